//! [`System`]: the one clock. Composes an optional fluid, optional beads with their force
//! field, an optional coupling and an optional Langevin thermostat, and steps exactly what the
//! scene contains.
//!
//! **Units.** The beads live in the scene's units (a [`crate::scene::Scene`] in Lennard-Jones or
//! SI units, or lattice units when built by hand), the fluid in lattice units; [`Units`] (the
//! lattice's `a`, `tau`, `mu` in scene units) converts at the coupling, so positions,
//! velocities, energies, temperatures and [`System::time`] are in the scene's units.
//!
//! One [`System::step`] is one LB step of `tau` made of `k` MD sub-steps of `dt = tau / k`
//! (docs/theory.md section 6.5):
//! 1. per sub-step, [`integrator::step_with`]: thermostat half step (if any), half kick, drift,
//!    conservative forces, the coupling force with the fluid velocity of the current LB step
//!    (held fixed), its reaction collected in a [`Deposit`], half kick, thermostat half step;
//! 2. the collected impulses go to the fluid's force density, then the fluid steps.
//!
//! Momentum bookkeeping: with half kicks around the force evaluation, the quantity conserved to
//! round-off is [`System::total_momentum`] = fluid momentum + impulses still owed to the fluid +
//! `sum_beads (m V + F dt / 2)` (the beads' half-step momentum).

#[cfg(feature = "serde")]
mod checkpoint;

use nalgebra::Vector3;

use crate::coupling::{Coupling, CouplingContext, Deposit, SubStep};
use crate::error::{Error, Result, significant};
use crate::execution::Execution;
use crate::lattice::{D3Q19, Fluid, FluidParams, Lattice, POISEUILLE_EXACT, Wall};
use crate::lees_edwards::{LeesEdwards, ShearProtocol};
use crate::particles::{
    BondPotential, Decomposition, Fene, ForceField, Langevin, LennardJones, PairPotential, Part, Particles, integrator,
};
use crate::units::Units;
#[cfg(feature = "serde")]
pub use checkpoint::FORMAT_VERSION;

/// A bead may move at most this fraction of the force field's cut-off in its first MD step from
/// the initial forces alone (`|F| dt^2 / m`); more means a force field in other units than the
/// scene, or a start that would explode.
const FIRST_STEP_LIMIT: f64 = 0.1;

/// Collects the parts of a scene; [`SystemBuilder::build`] checks them together. The usual way
/// in is [`crate::scene::Scene::system`], which sets the fluid, the units and the sub-steps.
///
/// ```
/// use lbmd::coupling::PlainFriction;
/// use lbmd::lattice::{CollisionParams, D3Q18, FluidParams};
/// use lbmd::particles::{Fene, ForceField, LennardJones, Particles, SimBox};
/// use lbmd::system::SystemBuilder;
/// use nalgebra::Vector3;
///
/// let fluid = FluidParams::new([8, 8, 8], CollisionParams::new(-1.75)).with_density(0.85);
/// let mut beads = Particles::new(SimBox::cubic(8.0).unwrap());
/// beads.add(Vector3::new(4.0, 4.0, 4.0), Vector3::new(1e-3, 0.0, 0.0), 1.0, 0).unwrap();
/// let mut system = SystemBuilder::<D3Q18, LennardJones, Fene>::new()
///     .fluid(fluid)
///     .beads(beads, ForceField::new(1))
///     .coupling(PlainFriction::new(0.1).unwrap())
///     .build()
///     .unwrap();
/// let p0 = system.total_momentum();
/// system.run(10).unwrap();
/// // Conserved to the round-off of the populations (sums of O(0.05) numbers over 512 nodes).
/// let mass = system.fluid().unwrap().total_mass();
/// assert!((system.total_momentum() - p0).norm() < 1e-15 * mass);
/// assert!(system.particles().unwrap().velocities()[0].x < 1e-3); // the kicked bead slows down
/// ```
#[derive(Clone)]
pub struct SystemBuilder<L: Lattice = D3Q19, P = LennardJones, B = Fene> {
    fluid: Option<FluidParams>,
    beads: Option<(Particles, ForceField<P, B>)>,
    coupling: Option<Box<dyn Coupling<L>>>,
    thermostat: Option<Langevin>,
    units: Units,
    substeps: u32,
    keep_previous: bool,
    thermostat_with_coupling: bool,
    execution: Execution,
    /// Walls of the fluid, scene units.
    walls: Vec<Wall>,
    /// Lees-Edwards faces of the scene, scene units ([`SystemBuilder::lees_edwards`]).
    lees_edwards: Option<LeesEdwards>,
}

impl<L: Lattice, P: PairPotential, B: BondPotential> Default for SystemBuilder<L, P, B> {
    fn default() -> Self {
        SystemBuilder {
            fluid: None,
            beads: None,
            coupling: None,
            thermostat: None,
            units: Units::default(),
            substeps: 1,
            keep_previous: false,
            thermostat_with_coupling: false,
            execution: Execution::default(),
            walls: vec![],
            lees_edwards: None,
        }
    }
}

/// The fluid's refusal of a wall faster than its collision's stable flow speed, said in the
/// scene's units (other errors as they are).
fn wall_speed_in_scene_units<L: Lattice>(e: Error, wall: &Wall, units: &Units, fluid: &Fluid<L>) -> Error {
    if !matches!(e, Error::InvalidParameter { name: "velocity |u|", .. }) {
        return e;
    }
    let speed = wall.velocity.iter().map(|v| v * v).sum::<f64>().sqrt();
    let limit = crate::lattice::flow_limit::<L>(&fluid.params().collision).unwrap_or(f64::NAN);
    Error::invalid(
        "wall velocity",
        format!("{:?} (scene units; |u| = {})", wall.velocity, significant(speed)),
        format!(
            "|u| < {} (scene units): the collision's stable flow speed, {} a/tau on the lattice; a slower wall, \
             or a smaller LB time step",
            significant(units.velocity_from_lattice(limit)),
            significant(limit)
        ),
    )
}

