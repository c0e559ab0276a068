//! Helpers shared by the test modules.

/// Runs a generic test function for both lattices.
#[macro_export]
macro_rules! both_lattices {
    ($name:ident, $f:ident) => {
        mod $name {
            #[test]
            fn d3q18() {
                super::$f::<lbmd::lattice::D3Q18>();
            }
            #[test]
            fn d3q19() {
                super::$f::<lbmd::lattice::D3Q19>();
            }
        }
    };
}

use lbmd::coupling::FdtFriction;
use lbmd::lattice::{CollisionParams, FluidParams, Lattice, Noise};
use lbmd::particles::{Fene, ForceField, KremerGrest, LennardJones, Particles, SimBox};
use lbmd::system::{System, SystemBuilder};

/// Temperature of the polymer scenes (lattice units), also the Lennard-Jones energy: the
/// Lennard-Jones time `sqrt(m sigma^2 / eps)` is then 100 LB steps, and `dt = tau` is 0.01 of it.
pub const POLYMER_KT: f64 = 1e-4;

/// A Kremer-Grest melt of `chains` chains of 16 beads (lattice spacing `sigma`, `eps = kT`, bead
/// mass 1) in a corner of a thermal D3Q18/D3Q19 fluid of `box_len^3` nodes (rho 1, lambda -1.5,
/// all-mode noise, seed `seed`), coupled by FDT friction zeta 0.1 with `k` MD sub-steps: the
/// melt expands into the solvent, so pair, bond, coupling and fluid all work.
pub fn polymer_in_fluid<L: Lattice>(chains: usize, box_len: usize, seed: u64, k: u32) -> System<L, LennardJones, Fene> {
    let (melt, ff) = KremerGrest::melt(chains, 16, 1.0).unwrap();
    let mut beads = Particles::new(SimBox::cubic(box_len as f64).unwrap());
    for x in melt.positions() {
        beads.add(*x, nalgebra::Vector3::zeros(), 1.0, 0).unwrap();
    }
    let force_field = ForceField::new(1)
        .with_pair(0, 0, LennardJones::wca(POLYMER_KT, 1.0).unwrap())
        .with_bonds(ff.topology().clone(), Fene::new(30.0 * POLYMER_KT, 1.5).unwrap());
    let fluid = FluidParams::new([box_len; 3], CollisionParams::new(-1.5))
        .with_temperature(POLYMER_KT, Noise::AllModes)
        .with_seed(seed);
    SystemBuilder::new()
        .fluid(fluid)
        .beads(beads, force_field)
        .coupling(FdtFriction::new(0.1, seed + 1).unwrap())
        .substeps(k)
        .build()
        .unwrap()
}
