//! [`System`]: the one clock. Composes an optional fluid, beads with their force field, an
//! optional coupling and an optional Langevin thermostat, and steps exactly what the scene
//! contains.
//!
//! Time is in LB steps (`tau = 1`). One [`System::step`] is one LB step made of `k` MD
//! sub-steps of `dt = 1/k` (docs/theory.md section 6.5):
//! 1. per sub-step: thermostat half step (if any), half kick, drift, conservative forces, the
//!    coupling force with the fluid velocity of the current LB step (held fixed), its reaction
//!    collected in a [`Deposit`], half kick, thermostat half step;
//! 2. the collected impulses go to the fluid's force density, then the fluid steps.
//!
//! Momentum bookkeeping: with half kicks around the force evaluation, the quantity conserved to
//! round-off is [`System::total_momentum`] = fluid momentum + impulses still owed to the fluid +
//! `sum_beads (m V + F dt / 2)` (the beads' half-step momentum).

use nalgebra::Vector3;

use crate::coupling::{Coupling, CouplingContext, Deposit, SubStep};
use crate::error::{Error, Result};
use crate::lattice::{Fluid, FluidParams, Lattice};
use crate::particles::{BondPotential, ForceField, Langevin, PairPotential, Particles};

/// Collects the parts of a scene; [`SystemBuilder::build`] checks them together.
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
/// assert!(system.particles().velocities()[0].x < 1e-3); // the kicked bead slows down
/// ```
pub struct SystemBuilder<L: Lattice, P, B> {
    fluid: Option<FluidParams>,
    beads: Option<(Particles, ForceField<P, B>)>,
    coupling: Option<Box<dyn Coupling<L>>>,
    thermostat: Option<Langevin>,
    substeps: u32,
    keep_previous: bool,
}

impl<L: Lattice, P: PairPotential, B: BondPotential> Default for SystemBuilder<L, P, B> {
    fn default() -> Self {
        SystemBuilder { fluid: None, beads: None, coupling: None, thermostat: None, substeps: 1, keep_previous: false }
    }
}

impl<L: Lattice, P: PairPotential, B: BondPotential> SystemBuilder<L, P, B> {
    /// An empty scene.
    pub fn new() -> Self {
        Self::default()
    }
    /// A fluid with `params`.
    #[must_use = "builder methods return the changed value"]
    pub fn fluid(mut self, params: FluidParams) -> Self {
        self.fluid = Some(params);
        self
    }
    /// Beads with their force field.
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
    /// A Langevin thermostat on the beads (for scenes without a fluid).
    #[must_use = "builder methods return the changed value"]
    pub fn thermostat(mut self, thermostat: Langevin) -> Self {
        self.thermostat = Some(thermostat);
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
    /// the beads' box must be the fluid's grid (lattice units); the coupling must accept the
    /// scene ([`Coupling::validate`]: the built-in frictions refuse a `zeta` past
    /// [`crate::coupling::friction_limit`]); the force field must fit the box. Computes the
    /// initial conservative forces.
    pub fn build(self) -> Result<System<L, P, B>> {
        if self.substeps == 0 {
            return Err(Error::invalid("MD sub-steps per LB step", 0, ">= 1"));
        }
        let fluid = self.fluid.map(Fluid::<L>::new).transpose()?;
        let (mut particles, mut force_field) = match self.beads {
            Some(b) => b,
            None => (Particles::new(crate::particles::SimBox::cubic(1.0)?), ForceField::new(0)),
        };
        if self.coupling.is_some() && (fluid.is_none() || particles.is_empty()) {
            return Err(Error::invalid("coupling", "set", "a scene with both a fluid and beads"));
        }
        if let Some(f) = &fluid
            && !particles.is_empty()
        {
            let grid = f.size().map(|n| n as f64);
            if particles.simbox().length() != grid {
                return Err(Error::invalid(
                    "bead box",
                    format!("{:?}", particles.simbox().length()),
                    format!("the fluid's grid {grid:?} (lattice units, a = 1)"),
                ));
            }
        }
        if let (Some(c), Some(f)) = (&self.coupling, &fluid) {
            c.validate(&CouplingContext::new(f.params(), &particles, self.substeps))?;
        }
        if !particles.is_empty() {
            force_field.compute(&mut particles, 0)?;
        }
        let previous = self.keep_previous.then(|| Box::new((fluid.clone(), particles.clone(), 0)));
        Ok(System {
            fluid,
            particles,
            force_field,
            coupling: self.coupling,
            thermostat: self.thermostat,
            substeps: self.substeps,
            deposit: Deposit::default(),
            md_steps: 0,
            previous,
        })
    }
}

/// A scene that steps: see the module documentation for the order.
pub struct System<L: Lattice, P, B> {
    fluid: Option<Fluid<L>>,
    particles: Particles,
    force_field: ForceField<P, B>,
    coupling: Option<Box<dyn Coupling<L>>>,
    thermostat: Option<Langevin>,
    substeps: u32,
    deposit: Deposit,
    md_steps: u64,
    /// The state before the current step (fluid, beads, MD steps), if asked for
    /// ([`SystemBuilder::keep_previous_state`]).
    previous: Option<Box<Previous<L>>>,
}

/// The state a failing step returns to.
type Previous<L> = (Option<Fluid<L>>, Particles, u64);

impl<L: Lattice, P: PairPotential, B: BondPotential> System<L, P, B> {
    /// The fluid, if the scene has one.
    pub fn fluid(&self) -> Option<&Fluid<L>> {
        self.fluid.as_ref()
    }
    /// The fluid, to change (an initial flow, a body force, a thermal start), if the scene has one.
    pub fn fluid_mut(&mut self) -> Option<&mut Fluid<L>> {
        self.fluid.as_mut()
    }
    /// The beads.
    pub fn particles(&self) -> &Particles {
        &self.particles
    }
    /// The beads, to change (velocities of a kicked bead, for example).
    pub fn particles_mut(&mut self) -> &mut Particles {
        &mut self.particles
    }
    /// The beads' force field (its [`crate::particles::ForceStats`] say which loops ran).
    pub fn force_field(&self) -> &ForceField<P, B> {
        &self.force_field
    }
    /// MD time step `dt = 1/k` in LB steps.
    pub fn dt(&self) -> f64 {
        1.0 / self.substeps as f64
    }

