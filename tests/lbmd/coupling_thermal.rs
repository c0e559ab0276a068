//! Beads in a thermal fluid (all-mode noise, AD98 section 3.2): with `FdtFriction` the bead
//! temperature is the fluid's and the velocity autocorrelation is the kicked-bead response
//! (Fig. 3); with `PlainFriction` the bead is colder, more so at small `zeta` (Fig. 2).
//! Tolerances: 3 standard errors from 20 block averages of 3000 LB steps (>= 30 relaxation
//! times `m / zeta`).

use crate::validation::Friction;
use crate::validation::{BeadDiffusion, ThermalBeads, ThermalBeadsResult, bead_diffusion, thermal_beads};
use lbmd::coupling::{PlainFriction, Spreading};
use lbmd::lattice::{CollisionParams, D3Q18, D3Q19, FluidParams, Lattice, Noise};
use lbmd::mapping::{KickedBead, cell_positions};
use lbmd::scene::Scene;

fn fluid() -> FluidParams {
    FluidParams::new([8; 3], CollisionParams::new(-1.75)).with_density(0.85).with_temperature(1e-4, Noise::AllModes)
}

fn run<L: Lattice>(friction: Friction, zeta: f64, k: u32, vacf_lags: usize, seed: u64) -> ThermalBeadsResult {
    let scene = ThermalBeads {
        fluid: fluid().with_seed(seed),
        beads: 8,
        mass: 1.0,
        friction,
        zeta,
        spreading: Spreading::Trilinear,
        update: lbmd::coupling::Update::Explicit,
        substeps: k,
        equilibration: 2000,
        steps: 60_000,
        vacf_lags,
        blocks: 20,
        seed,
    };
    thermal_beads::<L>(&scene).unwrap()
}

/// Bead `kT` = fluid `kT` (times `1 - m/M`, total momentum fixed) for `zeta tau / (rho a^3)` up to
/// 0.035, with k = 1 and 4 sub-steps. Larger frictions are hotter by a discretisation error of the
/// explicit coupling, `O(zeta tau / rho a^3)`: measured and reported in docs/validation.md.
#[test]
fn fdt_bead_temperature_is_the_fluids() {
    let cases: [(f64, u32, bool); 4] = [(0.01, 1, false), (0.03, 1, false), (0.03, 4, false), (0.03, 1, true)];
    for (zeta, k, q19) in cases {
        let r =
            if q19 { run::<D3Q19>(Friction::Fdt, zeta, k, 0, 11) } else { run::<D3Q18>(Friction::Fdt, zeta, k, 0, 7) };
        let (got, err, want) = (r.kt_bead_ratio.mean, r.kt_bead_ratio.error, r.kt_expected_ratio);
        assert!(
            (got - want).abs() < 3.0 * err,
            "zeta {zeta} k {k} D3Q19 {q19}: kT ratio {got:.4} +- {err:.4}, want {want:.4}"
        );
    }
}

/// AD98 Fig. 3: `<V(t) V(0)> / <V^2>` of the thermal bead equals the cell-averaged response of a
/// bead kicked in the resting fluid, lag by lag (0..60 LB steps, each within 3 standard errors).
#[test]
fn fdt_vacf_is_the_kicked_response() {
    let (zeta, lags) = (0.03, 60);
    let r = run::<D3Q18>(Friction::Fdt, zeta, 1, lags, 5);
    let kicked = KickedBead {
        fluid: FluidParams { kt: 0.0, noise: Noise::None, ..fluid() },
        mass: 1.0,
        coupling: PlainFriction::new(zeta).unwrap(),
        substeps: 1,
    };
    let positions = cell_positions(8, [4.0; 3]);
    let mut response = vec![0.0; lags + 1];
    for &p in &positions {
        for (avg, v) in response.iter_mut().zip(kicked.response::<D3Q18>(p, lags).unwrap()) {
            *avg += v / positions.len() as f64;
        }
    }
    for l in 1..=lags {
        let c = r.vacf[l];
        assert!(
            (c.mean - response[l]).abs() < 3.0 * c.error,
            "lag {l}: VACF {:.4} +- {:.4}, kicked {:.4}",
            c.mean,
            c.error,
            response[l]
        );
    }
}

/// AD98 Fig. 2: without the random force the bead only picks up the interpolated fluid velocity
/// it is dragged along with, so it is colder than the fluid, and colder still at small `zeta`
/// (the fluid velocity decorrelates faster than the bead can follow).
#[test]
fn plain_friction_bead_is_colder_than_the_fluid() {
    let small = run::<D3Q18>(Friction::Plain, 0.1, 1, 0, 3).kt_bead_ratio;
    let large = run::<D3Q18>(Friction::Plain, 1.0, 1, 0, 3).kt_bead_ratio;
    assert!(small.mean + 3.0 * small.error < large.mean - 3.0 * large.error, "{small:?} vs {large:?}");
    assert!(large.mean + 3.0 * large.error < 1.0, "zeta 1: {large:?}");
}

