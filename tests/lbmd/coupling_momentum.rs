//! The coupled step conserves momentum (fluid + beads) to round-off and the fluid's mass
//! exactly, for both couplings and both spreadings, with and without noise, for k = 1, 2, 5 MD sub-steps per LB
//! step, and for beads on nodes, on cell faces and across the periodic boundary.

use lbmd::coupling::{FdtFriction, PlainFriction, Spreading};
use lbmd::execution::Execution;
use lbmd::lattice::{CollisionParams, D3Q18, D3Q19, FluidParams, Lattice, Noise};
use lbmd::particles::{Fene, ForceField, LennardJones, Particles, SimBox};
use lbmd::system::SystemBuilder;
use nalgebra::Vector3;
use proptest::prelude::*;

fn special(l: f64, u: f64, kind: u8) -> f64 {
    match kind {
        0 => -1e-16,                // just below 0: folds onto the upper edge
        1 => l * (1.0 - 1e-16),     // just below L
        2 => (u * l).floor(),       // on a node
        3 => (u * l).floor() + 0.5, // on a cell face
        _ => u * l,
    }
}

/// One execution for all cases, so that each lattice, mass, sub-step count and spreading has
/// its friction limit worked out once (the builder's stability check was 85 % of this test's
/// time when every case worked out its own).
static EXECUTION: std::sync::LazyLock<Execution> = std::sync::LazyLock::new(Execution::default);

fn conserves<L: Lattice>(
    beads: &[(f64, f64, f64, u8, f64)],
    k: u32,
    fdt: bool,
    spreading: Spreading,
    thermal: bool,
    seed: u64,
) -> Result<(), TestCaseError> {
    let n = 6;
    let kt = if thermal { 1e-4 } else { 0.0 };
    let fluid = FluidParams::new([n, n, n], CollisionParams::new(-1.5))
        .with_density(0.85)
        .with_temperature(kt, Noise::AllModes)
        .with_seed(seed);
    let mut p = Particles::new(SimBox::cubic(n as f64).unwrap());
    for (i, &(x, y, z, kind, v)) in beads.iter().enumerate() {
        let l = n as f64;
        let r = Vector3::new(special(l, x, kind), special(l, y, (kind + 1) % 5), special(l, z, (kind + 2) % 5));
        p.add(r, Vector3::new(v, -0.5 * v, 0.3 * v), 1.0 + (i % 3) as f64, 0).unwrap();
    }
    let ff: ForceField<LennardJones, Fene> = ForceField::new(1);
    let builder = SystemBuilder::<L, _, _>::new().fluid(fluid).beads(p, ff).substeps(k).execution(EXECUTION.clone());
    let mut sys = if fdt {
        // At kT = 0 the FDT coupling is asked for by name (it is then plain friction).
        let fdt = FdtFriction::new(0.5, seed).unwrap().with_spreading(spreading);
        builder.coupling(if thermal { fdt } else { fdt.accept_incomplete_noise() }).build().unwrap()
    } else {
        builder.coupling(PlainFriction::new(0.5).unwrap().with_spreading(spreading)).build().unwrap()
    };
    let f0 = sys.fluid().unwrap();
    let (m0, q0) = (f0.total_mass(), sys.total_momentum());
    let scale = 1.0 + (0..f0.n_nodes()).map(|c| Vector3::from(f0.momentum_density(c)).norm()).sum::<f64>();
    for _ in 0..4 {
        sys.step().unwrap();
        let q = sys.total_momentum();
        prop_assert!((q - q0).norm() <= 1e-14 * scale, "momentum {q0:?} -> {q:?} (scale {scale})");
    }
    let m1 = sys.fluid().unwrap().total_mass();
    prop_assert!((m1 - m0).abs() <= 1e-14 * m0, "mass {m0} -> {m1}");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn coupled_step_conserves_momentum_and_mass(
        beads in prop::collection::vec((0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0, 0u8..5, -0.05f64..0.05), 1..6),
        k in prop::sample::select(vec![1u32, 2, 5]),
        fdt in any::<bool>(),
        pair in any::<bool>(),
        thermal in any::<bool>(),
        q19 in any::<bool>(),
        seed in 0u64..1000,
    ) {
        let spreading = if pair { Spreading::PairDeposit } else { Spreading::Trilinear };
        if q19 {
            conserves::<D3Q19>(&beads, k, fdt, spreading, thermal, seed)?;
        } else {
            conserves::<D3Q18>(&beads, k, fdt, spreading, thermal, seed)?;
        }
    }
}
