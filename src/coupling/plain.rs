//! [`PlainFriction`]: AD98 eqs. 9-10.

use nalgebra::Vector3;

use super::{Coupling, Deposit, SubStep, trilinear};
use crate::error::{Result, check_positive};
use crate::lattice::{Fluid, Lattice};
use crate::particles::Particles;

/// `F = -zeta [V - u(R)]` (eq. 9) with `u` interpolated trilinearly, and the reaction `-F`
/// spread onto the same 8 nodes with the same weights (so the exchanged power
/// `-zeta |V - u|^2` is never positive). Breaks fluctuation-dissipation in a thermal fluid
/// (AD98 Fig. 2); use [`super::FdtFriction`] there.
///
/// ```
/// use lbmd::coupling::PlainFriction;
/// assert!(PlainFriction::new(0.1).is_ok());
/// assert!(PlainFriction::new(-1.0).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlainFriction {
    zeta: f64,
}

impl PlainFriction {
    /// Bare friction `zeta > 0` (mass per LB time step, lattice units).
    pub fn new(zeta: f64) -> Result<Self> {
        Ok(PlainFriction { zeta: check_positive("friction zeta", zeta)? })
    }
    /// The bare friction.
    pub fn zeta(&self) -> f64 {
        self.zeta
    }
}

/// The friction force `-zeta (V - u(R))` on bead `i`, with the interpolation weights used.
pub(super) fn drag<L: Lattice>(
    zeta: f64,
    fluid: &Fluid<L>,
    p: &Particles,
    i: usize,
) -> (Vector3<f64>, [(usize, f64); 8]) {
    let r = p.positions()[i];
    let w = trilinear(fluid.size(), [r.x, r.y, r.z]);
    let mut u = Vector3::zeros();
    for &(cell, wn) in &w {
        u += Vector3::from(fluid.velocity(cell)) * wn;
    }
    (-(p.velocities()[i] - u) * zeta, w)
}

/// Adds `f` to bead `i` and owes `-f dt` to its 8 nodes, weighted.
pub(super) fn exchange(
    p: &mut Particles,
    deposit: &mut Deposit,
    i: usize,
    f: Vector3<f64>,
    w: &[(usize, f64); 8],
    dt: f64,
) {
    p.forces_mut()[i] += f;
    for &(cell, wn) in w {
        let s = -dt * wn;
        deposit.add(cell, [s * f.x, s * f.y, s * f.z]);
    }
}

impl<L: Lattice> Coupling<L> for PlainFriction {
    fn couple(&mut self, fluid: &Fluid<L>, p: &mut Particles, deposit: &mut Deposit, step: SubStep) -> Result<()> {
        for i in 0..p.len() {
            let (f, w) = drag(self.zeta, fluid, p, i);
            exchange(p, deposit, i, f, &w, step.dt);
        }
        Ok(())
    }
}
