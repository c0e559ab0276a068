//! `friction_mapping`: see [`lbmd_apps::programs::friction_mapping`].

fn main() {
    lbmd_apps::programs::friction_mapping::main();
}
