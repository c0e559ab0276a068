//! `sheared_fluid`: see [`lbmd_apps::programs::sheared_fluid`].

fn main() {
    lbmd_apps::programs::sheared_fluid::main();
}
