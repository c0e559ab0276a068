//! The multiple-tau correlator against brute force (level 0 exact), an Ornstein-Uhlenbeck
//! process (autocorrelation `exp(-lag / tau)` over four decades of lag) and a random walk (MSD
//! linear in the lag), with fixed seeds and tolerances from the statistics of the run.

use lbmd::observables::{Correlation, Correlator};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;

fn gaussians(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    (0..n).map(|_| StandardNormal.sample(&mut rng)).collect()
}

/// Level 0 is the plain time average of products at lags below `p`.
#[test]
fn level_zero_is_the_brute_force_correlation() {
    let x = gaussians(5000, 1);
    let mut c = Correlator::new(Correlation::Product, 1, 16, 2).unwrap();
    x.iter().for_each(|v| c.push(&[*v]).unwrap());
    for (lag, value) in c.result().into_iter().filter(|(lag, _)| *lag < 16) {
        let l = lag as usize;
        let brute = (0..x.len() - l).map(|t| x[t] * x[t + l]).sum::<f64>() / (x.len() - l) as f64;
        assert!((value - brute).abs() < 1e-12, "lag {lag}: {value} against {brute}");
    }
    assert!(Correlator::new(Correlation::Product, 1, 15, 2).is_err());
    assert!(c.push(&[1.0, 2.0]).is_err() && c.push(&[f64::NAN]).is_err());
}

/// An OU process with correlation time 50 samples, 10^6 samples: the normalised
/// autocorrelation is `exp(-lag / 50)` from lag 1 to 400, within 5 standard errors (the error of
/// a correlation estimate at lag `l` is about `sqrt(2 tau / T)` of `C(0)`, plus the averaging's
/// systematic error of order `(m^k / tau)^2` at the coarse levels).
#[test]
fn ornstein_uhlenbeck_autocorrelation_is_exponential() {
    let tau = 50.0;
    let a = (-1.0f64 / tau).exp();
    let noise = gaussians(1_000_000, 2);
    let mut c = Correlator::new(Correlation::Product, 1, 16, 2).unwrap();
    let mut x = 0.0;
    for (t, g) in noise.iter().enumerate() {
        x = a * x + (1.0 - a * a).sqrt() * g;
        if t > 1000 {
            c.push(&[x]).unwrap();
        }
    }
    let result = c.result();
    let c0 = result[0].1;
    let error = (2.0 * tau / noise.len() as f64).sqrt();
    for &(lag, value) in result.iter().filter(|(lag, _)| (1..=400).contains(lag)) {
        let want = (-(lag as f64) / tau).exp();
        let window = 2f64.powi((lag as f64 / 16.0).log2().ceil().max(0.0) as i32);
        let bias = (window / tau).powi(2);
        assert!((value / c0 - want).abs() < 5.0 * error + bias, "lag {lag}: {:.4} against {want:.4}", value / c0);
    }
}

/// A 3D random walk with unit-variance steps: MSD = 3 lag, from lag 1 to 10^4, within 5 relative
/// standard errors `sqrt(2 lag / T)`-ish of the estimate (here bounded by `sqrt(4 lag / T)`).
#[test]
fn random_walk_msd_is_linear() {
    let steps = gaussians(3 * 400_000, 3);
    let mut c = Correlator::new(Correlation::SquareDistance, 3, 16, 2).unwrap();
    let mut r = [0.0; 3];
    for s in steps.chunks_exact(3) {
        (0..3).for_each(|a| r[a] += s[a]);
        c.push(&r).unwrap();
    }
    for (lag, value) in c.result().into_iter().filter(|(lag, _)| (1..=10_000).contains(lag)) {
        let want = 3.0 * lag as f64;
        let rel = (4.0 * lag as f64 / 400_000.0).sqrt();
        // Averaging within a window of w samples lowers the MSD at lag l by about w / 3 (the
        // walk's own spread inside the window): a known bias of the coarse levels.
        let window = 2f64.powi((lag as f64 / 16.0).log2().ceil().max(0.0) as i32);
        assert!((value - want).abs() < 5.0 * rel * want + window, "lag {lag}: {value} against {want}");
    }
}