impl<L: Lattice, P: PairPotential, B: BondPotential> SystemBuilder<L, P, B> {
    /// An empty scene in lattice units.
    pub fn new() -> Self {
        Self::default()
    }
    /// A wall of the fluid, in the scene's units: its shape's lengths (node `(x, y, z)` at
    /// `(x, y, z) a`) and its surface velocity, converted at [`SystemBuilder::build`], which
    /// adds it with [`Fluid::add_wall`] (and refuses it as that does). Walls also make the
    /// odd ghosts relax at the magic product [`crate::lattice::POISEUILLE_EXACT`], where the
    /// wall lies half-way along the links at any viscosity (docs/accuracy-cost.md), unless the
    /// fluid's odd ghost eigenvalue was set to another value than -1. The beads do not see
    /// the wall: give the force field a wall potential for it ([`ForceField::with_wall`]).
    #[must_use = "builder methods return the changed value"]
    pub fn wall(mut self, wall: Wall) -> Self {
        self.walls.push(wall);
        self
    }
    /// Runs on the threads and with the kernel variant of `execution`, and remembers the
    /// stability limits it works out there (shared with the systems built with its clones).
    /// Rayon's global pool and the best variant of this CPU unless set.
    #[must_use = "builder methods return the changed value"]
    pub fn execution(mut self, execution: Execution) -> Self {
        self.execution = execution;
        self
    }
    /// A fluid with `params` (lattice units).
    #[must_use = "builder methods return the changed value"]
    pub fn fluid(mut self, params: FluidParams) -> Self {
        self.fluid = Some(params);
        self
    }
    /// Beads with their force field, both in the scene's units.
    #[must_use = "builder methods return the changed value"]
    pub fn beads(mut self, particles: Particles, force_field: ForceField<P, B>) -> Self {
        self.beads = Some((particles, force_field));
        self
    }
    /// The coupling between beads and fluid.
    #[must_use = "builder methods return the changed value"]
    pub fn coupling(mut self, coupling: impl Coupling<L> + 'static) -> Self {
        self.coupling = Some(Box::new(coupling));
        self
    }
    /// Shears the scene by Lees-Edwards faces (scene units: the offset a length, its time law in
    /// the scene's time; [`crate::lees_edwards`]): the beads' box
    /// ([`SimBox::with_lees_edwards`](crate::particles::SimBox::with_lees_edwards)) and the
    /// fluid (converted to lattice units). Beads whose box is sheared already shear the scene
    /// the same way without it; a different shear is refused.
    #[must_use = "builder methods return the changed value"]
    pub fn lees_edwards(mut self, lees_edwards: LeesEdwards) -> Self {
        self.lees_edwards = Some(lees_edwards);
        self
    }
    /// A Langevin thermostat on the beads (for scenes without a fluid coupling).
    #[must_use = "builder methods return the changed value"]
    pub fn thermostat(mut self, thermostat: Langevin) -> Self {
        self.thermostat = Some(thermostat);
        self
    }
    /// Accepts a Langevin thermostat together with a fluid coupling, which [`SystemBuilder::build`]
    /// otherwise refuses. What goes wrong: the beads are then thermostatted twice, by the
    /// Langevin friction against a fluid at rest and by the fluid, so their friction is the sum
    /// of both and part of it does not conserve momentum or carry hydrodynamic interactions
    /// (the dynamics are no longer Zimm's); the bead temperature is still the common `kT` only
    /// if both have the same.
    #[must_use = "builder methods return the changed value"]
    pub fn allow_thermostat_with_coupling(mut self) -> Self {
        self.thermostat_with_coupling = true;
        self
    }
    /// The lattice's base units in the scene's units (default: lattice units, all one). Bead
    /// quantities are in the scene's units, the fluid's parameters in lattice units.
    #[must_use = "builder methods return the changed value"]
    pub fn units(mut self, units: Units) -> Self {
        self.units = units;
        self
    }
    /// `k` MD sub-steps per LB step (`tau = k dt`), `k >= 1`.
    #[must_use = "builder methods return the changed value"]
    pub fn substeps(mut self, k: u32) -> Self {
        self.substeps = k;
        self
    }
    /// Keeps a copy of the state before every step, so that a step that fails leaves the
    /// system as it was before it (fluid populations, beads, step counters), to read or save.
    /// Costs a copy of the populations and the beads per step (a third to a half of a fluid
    /// step, which is bandwidth-bound); off by default. Without it, a failing step leaves the
    /// fluid one step past the state it found bad (the in-place step overwrites it).
    #[must_use = "builder methods return the changed value"]
    pub fn keep_previous_state(mut self) -> Self {
        self.keep_previous = true;
        self
    }

