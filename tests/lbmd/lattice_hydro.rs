//! Hydrodynamics: viscosity (eq. 3), sound speed and a forced flow, on both lattices.

use crate::validation::{kolmogorov_flow, shear_wave, sound_wave};
use lbmd::lattice::{CollisionParams, Lattice};

use crate::both_lattices;

/// The measured viscosity matches eq. 3 within 1 % from lambda = -0.5 to the edge at -1.9.
fn viscosity<L: Lattice>() {
    for lambda in [-0.5, -1.0, -1.5, -1.9] {
        let r = shear_wave::<L>(CollisionParams::new(lambda), 32, 2.0).unwrap();
        let err = r.nu_measured / r.nu_theory - 1.0;
        assert!(err.abs() < 0.01, "{} lambda {lambda}: nu {} vs {} ({err:+.2e})", L::NAME, r.nu_measured, r.nu_theory);
    }
}
both_lattices!(shear_wave_viscosity_matches_eq3, viscosity);

/// The measured speed of sound matches c_s within 1 %.
fn sound<L: Lattice>() {
    for lambda in [-1.0, -1.75] {
        let r = sound_wave::<L>(CollisionParams::new(lambda), 64, 6.0).unwrap();
        let err = r.cs_measured / r.cs_theory - 1.0;
        assert!(err.abs() < 0.01, "{} lambda {lambda}: c_s {} vs {} ({err:+.2e})", L::NAME, r.cs_measured, r.cs_theory);
    }
}
both_lattices!(sound_speed_matches_cs, sound);

/// The Kolmogorov flow matches its analytic profile (with the lattice's O(k^2) term) to 1e-3;
/// the continuum profile differs by the O(k^2) term itself.
fn kolmogorov<L: Lattice>() {
    for lambda in [-1.0, -1.5] {
        let r = kolmogorov_flow::<L>(CollisionParams::new(lambda), 32, 1e-6, 25.0).unwrap();
        let err = r.amplitude / r.amplitude_theory - 1.0;
        assert!(err.abs() < 1e-3, "{} lambda {lambda}: amplitude error {err:+.2e}", L::NAME);
        assert!(r.profile_error < 2e-3, "{} lambda {lambda}: profile error {:.2e}", L::NAME, r.profile_error);
    }
}
both_lattices!(kolmogorov_flow_matches_profile, kolmogorov);
