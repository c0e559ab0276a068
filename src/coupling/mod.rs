//! Beads coupled to the fluid by friction (AD98 section 2.3).
//!
//! A [`Coupling`] computes, for one MD sub-step, the force of the fluid on every bead and hands
//! the opposite impulse to a [`Deposit`], which the [`crate::system::System`] gives to the fluid
//! at the next LB step. Two implementations: [`PlainFriction`] (eqs. 9-10, trilinear
//! interpolation of the fluid velocity and trilinear spreading of the reaction) and
//! [`FdtFriction`] (plus the random force of eq. 17, given to the fluid too, eq. 20). Either
//! hands the reaction to the fluid by trilinear spreading or by AD98's population pairs
//! ([`Spreading`]); [`friction_limit_lattice`] is the stability limit of the explicit friction update and
//! [`FrictionCoupling::bead_temperature_lattice`] the bead temperature
//! the discrete scheme gives (both from linear response). [`FrictionCoupling`] is what
//! [`crate::mapping`]'s calibration needs of any coupling, a user's included.
//!
//! **Velocity convention.** The fluid velocity a coupling sees is [`crate::lattice::Fluid::velocity`]
//! at the start of the LB step: `(j + f_ext / 2) / rho` with only the external force in `f`
//! (the coupling's own reaction of this step is not yet known: the AD98 choice, docs/theory.md
//! section 2). It is held fixed during the `k` MD sub-steps of one LB step.

mod fdt;
pub(crate) mod interpolation;
mod plain;
mod response;
mod spreading;
mod stability;
mod temperature;
mod update;

pub use fdt::FdtFriction;
pub use interpolation::{interpolate, trilinear};
pub use plain::{MIDPOINT_EXACT, MIDPOINT_MAX, PlainFriction};
pub use spreading::Spreading;
pub use stability::{FrictionLimit, friction_limit_at_lattice, friction_limit_lattice};
pub use temperature::BeadTemperature;
pub use update::Update;

use nalgebra::Vector3;

use crate::domain::Grid;
use crate::error::{Error, Result};
use crate::execution::Limits;
use crate::lattice::{Fluid, FluidParams, Lattice};
use crate::particles::Particles;
use crate::units::Units;
use interpolation::Cell;

/// Impulses (momentum, lattice units) owed to fluid nodes, collected during the MD sub-steps of
/// one LB step and handed to the fluid before its next step: as a force density
/// ([`Spreading::Trilinear`]) or as population pairs ([`Spreading::PairDeposit`], AD98 eq. 11).
#[derive(Debug, Clone, Default)]
pub struct Deposit {
    forces: Vec<(usize, [f64; 3])>,
    /// `(lower, upper, axis, delta)`: `+delta` on the `+axis` population of `lower`, `-delta` on
    /// the `-axis` population of `upper` (momentum `2 delta` along `axis`, no mass).
    pairs: Vec<(usize, usize, usize, f64)>,
}

impl Deposit {
    /// Owes `impulse` (lattice units) to node `cell`, as a force density of the next LB step.
    /// `cell` is the node's global id ([`crate::domain::Domain::global_id`]: its index on one
    /// process); on a box shared over ranks each rank keeps what its own nodes are owed.
    #[inline]
    pub fn add(&mut self, cell: usize, impulse: Vector3<f64>) {
        self.forces.push((cell, impulse.into()));
    }
    /// Owes the momentum `2 delta` along `axis` to the link from `lower` to `upper` (its
    /// upper neighbour along `axis`), as the population pair of AD98 eq. 11.
    #[inline]
    pub fn add_pair(&mut self, lower: usize, upper: usize, axis: usize, delta: f64) {
        self.pairs.push((lower, upper, axis, delta));
    }
    /// The sum of everything owed (for momentum bookkeeping).
    pub fn total(&self) -> [f64; 3] {
        let mut t = [0.0; 3];
        for (_, p) in &self.forces {
            (0..3).for_each(|a| t[a] += p[a]);
        }
        for &(_, _, axis, delta) in &self.pairs {
            t[axis] += 2.0 * delta;
        }
        t
    }
    /// Hands everything to `fluid` and empties itself.
    pub fn apply<L: Lattice>(&mut self, fluid: &mut Fluid<L>) {
        for &(cell, p) in &self.forces {
            fluid.deposit_force(cell, p);
        }
        // The `+axis` unit velocities' indices, looked up once per call, not per pair.
        let plus: [usize; 3] = std::array::from_fn(|axis| {
            let mut c = [0; 3];
            c[axis] = 1;
            L::VELOCITIES.iter().position(|&v| v == c).expect("lattice has the unit velocities")
        });
        for &(lower, upper, axis, delta) in &self.pairs {
            let plus = plus[axis];
            fluid.deposit_population(lower, plus, delta);
            fluid.deposit_population(upper, L::OPPOSITE[plus], -delta);
        }
        self.forces.clear();
        self.pairs.clear();
    }
}

