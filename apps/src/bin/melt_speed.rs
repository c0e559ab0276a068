//! `melt_speed`: see [`lbmd_apps::programs::melt_speed`].

fn main() {
    lbmd_apps::programs::melt_speed::main();
}
