//! `kicked_particle`: see [`lbmd_apps::programs::kicked_particle`].

fn main() {
    lbmd_apps::programs::kicked_particle::main();
}