    /// Checks the scene as a whole and builds it: `k >= 1`; a coupling needs a fluid and beads;
    /// a thermostat and a coupling together need [`SystemBuilder::allow_thermostat_with_coupling`];
    /// the beads' box must be the fluid's grid times `a`; the coupling must accept the scene
    /// ([`Coupling::validate`]: the built-in frictions refuse a `zeta` past
    /// [`crate::coupling::friction_limit_lattice`], the FDT friction a fluid not in its Gibbs state); the
    /// force field must fit the box, and its initial forces must not move a bead by more than a
    /// tenth of its cut-off in the first MD step (a force field in other units than the scene).
    /// Computes the initial conservative forces.
    pub fn build(self) -> Result<System<L, P, B>> {
        if self.substeps == 0 {
            return Err(Error::invalid("MD sub-steps per LB step", 0, ">= 1"));
        }
        let units = self.units;
        let walled = |mut p: FluidParams| {
            if !self.walls.is_empty() && p.collision.odd_ghost == -1.0 {
                p.collision = p.collision.with_magic(POISEUILLE_EXACT);
            }
            p
        };
        let execution = &self.execution;
        let mut beads = self.beads;
        let shear = match (&mut beads, self.lees_edwards) {
            (Some((p, _)), Some(le)) => match p.simbox().lees_edwards() {
                None => {
                    p.shear_box(le)?;
                    Some(le)
                }
                Some(own) if *own == le => Some(le),
                Some(own) => {
                    return Err(Error::mismatch(
                        "Lees-Edwards faces",
                        format!("the beads' box's {own:?}"),
                        format!("the scene's {le:?}"),
                        "one shear: SystemBuilder::lees_edwards, or the beads' box's",
                    ));
                }
            },
            (Some((p, _)), None) => p.simbox().lees_edwards().copied(),
            (None, le) => le,
        };
        let coupled = beads.as_ref().is_some_and(|b| !b.0.is_empty());
        let sheared = |p: FluidParams| sheared_like_the_beads(p, shear, &units, execution, coupled);
        let mut fluid = self
            .fluid
            .map(walled)
            .map(sheared)
            .transpose()?
            .map(|p| Fluid::<L>::with_execution(p, execution.clone()))
            .transpose()?;
        if let Some(f) = fluid.as_mut() {
            for wall in &self.walls {
                let velocity = wall.velocity.map(|v| units.velocity_to_lattice(v));
                let added = f.add_wall(Wall { shape: wall.shape.scaled(1.0 / units.a), velocity });
                added.map_err(|e| wall_speed_in_scene_units(e, wall, &units, f))?;
            }
        } else if !self.walls.is_empty() {
            return Err(Error::invalid("walls", self.walls.len(), "walls in a scene with a fluid"));
        }
        let has_beads = beads.as_ref().is_some_and(|b| !b.0.is_empty());
        if let (Some(f), true) = (&fluid, has_beads)
            && f.params().lees_edwards.is_some()
            && shear.is_none()
        {
            return Err(Error::mismatch(
                "beads' box",
                "a plain box",
                "a fluid sheared by Lees-Edwards faces",
                "shear the beads' box too: SimBox::with_lees_edwards with the same shear in scene units (the fluid then \
                 takes it from the beads)",
            ));
        }
        if self.coupling.is_some() && (fluid.is_none() || !has_beads) {
            return Err(Error::invalid("coupling", "set", "a scene with both a fluid and beads"));
        }
        if self.coupling.is_some() && self.thermostat.is_some() && !self.thermostat_with_coupling {
            return Err(Error::mismatch(
                "thermostat",
                "a Langevin thermostat on the beads",
                "their coupling to a thermal fluid, which thermostats them already",
                "keep the coupling and drop the thermostat, or accept both with \
                 SystemBuilder::allow_thermostat_with_coupling",
            ));
        }
        if self.coupling.is_some() && self.thermostat.is_some() {
            log::warn!(
                "a Langevin thermostat and a fluid coupling on the same beads (allowed by name): both thermostat them"
            );
        }
        if self.coupling.is_none() && fluid.is_some() && has_beads {
            log::warn!(
                "a fluid and beads without a coupling: they do not exchange momentum (SystemBuilder::coupling, \
                 for example FdtFriction, couples them)"
            );
        }
        let dt = units.tau / self.substeps as f64;
        if let (Some(f), Some((particles, _))) = (&fluid, &beads) {
            let grid = f.size().map(|n| n as f64 * units.a);
            if particles.simbox().length() != grid {
                return Err(Error::mismatch(
                    "bead box",
                    format!("the beads' box {:?} (scene units)", particles.simbox().length()),
                    format!(
                        "the fluid's grid {:?} nodes times the spacing a = {}: {grid:?}",
                        f.size(),
                        significant(units.a)
                    ),
                    "the same box: SimBox::new(grid * a), or Scene::simbox()",
                ));
            }
        }
        let kt = fluid.as_ref().map_or(0.0, |f| units.energy_from_lattice(f.params().kt));
        if let (Some(c), Some(f), Some((particles, _))) = (&self.coupling, &fluid, &beads) {
            check_bead_masses(particles, f.params(), &units)?;
            c.validate(
                &CouplingContext::new(f.params(), units, particles, self.substeps).remembering(self.execution.limits()),
            )?;
        }
        let mut potential_energy = 0.0;
        if let Some((particles, force_field)) = beads.as_mut().filter(|b| !b.0.is_empty()) {
            force_field.check(particles)?;
            potential_energy = self.execution.install(|| force_field.compute(particles, 0))?;
            check_first_step(particles, force_field.cutoff(), dt)?;
            if let Some((i, j, omega)) = force_field.fastest_bond(particles)
                && omega * dt >= MAX_BOND_OMEGA_DT
            {
                return Err(Error::invalid(
                    "MD time step dt",
                    format!("{} (scene units)", significant(dt)),
                    format!(
                        "< {MAX_BOND_OMEGA_DT} / omega = {} for the stiffest bond, bead ids {i}-{j} (omega = {}, its \
                         bond and pair force's stiffness over the reduced mass): a bond period of fewer than 2 pi MD \
                         steps, where velocity Verlet with a friction breaks bonds; a smaller dt (more MD sub-steps \
                         per LB step)",
                        significant(MAX_BOND_OMEGA_DT / omega),
                        significant(omega)
                    ),
                ));
            }
        }
        let shared = match (&fluid, beads.as_mut().filter(|b| !b.0.is_empty())) {
            (Some(f), Some((particles, force_field))) if f.domain().is_shared() => {
                Some(distribute_beads(f, particles, force_field, &units)?)
            }
            _ => None,
        };
        let previous = self.keep_previous.then(|| {
            Box::new(Previous { fluid: fluid.clone(), particles: beads.as_ref().map(|b| b.0.clone()), steps: (0, 0) })
        });
        Ok(System {
            fluid,
            beads: beads.map(|(particles, force_field)| Beads { particles, force_field, shared }),
            coupling: self.coupling,
            thermostat: self.thermostat,
            units,
            kt,
            substeps: self.substeps,
            deposit: Deposit::default(),
            md_steps: 0,
            lb_steps: 0,
            potential_energy: Some(potential_energy),
            wall_potential_impulse: Vector3::zeros(),
            previous,
            execution: self.execution,
        })
    }
}

