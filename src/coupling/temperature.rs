//! The bead temperature of the discrete coupled scheme, predicted by linear response.
//!
//! One bead at a fixed position `r`, first with one MD step per LB step (`dt = tau = 1`),
//! half-step velocity `V_n` (the one the friction acts on):
//!
//! `V_{n+1} = V_n + F_n / m,   F_n = -zeta (V_n - u_n) + f_n,   u_n = u^th_n - sum_{l >= 1} R_l F_{n-l}`
//!
//! with `R_l` the lattice's velocity response at `r` to the bead's own impulse ([`super::response`])
//! and `u^th` the velocity the fluid would have at `r` without the bead. In z-transform
//! `V(z) D(z) = zeta u^th(z) + f(z)` with `D(z) = m (z - 1)(c + zeta R(z)) + zeta`, the same `D`
//! whose zeros decide [`super::friction_limit_lattice`]; `c = 1` for the explicit update and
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
//! **`k` MD sub-steps per LB step** (`dt = 1/k`). The fluid steps once per `k`, so within an LB
//! step the bead reads one fluid velocity `u_n = u^th_n - sum_{l >= 1} R_l I_{n-l}`, with
//! `I_n = m (V_{n+1,0} - V_{n,0})` the impulse of LB step `n` (the sum of its sub-steps'
//! `F dt`). The `k` sub-steps are a scalar linear chain: each `V_{n,j}` is a linear form in
//! `V_{n,0}`, `u_n` and the sub-steps' raw random forces `f_{n,i}` (variance `2 zeta / dt`), and
//! so is `V_{n+1,0} = alpha V_{n,0} + beta u_n + sum_i gamma_i f_{n,i}`. In z-transform over
//! LB steps, with `Q(z) = (z - 1) R(z)`,
//!
//! `V_{n,0} = [beta u^th + sum_i gamma_i f_i] / Delta`, `Delta = z - alpha + beta m Q`,
//!
//! and `V_{n,j} = P_j V_{n,0} + b_j u^th + sum_i g_{j,i} f_i` with `P_j = a_j - b_j m Q`, where
//! `a_j, b_j, g_{j,i}` are `V_{n,j}`'s coefficients of `V_{n,0}, u_n, f_{n,i}`. The variance is
//! the circle integral of `|P_j beta / Delta + b_j|^2 U + (2 zeta / dt) sum_i |P_j gamma_i /
//! Delta + g_{j,i}|^2`. For `k = 1` this is the formula above (`Delta = D / (c m)`). The
//! temperature depends on the sub-step phase `j` (the explicit update reads a fluid velocity
//! that is `j` sub-steps old); [`bead_temperature`] reports the phase a run sampled after each
//! [`crate::system::System::step`] sees: the half-step `V_{n+1,0}` and the full step
//! `(V_{n,k-1} + V_{n+1,0}) / 2`. The midpoint update with its own-impulse term
//! ([`super::Update`]) gives `1 - m/M` for the half-step velocity at every phase and every `k`
//! (to 1e-4 here; measured in docs/validation.md 7.3b).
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
use crate::domain::Grid;
use crate::error::{Error, Result, check_positive, significant};
use crate::lattice::{FluidParams, Lattice, Noise};

/// Bead temperature over fluid temperature, `m <V_x^2> / kT`, predicted by
/// [`super::FrictionCoupling::bead_temperature_lattice`] (both built-in frictions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeadTemperature {
    /// Of the full-step velocity Verlet `V(t)` (what [`crate::particles::Particles::temperature`] sees).
    pub full_step: f64,
    /// Of the half-step velocity `V + F dt / 2m`.
    pub half_step: f64,
}

/// Steps of the impulse response at least: its `t^-3/2` tail carries the low frequencies.
const MIN_LAGS: usize = 512;
/// The response must cover this many bead relaxation times `m / zeta`: a slower bead's
/// temperature is decided at frequencies the truncated response gets wrong (at `m / zeta` =
/// 1000 LB steps 512 lags predicted 0.967 where the scheme gives 0.9997).
const RELAXATION_TIMES: f64 = 8.0;
/// The longest response computed; a bead that relaxes more slowly is refused.
const MAX_LAGS: usize = 1 << 15;
/// Points on `[0, pi]` of the frequency integral per lag (the integrand is even in `theta`; its
/// narrowest feature, of width `zeta / m`, needs several points).
const ANGLES_PER_LAG: usize = 4;

