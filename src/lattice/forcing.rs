//! Body forces with second-order accuracy (the half-step, Guo-type scheme of Duenweg, Schiller &
//! Ladd 2007, as in ESPResSo 4).
//!
//! Let `f` be the force density acting on a node during one step (the momentum it gains per
//! node per step). The step then
//! 1. forms `u = (j + f/2) / rho` from the pre-collision `j = sum_i n_i c_i` and uses this `u` in
//!    the equilibrium;
//! 2. relaxes the modes and adds noise;
//! 3. adds `f` to the momentum: `j* = j + f`;
//! 4. adds to the stress modes the source
//!    `((1 + gamma_s)/2) [u f + f u - (2/3)(u.f) I] + ((1 + gamma_b)/3)(u.f) I`;
//!    the ghosts are untouched.
//!
//! **The observed (hydrodynamic) velocity is `u_obs = (sum_i n_i c_i + f/2) / rho`**, the `u` of
//! step 1, with `f` the force that the next step will apply. Every velocity this crate reports
//! ([`crate::lattice::Fluid::velocity`] and everything built on it) is this one. Under a constant
//! uniform force from rest, `u_obs = (t + 1/2) f / rho` after `t` steps.

use super::SLOTS;
use super::storage::Real;

/// Step 4 above, in mode space (slots 4..=9), together with step 3 (slots 1..=3), for the
/// relaxation factors `gamma = 1 + lambda` of the shear and the bulk modes.
#[inline(always)]
pub(crate) fn add_stress_source<R: Real>(m: &mut [R; SLOTS], u: [R; 3], f: [R; 3], shear: f64, bulk: f64) {
    let cs = R::of(1.0 + shear);
    let cb = R::of(1.0 + bulk);
    let half_cs = R::of(0.5 * (1.0 + shear));
    let (xx, yy, zz) = (u[0] * f[0], u[1] * f[1], u[2] * f[2]);
    m[1] += f[0];
    m[2] += f[1];
    m[3] += f[2];
    m[4] += cb * (xx + yy + zz);
    m[5] += cs * (xx - yy);
    m[6] += cs * (xx + yy - R::of(2.0) * zz);
    m[7] += half_cs * (u[0] * f[1] + u[1] * f[0]);
    m[8] += half_cs * (u[0] * f[2] + u[2] * f[0]);
    m[9] += half_cs * (u[1] * f[2] + u[2] * f[1]);
}
