//! Beads coupled to the fluid by friction (AD98 section 2.3).
//!
//! A [`Coupling`] computes, for one MD sub-step, the force of the fluid on every bead and hands
//! the opposite impulse to a [`Deposit`], which the [`crate::system::System`] gives to the fluid
//! at the next LB step. Two implementations: [`PlainFriction`] (eqs. 9-10, trilinear
//! interpolation of the fluid velocity and trilinear spreading of the reaction) and
//! [`FdtFriction`] (plus the random force of eq. 17, given to the fluid too, eq. 20).
//!
//! **Velocity convention.** The fluid velocity a coupling sees is [`crate::lattice::Fluid::velocity`]
//! at the start of the LB step: `(j + f_ext / 2) / rho` with only the external force in `f`
//! (the coupling's own reaction of this step is not yet known: the AD98 choice, physics.md
//! section 2). It is held fixed during the `k` MD sub-steps of one LB step.

mod fdt;
mod interpolation;
mod plain;

pub use fdt::FdtFriction;
pub use interpolation::trilinear;
pub use plain::PlainFriction;

use crate::error::Result;
use crate::lattice::{Fluid, Lattice};
use crate::particles::Particles;

/// Impulses (momentum, lattice units) owed to fluid nodes, collected during the MD sub-steps of
/// one LB step and applied as a force density by the next LB step.
#[derive(Debug, Clone, Default)]
pub struct Deposit {
    entries: Vec<(usize, [f64; 3])>,
}

impl Deposit {
    /// Owes `impulse` to node `cell`.
    #[inline]
    pub fn add(&mut self, cell: usize, impulse: [f64; 3]) {
        self.entries.push((cell, impulse));
    }
    /// The sum of everything owed (for momentum bookkeeping).
    pub fn total(&self) -> [f64; 3] {
        let mut t = [0.0; 3];
        for (_, p) in &self.entries {
            (0..3).for_each(|a| t[a] += p[a]);
        }
        t
    }
    /// Hands everything to `fluid`'s force density (per LB step of length 1) and empties itself.
    pub fn apply<L: Lattice>(&mut self, fluid: &mut Fluid<L>) {
        for &(cell, p) in &self.entries {
            fluid.add_force_density(cell, p);
        }
        self.entries.clear();
    }
}

/// What one MD sub-step tells a coupling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SubStep {
    /// MD time step in LB steps (`dt / tau = 1/k`).
    pub dt: f64,
    /// Index of this MD step since the start (keys the random numbers).
    pub md_step: u64,
}

/// The force between beads and fluid. Implement it for another kernel or a per-type friction.
pub trait Coupling<L: Lattice>: Send {
    /// Adds the fluid's force on every bead to `particles`' forces, and the opposite impulse
    /// (force times `step.dt`) to `deposit`. The fluid is read, not changed.
    fn couple(
        &mut self,
        fluid: &Fluid<L>,
        particles: &mut Particles,
        deposit: &mut Deposit,
        step: SubStep,
    ) -> Result<()>;
}
