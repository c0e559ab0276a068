//! `kremer_grest_chain`: see [`lbmd_apps::programs::kremer_grest_chain`].

fn main() {
    lbmd_apps::programs::kremer_grest_chain::main();
}
