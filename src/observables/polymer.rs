//! Chain observables of polymer physics, on the unwrapped bead positions of one chain in bond
//! order (`Particles::unwrapped_positions`): sizes, the Kirkwood hydrodynamic radius (Kirkwood &
//! Riseman, J. Chem. Phys. 16, 565 (1948)) and the Rouse modes (Doi & Edwards, *The Theory of
//! Polymer Dynamics*, 1986).
//! Average them over a run with [`super::block_average`]; correlate them in time with
//! [`super::Correlator`].

use nalgebra::Vector3;

/// Centre of mass of equal-mass beads `r`.
pub fn center(r: &[Vector3<f64>]) -> Vector3<f64> {
    r.iter().sum::<Vector3<f64>>() / r.len() as f64
}

/// Squared radius of gyration `R_g^2 = (1/N) sum_i |r_i - r_cm|^2`.
pub fn gyration_radius_sq(r: &[Vector3<f64>]) -> f64 {
    let c = center(r);
    r.iter().map(|x| (x - c).norm_squared()).sum::<f64>() / r.len() as f64
}

/// Squared end-to-end distance `R_e^2 = |r_N - r_1|^2`.
pub fn end_to_end_sq(r: &[Vector3<f64>]) -> f64 {
    match (r.first(), r.last()) {
        (Some(a), Some(b)) => (b - a).norm_squared(),
        _ => 0.0,
    }
}

/// The inverse Kirkwood hydrodynamic radius of one configuration,
/// `1/R_h = (1/N^2) sum_{i != j} 1/|r_i - r_j|` (normalised by `N^2`, not `N (N - 1)`):
/// averaged over configurations, `<1/R_h>` gives Kirkwood's preaveraged estimate of the chain's
/// diffusion coefficient in an unbounded solvent, `D_K = kT/(N zeta_eff) + kT <1/R_h> / (6 pi eta)`.
/// Average `1/R_h`, not `R_h`.
pub fn inverse_hydrodynamic_radius(r: &[Vector3<f64>]) -> f64 {
    let n = r.len();
    let mut sum = 0.0;
    for i in 0..n {
        for j in i + 1..n {
            sum += 2.0 / (r[i] - r[j]).norm();
        }
    }
    sum / (n * n) as f64
}

/// Rouse mode `p` of the chain, `X_p = (1/N) sum_{n=1..N} r_n cos(p pi (n - 1/2) / N)`: `X_0` is
/// the centre of mass; for `p >= 1`, `<X_p(t) . X_p(0)> ~ exp(-t / tau_p)` with
/// `tau_p ~ (N/p)^(1 + 2 nu)` without hydrodynamic interaction (Rouse, good solvent) and
/// `(N/p)^(3 nu)` with it (Zimm).
pub fn rouse_mode(r: &[Vector3<f64>], p: usize) -> Vector3<f64> {
    let n = r.len() as f64;
    let k = std::f64::consts::PI * p as f64 / n;
    r.iter().enumerate().map(|(i, x)| x * (k * (i as f64 + 0.5)).cos()).sum::<Vector3<f64>>() / n
}

/// `D(t) = <|R(s + t) - R(s)|^2> / 6t` of a trajectory `r` sampled every `dt`, at the lag
/// `t = lag dt`, averaged over every start `s` (the centre of mass of a chain, or one bead:
/// AD98 eq. 21's mean-square displacement at a finite time). `lag` must be `1..r.len()`.
///
/// ```
/// use lbmd::observables::polymer::diffusion_at_lag;
/// let walk: Vec<[f64; 3]> = (0..5).map(|t| [t as f64, 0.0, 0.0]).collect();
/// assert_eq!(diffusion_at_lag(&walk, 2, 0.5), 4.0 / 6.0); // |dR|^2 = 4 over t = 1
/// ```
pub fn diffusion_at_lag(r: &[[f64; 3]], lag: usize, dt: f64) -> f64 {
    let n = r.len() - lag;
    let sum: f64 = (0..n).map(|t| (0..3).map(|a| (r[t + lag][a] - r[t][a]).powi(2)).sum::<f64>()).sum();
    sum / (n as f64 * 6.0 * lag as f64 * dt)
}
