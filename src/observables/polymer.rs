//! Chain observables of polymer physics, on the unwrapped bead positions of one chain in bond
//! order (`Particles::unwrapped_positions`): sizes, the Kirkwood hydrodynamic radius (Kirkwood &
//! Riseman, J. Chem. Phys. 16, 565 (1948)) and the Rouse modes (Doi & Edwards, *The Theory of
//! Polymer Dynamics*, 1986).
//! Average them over a run with [`super::block_average`]; correlate them in time with
//! [`super::Correlator`].

use nalgebra::Vector3;

use crate::error::{Error, Result};

/// `r`, refused when it has fewer than `at_least` beads.
fn beads(r: &[Vector3<f64>], at_least: usize) -> Result<&[Vector3<f64>]> {
    if r.len() < at_least {
        return Err(Error::invalid("chain", format!("{} beads", r.len()), format!(">= {at_least} bead(s)")));
    }
    Ok(r)
}

/// Centre of mass of equal-mass beads `r` (at least one).
pub fn center(r: &[Vector3<f64>]) -> Result<Vector3<f64>> {
    Ok(beads(r, 1)?.iter().sum::<Vector3<f64>>() / r.len() as f64)
}

/// Squared radius of gyration `R_g^2 = (1/N) sum_i |r_i - r_cm|^2` (at least one bead).
pub fn gyration_radius_sq(r: &[Vector3<f64>]) -> Result<f64> {
    let c = center(r)?;
    Ok(r.iter().map(|x| (x - c).norm_squared()).sum::<f64>() / r.len() as f64)
}

/// Squared end-to-end distance `R_e^2 = |r_N - r_1|^2` (at least one bead).
pub fn end_to_end_sq(r: &[Vector3<f64>]) -> Result<f64> {
    let r = beads(r, 1)?;
    Ok((r[r.len() - 1] - r[0]).norm_squared())
}

/// The inverse Kirkwood hydrodynamic radius of one configuration,
/// `1/R_h = (1/N^2) sum_{i != j} 1/|r_i - r_j|` (normalised by `N^2`, not `N (N - 1)`):
/// averaged over configurations, `<1/R_h>` gives Kirkwood's preaveraged estimate of the chain's
/// diffusion coefficient in an unbounded solvent, `D_K = kT/(N zeta_eff) + kT <1/R_h> / (6 pi eta)`.
/// Average `1/R_h`, not `R_h`. Refused for fewer than two beads and for two at one place.
pub fn inverse_hydrodynamic_radius(r: &[Vector3<f64>]) -> Result<f64> {
    let n = beads(r, 2)?.len();
    let mut sum = 0.0;
    for i in 0..n {
        for j in i + 1..n {
            let d = (r[i] - r[j]).norm();
            if d == 0.0 {
                return Err(Error::invalid("chain", format!("beads {i} and {j} at one place"), "distinct positions"));
            }
            sum += 2.0 / d;
        }
    }
    Ok(sum / (n * n) as f64)
}

/// Rouse mode `p` of the chain, `X_p = (1/N) sum_{n=1..N} r_n cos(p pi (n - 1/2) / N)`: `X_0` is
/// the centre of mass; for `p >= 1`, `<X_p(t) . X_p(0)> ~ exp(-t / tau_p)` with
/// `tau_p ~ (N/p)^(1 + 2 nu)` without hydrodynamic interaction (Rouse, good solvent) and
/// `(N/p)^(3 nu)` with it (Zimm). At least one bead.
pub fn rouse_mode(r: &[Vector3<f64>], p: usize) -> Result<Vector3<f64>> {
    let n = beads(r, 1)?.len() as f64;
    let k = std::f64::consts::PI * p as f64 / n;
    Ok(r.iter().enumerate().map(|(i, x)| x * (k * (i as f64 + 0.5)).cos()).sum::<Vector3<f64>>() / n)
}

/// `D(t) = <|R(s + t) - R(s)|^2> / 6t` of a trajectory `r` sampled every `dt`, at the lag
/// `t = lag dt`, averaged over every start `s` (the centre of mass of a chain, or one bead:
/// AD98 eq. 21's mean-square displacement at a finite time). Refused unless `lag` is in
/// `1..r.len()` and `dt` finite and positive.
///
/// ```
/// use lbmd::observables::polymer::diffusion_at_lag;
/// let walk: Vec<[f64; 3]> = (0..5).map(|t| [t as f64, 0.0, 0.0]).collect();
/// assert_eq!(diffusion_at_lag(&walk, 2, 0.5)?, 4.0 / 6.0); // |dR|^2 = 4 over t = 1
/// # Ok::<(), lbmd::Error>(())
/// ```
pub fn diffusion_at_lag(r: &[[f64; 3]], lag: usize, dt: f64) -> Result<f64> {
    if lag == 0 || lag >= r.len() {
        return Err(Error::invalid("lag", lag, format!("1..{} (samples in the trajectory)", r.len())));
    }
    crate::error::check_positive("sampling interval dt", dt)?;
    let n = r.len() - lag;
    let sum: f64 = (0..n).map(|t| (0..3).map(|a| (r[t + lag][a] - r[t][a]).powi(2)).sum::<f64>()).sum();
    Ok(sum / (n as f64 * 6.0 * lag as f64 * dt))
}
