//! `particle_temperature`: see [`lbmd_apps::programs::particle_temperature`].

fn main() {
    lbmd_apps::programs::particle_temperature::main();
}