/// What one MD sub-step tells a coupling.
///
/// Beads live in the scene's units (positions, velocities, masses, forces, `dt`, `kT`), the
/// fluid in lattice units; `units` converts at the seam ([`Units::position_to_lattice`],
/// [`Units::velocity_vector_from_lattice`], [`Units::impulse_to_lattice`]). In a scene built in
/// lattice units every factor is one.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct SubStep {
    /// MD time step `dt = tau / k` (scene units).
    pub dt: f64,
    /// Index of this MD step since the start (keys the random numbers).
    pub md_step: u64,
    /// The lattice's base units in the scene's units.
    pub units: Units,
    /// The fluid's `k_B T` in scene units (0 for a deterministic fluid): the one temperature of
    /// the scene, which a fluctuation-dissipation coupling takes for its random force.
    pub kt: f64,
}

impl SubStep {
    /// Sub-step `md_step` of length `dt` (scene units) in a fluid of temperature `kt`.
    pub fn new(dt: f64, md_step: u64, units: Units, kt: f64) -> Self {
        SubStep { dt, md_step, units, kt }
    }
}

/// The force between beads and fluid. Implement it for another kernel or a per-type friction
/// (`apps/src/programs/custom_coupling/kernel.rs` does, with the Peskin stencils, from outside the crate): the
/// building blocks are [`interpolate`] and [`Spreading::spread_at`] (or [`Fluid::node_wrapped`]
/// and [`Deposit::add`] for other stencils), [`SubStep::units`] for the seam between scene and
/// lattice units, and [`crate::rng::Stream::User`] for random numbers. A coupling must be
/// `Clone` (a [`crate::system::System`] clones with it).
///
/// On a fluid shared over ranks, [`Coupling::couple`] sees a rank's own beads and its ghosts
/// (beads of other ranks near its brick, in id order), and the rank keeps the deposits into its
/// own nodes: every bead that touches a rank's nodes is coupled there, from the same state. The
/// beads may change between two sub-steps of an LB step: key any per-bead state by
/// [`Particles::ids`], and draw random numbers by bead id and step.
pub trait Coupling<L: Lattice>: CloneCoupling<L> + Send {
    /// Adds the fluid's force on every bead to `particles`' forces, and the opposite impulse
    /// (force times `step.dt`) to `deposit`. The fluid is read, not changed.
    fn couple(
        &mut self,
        fluid: &Fluid<L>,
        particles: &mut Particles,
        deposit: &mut Deposit,
        step: SubStep,
    ) -> Result<()>;

    /// Refuses a scene this coupling cannot step stably (called by
    /// [`crate::system::SystemBuilder::build`] before the first step). The default accepts
    /// everything.
    fn validate(&self, _scene: &CouplingContext) -> Result<()> {
        Ok(())
    }

    /// The coupling's type and parameters as a checkpoint records them
    /// ([`crate::system::System::write_checkpoint`]); a restore refuses a system whose coupling
    /// describes itself otherwise. The default is the type's name: a coupling with parameters
    /// should name them too. A checkpoint holds no state of the coupling, so a coupling that
    /// carries state from one step to the next does not restart exactly.
    fn describe(&self) -> String {
        std::any::type_name::<Self>().to_string()
    }

    /// What a restore compares: the coupling's parameters, encoded. The default is
    /// [`Coupling::describe`]'s text; the built-in frictions encode their parameters exactly
    /// (every bit of `zeta`), so two frictions that print alike but differ still differ here.
    fn parameter_bytes(&self) -> Vec<u8> {
        self.describe().into_bytes()
    }
}

