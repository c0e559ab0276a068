//! `stability`: see [`lbmd_apps::programs::stability`].

fn main() {
    lbmd_apps::programs::stability::main();
}
