//! `custom_coupling`: see [`lbmd_apps::programs::custom_coupling`].

fn main() {
    lbmd_apps::programs::custom_coupling::main();
}
