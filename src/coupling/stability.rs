//! The stability limit of the explicit friction update (physics.md 6.6), derived for the
//! coupled linear system of one bead and the lattice.
//!
//! Let `W_t = V_t - u_t` be the bead's velocity relative to the fluid it reads at LB step `t`.
//! The `k` MD sub-steps with the fluid held fixed give `V_{t+1} = V_t - x W_t` with
//! `x = 1 - (1 - zeta dt / m)^k`, and hand the fluid the impulse `m x W_t`. The fluid answers
//! linearly: the velocity read at the bead `l` steps after a unit impulse is `R_l` (`R_0 = 0`:
//! the impulse is applied in the step after it is read). In z-transform, with
//! `R(z) = sum_l R_l z^-l`, the characteristic equation is
//!
//! `(z - 1) [1 + m x R(z)] + x = 0.`
//!
//! A frozen fluid (`R = 0`) gives `z = 1 - x`: stable iff `0 < zeta dt / m < 2`. The fluid's
//! answer adds the bead's own deposit coming back, weighted by `m / rho a^3`: the limit depends
//! on the bead mass and the fluid mass it exchanges momentum with, not on `zeta dt / m` alone.
//! It is tightest for a bead sitting on a node, where all its deposit lands on the node it reads.
//! [`friction_limit`] measures `R_l` for a bead on a node (both sides of it) of a deterministic probe fluid, finds
//! the smallest `x` for which a root reaches the unit circle, and converts it to `zeta`.

use nalgebra::Complex;

use super::Spreading;
use super::response::response;
use crate::error::{Error, Result, check_positive};
use crate::lattice::{FluidParams, Lattice};

/// Nodes of the probe fluid along each axis: odd, so that no undamped staggered mode (physics.md
/// section 4) sits on the unit circle.
const PROBE_SIZE: usize = 9;
/// Steps of the impulse response kept: the short lags decide a high-frequency instability.
const LAGS: usize = 64;
/// Points on the upper half of the unit circle.
const ANGLES: usize = 4096;

/// A node approached from above and from below along every axis: the pair deposit (eq. 11)
/// is discontinuous there (the node is the lower end of its links on one side, the upper on the
/// other).
const NODE_SIDES: [[f64; 3]; 2] = [[0.0; 3], [1.0 - 1e-12; 3]];

/// The largest bare friction `zeta` (lattice units, mass per LB step) for which a bead of mass
/// `mass` on a node of `fluid`, stepped with `substeps` MD sub-steps per LB step and giving its
/// reaction by `spreading`, is linearly stable. Scenes at or above it grow exponentially.
///
/// ```
/// use lbmd::coupling::{Spreading, friction_limit};
/// use lbmd::lattice::{CollisionParams, D3Q18, FluidParams};
/// let fluid = FluidParams::new([8, 8, 8], CollisionParams::new(-1.75)).with_density(0.85);
/// // A light bead: the frozen-fluid limit zeta dt / m < 2.
/// let light = friction_limit::<D3Q18>(&fluid, Spreading::Trilinear, 0.085, 1).unwrap();
/// assert!(light > 0.15 && light < 0.2);
/// // A heavy bead: the fluid's answer sets the limit, far below 2 m / dt.
/// let heavy = friction_limit::<D3Q18>(&fluid, Spreading::Trilinear, 8.5, 1).unwrap();
/// assert!(heavy < 0.5 * 8.5);
/// ```
pub fn friction_limit<L: Lattice>(fluid: &FluidParams, spreading: Spreading, mass: f64, substeps: u32) -> Result<f64> {
    let m = check_positive("bead mass", mass)?;
    if substeps == 0 {
        return Err(Error::invalid("MD sub-steps per LB step", 0, ">= 1"));
    }
    let mut x = f64::INFINITY;
    for r in NODE_SIDES {
        let probe = FluidParams { size: [PROBE_SIZE; 3], ..*fluid };
        x = x.min(critical_exchange(&response::<L>(&probe, spreading, r, LAGS)?, m));
    }
    // x = 1 - (1 - a)^k with a = zeta dt / m. For even k, x <= 1 whatever a; past a = 2 the
    // sub-steps themselves diverge within one LB step.
    let k = substeps as f64;
    let a = if substeps == 1 {
        x
    } else if x <= 1.0 {
        1.0 - (1.0 - x).powf(1.0 / k)
    } else if substeps % 2 == 1 {
        (1.0 + (x - 1.0).powf(1.0 / k)).min(2.0)
    } else {
        2.0
    };
    Ok(a * m * k)
}

/// The smallest `x > 0` at which a root of `(z - 1)(1 + m x R(z)) + x = 0` lies on the unit
/// circle: on it, `x = -(z - 1) / ((z - 1) m R(z) + 1)` must be real and positive.
fn critical_exchange(response: &[f64], m: f64) -> f64 {
    let x_at = |theta: f64| {
        let z = Complex::from_polar(1.0, theta);
        let zinv = z.conj();
        let (mut r, mut p) = (Complex::new(0.0, 0.0), Complex::new(1.0, 0.0));
        for &rl in response {
            p *= zinv;
            r += p * rl;
        }
        let zm1 = z - 1.0;
        -zm1 / (zm1 * m * r + 1.0)
    };
    let mut best = f64::INFINITY;
    let step = std::f64::consts::PI / ANGLES as f64;
    let mut prev = x_at(step);
    for i in 2..=ANGLES {
        let cur = x_at(step * i as f64);
        if i == ANGLES {
            // theta = pi: x is real by symmetry.
            if cur.re > 0.0 {
                best = best.min(cur.re);
            }
        } else if prev.im.signum() != cur.im.signum() {
            // Bisect to Im x = 0; a sign change across a pole of x is not a root.
            let (mut lo, mut hi) = (step * (i - 1) as f64, step * i as f64);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if x_at(mid).im.signum() == prev.im.signum() { lo = mid } else { hi = mid }
            }
            let x = x_at(0.5 * (lo + hi));
            if x.re > 0.0 && x.im.abs() <= 1e-6 * (1.0 + x.re) {
                best = best.min(x.re);
            }
        }
        prev = cur;
    }
    best
}
