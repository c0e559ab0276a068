//! Beads: the molecular-dynamics half of the method (AD98 section 2.2).
//!
//! - [`Particles`]: a structure of arrays in a periodic [`SimBox`];
//! - potentials behind small traits ([`PairPotential`], [`BondPotential`]): Lennard-Jones and
//!   its purely repulsive WCA case, FENE and harmonic bonds;
//! - [`Topology`] (bonds) with a self-avoiding chain builder and the Kremer-Grest preset;
//! - [`BinList`] and [`VerletList`]: periodic O(N) neighbour search;
//! - [`ForceField`]: pairs and bonds -> forces and potential energy;
//! - velocity Verlet (eq. 8) split into half-kick / drift / force / half-kick
//!   ([`integrator`]), and a Langevin thermostat for scenes without a fluid.

pub(crate) mod decomposition;
mod forces;
pub mod integrator;
mod neighbors;
mod potentials;
mod simbox;
mod store;
mod thermostat;
mod topology;

pub(crate) use decomposition::{Decomposition, Part};
pub(crate) use forces::Shares;
pub use forces::{DEFAULT_SKIN, ForceField, ForceStats};
pub use neighbors::{BinList, VerletList};
pub use potentials::{BondPotential, Fene, Harmonic, LennardJones, PairPotential};
pub use simbox::SimBox;
pub use store::Particles;
pub use thermostat::{ImposedFlow, Langevin};
pub use topology::{Bond, KremerGrest, Topology, self_avoiding_chain};

/// Fewer beads run the pair loop and the neighbour-list build on the calling thread
/// ([`crate::parallel::worth_it`]); more run in tasks of half as many.
const MIN_PARALLEL_BEADS: usize = 512;
