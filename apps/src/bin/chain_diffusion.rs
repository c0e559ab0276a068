//! `chain_diffusion`: see [`lbmd_apps::programs::chain_diffusion`].

fn main() {
    lbmd_apps::programs::chain_diffusion::main();
}
