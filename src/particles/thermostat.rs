//! Langevin thermostat for scenes with beads but no fluid, at rest or in a prescribed flow.

use nalgebra::Vector3;

use super::Particles;
use crate::error::{Result, check_non_negative, check_positive};
use crate::lees_edwards::{LeesEdwards, ShearProtocol};
use crate::rng::{self, Stream};

/// Friction `zeta` and random force at temperature `kT`, applied as the exact
/// Ornstein-Uhlenbeck update of the velocities over half a step,
/// `V <- u + c (V - u) + sqrt((1 - c^2) kT / m) xi`, `c = exp(-zeta dt / (2 m))`, before and
/// after each velocity-Verlet step (OBABO), with `u` the background [`ImposedFlow`] at the bead (zero
/// unless [`Langevin::with_flow`]: free-draining beads in a flow, the control without
/// hydrodynamic interactions). Gaussian `xi` from Philox keyed by (seed, step, bead).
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
    #[cfg_attr(feature = "serde", serde(default))]
    flow: ImposedFlow,
}

/// A prescribed solvent flow for [`Langevin`] (scene units).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ImposedFlow {
    /// The solvent at rest.
    #[default]
    Rest,
    /// Plane Poiseuille flow along axis `along` between walls at `lower` and `upper` on axis
    /// `across`: `u = 4 peak s (H - s) / H^2`, `s = r_across - lower`, `H = upper - lower`,
    /// zero outside.
    Poiseuille {
        /// The flow's axis (0, 1, 2).
        along: usize,
        /// The axis across the channel.
        across: usize,
        /// The lower wall's coordinate.
        lower: f64,
        /// The upper wall's coordinate.
        upper: f64,
        /// The speed on the centre line.
        peak: f64,
    },
    /// Simple shear along axis `along` with gradient along `across`: `u = rate (r_across -
    /// centre)` (the flow of a Lees-Edwards box at rest in its sheared frame:
    /// [`ImposedFlow::lees_edwards`]).
    Shear {
        /// The flow's axis (0, 1, 2).
        along: usize,
        /// The gradient's axis.
        across: usize,
        /// The shear rate (1 / time).
        rate: f64,
        /// Where the flow is at rest along `across`.
        centre: f64,
    },
}

impl ImposedFlow {
    /// The flow's velocity at `r`.
    pub fn velocity(&self, r: &Vector3<f64>) -> Vector3<f64> {
        match *self {
            ImposedFlow::Rest => Vector3::zeros(),
            ImposedFlow::Poiseuille { along, across, lower, upper, peak } => {
                let (h, s) = (upper - lower, r[across] - lower);
                let mut u = Vector3::zeros();
                if (0.0..=h).contains(&s) {
                    u[along] = 4.0 * peak * s * (h - s) / (h * h);
                }
                u
            }
            ImposedFlow::Shear { along, across, rate, centre } => {
                let mut u = Vector3::zeros();
                u[along] = rate * (r[across] - centre);
                u
            }
        }
    }

    /// The steady linear profile of a box sheared by a steady Lees-Edwards shear (velocity `v`
    /// over the normal's edge `L`): `rate = v / L`, at rest at the box's centre `L / 2`; its jump
    /// across the sheared face is the images' velocity. Refused for a plain box and an
    /// oscillatory shear (this flow does not change in time).
    ///
    /// ```
    /// use lbmd::lees_edwards::LeesEdwards;
    /// use lbmd::particles::{ImposedFlow, SimBox};
    /// let b = SimBox::cubic(10.0).unwrap().with_lees_edwards(LeesEdwards::steady(1, 0, 0.5)).unwrap();
    /// let flow = ImposedFlow::lees_edwards(&b).unwrap();
    /// assert_eq!(flow, ImposedFlow::Shear { along: 0, across: 1, rate: 0.05, centre: 5.0 });
    /// ```
    pub fn lees_edwards(simbox: &super::SimBox) -> Result<Self> {
        match simbox.lees_edwards() {
            Some(&LeesEdwards { normal, shear, protocol: ShearProtocol::Steady { velocity }, .. }) => {
                let l = simbox.length()[normal];
                Ok(ImposedFlow::Shear { along: shear, across: normal, rate: velocity / l, centre: 0.5 * l })
            }
            other => Err(crate::error::Error::invalid(
                "Lees-Edwards shear of the box",
                format!("{other:?}"),
                "a steady Lees-Edwards shear (SimBox::with_lees_edwards with LeesEdwards::steady)",
            )),
        }
    }
}

impl Langevin {
    /// Temperature `kt >= 0`, friction `zeta > 0` (mass / time), noise seed.
    pub fn new(kt: f64, zeta: f64, seed: u64) -> Result<Self> {
        Ok(Langevin {
            kt: check_non_negative("temperature kT", kt)?,
            zeta: check_positive("friction zeta", zeta)?,
            seed,
            flow: ImposedFlow::Rest,
        })
    }

    /// The same, dragging the beads towards `flow` instead of rest. Refuses axes past 2, an
    /// `across` equal to `along`, and non-finite or empty channels.
    pub fn with_flow(self, flow: ImposedFlow) -> Result<Self> {
        if let ImposedFlow::Poiseuille { along, across, lower, upper, peak } = flow {
            let ok = along < 3 && across < 3 && along != across && lower < upper && peak.is_finite();
            if !ok || !lower.is_finite() || !upper.is_finite() {
                return Err(crate::error::Error::invalid(
                    "Poiseuille flow",
                    format!("{flow:?}"),
                    "axes 0..3 with along != across, finite lower < upper and a finite peak",
                ));
            }
        }
        if let ImposedFlow::Shear { along, across, rate, centre } = flow
            && !(along < 3 && across < 3 && along != across && rate.is_finite() && centre.is_finite())
        {
            return Err(crate::error::Error::invalid(
                "shear flow",
                format!("{flow:?}"),
                "axes 0..3 with along != across, a finite rate and centre",
            ));
        }
        Ok(Langevin { flow, ..self })
    }

    /// The OU update over `dt / 2`; `counter` numbers the half steps.
    pub fn half_step(&self, p: &mut Particles, dt: f64, counter: u64) {
        let key = rng::key(self.seed);
        let (pos, vel, m, ids) = p.positions_velocities_masses_ids();
        for (i, v) in vel.iter_mut().enumerate() {
            let c = (-self.zeta * dt / (2.0 * m[i])).exp();
            if self.flow == ImposedFlow::Rest {
                *v *= c;
            } else {
                let u = self.flow.velocity(&pos[i]);
                *v = u + (*v - u) * c;
            }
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
