//! `channel_flow`: see [`lbmd_apps::programs::channel_flow`].

fn main() {
    lbmd_apps::programs::channel_flow::main();
}
