//! The explicit friction update's stability limit (`lbmd::coupling::friction_limit_lattice`, derived in
//! `src/coupling/stability.rs`): the builder refuses a friction at or past it, scenes just below
//! it stay bounded at the tightest place in the cell for light and heavy beads, sub-steps and
//! both spreadings, and just above it they blow up (run through a coupling that skips the check).

use lbmd::coupling::{
    Coupling, Deposit, PlainFriction, Spreading, SubStep, friction_limit_at_lattice, friction_limit_lattice,
};
use lbmd::lattice::{CollisionParams, D3Q18, D3Q19, Fluid, FluidParams, Lattice};
use lbmd::particles::{Fene, ForceField, LennardJones, Particles, SimBox};
use lbmd::system::{System, SystemBuilder};
use lbmd::{Error, Result};
use nalgebra::Vector3;

use crate::both_lattices;

/// The probe box of the analysis (`friction_limit_lattice` measures the response on 9^3 nodes): there
/// it is exact but for the response truncated after 64 steps (0.4 % conservative for a heavy
/// bead); other boxes differ by their periodic images (docs/stability.md).
const N: usize = 9;
const RHO: f64 = 0.85;

fn fluid() -> FluidParams {
    fluid_at(-1.75, RHO)
}

fn fluid_at(lambda: f64, rho: f64) -> FluidParams {
    FluidParams::new([N; 3], CollisionParams::new(lambda)).with_density(rho)
}

/// `PlainFriction` without the builder's check: the trait's default `validate` accepts all.
#[derive(Clone)]
struct Unchecked(PlainFriction);

impl<L: Lattice> Coupling<L> for Unchecked {
    fn couple(&mut self, f: &Fluid<L>, p: &mut Particles, d: &mut Deposit, s: SubStep) -> Result<()> {
        self.0.couple(f, p, d, s)
    }
}

/// Kick of the bead along each axis: the unstable direction need not be the kick's (the response
/// tensor is anisotropic off the nodes), so all three are excited.
const KICK: f64 = 1e-6;

/// A bead of mass `m` kicked along (1, 1, 1) at fractional cell position `frac` of the middle cell.
fn scene<L: Lattice>(
    fluid: FluidParams,
    coupling: impl Coupling<L> + 'static,
    m: f64,
    k: u32,
    frac: [f64; 3],
) -> Result<System<L, LennardJones, Fene>> {
    let mut beads = Particles::new(SimBox::cubic(N as f64).unwrap());
    let r = frac.map(|f| (N / 2) as f64 + f);
    beads.add(Vector3::from(r), Vector3::repeat(KICK), m, 0).unwrap();
    SystemBuilder::new().fluid(fluid).beads(beads, ForceField::new(1)).coupling(coupling).substeps(k).build()
}

/// `|V| / |V0|` of a kicked bead over 4000 steps: the largest over the whole run (a bead past the
/// limit may run away from the tight spot once its oscillation has grown, so all steps count)
/// and over the last 500 (infinite if the fluid failed).
fn speeds<L: Lattice>(mut s: System<L, LennardJones, Fene>) -> (f64, f64) {
    let (mut peak, mut late): (f64, f64) = (0.0, 0.0);
    for t in 0..4000 {
        if s.step().is_err() {
            return (f64::INFINITY, f64::INFINITY);
        }
        let v = s.particles().unwrap().velocities()[0].norm() / (3f64.sqrt() * KICK);
        peak = peak.max(v);
        if t >= 3500 {
            late = late.max(v);
        }
    }
    (peak, late)
}