/// Refuses beads so light against the fluid of one cell, `m / (rho a^3) < sqrt(epsilon)` of the
/// populations' precision, that the momentum they exchange with their nodes keeps less than half
/// its digits there (at `1e-300` of it, none: the fluid never feels them). An absurd solvent
/// density in a scene is refused here, said in the scene's units.
fn check_bead_masses(p: &Particles, fluid: &FluidParams, units: &Units) -> Result<()> {
    let floor = fluid.precision.epsilon().sqrt();
    let cell = units.mass_from_lattice(fluid.density);
    let lightest = p.masses().iter().copied().fold(f64::INFINITY, f64::min);
    if lightest / cell < floor {
        return Err(Error::invalid(
            "bead mass",
            format!("{} (scene units)", significant(lightest)),
            format!(
                ">= {} times the fluid mass of one cell, rho a^3 = {} ({} populations keep the momentum a \
                 bead exchanges with its nodes to at least half its digits): a heavier bead, or a lighter \
                 solvent or smaller lattice spacing",
                significant(floor),
                significant(cell),
                fluid.precision.name()
            ),
        ));
    }
    Ok(())
}

/// The largest `omega dt` of the stiffest bond a scene is built with: velocity Verlet alone is
/// stable to 2, but with a friction of `zeta dt / m ~ 1` and thermal kicks a Kremer-Grest bond
/// broke within 6 MD steps at `omega dt = 1.63` (the property test over a scene's fields); at 1
/// a bond period has 2 pi steps (the Kremer-Grest chain at `dt = 0.01 tau_LJ`: 0.42).
const MAX_BOND_OMEGA_DT: f64 = 1.0;

/// Refuses initial forces that move a bead by more than [`FIRST_STEP_LIMIT`] of the cut-off in
/// one MD step of `dt`.
fn check_first_step(p: &Particles, cutoff: f64, dt: f64) -> Result<()> {
    if cutoff <= 0.0 {
        return Ok(());
    }
    let moves = p.forces().iter().zip(p.masses()).map(|(f, m)| f.norm() * dt * dt / m);
    let (i, largest) = moves.enumerate().fold((0, 0.0), |best, (i, x)| if x > best.1 { (i, x) } else { best });
    if largest > FIRST_STEP_LIMIT * cutoff {
        return Err(Error::mismatch(
            "force field and scene",
            format!(
                "the initial force {} on bead {i}, which moves it by |F| dt^2 / m = {} in the first MD step",
                significant(p.forces()[i].norm()),
                significant(largest)
            ),
            format!(
                "the MD step dt = {} and the force field's cut-off {} (a move below {FIRST_STEP_LIMIT} of it)",
                significant(dt),
                significant(cutoff)
            ),
            "the force field in the scene's units (energies, lengths, dt), or a start without overlaps",
        ));
    }
    Ok(())
}

/// Beads and the force field between them.
#[derive(Clone)]
struct Beads<P, B> {
    /// On a fluid shared over ranks, this rank's own beads.
    particles: Particles,
    force_field: ForceField<P, B>,
    /// On a fluid shared over ranks: this rank's beads and ghosts.
    shared: Option<Decomposition>,
}

/// `particles` (every bead, on every rank) shared over the ranks of `fluid`: each rank keeps the
/// beads of its brick and holds their ghosts ([`crate::particles::decomposition`]), by the
/// positions of the neighbour list's last build, for which its share of the list is built again.
fn distribute_beads<L: Lattice, P: PairPotential, B: BondPotential>(
    fluid: &Fluid<L>,
    particles: &mut Particles,
    force_field: &mut ForceField<P, B>,
    units: &Units,
) -> Result<Decomposition> {
    let ranks = fluid.ranks().clone();
    let grid = ranks.layout();
    let (cutoff, skin) = match force_field.list() {
        Some(_) => (force_field.cutoff(), force_field.skin()),
        // Without pair potentials the skin only times the distributions: one spacing.
        None => (0.0, units.a),
    };
    let mut shared = Decomposition::new(ranks, fluid.size(), grid, units.a, cutoff, skin);
    redistribute_everywhere(&mut shared, particles, force_field)?;
    Ok(shared)
}

