//! The explicit friction update's stability limit (physics.md 6.6, `lbmd::coupling::friction_limit`):
//! the builder refuses a friction at or past it, scenes just below it stay bounded for light
//! and heavy beads, and just above it they blow up (run through a coupling that skips the check).

use lbmd::coupling::{Coupling, Deposit, PlainFriction, Spreading, SubStep, friction_limit};
use lbmd::lattice::{CollisionParams, D3Q18, D3Q19, Fluid, FluidParams, Lattice};
use lbmd::particles::{Fene, ForceField, LennardJones, Particles, SimBox};
use lbmd::system::{System, SystemBuilder};
use lbmd::{Error, Result};
use nalgebra::Vector3;

use crate::both_lattices;

const N: usize = 8;
const RHO: f64 = 0.85;

fn fluid() -> FluidParams {
    FluidParams::new([N; 3], CollisionParams::new(-1.75)).with_density(RHO)
}

/// `PlainFriction` without the builder's check: the trait's default `validate` accepts all.
struct Unchecked(PlainFriction);

impl<L: Lattice> Coupling<L> for Unchecked {
    fn couple(&mut self, f: &Fluid<L>, p: &mut Particles, d: &mut Deposit, s: SubStep) -> Result<()> {
        self.0.couple(f, p, d, s)
    }
}

fn scene<L: Lattice>(coupling: impl Coupling<L> + 'static, m: f64, k: u32) -> Result<System<L, LennardJones, Fene>> {
    let mut beads = Particles::new(SimBox::cubic(N as f64).unwrap());
    // On a node: the tightest place.
    beads.add(Vector3::new(4.0, 4.0, 4.0), Vector3::new(1e-6, 0.0, 0.0), m, 0).unwrap();
    SystemBuilder::new().fluid(fluid()).beads(beads, ForceField::new(1)).coupling(coupling).substeps(k).build()
}

/// Largest `|V| / V0` over steps 3500..4000 of a kicked bead; infinite if the fluid failed.
fn late_speed<L: Lattice>(mut s: System<L, LennardJones, Fene>) -> f64 {
    let mut vmax: f64 = 0.0;
    for t in 0..4000 {
        if s.step().is_err() {
            return f64::INFINITY;
        }
        if t >= 3500 {
            vmax = vmax.max(s.particles().velocities()[0].norm() / 1e-6);
        }
    }
    vmax
}

/// For m from 0.1 to 100 fluid masses per node and k = 1, 3: 3 % below the limit the kicked
/// bead settles on the momentum plateau `m / (m + rho L^3)`; 3 % above it grows by orders of
/// magnitude (light beads: the bead's own update; heavy: the fluid's answer).
fn sharp<L: Lattice>() {
    for (k, m_over_rho) in [(1, 0.1), (1, 1.0), (1, 10.0), (1, 100.0), (3, 1.0), (3, 100.0)] {
        let m = m_over_rho * RHO;
        let limit = friction_limit::<L>(&fluid(), Spreading::Trilinear, m, k).unwrap();
        let plateau = m / (m + RHO * (N * N * N) as f64);
        let below = late_speed(scene::<L>(PlainFriction::new(0.97 * limit).unwrap(), m, k).unwrap());
        assert!(below < 1.01 * plateau, "{} m {m} k {k}: 0.97 x limit {limit} -> {below} (plateau {plateau})", L::NAME);
        let above = late_speed(scene::<L>(Unchecked(PlainFriction::new(1.03 * limit).unwrap()), m, k).unwrap());
        assert!(above > 1e3, "{} m {m} k {k}: 1.03 x limit {limit} -> {above}", L::NAME);
    }
}
both_lattices!(friction_limit_is_sharp_for_light_and_heavy_beads, sharp);

/// The limit is not `zeta dt / m < 2` alone: for a heavy bead the fluid's answer sets it.
#[test]
fn heavy_beads_are_limited_by_the_fluid() {
    let light = friction_limit::<D3Q18>(&fluid(), Spreading::Trilinear, 0.1 * RHO, 1).unwrap();
    assert!((light / (0.1 * RHO) - 2.0).abs() < 0.2, "light bead: zeta* dt / m = {}", light / (0.1 * RHO));
    let heavy = friction_limit::<D3Q18>(&fluid(), Spreading::Trilinear, 100.0 * RHO, 1).unwrap();
    assert!(heavy / (100.0 * RHO) < 0.1, "heavy bead: zeta* dt / m = {}", heavy / (100.0 * RHO));
}

/// The builder says what the limit is, for both frictions and both spreadings.
#[test]
fn builder_refuses_past_the_limit() {
    for spreading in [Spreading::Trilinear, Spreading::PairDeposit] {
        let limit = friction_limit::<D3Q19>(&fluid(), spreading, 1.0, 2).unwrap();
        let c = PlainFriction::new(1.01 * limit).unwrap().with_spreading(spreading);
        match scene::<D3Q19>(c, 1.0, 2) {
            Err(Error::InvalidParameter { name, valid, .. }) => {
                assert_eq!(name, "friction zeta");
                assert!(valid.contains(&format!("{limit:.4}")), "{valid}");
            }
            Err(e) => panic!("wrong error {e}"),
            Ok(_) => panic!("{spreading:?}: accepted zeta past the limit {limit}"),
        }
        let c = lbmd::coupling::FdtFriction::new(1.01 * limit, 0.0, 1).unwrap().with_spreading(spreading);
        assert!(scene::<D3Q19>(c, 1.0, 2).is_err());
        assert!(scene::<D3Q19>(PlainFriction::new(0.99 * limit).unwrap().with_spreading(spreading), 1.0, 2).is_ok());
    }
}

/// Past the limit (stepped without the check) the run stops with an error as soon as the state
/// leaves the physical range; it never keeps stepping garbage.
#[test]
fn unstable_scene_stops_with_an_error() {
    let m = RHO;
    let limit = friction_limit::<D3Q18>(&fluid(), Spreading::Trilinear, m, 1).unwrap();
    let mut s = scene::<D3Q18>(Unchecked(PlainFriction::new(1.5 * limit).unwrap()), m, 1).unwrap();
    let err = (0..5000).find_map(|_| s.step().err()).expect("the blow-up is reported");
    assert!(matches!(err, Error::NegativeDensity { .. } | Error::NonFinite { .. }), "{err}");
}

/// A bead velocity that is no longer finite stops the step before the fluid gets anything.
#[test]
fn non_finite_bead_is_reported() {
    let mut s = scene::<D3Q19>(PlainFriction::new(0.1).unwrap(), 1.0, 2).unwrap();
    s.step().unwrap();
    s.particles_mut().velocities_mut()[0].y = f64::NAN;
    match s.step() {
        Err(Error::NonFinite { field, step }) => assert_eq!((field, step), ("bead velocity", 4)),
        other => panic!("{other:?}"),
    }
    assert!(s.fluid().unwrap().total_mass().is_finite());
}
