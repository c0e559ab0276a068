//! Velocity Verlet (AD98 eq. 8), split so that a coupling can insert its force at the right
//! place:
//! 1. half kick `V += F dt / (2m)`; 2. drift `R += V dt`; 3. forces at the new positions
//!    (a coupling adds its own here); 4. half kick.
//!
//! With a Langevin thermostat the exact Ornstein-Uhlenbeck half steps wrap it (OBABO). The one
//! implementation, [`step_with`], is what [`crate::system::System`] runs for every MD sub-step.

use super::{BondPotential, ForceField, Langevin, PairPotential, Particles};
use crate::error::Result;

/// `V += F dt / (2 m)` for every bead.
pub fn half_kick(p: &mut Particles, dt: f64) {
    p.kick(0.5 * dt);
}

/// One full step of plain MD (no fluid): [`step_with`] without an extra force. The forces must
/// be current when it is called (run [`ForceField::compute`] once before the first step).
/// Returns the potential energy at the new positions.
pub fn step<P: PairPotential, B: BondPotential>(
    p: &mut Particles,
    ff: &mut ForceField<P, B>,
    dt: f64,
    thermostat: Option<&Langevin>,
    step: u64,
) -> Result<f64> {
    step_with(p, ff, dt, thermostat, step, |_| Ok(()))
}

/// One MD step `step` of length `dt`: optional Langevin half step, half kick, drift (a sheared
/// box's images moved to the step's end, `(step + 1) dt`, first), the
/// conservative forces at the new positions, then `extra` (which adds its own forces, a
/// coupling's), half kick, Langevin half step (exact in the velocities for a free bead).
/// Returns the potential energy at the new positions.
pub fn step_with<P: PairPotential, B: BondPotential>(
    p: &mut Particles,
    ff: &mut ForceField<P, B>,
    dt: f64,
    thermostat: Option<&Langevin>,
    step: u64,
    extra: impl FnOnce(&mut Particles) -> Result<()>,
) -> Result<f64> {
    step_around(p, dt, thermostat, step, |p| {
        let energy = ff.compute(p, step + 1)?;
        extra(p)?;
        Ok(energy)
    })
}

/// [`step_with`] with every force (conservative and extra) set by `forces`, which returns the
/// potential energy: the step of beads shared over ranks, whose forces need their ghosts
/// ([`crate::particles::decomposition`]).
pub(crate) fn step_around(
    p: &mut Particles,
    dt: f64,
    thermostat: Option<&Langevin>,
    step: u64,
    forces: impl FnOnce(&mut Particles) -> Result<f64>,
) -> Result<f64> {
    if let Some(t) = thermostat {
        t.half_step(p, dt, 2 * step);
    }
    half_kick(p, dt);
    if p.simbox().lees_edwards().is_some() {
        p.set_time((step + 1) as f64 * dt);
    }
    p.drift(dt);
    let energy = forces(p)?;
    half_kick(p, dt);
    if let Some(t) = thermostat {
        t.half_step(p, dt, 2 * step + 1);
    }
    Ok(energy)
}
