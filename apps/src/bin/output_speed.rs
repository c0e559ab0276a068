//! `output_speed`: see [`lbmd_apps::programs::output_speed`].

fn main() {
    lbmd_apps::programs::output_speed::main();
}
