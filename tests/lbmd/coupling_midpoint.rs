//! The midpoint update (`coupling::Update::Midpoint`): its first step is the solved time-centred
//! map, the bead temperature is the fluid's for every `zeta` (FDT exact for one bead), with one
//! MD step per LB step and with several, and it is stable far past the explicit update's limit.

use crate::validation::{Friction, ThermalBeads, thermal_beads};
use lbmd::coupling::{FdtFriction, PlainFriction, Spreading, Update, friction_limit_lattice};
use lbmd::lattice::{CollisionParams, D3Q18, D3Q19, FluidParams, Lattice, Noise};
use lbmd::particles::{Fene, ForceField, LennardJones, Particles, SimBox};
use lbmd::system::SystemBuilder;
use nalgebra::Vector3;

use crate::both_lattices;

const RHO: f64 = 0.85;

fn fluid(n: usize) -> FluidParams {
    FluidParams::new([n; 3], CollisionParams::new(-1.75)).with_density(RHO)
}

/// From rest, the first step is `V1/V0 = 1 - zeta / (m c)` with `c = 1 + zeta (1/m + S)/2` and
/// `S = sum_n w_n^2 / rho` (to 1e-14): the bead's and the fluid's velocities both time-centred.
fn first_step<L: Lattice>() {
    let (zeta, m) = (2.0, 1.5);
    let r = Vector3::new(3.3, 4.7, 2.1);
    let mut beads = Particles::new(SimBox::cubic(8.0).unwrap());
    beads.add(r, Vector3::new(1e-3, 0.0, 0.0), m, 0).unwrap();
    let mut s = SystemBuilder::<L, LennardJones, Fene>::new()
        .fluid(fluid(8))
        .beads(beads, ForceField::new(1))
        .coupling(PlainFriction::new(zeta).unwrap().with_update(Update::Midpoint))
        .build()
        .unwrap();
    s.step().unwrap();
    let p = s.particles().unwrap();
    let v1 = p.velocities()[0].x + p.forces()[0].x / (2.0 * m);
    // The force acts where the first drift took the bead: r + V0 dt.
    let w: f64 = lbmd::coupling::trilinear([8; 3], [r.x + 1e-3, r.y, r.z]).iter().map(|(_, w)| w * w).sum();
    let want = 1.0 - zeta / (m * (1.0 + 0.5 * zeta * (1.0 / m + w / RHO)));
    assert!((v1 / 1e-3 - want).abs() < 1e-14, "{}: {} want {want}", L::NAME, v1 / 1e-3);
}
both_lattices!(midpoint_first_step_is_the_time_centred_map, first_step);

/// One FDT bead of mass 1 in a 9^3 fluid at kT = 1e-5 with the midpoint update, 150 000 LB steps.
fn one_bead(zeta: f64, substeps: u32, seed: u64) -> ThermalBeads {
    ThermalBeads {
        fluid: fluid(9).with_temperature(1e-5, Noise::AllModes).with_seed(seed),
        beads: 1,
        mass: 1.0,
        friction: Friction::Fdt,
        zeta,
        spreading: Spreading::Trilinear,
        update: Update::Midpoint,
        substeps,
        equilibration: 2000,
        steps: 150_000,
        vacf_lags: 0,
        blocks: 20,
        seed,
    }
}

/// `m <V^2> / kT` of the velocity the friction acts on is `1 - m/M` within 3 standard errors at
/// zeta = 1 and 10 (the explicit update: 15 % hot at 1, unstable at 10), one bead in 9^3 for
/// 150 000 steps at the paper's kT = 1e-5 (at 1e-4 and zeta = 10 two seeds gave 1.0059(25) and
/// 0.9954(22): the bead then moves about a cell within its velocity correlation time, a
/// nonlinear effect outside the fixed-position theory, and the block errors undercount it); and `bead_temperature` says exactly `1 - m/M` too (to 1e-4: it leaves out the
/// zero mode, whose share is that `m/M`).
#[test]
fn midpoint_bead_temperature_is_the_fluids_past_the_explicit_limit() {
    for (zeta, seed) in [(1.0, 31), (10.0, 32)] {
        let scene = one_bead(zeta, 1, seed);
        let r = thermal_beads::<D3Q18>(&scene).unwrap();
        let (got, err, want) = (r.kt_half_step_ratio.mean, r.kt_half_step_ratio.error, r.kt_expected_ratio);
        assert!((got - want).abs() < 3.0 * err, "zeta {zeta}: {got:.4} +- {err:.4}, want {want:.4}");
        let predicted = scene.predicted::<D3Q18>(2).unwrap();
        assert!((predicted.half_step - want).abs() < 1e-4, "zeta {zeta}: predicted {predicted:?}, want {want}");
    }
}