/// The bead temperature (relative to the fluid's `kT`) that the coupled scheme (friction `zeta`
/// with the random force or without, `spreading`, `update`) gives for a bead of `mass`, with
/// `substeps` MD steps per LB step, in `fluid` (its box, density and collision; all-mode noise;
/// lattice units), averaged over the cell on the midpoints of `(2 points)^3` positions (`points^3`
/// probes of `max(512, 8 m / zeta)` LB steps each, using the cell's mirror symmetry).
pub(super) fn bead_temperature<L: Lattice>(
    fluid: &FluidParams,
    (zeta, spreading, update): (f64, Spreading, Update),
    random_force: bool,
    (mass, substeps): (f64, u32),
    points: usize,
) -> Result<BeadTemperature> {
    let m = check_positive("bead mass", mass)?;
    let zeta = check_positive("friction zeta", zeta)?;
    if fluid.noise != Noise::AllModes {
        return Err(Error::invalid("noise", format!("{:?}", fluid.noise), "AllModes (the fluid in its Gibbs state)"));
    }
    if points == 0 {
        return Err(Error::invalid("positions per half cell edge", 0, ">= 1"));
    }
    if substeps == 0 {
        return Err(Error::invalid("MD sub-steps per LB step", 0, ">= 1"));
    }
    let lags = ((RELAXATION_TIMES * m / zeta).ceil() as usize).max(MIN_LAGS).next_power_of_two();
    if lags > MAX_LAGS {
        return Err(Error::invalid(
            "bead relaxation time m / zeta",
            format!("{} LB steps", significant(m / zeta)),
            format!(
                "<= {} LB steps for the prediction (its response covers {RELAXATION_TIMES} of them); \
                 the coupling error of so slow a bead is below the statistics of any run",
                MAX_LAGS as f64 / RELAXATION_TIMES
            ),
        ));
    }
    // The probed positions, `points` per half cell edge (the other half by mirror symmetry).
    let probes = Grid::new([points; 3]);
    let nodes: usize = fluid.size.iter().product();
    let plateau = 1.0 / (fluid.density * nodes as f64);
    let origin = fluid.size.map(|n| (n / 2) as f64);
    let at = |i: usize| -> Result<(f64, f64)> {
        let frac = probes.coords(i).map(|k| (k as f64 + 0.5) / (2 * points) as f64);
        let r = std::array::from_fn(|a| origin[a] + frac[a]);
        let own = response::<L>(fluid, spreading, r, lags)?;
        let thermal = if spreading == Spreading::Trilinear {
            own.clone()
        } else {
            response::<L>(fluid, Spreading::Trilinear, r, lags)?
        };
        let u0 = trilinear(fluid.size, r).iter().map(|(_, w)| w * w).sum::<f64>() / fluid.density;
        let step = SubSteps::new(update, (m, zeta, u0), substeps as usize, random_force);
        Ok(spectral_variance(&own, &thermal, (u0, plateau), &step))
    };
    // Positions are independent: in parallel (collected in order, so the sum is the same for any
    // thread count).
    #[cfg(feature = "parallel")]
    let each: Vec<(f64, f64)> = {
        use rayon::prelude::*;
        (0..probes.len()).into_par_iter().map(at).collect::<Result<_>>()?
    };
    #[cfg(not(feature = "parallel"))]
    let each: Vec<(f64, f64)> = (0..probes.len()).map(at).collect::<Result<_>>()?;
    let n = probes.len() as f64;
    Ok(BeadTemperature {
        full_step: each.iter().map(|e| e.0).sum::<f64>() / n,
        half_step: each.iter().map(|e| e.1).sum::<f64>() / n,
    })
}

/// The `k` MD sub-steps of one LB step as linear maps: half-step velocities `V_j` as
/// coefficients of `[V_0, u, f_0 .. f_{k-1}]`, with `u` the fluid velocity the bead reads during
/// the LB step (without its own impulses of this LB step) and `f_i` the raw random force of
/// sub-step `i` (variance `2 zeta / dt`, `kT = 1`).
struct SubSteps {
    mass: f64,
    /// `V_0`.
    start: Vec<f64>,
    /// `V_k`, which is `V_0` of the next LB step.
    end: Vec<f64>,
    /// The full-step velocity at the end of the LB step, `(V_{k-1} + V_k) / 2`.
    full_step: Vec<f64>,
    /// The variance of each raw random force (0 without it).
    noise: f64,
}

