//! `vacf`: see [`lbmd_apps::programs::vacf`].

fn main() {
    lbmd_apps::programs::vacf::main();
}