/// 3 % below the limit the kicked bead, at the tightest place, settles on the momentum plateau
/// `m / (m + rho L^3)`; 3 % above it grows by orders of magnitude.
fn assert_sharp<L: Lattice>(fluid: FluidParams, spreading: Spreading, m: f64, k: u32) {
    let limit = friction_limit_lattice::<L>(&fluid, spreading, m, k).unwrap();
    let at = limit.position;
    let coupling = |f: f64| PlainFriction::new(f * limit.zeta).unwrap().with_spreading(spreading);
    let plateau = m / (m + fluid.density * (N * N * N) as f64);
    let (_, below) = speeds(scene::<L>(fluid, coupling(0.97), m, k, at).unwrap());
    let what = format!("{} {spreading:?} lambda {} m {m} k {k}: limit {limit:?}", L::NAME, fluid.collision.shear);
    assert!(below < 1.01 * plateau, "{what}: 0.97 x limit -> {below} (plateau {plateau})");
    let (above, _) = speeds(scene::<L>(fluid, Unchecked(coupling(1.03)), m, k, at).unwrap());
    assert!(above > 1e3, "{what}: 1.03 x limit -> {above}");
}

/// Light and heavy beads (0.1 to 100 fluid masses per node), 1, 3 and 10 sub-steps, both
/// spreadings, at lambda -1.75 and -1 (where the tightest place is no longer the node).
fn sharp<L: Lattice>() {
    for spreading in [Spreading::Trilinear, Spreading::PairDeposit] {
        for (k, m_over_rho) in [(1, 0.1), (1, 1.0), (1, 10.0), (1, 100.0), (3, 0.1), (3, 100.0), (10, 1.0), (10, 10.0)]
        {
            assert_sharp::<L>(fluid(), spreading, m_over_rho * RHO, k);
        }
        for (k, m_over_rho) in [(1, 0.1), (1, 1.0), (3, 10.0)] {
            assert_sharp::<L>(fluid_at(-1.0, 1.0), spreading, m_over_rho, k);
        }
    }
}
both_lattices!(friction_limit_is_sharp_at_the_tightest_place, sharp);

/// Regression (issue: the limit was taken on a node only): D3Q18, m = rho a^3 = 1, lambda = -1.
/// On a node the limit is 2.152, on an edge centre 1.859 (a kicked bead there grows between
/// 1.85 and 1.87, measured); the kicked bead on the edge centre
/// at zeta 2.1, which the node-only check accepted, now is refused, and the limit holds there.
#[test]
fn the_limit_holds_off_the_nodes() {
    let f = fluid_at(-1.0, 1.0);
    let limit = friction_limit_lattice::<D3Q18>(&f, Spreading::Trilinear, 1.0, 1).unwrap();
    let node = friction_limit_at_lattice::<D3Q18>(&f, Spreading::Trilinear, 1.0, 1, [0.0; 3]).unwrap();
    let edge = friction_limit_at_lattice::<D3Q18>(&f, Spreading::Trilinear, 1.0, 1, [0.5, 0.0, 0.0]).unwrap();
    assert!((node - 2.1522).abs() < 1e-3 && (edge - 1.8591).abs() < 1e-3, "node {node}, edge {edge}");
    assert!(limit.zeta <= edge + 1e-9 && limit.position != [0.0; 3], "{limit:?}");
    match scene::<D3Q18>(f, PlainFriction::new(2.1).unwrap(), 1.0, 1, [0.5, 0.0, 0.0]) {
        Err(Error::InvalidParameter { name, valid, .. }) => {
            assert_eq!(name, "friction zeta");
            assert!(valid.contains(&format!("< {:.4}", limit.zeta)) && valid.contains("cell position"), "{valid}");
        }
        other => panic!("accepted or wrong error: {:?}", other.err()),
    }
    assert!(
        speeds(scene::<D3Q18>(f, Unchecked(PlainFriction::new(2.1).unwrap()), 1.0, 1, [0.5, 0.0, 0.0]).unwrap()).0
            > 1e3
    );
}

/// The minimum over the cell is a minimum: no position of a quasi-random set over the whole
/// cell (mirror images and permutations included) is tighter, for both spreadings.
#[test]
fn no_position_is_tighter_than_the_limit() {
    for (f, spreading, m) in [
        (fluid_at(-1.0, 1.0), Spreading::Trilinear, 1.0),
        (fluid(), Spreading::Trilinear, 8.5),
        (fluid_at(-1.0, 1.0), Spreading::PairDeposit, 1.0),
        (fluid_at(-1.9, 1.0), Spreading::PairDeposit, 0.3),
    ] {
        let limit = friction_limit_lattice::<D3Q19>(&f, spreading, m, 1).unwrap();
        for r in lbmd::mapping::cell_positions(12, [0.0; 3]) {
            let here = friction_limit_at_lattice::<D3Q19>(&f, spreading, m, 1, r).unwrap();
            assert!(here >= limit.zeta * (1.0 - 1e-6), "{spreading:?} m {m}: {here} at {r:?} < {limit:?}");
        }
    }
}