    /// One LB step: `k` MD sub-steps, then the fluid (only the parts the scene has run). Fails
    /// with [`Error::NonFinite`] (MD step count, the bead) when a bead velocity is no longer
    /// finite, before the fluid receives anything from it (the fluid then still holds the state
    /// before the step), and with the fluid's own errors (naming the node). With
    /// [`SystemBuilder::keep_previous_state`] a failing step leaves the whole system as it was
    /// before it.
    pub fn step(&mut self) -> Result<()> {
        if let Some(previous) = self.previous.as_deref_mut() {
            match (&mut previous.0, &self.fluid) {
                (Some(kept), Some(f)) => kept.copy_state_from(f),
                (kept, f) => kept.clone_from(f),
            }
            previous.1.clone_from(&self.particles);
            previous.2 = self.md_steps;
        }
        let result = self.advance();
        if result.is_err()
            && let Some(previous) = self.previous.as_deref()
        {
            match (&mut self.fluid, &previous.0) {
                (Some(f), Some(kept)) => f.copy_state_from(kept),
                (f, kept) => f.clone_from(kept),
            }
            self.particles.clone_from(&previous.1);
            self.md_steps = previous.2;
            self.deposit = Deposit::default();
        }
        result
    }

    /// [`System::step`] without the copy of the previous state.
    fn advance(&mut self) -> Result<()> {
        let dt = self.dt();
        if !self.particles.is_empty() {
            for _ in 0..self.substeps {
                let md = self.md_steps;
                let p = &mut self.particles;
                if let Some(t) = &self.thermostat {
                    t.half_step(p, dt, 2 * md);
                }
                p.kick(0.5 * dt);
                p.drift(dt);
                self.force_field.compute(p, md + 1)?;
                if let (Some(c), Some(f)) = (self.coupling.as_mut(), self.fluid.as_ref()) {
                    c.couple(f, p, &mut self.deposit, SubStep { dt, md_step: md })?;
                }
                p.kick(0.5 * dt);
                if let Some(t) = &self.thermostat {
                    t.half_step(p, dt, 2 * md + 1);
                }
                self.md_steps += 1;
            }
            if let Some(index) = self.particles.velocities().iter().position(|v| v.iter().any(|c| !c.is_finite())) {
                return Err(Error::NonFinite { step: self.md_steps, field: "velocity", part: "bead", index });
            }
        }
        if let Some(f) = self.fluid.as_mut() {
            self.deposit.apply(f);
            f.step()?;
        }
        Ok(())
    }

    /// `steps` LB steps; stops at the first error.
    pub fn run(&mut self, steps: u64) -> Result<()> {
        (0..steps).try_for_each(|_| self.step())
    }

    /// The momentum conserved by the coupled step (module documentation): fluid momentum, plus
    /// the impulses still owed to it, plus `sum (m V + F dt / 2)` over the beads.
    pub fn total_momentum(&self) -> Vector3<f64> {
        let mut total = Vector3::zeros();
        if let Some(f) = &self.fluid {
            total += Vector3::from(f.total_momentum());
        }
        total += Vector3::from(self.deposit.total());
        let half = 0.5 * self.dt();
        let p = &self.particles;
        for i in 0..p.len() {
            total += p.velocities()[i] * p.masses()[i] + p.forces()[i] * half;
        }
        total
    }
}