/// One bead in an odd 9^3 box (no staggered modes) at kT 1e-4 with all-mode noise, its full- and
/// half-step temperatures against the linear-response prediction (`coupling::bead_temperature`,
/// cell-averaged on a 12^3 midpoint grid, whose truncation error is below 1e-3 here: 1.1430,
/// 1.1483, 1.1502, 1.1515 for grids of 4^3 .. 12^3 at zeta = 1), each within 3 standard errors
/// of 20 blocks, and each more than 3 standard errors from the fluid's temperature: the scheme's
/// own, not equipartition.
fn follows_linear_response(friction: Friction, zeta: f64, substeps: u32, seed: u64, steps: usize) {
    let fluid = FluidParams::new([9; 3], CollisionParams::new(-1.75))
        .with_density(0.85)
        .with_temperature(1e-4, Noise::AllModes);
    let scene = ThermalBeads {
        fluid: fluid.with_seed(seed),
        beads: 1,
        mass: 1.0,
        friction,
        zeta,
        spreading: Spreading::Trilinear,
        update: lbmd::coupling::Update::Explicit,
        substeps,
        equilibration: 2000,
        steps,
        vacf_lags: 0,
        blocks: 20,
        seed,
    };
    let got = thermal_beads::<D3Q18>(&scene).unwrap();
    let want = scene.predicted::<D3Q18>(6).unwrap();
    for (name, g, w) in [("full", got.kt_bead_ratio, want.full_step), ("half", got.kt_half_step_ratio, want.half_step)]
    {
        let case = format!("{friction:?} zeta {zeta}, {substeps} sub-steps, {name}-step");
        assert!(
            (g.mean - w).abs() < 3.0 * g.error,
            "{case}: measured {:.4} +- {:.4}, predicted {w:.4}",
            g.mean,
            g.error
        );
        assert!(
            (g.mean - got.kt_expected_ratio).abs() > 3.0 * g.error,
            "{case}: measured {:.4} +- {:.4} cannot tell the prediction from the fluid's {:.4}",
            g.mean,
            g.error,
            got.kt_expected_ratio
        );
    }
}

/// Beyond small `zeta` the bead temperature of the discrete scheme is not the fluid's, and linear
/// response predicts by how much: the FDT coupling at zeta = 0.3 and 1 (predicted 3.7 % and 15 %
/// hot at the full step) and the plain one at zeta = 1, 50 000 LB steps each (measured: 1.029(9),
/// 1.158(8), 0.190(5) at the full step against 1.0375, 1.1516, 0.1830). The same runs 4x longer
/// (the test's length before issue 24), and at other frictions: `particle_temperature`
/// (docs/validation.md 7.3).
#[test]
fn bead_temperature_follows_linear_response() {
    for (friction, zeta, seed) in [(Friction::Fdt, 0.3, 21), (Friction::Fdt, 1.0, 22), (Friction::Plain, 1.0, 23)] {
        follows_linear_response(friction, zeta, 1, seed, 50_000);
    }
}

/// With 4 MD sub-steps per LB step the FDT coupling at zeta = 1 is predicted 15 % hot at the full
/// step and 31 % at the half step: the fluid velocity the bead reads is 4 sub-steps old at the
/// end of the LB step. 200 000 LB steps, as before the reduction of its k = 1 companions: longer
/// runs put the measurement about 0.5 % below the prediction (400 000 steps, seeds 24 and 25:
/// 1.1462(21) and 1.1487(20) against 1.1529, 1.1534 on a finer position grid), an open question
/// recorded in docs/validation.md 7.3; this run (1.1472(25)) is within 3 standard errors.
#[test]
fn bead_temperature_with_substeps_follows_linear_response() {
    follows_linear_response(Friction::Fdt, 1.0, 4, 24, 200_000);
}

/// The prediction's response covers 8 relaxation times `m / zeta` of the bead (a fixed 512 LB
/// steps gave 0.967 for `m / zeta` = 1000, where the scheme gives 0.9997), and a bead slower
/// than 4096 LB steps is refused by name.
#[test]
fn bead_temperature_resolves_slow_beads_and_refuses_slower() {
    use lbmd::coupling::FrictionCoupling;
    let fluid = FluidParams::new([9; 3], CollisionParams::new(-1.75))
        .with_density(0.85)
        .with_temperature(1e-4, Noise::AllModes);
    let want = 1.0 - 1.0 / (0.85 * 729.0 + 1.0);
    let slow = lbmd::coupling::FdtFriction::new(1e-3, 1).unwrap().with_update(lbmd::coupling::Update::Midpoint);
    let t = slow.bead_temperature_lattice::<D3Q18>(&fluid, 1.0, 1, 1).unwrap();
    assert!((t.half_step - want).abs() < 1e-3, "m / zeta = 1000: {t:?}, want {want}");
    let err = slow.bead_temperature_lattice::<D3Q18>(&fluid, 5.0, 1, 1).unwrap_err().to_string();
    assert!(err.contains("bead relaxation time m / zeta") && err.contains("4096"), "{err}");
}

/// A free bead's long-time diffusion is `kT / zeta_eff`, the kicked bead's effective friction in
/// the same box (the FDT at the level of `D`, docs/validation.md 8.5; the example
/// `bead_diffusion` runs 64 beads in 16^3 at three frictions): 8 beads in 8^3 in the AD99
/// solvent (LJ units), zeta 20 m/tau_LJ, 2000 tau_LJ, `D` at a lag of 10 tau_LJ within 3
/// standard errors of 10 blocks (measured: 1.026 +- 0.015).
#[test]
fn fdt_bead_diffuses_as_kt_over_zeta_eff() {
    let run = BeadDiffusion {
        scene: Scene { grid: [8; 3], seed: 3, ..Scene::default() },
        zeta: 20.0,
        update: lbmd::coupling::Update::Explicit,
        per_axis: 2,
        equilibration: 5000,
        steps: 200_000,
        every: 100,
        lag: 10,
        blocks: 10,
    };
    let r = bead_diffusion(&run).unwrap();
    let (d, err) = (r.d.mean, r.d.error);
    assert!(err < 0.03 * r.predicted, "error {err} of D = {d}");
    assert!((d - r.predicted).abs() < 3.0 * err, "D = {d} +- {err} against kT / zeta_eff = {}", r.predicted);
}
