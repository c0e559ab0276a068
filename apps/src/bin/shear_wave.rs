//! `shear_wave`: see [`lbmd_apps::programs::shear_wave`].

fn main() {
    lbmd_apps::programs::shear_wave::main();
}
