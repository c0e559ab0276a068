//! `wall_beads`: see [`lbmd_apps::programs::wall_beads`].

fn main() {
    lbmd_apps::programs::wall_beads::main();
}
