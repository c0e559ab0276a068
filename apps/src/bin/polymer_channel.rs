//! `polymer_channel`: see [`lbmd_apps::programs::polymer_channel`].

fn main() {
    lbmd_apps::programs::polymer_channel::main();
}