/// [`Decomposition::distribute`] of every bead (held on every rank: a new system or a restore),
/// owned by its position at the neighbour list's last build, and this rank's share of the list
/// built again for those positions (so that it holds the one process's pairs in its order).
fn redistribute_everywhere<P: PairPotential, B: BondPotential>(
    shared: &mut Decomposition,
    particles: &mut Particles,
    force_field: &mut ForceField<P, B>,
) -> Result<()> {
    let simbox = *particles.simbox();
    let (reference, builds) = match force_field.list() {
        Some(list) => (list.reference().to_vec(), Some(list.builds())),
        None => (particles.positions().to_vec(), None),
    };
    let local = shared.distribute(particles, &reference, true, force_field.topology());
    force_field.build_list_at(&simbox, &local, builds, false)
}

/// Refuses a bead velocity that is no longer finite after MD step `step` ([`Error::NonFinite`],
/// naming the bead's id).
fn finite_velocities(p: &Particles, step: u64) -> Result<()> {
    match p.velocities().iter().position(|v| v.iter().any(|c| !c.is_finite())) {
        Some(i) => Err(Error::NonFinite { step, field: "velocity", part: "bead", index: p.ids()[i] }),
        None => Ok(()),
    }
}

/// What the shared beads' forces reach of the fluid: the fluid, the coupling and its deposit.
type FluidSide<'a, L> = (&'a mut Option<Fluid<L>>, &'a mut Option<Box<dyn Coupling<L>>>, &'a mut Deposit);

/// The forces of one MD step `step` on this rank's beads `own` of a box shared over ranks
/// ([`crate::particles::decomposition`]): the ghosts' motion from their owners, the beads
/// distributed again where one process rebuilds its neighbour list (and the fluid's nodes they
/// read gathered again), the conservative forces, then the coupling on the own beads and the
/// ghosts (with the ghosts' forces from their owners), each rank keeping the deposits into its
/// nodes. Every error stops every rank.
fn shared_forces<L: Lattice, P: PairPotential, B: BondPotential>(
    own: &mut Particles,
    (force_field, shared): (&mut ForceField<P, B>, &mut Decomposition),
    (fluid, coupling, deposit): FluidSide<'_, L>,
    sub: SubStep,
) -> Result<()> {
    let step = sub.md_step + 1;
    let ranks = shared.ranks().clone();
    let simbox = *own.simbox();
    let mut due = shared.is_stale();
    if !due {
        ranks.agree(shared.check_own(own), step)?;
        shared.refresh(own, Part::Motion);
        due = match force_field.list_is_fresh(shared.local().positions(), &simbox) {
            Some(fresh) => !fresh,
            None => shared.moved(own),
        };
    }
    if shared.due_anywhere(due) {
        let reference = own.positions().to_vec();
        let local = shared.distribute(own, &reference, false, force_field.topology());
        ranks.agree(force_field.build_list_at(&simbox, &local, None, true), step)?;
        if let (Some(f), Some(_)) = (fluid.as_mut(), coupling.as_ref()) {
            let units = sub.units;
            f.gather_probe(shared.local().positions().iter().map(|r| units.position_to_lattice(*r).into()));
        }
    }
    let computed = shared.compute(force_field, step);
    ranks.agree(computed, step)?;
    if let (Some(c), Some(f)) = (coupling.as_mut(), fluid.as_ref()) {
        shared.refresh(own, Part::Forces);
        let coupled = c.couple(f, shared.local_mut(), deposit, sub);
        ranks.agree(coupled, step)?;
    }
    shared.forces_into(own);
    Ok(())
}

/// The state a failing step returns to ([`SystemBuilder::keep_previous_state`]).
#[derive(Clone)]
struct Previous<L: Lattice> {
    fluid: Option<Fluid<L>>,
    particles: Option<Particles>,
    /// MD steps and LB steps.
    steps: (u64, u64),
}

/// A scene that steps: see the module documentation for the order and the units.
#[derive(Clone)]
pub struct System<L: Lattice = D3Q19, P = LennardJones, B = Fene> {
    fluid: Option<Fluid<L>>,
    beads: Option<Beads<P, B>>,
    coupling: Option<Box<dyn Coupling<L>>>,
    thermostat: Option<Langevin>,
    units: Units,
    /// The fluid's `kT` in scene units (0 without a fluid).
    kt: f64,
    substeps: u32,
    deposit: Deposit,
    md_steps: u64,
    lb_steps: u64,
    /// The potential energy of the last force evaluation (`None`: beads shared over ranks hold
    /// its terms, [`System::potential_energy`] sums them).
    potential_energy: Option<f64>,
    /// The momentum the force field's wall potentials gave the beads so far (scene units; the
    /// walls received the opposite): `dt` times the wall force of every MD step.
    wall_potential_impulse: Vector3<f64>,
    previous: Option<Box<Previous<L>>>,
    execution: Execution,
}

