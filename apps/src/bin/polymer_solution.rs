//! `polymer_solution`: see [`lbmd_apps::programs::polymer_solution`].

fn main() {
    lbmd_apps::programs::polymer_solution::main();
}
