//! `accuracy_cost`: see [`lbmd_apps::programs::accuracy_cost`].

fn main() {
    lbmd_apps::programs::accuracy_cost::main();
}
