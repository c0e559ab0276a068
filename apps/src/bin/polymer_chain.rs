//! `polymer_chain`: see [`lbmd_apps::programs::polymer_chain`].

fn main() {
    lbmd_apps::programs::polymer_chain::main();
}
