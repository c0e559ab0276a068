//! [`FdtFriction`]: plain friction plus the random force of AD98 eqs. 17 and 20.

use nalgebra::Vector3;

use super::plain::{Forces, check_limit, drag, exchange, for_each_bead};
use super::{Coupling, CouplingContext, Deposit, Spreading, SubStep, Update};
use crate::error::{Result, check_non_negative, check_positive};
use crate::lattice::{Fluid, Lattice};
use crate::particles::Particles;
use crate::rng::{self, Stream};

/// `F = -zeta [V - u(R)] + f` with `<f_a f_b> = 2 kT zeta delta_ab / dt` per MD step (eq. 17,
/// discretised with the MD step), and `-F`, random part included, given to the fluid (eq. 20):
/// total momentum is conserved and bead and fluid share `kT` for any `zeta`.
///
/// ```
/// use lbmd::coupling::FdtFriction;
/// assert!(FdtFriction::new(0.1, 1e-5, 3).is_ok());
/// ```
#[derive(Debug, Clone)]
pub struct FdtFriction {
    zeta: f64,
    kt: f64,
    seed: u64,
    spreading: Spreading,
    update: Update,
    forces: Forces,
}

impl FdtFriction {
    /// Bare friction `zeta > 0`, temperature `kt >= 0` (the fluid's), noise seed.
    pub fn new(zeta: f64, kt: f64, seed: u64) -> Result<Self> {
        Ok(FdtFriction {
            zeta: check_positive("friction zeta", zeta)?,
            kt: check_non_negative("temperature kT", kt)?,
            seed,
            spreading: Spreading::default(),
            update: Update::default(),
            forces: Forces::default(),
        })
    }
    /// The same, with the time discretisation `update` ([`Update::Midpoint`]: exact FDT).
    #[must_use = "builder methods return the changed value"]
    pub fn with_update(self, update: Update) -> Self {
        FdtFriction { update, ..self }
    }
    /// The same, giving the reaction (random part included) to the fluid by `spreading`.
    #[must_use = "builder methods return the changed value"]
    pub fn with_spreading(self, spreading: Spreading) -> Self {
        FdtFriction { spreading, ..self }
    }
}

impl<L: Lattice> Coupling<L> for FdtFriction {
    fn couple(&mut self, fluid: &Fluid<L>, p: &mut Particles, deposit: &mut Deposit, step: SubStep) -> Result<()> {
        let key = rng::key(self.seed);
        let amplitude = (2.0 * self.kt * self.zeta / step.dt).sqrt();
        let (zeta, thermal) = (self.zeta, self.kt > 0.0);
        let beads: &Particles = p;
        let update = self.update;
        for_each_bead(p.len(), &mut self.forces, |i| {
            let (f, cell, divisor) = drag(zeta, update, fluid, beads, i, step.dt);
            if !thermal {
                return (f, cell);
            }
            let noise = Vector3::from(rng::gaussians3(key, Stream::Coupling, i as u64, step.md_step));
            (f + noise * (amplitude / divisor), cell)
        });
        exchange(p, deposit, &self.forces, self.spreading, step.dt);
        Ok(())
    }

    fn validate(&self, scene: &CouplingContext) -> Result<()> {
        check_limit::<L>(self.zeta, self.spreading, scene, self.update)
    }
}