impl SubSteps {
    /// `dt = 1/k`: `F_j = [-zeta (V_j - u + S sum_{i<j} F_i dt) + f_j] / c`,
    /// `V_{j+1} = V_j + F_j dt / m`, with the own-impulse term and the divisor
    /// `c = 1 + zeta dt (1/m + S)/2` of the midpoint update (none and 1 for the explicit one).
    fn new(update: Update, (m, zeta, s): (f64, f64, f64), k: usize, random_force: bool) -> Self {
        let dt = 1.0 / k as f64;
        let c = update.divisor(zeta, dt, m, s);
        let own_share = if update == Update::Midpoint { s } else { 0.0 };
        let mut v = vec![0.0; k + 2];
        v[0] = 1.0;
        let start = v.clone();
        let mut own = vec![0.0; k + 2];
        let mut before_last = v.clone();
        for j in 0..k {
            before_last.clone_from(&v);
            let force: Vec<f64> = (0..k + 2)
                .map(|b| {
                    let read = if b == 1 { 1.0 } else { 0.0 } - own_share * own[b];
                    let noise = if b == j + 2 { 1.0 } else { 0.0 };
                    (-zeta * (v[b] - read) + noise) / c
                })
                .collect();
            for b in 0..k + 2 {
                own[b] += force[b] * dt;
                v[b] += force[b] * dt / m;
            }
        }
        let full_step = before_last.iter().zip(&v).map(|(a, b)| 0.5 * (a + b)).collect();
        let noise = if random_force { 2.0 * zeta / dt } else { 0.0 };
        SubSteps { mass: m, start, end: v, full_step, noise }
    }

    /// `<V^2>` of the linear form `v` (coefficients of `[V_0, u, f..]`) at `z = e^{i theta}`:
    /// `V_0 = (beta u^th + sum gamma_i f_i) / Delta` with `Delta = z - alpha + beta m Q`,
    /// `Q = (z - 1) R(z)` and `u = u^th - m Q V_0`, so the form is
    /// `P V_0 + v_u u^th + sum v_i f_i` with `P = v_0 - v_u m Q`; `spectrum` is `U(theta)`.
    fn variance(&self, v: &[f64], (delta, q, spectrum): (Complex<f64>, Complex<f64>, f64)) -> f64 {
        let end = &self.end;
        let p = (v[0] - q * v[1] * self.mass) / delta;
        let thermal = (p * end[1] + v[1]).norm_sqr() * spectrum;
        let noise: f64 = (2..v.len()).map(|i| (p * end[i] + v[i]).norm_sqr()).sum();
        thermal + self.noise * noise
    }
}

/// `m <V^2> / kT` for full- and half-step velocities from the integral of the module docs, at the
/// end of an LB step (what a run sampled after each [`crate::system::System::step`] sees): the
/// full-step velocity `(V_{k-1} + V_k) / 2` and the half-step `V_k`, which is `V_0` of the next.
fn spectral_variance(own: &[f64], thermal: &[f64], (u0, plateau): (f64, f64), step: &SubSteps) -> (f64, f64) {
    let (m, end) = (step.mass, &step.end);
    let angles = ANGLES_PER_LAG * own.len();
    let (mut full, mut half) = (0.0, 0.0);
    for i in 0..angles {
        let theta = std::f64::consts::PI * (i as f64 + 0.5) / angles as f64;
        let z = Complex::from_polar(1.0, theta);
        let (mut r, mut p) = (Complex::new(0.0, 0.0), Complex::new(1.0, 0.0));
        let mut u = u0 - plateau;
        for (&rl, &ul) in own.iter().zip(thermal) {
            p *= z.conj(); // z^-l, so p.re = cos(l theta)
            r += p * (rl - plateau);
            u += 2.0 * (ul - plateau) * p.re;
        }
        // (z - 1) R(z), the zero mode's share plateau / (z - 1) included.
        let q = (z - 1.0) * r + plateau;
        let delta = z - end[0] + q * (end[1] * m);
        half += step.variance(&step.start, (delta, q, u));
        full += step.variance(&step.full_step, (delta, q, u));
    }
    (m * full / angles as f64, m * half / angles as f64)
}
