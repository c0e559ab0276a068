//! A kicked bead in a resting deterministic fluid (docs/theory.md 7.4): the first step follows the
//! explicit friction update exactly, and the final plateau is set by momentum conservation.

use lbmd::coupling::PlainFriction;
use lbmd::lattice::{CollisionParams, FluidParams, Lattice};
use lbmd::particles::{Fene, ForceField, LennardJones, Particles, SimBox};
use lbmd::system::{System, SystemBuilder};
use nalgebra::Vector3;

use crate::both_lattices;

fn kicked<L: Lattice>(zeta: f64, k: u32, r: Vector3<f64>) -> System<L, LennardJones, Fene> {
    let n = 8;
    let fluid = FluidParams::new([n, n, n], CollisionParams::new(-1.75)).with_density(0.85);
    let mut beads = Particles::new(SimBox::cubic(n as f64).unwrap());
    beads.add(r, Vector3::new(1e-3, 0.0, 0.0), 1.0, 0).unwrap();
    SystemBuilder::new()
        .fluid(fluid)
        .beads(beads, ForceField::new(1))
        .coupling(PlainFriction::new(zeta).unwrap())
        .substeps(k)
        .build()
        .unwrap()
}

/// The half-step velocity `V + F dt / 2m`, the one the explicit friction map acts on.
fn half_step_velocity<L: Lattice>(s: &System<L, LennardJones, Fene>) -> f64 {
    let p = s.particles().unwrap();
    p.velocities()[0].x + p.forces()[0].x * s.dt() / (2.0 * p.masses()[0])
}

/// First MD step from rest: `V_1/2 / V0 = 1 - zeta dt / m` exactly (the fluid is still at rest).
fn first_step<L: Lattice>() {
    for (zeta, k) in [(0.1, 1), (0.5, 1), (0.5, 4)] {
        let mut s = kicked::<L>(zeta, k, Vector3::new(3.3, 4.7, 2.1));
        // One MD sub-step only: for k > 1 the fluid is still at rest after it, too.
        s.step().unwrap();
        if k == 1 {
            let ratio = half_step_velocity(&s) / 1e-3;
            let want = 1.0 - zeta * s.dt();
            assert!((ratio - want).abs() < 1e-14, "{} zeta {zeta}: {ratio} want {want}", L::NAME);
        } else {
            // k sub-steps in a fluid held at rest: (1 - zeta dt/m)^k.
            let want = (1.0 - zeta * s.dt()).powi(k as i32);
            let ratio = half_step_velocity(&s) / 1e-3;
            assert!((ratio - want).abs() < 1e-14, "{} zeta {zeta} k {k}: {ratio} want {want}", L::NAME);
        }
    }
}
both_lattices!(kicked_bead_first_step_is_the_euler_friction_map, first_step);

/// Late times: bead and fluid share the momentum, `V(inf) / V0 = m / (m + rho L^3)`; the
/// two-step average removes the staggered momentum of the even box.
fn plateau<L: Lattice>() {
    let mut s = kicked::<L>(0.1, 1, Vector3::new(3.3, 4.7, 2.1));
    s.run(6000).unwrap();
    let a = half_step_velocity(&s);
    s.step().unwrap();
    let b = half_step_velocity(&s);
    let got = 0.5 * (a + b) / 1e-3;
    let want = 1.0 / (1.0 + 0.85 * 512.0);
    // docs/theory.md 7.4: the two-step average matches to 1e-8 (measured -6.4e-9 after 6000 steps,
    // -4.6e-9 after 12000: a slow near-zone-boundary mode, docs/theory.md section 4, still decays).
    assert!(
        (got / want - 1.0).abs() < 1e-8,
        "{}: plateau {got:.10e} want {want:.10e} ({:.2e})",
        L::NAME,
        got / want - 1.0
    );
}
both_lattices!(kicked_bead_plateau_is_set_by_momentum, plateau);

/// The long-time tail (AD98 Fig. 1): in a 32^3 box (D3Q18, lambda -1.75, rho 0.85, zeta 0.1,
/// m 1) `V(t)/V0` minus the plateau, least-squares fitted over t = 300..1200 LB steps to the
/// periodic-box hydrodynamic prediction `validation::kicked_tail_periodic` (whose L -> infinity
/// limit is `(2m / 3 rho)(4 pi nu t)^(-3/2)`), has amplitude 1 within 0.05. The tolerance is the
/// first-order delay correction the prediction leaves out: the momentum reaches the fluid with
/// a mean delay `m / zeta_eff` (12 steps), and shifting the prediction by it moves the fitted
/// amplitude from 1.025 to 0.979 (measured), so the exact value lies between.
#[test]
fn kicked_bead_tail_has_the_hydrodynamic_amplitude() {
    let l = 32;
    let c = CollisionParams::new(-1.75);
    let kicked = lbmd::mapping::KickedBead {
        fluid: FluidParams::new([l; 3], c).with_density(0.85),
        mass: 1.0,
        coupling: PlainFriction::new(0.1).unwrap(),
        substeps: 1,
    };
    let r = kicked.response::<lbmd::lattice::D3Q18>([16.3, 16.6, 16.45], 1200).unwrap();
    let p = kicked.plateau();
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for t in 300..=1200 {
        let theory = crate::validation::kicked_tail_periodic([l; 3], 1.0, 0.85, c.shear_viscosity(), t as f64) - p;
        sxy += (r[t] - p) * theory;
        sxx += theory * theory;
    }
    let amplitude = sxy / sxx;
    assert!((amplitude - 1.0).abs() < 0.05, "tail amplitude {amplitude:.4} of the hydrodynamic one");
}