impl<L: Lattice, P: PairPotential, B: BondPotential> System<L, P, B> {
    /// The threads and kernel variant it runs with ([`SystemBuilder::execution`]).
    pub fn execution(&self) -> &Execution {
        &self.execution
    }
    /// Runs with `execution` from now on (bit-identical results, other speed).
    pub fn set_execution(&mut self, execution: Execution) {
        if let Some(f) = self.fluid.as_mut() {
            f.set_execution(execution.clone());
        }
        self.execution = execution;
    }
    /// The fluid (lattice units), if the scene has one.
    pub fn fluid(&self) -> Option<&Fluid<L>> {
        self.fluid.as_ref()
    }
    /// The fluid, to change (an initial flow, a body force, a thermal start), if the scene has one.
    pub fn fluid_mut(&mut self) -> Option<&mut Fluid<L>> {
        self.fluid.as_mut()
    }
    /// The beads (scene units), if the scene has them. On a fluid shared over ranks, this rank's
    /// own beads (those of its brick, in id order); [`System::gather_particles`] gives all.
    pub fn particles(&self) -> Option<&Particles> {
        self.beads.as_ref().map(|b| &b.particles)
    }
    /// Every bead of the scene (scene units) in id order, if it has beads: on a fluid shared over
    /// ranks gathered from every rank onto every rank (a collective call: every rank calls it),
    /// otherwise [`System::particles`] itself. What observables over all beads read.
    pub fn gather_particles(&self) -> Option<std::borrow::Cow<'_, Particles>> {
        let b = self.beads.as_ref()?;
        Some(match &b.shared {
            Some(shared) => std::borrow::Cow::Owned(shared.gather(&b.particles)),
            None => std::borrow::Cow::Borrowed(&b.particles),
        })
    }
    /// Seconds this rank has spent exchanging beads with the others (on a fluid shared over
    /// ranks: the ghosts' positions, velocities and forces every MD step, the reduction that
    /// decides a distribution, the distributions); 0 on one process. The fluid's own are
    /// [`Fluid::comm_time`].
    pub fn bead_comm_time(&self) -> f64 {
        self.beads.as_ref().and_then(|b| b.shared.as_ref()).map_or(0.0, Decomposition::comm_time)
    }
    /// The number of beads in the scene (all ranks'), 0 without beads.
    pub fn bead_count(&self) -> usize {
        self.beads.as_ref().map_or(0, |b| b.shared.as_ref().map_or(b.particles.len(), Decomposition::total))
    }
    /// The beads, to change (velocities of a kicked bead, for example). On a fluid shared over
    /// ranks, this rank's own beads: change their state, not their number.
    pub fn particles_mut(&mut self) -> Option<&mut Particles> {
        self.beads.as_mut().map(|b| &mut b.particles)
    }
    /// The beads' force field (its [`crate::particles::ForceStats`] say which loops ran).
    pub fn force_field(&self) -> Option<&ForceField<P, B>> {
        self.beads.as_ref().map(|b| &b.force_field)
    }
    /// The lattice's base units in the scene's units.
    pub fn units(&self) -> Units {
        self.units
    }
    /// MD time step `dt = tau / k` (scene units).
    pub fn dt(&self) -> f64 {
        self.units.tau / self.substeps as f64
    }
    /// MD sub-steps per LB step.
    pub fn substeps(&self) -> u32 {
        self.substeps
    }
    /// LB steps taken.
    pub fn steps(&self) -> u64 {
        self.lb_steps
    }
    /// MD steps taken (`k` per LB step).
    pub fn md_steps(&self) -> u64 {
        self.md_steps
    }
    /// Simulated time, `steps * tau` (scene units).
    pub fn time(&self) -> f64 {
        self.lb_steps as f64 * self.units.tau
    }
    /// The fluid's `k_B T` in scene units (0 without a fluid).
    pub fn kt(&self) -> f64 {
        self.kt
    }
    /// The beads' potential energy at the last force evaluation (scene units; 0 without beads).
    /// On a fluid shared over ranks, a collective call: the sum over every rank's beads, in the
    /// one process's order (bit for bit its value).
    pub fn potential_energy(&self) -> f64 {
        match (self.potential_energy, &self.beads) {
            (Some(e), _) => e,
            (None, Some(Beads { force_field, shared: Some(shared), .. })) => shared.potential_energy(force_field),
            (None, _) => 0.0,
        }
    }

    /// A uniform body force on the fluid, `force_density` in scene units (force per volume: a
    /// pressure gradient driving a flow, or gravity times the density), applied every step from
    /// now on (AD98's external force, with the second-order forcing). Refused without a fluid.
    ///
    /// ```
    /// # use lbmd::prelude::*;
    /// let scene = Scene { grid: [4; 3], kt: 0.0, ..Scene::default() };
    /// let mut system = scene.system()?.build()?;
    /// system.set_body_force(Vector3::new(1e-3, 0.0, 0.0))?; // epsilon / sigma^4
    /// system.run(100)?; // 1 tau_LJ
    /// // Momentum grows by f V t: 1e-3 * 64 sigma^3 * 1 tau_LJ.
    /// assert!((system.total_momentum().x / 0.064 - 1.0).abs() < 1e-9);
    /// # Ok::<(), lbmd::Error>(())
    /// ```
    pub fn set_body_force(&mut self, force_density: Vector3<f64>) -> Result<()> {
        let lattice = force_density.map(|f| self.units.force_density_to_lattice(f));
        let Some(fluid) = self.fluid.as_mut() else {
            return Err(Error::invalid("body force", "on a scene without a fluid", "a scene with a fluid"));
        };
        let per_lattice_unit = self.units.force_density_to_lattice(1.0);
        let rho_cs = fluid.params().density * L::CS2.sqrt() / per_lattice_unit;
        fluid.set_uniform_force_density(lattice.into()).map_err(|_| {
            Error::invalid(
                "body force density",
                format!("{force_density:?} (scene units)"),
                format!(
                    "finite, |f| < rho c_s / tau = {} (scene units): one LB step of a larger force moves the fluid \
                     faster than sound",
                    significant(rho_cs)
                ),
            )
        })
    }

    /// One LB step: `k` MD sub-steps, then the fluid (only the parts the scene has run). Fails
    /// with [`Error::NonFinite`] (MD step count, the bead) when a bead velocity is no longer
    /// finite, before the fluid receives anything from it (the fluid then still holds the state
    /// before the step), and with the fluid's own errors (naming the node). With
    /// [`SystemBuilder::keep_previous_state`] a failing step leaves the whole system as it was
    /// before it.
    pub fn step(&mut self) -> Result<()> {
        if let Some(previous) = self.previous.as_deref_mut() {
            match (&mut previous.fluid, &self.fluid) {
                (Some(kept), Some(f)) => kept.copy_state_from(f),
                (kept, f) => kept.clone_from(f),
            }
            match (&mut previous.particles, &self.beads) {
                (Some(kept), Some(b)) => kept.clone_from(&b.particles),
                (kept, b) => *kept = b.as_ref().map(|b| b.particles.clone()),
            }
            previous.steps = (self.md_steps, self.lb_steps);
        }
        let execution = self.execution.clone();
        let result = execution.install(|| self.advance());
        if result.is_err()
            && let Some(previous) = self.previous.as_deref()
        {
            match (&mut self.fluid, &previous.fluid) {
                (Some(f), Some(kept)) => f.copy_state_from(kept),
                (f, kept) => f.clone_from(kept),
            }
            if let (Some(b), Some(kept)) = (self.beads.as_mut(), &previous.particles) {
                b.particles.clone_from(kept);
                if let Some(shared) = b.shared.as_mut() {
                    shared.mark_stale();
                }
            }
            (self.md_steps, self.lb_steps) = previous.steps;
            self.deposit = Deposit::default();
        }
        result
    }

    /// [`System::step`] without the copy of the previous state.
    fn advance(&mut self) -> Result<()> {
        let dt = self.dt();
        if self.beads.as_ref().is_some_and(|b| b.shared.is_some()) {
            self.advance_shared_beads()?;
        } else if let Some(beads) = self.beads.as_mut().filter(|b| !b.particles.is_empty()) {
            for _ in 0..self.substeps {
                let md = self.md_steps;
                let (coupling, fluid, deposit) = (&mut self.coupling, &self.fluid, &mut self.deposit);
                let sub = SubStep::new(dt, md, self.units, self.kt);
                self.potential_energy = Some(integrator::step_with(
                    &mut beads.particles,
                    &mut beads.force_field,
                    dt,
                    self.thermostat.as_ref(),
                    md,
                    |p| match (coupling.as_mut(), fluid.as_ref()) {
                        (Some(c), Some(f)) => c.couple(f, p, deposit, sub),
                        _ => Ok(()),
                    },
                )?);
                for f in beads.force_field.wall_forces() {
                    self.wall_potential_impulse += f * dt;
                }
                self.md_steps += 1;
            }
            finite_velocities(&beads.particles, self.md_steps)?;
        }
        if let Some(f) = self.fluid.as_mut() {
            self.deposit.apply(f);
            if let Err(err) = f.step() {
                return Err(self.with_cause(err));
            }
        }
        self.lb_steps += 1;
        Ok(())
    }

    /// The MD sub-steps of one LB step for beads shared over ranks ([`shared_forces`]): the
    /// probe of the nodes this rank's beads and ghosts read, then per sub-step velocity Verlet of
    /// the own beads around the shared forces, the wall potentials' forces summed over every
    /// rank's beads; a bead velocity that is no longer finite on any rank stops every rank.
    fn advance_shared_beads(&mut self) -> Result<()> {
        let dt = self.dt();
        let Some(Beads { particles, force_field, shared: Some(shared) }) = self.beads.as_mut() else {
            unreachable!("called for shared beads")
        };
        if let (Some(f), Some(_), false) = (self.fluid.as_mut(), &self.coupling, shared.is_stale()) {
            let units = self.units;
            f.gather_probe(shared.local().positions().iter().map(|r| units.position_to_lattice(*r).into()));
        }
        for _ in 0..self.substeps {
            let md = self.md_steps;
            let sub = SubStep::new(dt, md, self.units, self.kt);
            let parts = (&mut self.fluid, &mut self.coupling, &mut self.deposit);
            integrator::step_around(particles, dt, self.thermostat.as_ref(), md, |own| {
                shared_forces(own, (force_field, shared), parts, sub).map(|()| 0.0)
            })?;
            self.potential_energy = None;
            let walls = force_field.wall_forces().len();
            if walls > 0 {
                for f in shared.wall_forces(walls) {
                    self.wall_potential_impulse += f * dt;
                }
            }
            self.md_steps += 1;
        }
        shared.ranks().agree(finite_velocities(particles, self.md_steps), self.md_steps)
    }

    /// A fluid's [`Error::NegativeDensity`] with what drove the node there, in scene units: the
    /// body force at the node and the bead nearest it with its speed (against the lattice's
    /// speed of sound, which no flow may approach).
    fn with_cause(&self, err: Error) -> Error {
        let (Error::NegativeDensity { step, node, density, .. }, Some(fluid)) = (&err, &self.fluid) else { return err };
        let units = &self.units;
        let mut cause = String::new();
        let g = fluid.force_density(fluid.node(node[0], node[1], node[2]));
        if g.iter().any(|&x| x != 0.0) {
            let scene = g.map(|x| significant(x / units.force_density_to_lattice(1.0)));
            cause += &format!("; the body force there is [{}] (scene units)", scene.join(", "));
        }
        let particles = self.beads.as_ref().map(|b| &b.particles).filter(|p| !p.is_empty());
        if let Some(p) = particles {
            let at = Vector3::from(node.map(|n| n as f64 * units.a));
            let distance = |i: usize| p.simbox().minimum_image(&p.positions()[i], &at).norm();
            let nearest = (0..p.len()).min_by(|&i, &j| distance(i).total_cmp(&distance(j))).expect("beads");
            let speed = p.velocities()[nearest].norm();
            let mach = units.velocity_to_lattice(speed) / L::CS2.sqrt();
            cause += &format!(
                "; the nearest bead, id {}, is {} a away at speed {} (scene units; {} times the lattice's speed of sound)",
                p.ids()[nearest],
                significant(distance(nearest) / units.a),
                significant(speed),
                significant(mach)
            );
        }
        Error::NegativeDensity { step: *step, node: *node, density: *density, cause }
    }

    /// `steps` LB steps; stops at the first error.
    pub fn run(&mut self, steps: u64) -> Result<()> {
        let execution = self.execution.clone();
        execution.install(|| (0..steps).try_for_each(|_| self.step()))
    }

    /// `steps` LB steps, calling `measure` with the system after every `every`-th (`every >= 1`):
    /// the place for observables, output and progress. Stops at the first error.
    ///
    /// ```
    /// # use lbmd::prelude::*;
    /// let fluid = FluidParams::new([4; 3], CollisionParams::new(-1.0));
    /// let mut system = SystemBuilder::<D3Q19>::new().fluid(fluid).build()?;
    /// let mut times = vec![];
    /// system.run_with(10, 5, |s| times.push(s.time()))?;
    /// assert_eq!(times, [5.0, 10.0]);
    /// # Ok::<(), lbmd::Error>(())
    /// ```
    pub fn run_with(&mut self, steps: u64, every: u64, mut measure: impl FnMut(&Self)) -> Result<()> {
        if every == 0 {
            return Err(Error::invalid("steps between measurements", 0, ">= 1"));
        }
        for s in 1..=steps {
            self.step()?;
            if s % every == 0 {
                measure(self);
            }
        }
        Ok(())
    }

    /// The momentum conserved by the coupled step (module documentation), in scene units: fluid
    /// momentum, plus the impulses still owed to it, plus `sum (m V + F dt / 2)` over the beads,
    /// plus what the walls received: from the fluid ([`Fluid::wall_impulse`]) and from the beads
    /// through the force field's wall potentials. A body force adds its own.
    pub fn total_momentum(&self) -> Vector3<f64> {
        let mut lattice = Vector3::zeros();
        if let Some(f) = &self.fluid {
            lattice += Vector3::from(f.total_momentum());
            for w in 0..f.walls().len() {
                lattice += Vector3::from(f.wall_impulse(w));
            }
        }
        lattice += Vector3::from(self.deposit.total());
        let mut total = lattice.map(|p| self.units.momentum_from_lattice(p)) - self.wall_potential_impulse;
        let half = 0.5 * self.dt();
        if let Some(p) = self.gather_particles() {
            for i in 0..p.len() {
                total += p.velocities()[i] * p.masses()[i] + p.forces()[i] * half;
            }
        }
        total
    }
}

