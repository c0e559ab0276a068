//! f32 populations ([`Precision::F32`], stored and collided as deviations from the rest state):
//! the physics of the f64 fluid to f32's round-off, mass and momentum without drift, and the
//! same state for any thread count.

use crate::validation::{equipartition_factor, shear_wave_of, thermal_equilibrium};
use lbmd::lattice::{CollisionParams, Fluid, FluidParams, Lattice, Noise, Precision};
use lbmd::observables::BlockAverage;

use crate::both_lattices;

/// f32's unit round-off, `2^-24`.
const EPS32: f64 = 5.960_464_477_539_063e-8;

/// The shear wave decays at the f64 rate: its viscosity agrees with f64's to 1e-6 and its
/// amplitude at every step to 1e-6 of the start, from lambda = -1 to the edge at -1.9 (about
/// 6000 steps there). Collided as whole populations rather than as changes, with the rounded
/// f32 weights (1/18, 1/36 are no f32), the wave's viscosity is off by 1.4e-6 (D3Q19) and
/// 4.7e-6 (D3Q18) at lambda = -1.
fn shear_wave<L: Lattice>() {
    for lambda in [-1.0, -1.9] {
        let p = FluidParams::new([32, 1, 1], CollisionParams::new(lambda));
        let wide = shear_wave_of::<L>(p, 2.0).unwrap();
        let narrow = shear_wave_of::<L>(p.with_precision(Precision::F32), 2.0).unwrap();
        let what = format!("{} lambda {lambda}", L::NAME);
        let dnu = narrow.nu_measured / wide.nu_measured - 1.0;
        assert!(
            dnu.abs() < 1e-6,
            "{what}: nu f32 {} against f64 {} ({dnu:+.1e})",
            narrow.nu_measured,
            wide.nu_measured
        );
        let worst = narrow.series.iter().zip(&wide.series).map(|(a, b)| (a.1 - b.1).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-6, "{what}: amplitude differs from f64 by {worst:.1e} of the start");
    }
}
both_lattices!(f32_shear_wave_decays_at_the_f64_rate, shear_wave);

/// A uniform body force from rest: `u_obs = (t + 1/2) f / rho` after `t` steps, in f32 as in f64
/// (the forced kernel, the only place the momentum mode changes), to f32's round-off.
fn uniform_force<L: Lattice>() {
    let p = FluidParams::new([6, 5, 4], CollisionParams::new(-1.3)).with_precision(Precision::F32);
    let mut f = Fluid::<L>::new(p).unwrap();
    let g = [1e-5, -2e-5, 3e-5];
    f.set_external_force_density(|_| g).unwrap();
    let steps = 2000;
    f.run(steps).unwrap();
    for cell in [0, 57, f.n_nodes() - 1] {
        let u = f.velocity(cell);
        for a in 0..3 {
            let want = (steps as f64 + 0.5) * g[a];
            assert!((u[a] / want - 1.0).abs() < 1e-5, "{} cell {cell}: u_{a} {} want {want}", L::NAME, u[a]);
        }
    }
}
both_lattices!(f32_uniform_force_accelerates_exactly, uniform_force);

/// Total mass and momentum of a thermal f32 fluid change only by a random walk of round-off:
/// after `t` steps at most 5 standard deviations of a walk with one rounding of relative size
/// `2^-24` of the rms deviation `s` per value, `4 Q` values per node and step
/// (`5 * 2^-24 * s * sqrt(4 Q N t)`).
fn conservation<L: Lattice>() {
    let n = 8usize;
    let p = FluidParams::new([n; 3], CollisionParams::new(-1.5))
        .with_temperature(1e-4, Noise::AllModes)
        .with_precision(Precision::F32)
        .with_seed(4);
    let mut f = Fluid::<L>::new(p).unwrap();
    f.thermalize(5);
    let (m0, j0) = (f.total_mass(), f.total_momentum());
    let steps = 20_000;
    f.run(steps).unwrap();
    let cells = f.n_nodes();
    let s = ((0..cells)
        .flat_map(|c| {
            let pops = f.populations(c);
            (0..L::Q).map(move |q| (pops.as_ref()[q] - L::WEIGHTS[q]).powi(2)).collect::<Vec<_>>()
        })
        .sum::<f64>()
        / (cells * L::Q) as f64)
        .sqrt();
    let bound = 5.0 * EPS32 * s * ((4 * L::Q * cells) as f64 * steps as f64).sqrt();
    let (m, j) = (f.total_mass(), f.total_momentum());
    assert!((m - m0).abs() < bound, "{}: mass changed by {:.2e} (bound {bound:.2e})", L::NAME, m - m0);
    for a in 0..3 {
        let dj = j[a] - j0[a];
        assert!(dj.abs() < bound, "{}: momentum {a} changed by {dj:.2e} (bound {bound:.2e})", L::NAME);
    }
}
both_lattices!(f32_conserves_mass_and_momentum_to_round_off, conservation);

/// A uniform flow at Mach 0.04 keeps its momentum to 1e-6 over 10^4 steps.
fn uniform_flow<L: Lattice>() {
    let p = FluidParams::new([4, 4, 4], CollisionParams::new(-1.8)).with_precision(Precision::F32);
    let mut f = Fluid::<L>::new(p).unwrap();
    f.set_equilibrium(|_| (1.0, [0.02, -0.01, 0.005])).unwrap();
    let j0 = f.total_momentum();
    f.run(10_000).unwrap();
    let j = f.total_momentum();
    for a in 0..3 {
        let change = j[a] / j0[a] - 1.0;
        assert!(change.abs() < 1e-6, "{}: momentum {a} changed by {change:+.1e} of itself", L::NAME);
    }
}
both_lattices!(f32_uniform_flow_keeps_its_momentum, uniform_flow);

/// `|measured - want| <= 3.5 sigma`.
fn assert_within(what: &str, got: BlockAverage, want: f64) {
    let z = (got.mean - want) / got.error;
    assert!(z.abs() <= 3.5, "{what}: {:.5} +- {:.5}, want {want:.5} (z = {z:+.1})", got.mean, got.error);
}

/// All-mode noise in f32: kinetic energy and density fluctuations per node at equipartition,
/// with the exact finite-box factor, as `lattice_thermal` checks in f64.
fn equipartition<L: Lattice>() {
    let c = CollisionParams::new(-1.9).with_bulk(-0.5);
    let p = FluidParams::new([5, 5, 5], c)
        .with_temperature(1e-5, Noise::AllModes)
        .with_precision(Precision::F32)
        .with_seed(13);
    let r = thermal_equilibrium::<L>(p, 50, 4000, 5, 20).unwrap();
    let want = equipartition_factor([5, 5, 5]);
    assert_within(&format!("{} f32: kT per node", L::NAME), r.kt_node_ratio, want);
    assert_within(&format!("{} f32: density variance", L::NAME), r.density_var_ratio, want);
}
both_lattices!(f32_all_mode_noise_gives_equipartition, equipartition);
