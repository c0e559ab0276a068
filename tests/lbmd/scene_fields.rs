//! A property test over a scene's fields (issue "every input answered"): each of `grid`, `a`,
//! `tau`, `dt`, the density, the viscosity, `kT`, the bead mass and the friction drawn from
//! sane values and from hostile ones (0, negative, NaN, infinite, 1e300, 1e-300). The build
//! either refuses with a typed error whose message names what was wrong, or the system runs
//! steps with a finite state and its momentum conserved: nothing panics, nothing runs into
//! garbage.

use lbmd::Error;
use lbmd::coupling::{FdtFriction, Update};
use lbmd::execution::Execution;
use lbmd::particles::{KremerGrest, Particles};
use lbmd::scene::Scene;
use lbmd::system::System;
use nalgebra::Vector3;
use proptest::prelude::*;

/// One execution for all cases: each friction limit is worked out once.
static EXECUTION: std::sync::LazyLock<Execution> = std::sync::LazyLock::new(Execution::default);

/// A field: mostly a sane value (a log-uniform factor of 0.1..10 around `typical`), else a
/// hostile one (each of the six in about 2 % of the cases).
fn field(typical: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        48 => (-1.0f64..1.0).prop_map(move |e| typical * 10f64.powf(e)),
        1 => Just(0.0),
        1 => Just(-typical),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(1e300),
        1 => Just(1e-300),
    ]
}

/// The scene, built with a 3-bead chain (LJ sizes) and FDT friction, or the refusal.
fn build(scene: &Scene, mass: f64, zeta: f64, midpoint: bool) -> lbmd::Result<System> {
    let (chain, force_field) = KremerGrest::chain(3, scene.grid[0] as f64 * scene.a, 1)?;
    let mut beads = Particles::new(*chain.simbox());
    for i in 0..chain.len() {
        beads.add(chain.positions()[i], Vector3::zeros(), mass, 0)?;
    }
    let update = if midpoint { Update::Midpoint } else { Update::Explicit };
    let coupling = FdtFriction::new(zeta, 1)?.with_update(update);
    scene.system()?.execution(EXECUTION.clone()).beads(beads, force_field).coupling(coupling).build()
}

/// The sum of the magnitudes of every momentum in `system` (nodes and beads, scene units),
/// plus the fluid's mass times the lattice's velocity unit `a / tau` (a node's momentum is a sum
/// of populations of its density's size: its round-off is relative to that): what round-off is
/// relative to.
fn momentum_scale(system: &System) -> f64 {
    let (fluid, units, beads) = (system.fluid().unwrap(), system.units(), system.particles().unwrap());
    let nodes: f64 = (0..fluid.n_nodes())
        .map(|c| units.momentum_from_lattice(Vector3::from(fluid.momentum_density(c)).norm() + fluid.density(c)))
        .sum();
    nodes + beads.velocities().iter().zip(beads.masses()).map(|(v, m)| m * v.norm()).sum::<f64>() + f64::MIN_POSITIVE
}

proptest! {
    // A fixed seed: the same 128 scenes every run (400 and 1500 cases passed as well).
    #![proptest_config(ProptestConfig {
        cases: 128,
        rng_seed: proptest::test_runner::RngSeed::Fixed(25),
        ..ProptestConfig::default()
    })]

    #[test]
    fn a_scene_is_refused_by_name_or_runs_finite_and_conserving(
        n in prop::sample::select(vec![0usize, 1, 2, 4, 6, 8, 8, 8]),
        a in field(1.0),
        tau in field(0.01),
        k in prop::sample::select(vec![1.0f64, 2.0, 4.0, 2.5]),
        density in field(0.85),
        viscosity in field(2.4),
        kt in field(1.0),
        mass in field(1.0),
        zeta in field(20.0),
        midpoint in any::<bool>(),
    ) {
        let scene = Scene { grid: [n, n, n], a, tau, dt: tau / k, density, viscosity, kt, ..Scene::default() };
        match build(&scene, mass, zeta, midpoint) {
            Err(err) => {
                prop_assert!(
                    matches!(err, Error::InvalidParameter { .. } | Error::SceneMismatch { .. }),
                    "{scene:?} m {mass} zeta {zeta}: refused as {err:?}"
                );
                prop_assert!(err.to_string().len() > 20, "{err}");
            }
            Ok(mut system) => {
                let p0 = system.total_momentum();
                let mut scale = momentum_scale(&system);
                for step in 0..3 {
                    let stepped = system.step();
                    prop_assert!(stepped.is_ok(), "{scene:?} m {mass} zeta {zeta} midpoint {midpoint}: step {step}: {stepped:?}");
                    scale = scale.max(momentum_scale(&system));
                }
                let p = system.total_momentum();
                let beads = system.particles().unwrap();
                prop_assert!(beads.positions().iter().chain(beads.velocities()).all(|v| v.iter().all(|c| c.is_finite())));
                prop_assert!((p - p0).norm() <= 1e-12 * scale, "{scene:?}: momentum {p0:?} -> {p:?} (scale {scale:e})");
            }
        }
    }
}