/// Far past the explicit limit (zeta = 100 x it) a kicked bead settles, light or heavy, on a node,
/// and so do 8 beads crowded into one cell; and the builder asks for no limit.
#[test]
fn midpoint_is_stable_past_the_explicit_limit() {
    for m in [0.1, 1.0, 100.0] {
        let limit = friction_limit_lattice::<D3Q19>(&fluid(8), Spreading::Trilinear, m, 1).unwrap().zeta;
        let mut beads = Particles::new(SimBox::cubic(8.0).unwrap());
        beads.add(Vector3::new(4.0, 4.0, 4.0), Vector3::new(1e-3, 0.0, 0.0), m, 0).unwrap();
        let mut s = SystemBuilder::<D3Q19, LennardJones, Fene>::new()
            .fluid(fluid(8))
            .beads(beads, ForceField::new(1))
            .coupling(PlainFriction::new(100.0 * limit).unwrap().with_update(Update::Midpoint))
            .build()
            .unwrap();
        s.run(3000).unwrap();
        let plateau = m / (m + RHO * 512.0);
        let v = s.particles().unwrap().velocities()[0].x / 1e-3;
        assert!((v / plateau - 1.0).abs() < 1e-3, "m {m}: V/V0 {v:e}, plateau {plateau:e}");
    }
    let mut crowd = Particles::new(SimBox::cubic(8.0).unwrap());
    for i in 0..8 {
        let d = [i & 1, (i >> 1) & 1, (i >> 2) & 1].map(|b| 0.2 + 0.6 * b as f64);
        crowd.add(Vector3::new(4.0 + d[0], 4.0 + d[1], 4.0 + d[2]), Vector3::new(1e-3, 0.0, -1e-3), 1.0, 0).unwrap();
    }
    let mut s = SystemBuilder::<D3Q19, LennardJones, Fene>::new()
        .fluid(fluid(8).with_temperature(1e-4, Noise::AllModes))
        .beads(crowd, ForceField::new(1))
        .coupling(FdtFriction::new(200.0, 3).unwrap().with_update(Update::Midpoint))
        .build()
        .unwrap();
    s.run(3000).unwrap();
    let t = s.particles().unwrap().temperature();
    assert!(t.is_finite() && t < 1e-2, "crowded beads: T = {t}");
}

/// With `k` = 2 and 4 MD sub-steps per LB step the bead reads its own impulses of the earlier
/// sub-steps (the fluid steps once per `k`), and the temperature of the velocity the friction
/// acts on stays `1 - m/M` within 3 standard errors: one bead in 9^3, zeta = 10 per LB step
/// (the explicit update is unstable there at k = 1), 150 000 LB steps at kT = 1e-5, as
/// `bead_temperature` predicts; the stored full-step velocity is colder, also as predicted
/// (0.70 at k = 2, 0.81 at k = 4: `1 / (1 + zeta dt / 2m)` roughly). Without the
/// bead's own impulses the same scheme runs 12 % cold at k = 2 (0.875(5)). Total momentum is
/// conserved to round-off with the sub-steps too.
#[test]
fn midpoint_with_substeps_keeps_the_fluids_temperature() {
    for (substeps, seed) in [(2, 41), (4, 42)] {
        let scene = one_bead(10.0, substeps, seed);
        let r = thermal_beads::<D3Q18>(&scene).unwrap();
        let (got, err, want) = (r.kt_half_step_ratio.mean, r.kt_half_step_ratio.error, r.kt_expected_ratio);
        assert!((got - want).abs() < 3.0 * err, "k = {substeps}: {got:.4} +- {err:.4}, want {want:.4}");
        let predicted = scene.predicted::<D3Q18>(2).unwrap();
        assert!((predicted.half_step - want).abs() < 1e-4, "k = {substeps}: predicted {predicted:?}, want {want}");
        let (full, full_err) = (r.kt_bead_ratio.mean, r.kt_bead_ratio.error);
        assert!(
            (full - predicted.full_step).abs() < 3.0 * full_err,
            "k = {substeps}: full step {full:.4} +- {full_err:.4}, predicted {:.4}",
            predicted.full_step
        );
    }
    let mut beads = Particles::new(SimBox::cubic(8.0).unwrap());
    beads.add(Vector3::new(1.3, 2.6, 3.1), Vector3::new(1e-3, -2e-3, 0.0), 1.0, 0).unwrap();
    let mut s = SystemBuilder::<D3Q19, LennardJones, Fene>::new()
        .fluid(fluid(8).with_temperature(1e-4, Noise::AllModes))
        .beads(beads, ForceField::new(1))
        .coupling(FdtFriction::new(10.0, 5).unwrap().with_update(Update::Midpoint))
        .substeps(4)
        .build()
        .unwrap();
    let p0 = s.total_momentum();
    s.run(500).unwrap();
    let drift = (s.total_momentum() - p0).norm();
    assert!(drift < 1e-12 * RHO * 512.0, "momentum drifted by {drift:e}");
}

