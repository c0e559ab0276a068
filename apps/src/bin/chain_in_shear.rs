//! `chain_in_shear`: see [`lbmd_apps::programs::chain_in_shear`].

fn main() {
    lbmd_apps::programs::chain_in_shear::main();
}
