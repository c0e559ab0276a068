//! `rouse_scaling`: see [`lbmd_apps::programs::rouse_scaling`].

fn main() {
    lbmd_apps::programs::rouse_scaling::main();
}
