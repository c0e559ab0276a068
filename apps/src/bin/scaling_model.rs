//! `scaling_model`: see [`lbmd_apps::programs::scaling_model`].

fn main() {
    lbmd_apps::programs::scaling_model::main();
}
