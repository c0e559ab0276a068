//! `wall_mobility`: see [`lbmd_apps::programs::wall_mobility`].

fn main() {
    lbmd_apps::programs::wall_mobility::main();
}
