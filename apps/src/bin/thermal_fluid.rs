//! `thermal_fluid`: see [`lbmd_apps::programs::thermal_fluid`].

fn main() {
    lbmd_apps::programs::thermal_fluid::main();
}