/// The limit is not `zeta dt / m < 2` alone: for a heavy bead the fluid's answer sets it.
#[test]
fn heavy_beads_are_limited_by_the_fluid() {
    let light = friction_limit_lattice::<D3Q18>(&fluid(), Spreading::Trilinear, 0.1 * RHO, 1).unwrap().zeta;
    assert!((light / (0.1 * RHO) - 2.0).abs() < 0.2, "light bead: zeta* dt / m = {}", light / (0.1 * RHO));
    let heavy = friction_limit_lattice::<D3Q18>(&fluid(), Spreading::Trilinear, 100.0 * RHO, 1).unwrap().zeta;
    assert!(heavy / (100.0 * RHO) < 0.1, "heavy bead: zeta* dt / m = {}", heavy / (100.0 * RHO));
}

/// The builder says what the limit is, for both frictions and both spreadings.
#[test]
fn builder_refuses_past_the_limit() {
    for spreading in [Spreading::Trilinear, Spreading::PairDeposit] {
        let limit = friction_limit_lattice::<D3Q19>(&fluid(), spreading, 1.0, 2).unwrap().zeta;
        let c = PlainFriction::new(1.01 * limit).unwrap().with_spreading(spreading);
        match scene::<D3Q19>(fluid(), c, 1.0, 2, [0.0; 3]) {
            Err(Error::InvalidParameter { name, valid, .. }) => {
                assert_eq!(name, "friction zeta");
                assert!(valid.contains(&format!("{limit:.4}")), "{valid}");
            }
            Err(e) => panic!("wrong error {e}"),
            Ok(_) => panic!("{spreading:?}: accepted zeta past the limit {limit}"),
        }
        let c = lbmd::coupling::FdtFriction::new(1.01 * limit, 1).unwrap().with_spreading(spreading);
        assert!(scene::<D3Q19>(fluid(), c, 1.0, 2, [0.0; 3]).is_err());
        let c = PlainFriction::new(0.99 * limit).unwrap().with_spreading(spreading);
        assert!(scene::<D3Q19>(fluid(), c, 1.0, 2, [0.0; 3]).is_ok());
    }
}

/// Past the limit (stepped without the check) the run stops with an error as soon as the state
/// leaves the physical range; it never keeps stepping garbage.
#[test]
fn unstable_scene_stops_with_an_error() {
    let m = RHO;
    let limit = friction_limit_lattice::<D3Q18>(&fluid(), Spreading::Trilinear, m, 1).unwrap();
    let mut s = scene::<D3Q18>(fluid(), Unchecked(PlainFriction::new(1.5 * limit.zeta).unwrap()), m, 1, limit.position)
        .unwrap();
    let err = (0..5000).find_map(|_| s.step().err()).expect("the blow-up is reported");
    assert!(matches!(err, Error::NegativeDensity { .. } | Error::NonFinite { .. }), "{err}");
}

/// A bead velocity that is no longer finite stops the step before the fluid gets anything.
#[test]
fn non_finite_bead_is_reported() {
    let mut s = scene::<D3Q19>(fluid(), PlainFriction::new(0.1).unwrap(), 1.0, 2, [0.0; 3]).unwrap();
    s.step().unwrap();
    s.particles_mut().unwrap().velocities_mut()[0].y = f64::NAN;
    match s.step() {
        Err(Error::NonFinite { field, part, index, step }) => {
            assert_eq!((field, part, index, step), ("velocity", "bead", 0, 4))
        }
        other => panic!("{other:?}"),
    }
    assert!(s.fluid().unwrap().total_mass().is_finite());
}