/// The fluid's parameters sheared as the scene is (`beads`: the beads' box's or the scene's
/// shear, scene units, converted with `units`): set where the fluid has no Lees-Edwards faces,
/// compared where it has; refused on ranks with beads (`coupled`: their ghosts and probe of
/// nodes do not follow the sheared images yet).
fn sheared_like_the_beads(
    mut p: FluidParams,
    beads: Option<LeesEdwards>,
    units: &Units,
    execution: &Execution,
    coupled: bool,
) -> Result<FluidParams> {
    let Some(le) = beads else { return Ok(p) };
    if coupled && execution.ranks().count() > 1 {
        return Err(Error::invalid(
            "Lees-Edwards beads",
            format!("beads in a sheared box on {} ranks", execution.ranks().count()),
            "one process for beads in a sheared box (a sheared fluid alone runs on ranks; beads are distributed \
             over ranks in a plain box)",
        ));
    }
    let protocol = match le.protocol {
        ShearProtocol::Steady { velocity } => ShearProtocol::Steady { velocity: units.velocity_to_lattice(velocity) },
        ShearProtocol::Oscillatory { amplitude, omega } => ShearProtocol::Oscillatory {
            amplitude: units.length_to_lattice(amplitude),
            omega: omega / units.time_to_lattice(1.0),
        },
    };
    let lattice = LeesEdwards { protocol, ..le };
    match p.lees_edwards {
        None => p.lees_edwards = Some(lattice),
        Some(given) => {
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
            let same = given.normal == lattice.normal
                && given.shear == lattice.shear
                && given.interpolation == lattice.interpolation
                && match (given.protocol, lattice.protocol) {
                    (ShearProtocol::Steady { velocity: a }, ShearProtocol::Steady { velocity: b }) => close(a, b),
                    (
                        ShearProtocol::Oscillatory { amplitude: a, omega: w },
                        ShearProtocol::Oscillatory { amplitude: b, omega: x },
                    ) => close(a, b) && close(w, x),
                    _ => false,
                };
            if !same {
                return Err(Error::mismatch(
                    "Lees-Edwards faces",
                    format!("the fluid's {given:?} (lattice units)"),
                    format!("the beads' box's {le:?} (scene units; {lattice:?} in lattice units)"),
                    "the same shear: leave the fluid's unset, it takes the beads' box's",
                ));
            }
        }
    }
    Ok(p)
}
