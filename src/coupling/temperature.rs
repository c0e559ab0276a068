//! The bead temperature of the discrete coupled scheme, predicted by linear response.
//!
//! One bead at a fixed position `r`, one MD step per LB step (`dt = tau = 1`), half-step
//! velocity `V_n` (the one the friction acts on):
//!
//! `V_{n+1} = V_n + F_n / m,   F_n = -zeta (V_n - u_n) + f_n,   u_n = u^th_n - sum_{l >= 1} R_l F_{n-l}`
//!
//! with `R_l` the lattice's velocity response at `r` to the bead's own impulse ([`super::response`])
//! and `u^th` the velocity the fluid would have at `r` without the bead. In z-transform
//! `V(z) D(z) = zeta u^th(z) + f(z)` with `D(z) = m (z - 1)(c + zeta R(z)) + zeta`, the same `D`
//! whose zeros decide [`super::friction_limit`]; `c = 1` for the explicit update and
//! `1 + zeta (1/m + U_0)/2` for the midpoint one ([`super::Update`]). With all-mode noise the fluid alone is in its
//! Gibbs state, so `<u^th_{n+l} u^th_n> = kT U_l` with `U_0 = sum_n w_n^2 / rho` and, for `l >= 1`,
//! `U_l` = the response of trilinear spreading (around rest a Guo force and a pre-collision
//! momentum change differ only at lag 0). Hence
//!
//! `m <V^2> / kT = (m / 2 pi) int [zeta^2 U(theta) + 2 zeta c] / |D(e^{i theta})|^2 d theta`
//!
//! with `c = 1` for [`super::FdtFriction`] (the random force, `<f^2> = 2 kT zeta`) and `c = 0` for
//! [`super::PlainFriction`]; the full-step velocity `(V_n + V_{n+1}) / 2` adds the factor
//! `|1 + e^{i theta}|^2 / 4`. In the continuum limit the FDT ratio is 1; on the lattice it is not,
//! by an error that grows with `zeta tau / (rho a^3)`. The bead moves slowly compared with its
//! velocity correlation time, so what a run measures is the average over the bead's position in
//! the cell. The mode of zero wave vector (total momentum, fixed in a run) is left out.
//!
//! For the midpoint update the same algebra gives exactly 1 for the half-step velocity with the
//! random force: with `R~ = R + U_0/2` (the bead reads half of its own reaction), `U = 2 Re R~`
//! on the unit circle, so the noise spectrum `zeta^2 U + 2 zeta` is `2 Re K |1 + zeta R~|^2` with
//! the friction kernel `K = zeta / (1 + zeta R~)`, and the trapezoidal equation
//! `m (z - 1) V = -K (z + 1)/2 V + eta` has `m <V^2> = kT` for every passive (`Re K >= 0`) kernel:
//! the mean of `Re[8 z / ((z + 1)(2m (z - 1) + K (z + 1)))]` over the circle is the half residue
//! at `z = -1`, `1/m`. The same positivity makes the update stable for every `zeta`.

use nalgebra::Complex;

use super::response::response;
use super::trilinear;
use super::{Spreading, Update};
use crate::error::{Error, Result, check_positive};
use crate::lattice::{FluidParams, Lattice, Noise};

/// Bead temperature over fluid temperature, `m <V_x^2> / kT`, predicted by
/// [`super::PlainFriction::bead_temperature`] and [`super::FdtFriction::bead_temperature`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeadTemperature {
    /// Of the full-step velocity Verlet `V(t)` (what [`crate::particles::Particles::temperature`] sees).
    pub full_step: f64,
    /// Of the half-step velocity `V + F dt / 2m`.
    pub half_step: f64,
}

/// Steps of the impulse response: its `t^-3/2` tail carries the low frequencies.
const LAGS: usize = 512;
/// Points on `[0, pi]` of the frequency integral (the integrand is even in `theta`).
const ANGLES: usize = 2048;

