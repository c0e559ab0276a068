//! Thermal equilibrium of the fluctuating fluid: equipartition with all-mode noise, the
//! long-wavelength limits of the AD98 stress noise.

use crate::validation::{equipartition_factor, thermal_equilibrium};
use lbmd::lattice::{CollisionParams, D3Q19, FluidParams, Lattice, Noise, Variates};
use lbmd::observables::BlockAverage;

use crate::both_lattices;

/// `|measured - want| <= 3.5 sigma` (fails by chance with probability 5e-4 per assertion).
fn assert_within(what: &str, got: BlockAverage, want: f64) {
    let z = (got.mean - want) / got.error;
    assert!(z.abs() <= 3.5, "{what}: {:.5} +- {:.5}, want {want:.5} (z = {z:+.1})", got.mean, got.error);
}

/// All-mode noise: per-node kinetic energy and density fluctuations at equipartition, with the
/// exact finite-box factor (1 - 1/N) of an odd box with zero total momentum, for several
/// eigenvalue sets.
fn all_modes<L: Lattice>() {
    let sets = [
        CollisionParams::new(-1.0),
        CollisionParams::new(-1.9).with_bulk(-0.5),
        // Shear -0.9: -0.5 (nu = 0.5) is past the 5^3 grid's Newtonian limit nu < 5 / (4 pi sqrt 3) = 0.23.
        CollisionParams::new(-0.9).with_bulk(-1.5).with_ghosts(-1.2, -0.8),
    ];
    for (i, c) in sets.into_iter().enumerate() {
        let p = FluidParams::new([5, 5, 5], c).with_temperature(1e-5, Noise::AllModes).with_seed(11 + i as u64);
        let r = thermal_equilibrium::<L>(p, 50, 4000, 5, 20).unwrap();
        let want = 1.0 - 1.0 / 125.0;
        assert_eq!(equipartition_factor([5, 5, 5]), want);
        assert_within(&format!("{} {c:?}: kT per node", L::NAME), r.kt_node_ratio, want);
        assert_within(&format!("{} {c:?}: density variance", L::NAME), r.density_var_ratio, want);
    }
}

/// An even box: the staggered momentum never thermalises, one more 1/N per even axis.
fn even_box<L: Lattice>() {
    let p =
        FluidParams::new([4, 4, 3], CollisionParams::new(-1.2)).with_temperature(1e-5, Noise::AllModes).with_seed(8);
    let r = thermal_equilibrium::<L>(p, 50, 4000, 5, 20).unwrap();
    let want = equipartition_factor([4, 4, 3]);
    assert!((want - (1.0 - 1.0 / 48.0 - 2.0 / 144.0)).abs() < 1e-15);
    assert_within(&format!("{}: kT per node, even box", L::NAME), r.kt_node_ratio, want);
}
both_lattices!(even_box_keeps_staggered_momentum_cold, even_box);
both_lattices!(all_mode_noise_gives_equipartition, all_modes);

/// AD98 stress noise: only the long-wavelength limits are fixed by theory,
/// `S_T(k -> 0) = 1` and `S_L(k -> 0) = (4 nu / 3) / (4 nu / 3 + nu_b)` (no bulk noise). Both
/// are extrapolated by a fit `a + b k^2` over the three smallest `k`.
fn stress_noise<L: Lattice>() {
    let c = CollisionParams::new(-1.0).with_bulk(-1.0);
    let p = FluidParams::new([24, 4, 4], c).with_temperature(1e-5, Noise::Stress).with_seed(5);
    let r = thermal_equilibrium::<L>(p, 500, 6000, 20, 20).unwrap();
    let fit = |pick: fn(&crate::validation::SpectrumPoint) -> BlockAverage| {
        // Weighted least squares of y = a + b k^2; returns a with its error.
        let pts: Vec<(f64, BlockAverage)> = r.spectrum[..3].iter().map(|s| (s.k * s.k, pick(s))).collect();
        let (mut s, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (x, y) in &pts {
            let w = 1.0 / (y.error * y.error);
            s += w;
            sx += w * x;
            sy += w * y.mean;
            sxx += w * x * x;
            sxy += w * x * y.mean;
        }
        let det = s * sxx - sx * sx;
        BlockAverage { mean: (sxx * sy - sx * sxy) / det, error: (sxx / det).sqrt() }
    };
    let nu = c.shear_viscosity();
    let nu_b = c.bulk_viscosity::<L>();
    assert_within(&format!("{}: S_T(0)", L::NAME), fit(|s| s.transverse), 1.0);
    assert_within(&format!("{}: S_L(0)", L::NAME), fit(|s| s.longitudinal), (4.0 * nu / 3.0) / (4.0 * nu / 3.0 + nu_b));
    // And the node average is well below kT (measured in docs/validation.md).
    assert!(r.kt_node_ratio.mean < 0.6, "{}: {:?}", L::NAME, r.kt_node_ratio);
}
both_lattices!(stress_noise_long_wavelength_limits, stress_noise);

/// Gaussian variates: the same equipartition as the uniform ones, and every node's velocity and
/// ghost mode normal (excess kurtosis 0). With uniform variates the ghost mode, relaxed to zero
/// memory at eigenvalue -1, keeps a measurable deficit (docs/accuracy-cost.md).
#[test]
fn gaussian_variates_give_equipartition_and_normal_modes() {
    let p = FluidParams::new([5, 5, 5], CollisionParams::new(-1.0))
        .with_temperature(1e-5, Noise::AllModes)
        .with_variates(Variates::Gaussian)
        .with_seed(21);
    let r = thermal_equilibrium::<D3Q19>(p, 50, 4000, 5, 20).unwrap();
    let want = equipartition_factor([5, 5, 5]);
    assert_within("Gaussian variates: kT per node", r.kt_node_ratio, want);
    assert_within("Gaussian variates: density variance", r.density_var_ratio, want);
    assert_within("Gaussian variates: kurtosis of u_x", r.velocity_kurtosis, 0.0);
    assert_within("Gaussian variates: kurtosis of a ghost", r.ghost_kurtosis, 0.0);
    let uniform = thermal_equilibrium::<D3Q19>(p.with_variates(Variates::Uniform), 50, 16000, 5, 20).unwrap();
    let z = uniform.ghost_kurtosis.mean / uniform.ghost_kurtosis.error;
    assert!(z < -3.5, "uniform variates: ghost kurtosis {:?}", uniform.ghost_kurtosis);
}
