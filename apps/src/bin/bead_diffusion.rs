//! `bead_diffusion`: see [`lbmd_apps::programs::bead_diffusion`].

fn main() {
    lbmd_apps::programs::bead_diffusion::main();
}