/// A coupling with one bare friction coefficient `zeta`: what the calibration in
/// [`crate::mapping`] (kicked response, effective friction, the inverse map, the measured bead
/// temperature and stability limit) varies and needs to know. Implemented by both built-in
/// frictions; a user's coupling implements it to be calibrated with the same tools.
pub trait FrictionCoupling: Clone + 'static {
    /// The bare friction.
    fn zeta(&self) -> f64;
    /// The same coupling with bare friction `zeta` (refusing an invalid one).
    fn with_zeta(&self, zeta: f64) -> Result<Self>;
    /// Its time discretisation: the Green-Kubo sum of [`crate::mapping::effective_friction`]
    /// follows it. Default: explicit.
    fn update(&self) -> Update {
        Update::Explicit
    }
    /// The largest bare friction it can be stepped with for a bead of `mass` with `substeps`
    /// MD sub-steps per LB step in `fluid` (lattice units). Default: no known limit
    /// (`f64::INFINITY`); [`crate::mapping::measured_friction_limit`] measures one.
    fn largest_friction<L: Lattice>(&self, _fluid: &FluidParams, _mass: f64, _substeps: u32) -> Result<f64> {
        Ok(f64::INFINITY)
    }
    /// The bead temperature over the fluid's, predicted by linear response for a bead of `mass`
    /// in `fluid` with `substeps` MD sub-steps per LB step, on `(2 points)^3` positions of the
    /// cell (all in lattice units; [`crate::scene::Scene::bead_temperature`] takes the scene's).
    /// Default: no prediction (an error naming the coupling).
    fn bead_temperature_lattice<L: Lattice>(
        &self,
        _fluid: &FluidParams,
        _mass: f64,
        _substeps: u32,
        _points: usize,
    ) -> Result<BeadTemperature> {
        Err(Error::invalid("coupling", "without a linear-response prediction", "PlainFriction or FdtFriction"))
    }
}

/// Cloning behind `Box<dyn Coupling>`; implemented for every `Coupling + Clone`.
pub trait CloneCoupling<L: Lattice> {
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn Coupling<L>>;
}

impl<L: Lattice, C: Coupling<L> + Clone + 'static> CloneCoupling<L> for C {
    fn clone_box(&self) -> Box<dyn Coupling<L>> {
        Box::new(self.clone())
    }
}

impl<L: Lattice> Clone for Box<dyn Coupling<L>> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// What a coupling is told about a scene before its first step ([`Coupling::validate`]).
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub struct CouplingContext<'a> {
    /// The fluid (lattice units).
    pub fluid: &'a FluidParams,
    /// The lattice's base units in the scene's units (how bead quantities convert).
    pub units: Units,
    /// The fluid's `k_B T` in scene units.
    pub kt: f64,
    /// Every bead's mass (scene units).
    pub masses: &'a [f64],
    /// MD sub-steps per LB step.
    pub substeps: u32,
    /// The most crowded cell at the start: how many beads share it and their total mass. Beads
    /// at one place act on the fluid as one bead of their total mass and summed friction, so
    /// a crowd has a lower stability limit per bead than a bead alone.
    pub crowd: Crowd,
    /// Where the system remembers its stability limits (none: computed anew).
    pub(crate) limits: Option<&'a Limits>,
}

/// Beads sharing one lattice cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crowd {
    /// How many.
    pub beads: usize,
    /// Their total mass (scene units).
    pub mass: f64,
}

impl<'a> CouplingContext<'a> {
    /// The context of `particles` (scene units, converted by `units`) in a fluid of `params`
    /// with `substeps` MD sub-steps per LB step.
    pub fn new(fluid: &'a FluidParams, units: Units, particles: &'a Particles, substeps: u32) -> Self {
        let mut cells: Vec<(usize, f64)> = particles
            .positions()
            .iter()
            .zip(particles.masses())
            .map(|(r, &m)| (Cell::of(Grid::new(fluid.size), units.position_to_lattice(*r).into()).node([0; 3]), m))
            .collect();
        cells.sort_by_key(|c| c.0);
        let mut crowd = Crowd { beads: 0, mass: 0.0 };
        for run in cells.chunk_by(|a, b| a.0 == b.0) {
            let mass = run.iter().map(|c| c.1).sum();
            if run.len() > crowd.beads || (run.len() == crowd.beads && mass > crowd.mass) {
                crowd = Crowd { beads: run.len(), mass };
            }
        }
        let kt = units.energy_from_lattice(fluid.kt);
        CouplingContext { fluid, units, kt, masses: particles.masses(), substeps, crowd, limits: None }
    }

    /// The same, remembering the limits it works out in `limits` (the system's execution).
    pub(crate) fn remembering(self, limits: &'a Limits) -> Self {
        CouplingContext { limits: Some(limits), ..self }
    }
}