/// At k = 4 sub-steps and zeta = 1 per LB step (zeta dt / m = 1/4 per sub-step) the exact
/// temperature does not cost dynamics. The midpoint update's normalised VACF lies closer to its
/// kicked response than the explicit update's to its own: averaged over lags 2..10, by more
/// than 3 standard errors (each scheme's error taken as the mean of its lags' errors, as if the
/// lags were fully correlated, which they nearly are). Neither is its response exactly, as a
/// discrete scheme's VACF need not be (docs/validation.md 7.3b, 400 000 steps: the midpoint
/// 2-4 % low, the explicit 4-25 %). And the kicked response itself, whose sum is the effective
/// friction, hardly depends on how the LB step is split with the midpoint update:
/// `zeta_eff` at k = 4 is within 0.2 % of k = 1 at zeta 0.1 (measured 0.12 %), where the
/// explicit update's is 3 % lower.
#[test]
fn midpoint_with_substeps_keeps_the_dynamics() {
    let lags = 10;
    let off = |update: Update, seed: u64| -> (f64, f64) {
        let scene = ThermalBeads { update, steps: 200_000, vacf_lags: lags, ..one_bead(1.0, 4, seed) };
        let r = thermal_beads::<D3Q18>(&scene).unwrap();
        let kicked = lbmd::mapping::KickedBead {
            fluid: fluid(9),
            mass: 1.0,
            coupling: PlainFriction::new(1.0).unwrap().with_update(update),
            substeps: 4,
        };
        let positions = lbmd::mapping::cell_positions(8, [4.5; 3]);
        let mut response = vec![0.0; lags + 1];
        for &p in &positions {
            for (avg, v) in response.iter_mut().zip(kicked.response::<D3Q18>(p, lags).unwrap()) {
                *avg += v / positions.len() as f64;
            }
        }
        let n = (lags - 1) as f64;
        let mean = (2..=lags).map(|l| r.vacf[l].mean - response[l]).sum::<f64>() / n;
        (mean, (2..=lags).map(|l| r.vacf[l].error).sum::<f64>() / n)
    };
    let (m, m_err) = off(Update::Midpoint, 51);
    let (e, e_err) = off(Update::Explicit, 52);
    assert!(
        e.abs() - m.abs() > 3.0 * m_err.hypot(e_err),
        "VACF - kicked over lags 2..10: {m:.4} +- {m_err:.4} (midpoint), {e:.4} +- {e_err:.4} (explicit)"
    );
    let zeta_eff = |update: Update, k: u32| {
        let kicked = lbmd::mapping::KickedBead {
            fluid: fluid(16),
            mass: 1.0,
            coupling: PlainFriction::new(0.1).unwrap().with_update(update),
            substeps: k,
        };
        lbmd::mapping::effective_friction_of::<D3Q18>(&kicked, 2, 3000).unwrap().0
    };
    let midpoint = zeta_eff(Update::Midpoint, 4) / zeta_eff(Update::Midpoint, 1) - 1.0;
    let explicit = zeta_eff(Update::Explicit, 4) / zeta_eff(Update::Explicit, 1) - 1.0;
    assert!(midpoint.abs() < 2e-3, "midpoint: zeta_eff at k = 4 {:+.3} % off k = 1", 100.0 * midpoint);
    assert!(explicit < -0.02, "explicit: zeta_eff at k = 4 {:+.3} % off k = 1", 100.0 * explicit);
}

/// The midpoint update's range (docs/stability.md): refused past `zeta dt / m = MIDPOINT_MAX`
/// for the lightest bead, with the largest friction in the scene's units; built up to it.
#[test]
fn midpoint_beyond_its_range_is_refused() {
    use lbmd::coupling::{MIDPOINT_MAX, Update};
    use lbmd::prelude::*;
    let scene = Scene { grid: [8; 3], dt: 0.0025, ..Scene::default() }; // k = 4
    let build = |zeta: f64| {
        let (chain, force_field) = KremerGrest::chain(5, 8.0, 1).unwrap();
        let coupling = FdtFriction::new(zeta, 1).unwrap().with_update(Update::Midpoint);
        scene.system().unwrap().beads(chain, force_field).coupling(coupling).build()
    };
    let largest = MIDPOINT_MAX * 1.0 / 0.0025;
    assert!(build(0.99 * largest).is_ok());
    let err = build(1.01 * largest).err().expect("past the range").to_string();
    assert!(err.contains("zeta dt / m = 252.50") && err.contains("zeta <= 1.0000e5"), "{err}");
}