/// The bead temperature (relative to the fluid's `kT`) that the coupled scheme (friction `zeta`
/// with the random force or without, `spreading`, `update`) gives for a bead of `mass`, one MD
/// step per LB step, in `fluid` (its box, density and collision; all-mode noise; lattice units),
/// averaged over the cell on a midpoint grid of `(2 grid)^3` positions (`grid^3` probes of
/// `LAGS` = 512 LB steps each, using the cell's mirror symmetry).
pub(super) fn bead_temperature<L: Lattice>(
    fluid: &FluidParams,
    (zeta, spreading, update): (f64, Spreading, Update),
    random_force: bool,
    mass: f64,
    grid: usize,
) -> Result<BeadTemperature> {
    let m = check_positive("bead mass", mass)?;
    let zeta = check_positive("friction zeta", zeta)?;
    if fluid.noise != Noise::AllModes {
        return Err(Error::invalid("noise", format!("{:?}", fluid.noise), "AllModes (the fluid in its Gibbs state)"));
    }
    if grid == 0 {
        return Err(Error::invalid("position grid", 0, ">= 1 point per half cell edge"));
    }
    let nodes: usize = fluid.size.iter().product();
    let plateau = 1.0 / (fluid.density * nodes as f64);
    let origin = fluid.size.map(|n| (n / 2) as f64);
    let noise = if random_force { 2.0 * zeta } else { 0.0 };
    let at = |i: usize| -> Result<(f64, f64)> {
        let frac = [i % grid, (i / grid) % grid, i / (grid * grid)].map(|k| (k as f64 + 0.5) / (2 * grid) as f64);
        let r = std::array::from_fn(|a| origin[a] + frac[a]);
        let own = response::<L>(fluid, spreading, r, LAGS)?;
        let thermal = if spreading == Spreading::Trilinear {
            own.clone()
        } else {
            response::<L>(fluid, Spreading::Trilinear, r, LAGS)?
        };
        let u0 = trilinear(fluid.size, r).iter().map(|(_, w)| w * w).sum::<f64>() / fluid.density;
        let c = update.divisor(zeta, 1.0, m, u0);
        Ok(spectral_variance(&own, &thermal, (u0, plateau), (m, zeta, c), noise))
    };
    let points = grid * grid * grid;
    // Positions are independent: in parallel (collected in order, so the sum is the same for any
    // thread count).
    #[cfg(feature = "parallel")]
    let each: Vec<(f64, f64)> = {
        use rayon::prelude::*;
        (0..points).into_par_iter().map(at).collect::<Result<_>>()?
    };
    #[cfg(not(feature = "parallel"))]
    let each: Vec<(f64, f64)> = (0..points).map(at).collect::<Result<_>>()?;
    let n = points as f64;
    Ok(BeadTemperature {
        full_step: each.iter().map(|e| e.0).sum::<f64>() / n,
        half_step: each.iter().map(|e| e.1).sum::<f64>() / n,
    })
}

/// `m <V^2> / kT` for full- and half-step velocities from the integral of the module docs, with
/// the update's divisor `c` (`D = m (z - 1)(c + zeta R) + zeta`).
fn spectral_variance(
    own: &[f64],
    thermal: &[f64],
    (u0, plateau): (f64, f64),
    (m, zeta, c): (f64, f64, f64),
    noise: f64,
) -> (f64, f64) {
    let (mut full, mut half) = (0.0, 0.0);
    for i in 0..ANGLES {
        let theta = std::f64::consts::PI * (i as f64 + 0.5) / ANGLES as f64;
        let z = Complex::from_polar(1.0, theta);
        let (mut r, mut p) = (Complex::new(0.0, 0.0), Complex::new(1.0, 0.0));
        let mut u = u0 - plateau;
        for (&rl, &ul) in own.iter().zip(thermal) {
            p *= z.conj(); // z^-l, so p.re = cos(l theta)
            r += p * (rl - plateau);
            u += 2.0 * (ul - plateau) * p.re;
        }
        // The zero mode's share of R(z): plateau / (z - 1), times (z - 1).
        let d = (z - 1.0) * m * (r * zeta + c) + zeta * (1.0 + m * plateau);
        let s = (zeta * zeta * u + noise) / d.norm_sqr();
        half += s;
        full += s * (z + 1.0).norm_sqr() / 4.0;
    }
    (m * full / ANGLES as f64, m * half / ANGLES as f64)
}
