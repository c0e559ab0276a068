//! Langevin thermostat for scenes with beads but no fluid.

use super::Particles;
use crate::error::{Result, check_non_negative, check_positive};
use crate::rng::{self, Stream};

/// Friction `zeta` and random force at temperature `kT`, applied as the exact
/// Ornstein-Uhlenbeck update of the velocities over half a step,
/// `V <- c V + sqrt((1 - c^2) kT / m) xi`, `c = exp(-zeta dt / (2 m))`, before and after each
/// velocity-Verlet step (OBABO). Gaussian `xi` from Philox keyed by (seed, step, bead).
///
/// ```
/// use lbmd::particles::Langevin;
/// assert!(Langevin::new(1.0, 0.5, 7).is_ok());
/// assert!(Langevin::new(-1.0, 0.5, 7).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Langevin {
    kt: f64,
    zeta: f64,
    seed: u64,
}

impl Langevin {
    /// Temperature `kt >= 0`, friction `zeta > 0` (mass / time), noise seed.
    pub fn new(kt: f64, zeta: f64, seed: u64) -> Result<Self> {
        Ok(Langevin {
            kt: check_non_negative("temperature kT", kt)?,
            zeta: check_positive("friction zeta", zeta)?,
            seed,
        })
    }

    /// The OU update over `dt / 2`; `counter` numbers the half steps.
    pub fn half_step(&self, p: &mut Particles, dt: f64, counter: u64) {
        let key = rng::key(self.seed);
        let (vel, m, ids) = p.velocities_masses_ids();
        for (i, v) in vel.iter_mut().enumerate() {
            let c = (-self.zeta * dt / (2.0 * m[i])).exp();
            *v *= c;
            if self.kt > 0.0 {
                let s = ((1.0 - c * c) * self.kt / m[i]).sqrt();
                let g = rng::gaussians3(key, Stream::Beads, ids[i], counter);
                for a in 0..3 {
                    v[a] += s * g[a];
                }
            }
        }
    }
}
