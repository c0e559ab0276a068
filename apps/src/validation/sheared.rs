//! A fluid sheared by Lees-Edwards faces, against its exact solutions (docs/validation.md,
//! "Lees-Edwards"): the planar Couette start-up and its steady linear profile, the shear
//! stress against `eta * shear rate`, and the temperature of the sheared thermal fluid layer by
//! layer in the sheared frame.
//!
//! The box is `n_normal` nodes along the normal axis; node `y` (its coordinate along the
//! normal) sits at `y - (n - 1)/2` from the box's centre, and the sheared faces lie half-way
//! between the layers `n - 1` and `0` of the next image.

use std::f64::consts::PI;

use lbmd::error::{Error, Result};
use lbmd::lattice::{Fluid, FluidParams, Lattice, Noise};
use lbmd::lees_edwards::LeesEdwards;
use lbmd::observables::{BlockAverage, block_average};

/// The steady linear profile along the shear axis at node `y` of `n` along the normal, for a
/// velocity jump `v`: `v (y - (n - 1)/2) / n`.
pub fn linear_profile(y: f64, n: usize, v: f64) -> f64 {
    v * (y - (n as f64 - 1.0) / 2.0) / n as f64
}

/// The planar Couette start-up from rest at node `y` and time `t`: the linear profile minus
/// the sawtooth's Fourier series, each term decaying as `exp(-nu q_k^2 t)`, `q_k = 2 pi k / n`.
pub fn couette_start_up(y: f64, t: f64, n: usize, nu: f64, v: f64) -> f64 {
    let l = n as f64;
    let xi = y - (l - 1.0) / 2.0;
    let mut u = linear_profile(y, n, v);
    for k in 1..4000 {
        let q = 2.0 * PI * k as f64 / l;
        let decay = (-nu * q * q * t).exp();
        if decay < 1e-18 {
            break;
        }
        let sign = if k % 2 == 1 { 1.0 } else { -1.0 };
        u -= v / PI * sign * (q * xi).sin() / k as f64 * decay;
    }
    u
}

/// Result of [`sheared_start_up`].
#[derive(Debug, Clone, PartialEq)]
pub struct ShearedStartUp {
    /// `(step, max |u - Fourier series| / v)` over every layer at the steps asked for.
    pub start_up: Vec<(u64, f64)>,
    /// `(y - (n - 1)/2, u / v, series / v)` at the first step asked for.
    pub profile: Vec<(f64, f64, f64)>,
    /// `max |u - linear profile| / v` once steady (after the last step asked for and `settle`
    /// more; `5 n^2 / nu` settles to 1e-12).
    pub steady_error: f64,
    /// The kinematic viscosity from the steady shear stress, `-(1 + lambda/2) Pi^neq / (rho *
    /// shear rate)`, averaged over the layers, with the largest deviation of a layer from it.
    pub nu_measured: (f64, f64),
    /// The input viscosity `-(2/lambda + 1)/6`.
    pub nu_input: f64,
    /// LB steps run.
    pub steps: u64,
    /// Mass change over the run over the mass (round-off).
    pub mass_change: f64,
    /// Momentum change along the normal and the third axis over the mass.
    pub cross_momentum_change: [f64; 2],
}

/// Planar Couette start-up in a Lees-Edwards box `params.size` (sheared by `le`, a steady
/// shear) from rest: the profile along the shear axis at the steps `at` against the Fourier
/// series, then, `settle` steps later, the steady profile and the shear stress.
pub fn sheared_start_up<L: Lattice>(
    params: FluidParams,
    le: LeesEdwards,
    at: &[u64],
    settle: u64,
) -> Result<ShearedStartUp> {
    let v = le.velocity(0.0);
    if v == 0.0 {
        return Err(Error::invalid("shear velocity", v, "a steady shear, != 0"));
    }
    let mut fluid = Fluid::<L>::new(params.with_lees_edwards(le))?;
    let (n, nu) = (params.size[le.normal], params.collision.shear_viscosity());
    let (mass0, p0) = (fluid.total_mass(), fluid.total_momentum());
    // Every node of each layer: the profile is the same along the shear and the third axis.
    let layer = |fluid: &Fluid<L>, y: usize| {
        let mut p = [0; 3];
        p[le.normal] = y;
        fluid.node(p[0], p[1], p[2])
    };
    let mut start_up = Vec::new();
    let mut profile = Vec::new();
    for &t in at {
        fluid.run(t.saturating_sub(fluid.steps()))?;
        let series: Vec<f64> = (0..n).map(|y| couette_start_up(y as f64, t as f64, n, nu, v)).collect();
        let worst = (0..fluid.n_nodes())
            .map(|node| (fluid.velocity(node)[le.shear] - series[fluid.coords(node)[le.normal]]).abs() / v.abs())
            .fold(0.0, f64::max);
        start_up.push((t, worst));
        if profile.is_empty() {
            profile = (0..n)
                .map(|y| {
                    let u = fluid.velocity(layer(&fluid, y))[le.shear];
                    let c = y as f64 - (n as f64 - 1.0) / 2.0;
                    (c, u / v, couette_start_up(y as f64, t as f64, n, nu, v) / v)
                })
                .collect();
        }
    }
    fluid.run(settle)?;
    let steady_error = (0..fluid.n_nodes())
        .map(|node| {
            let y = fluid.coords(node)[le.normal] as f64;
            (fluid.velocity(node)[le.shear] - linear_profile(y, n, v)).abs() / v.abs()
        })
        .fold(0.0, f64::max);
    // The viscous stress is (1 + lambda/2) times the pre-collision non-equilibrium stress.
    let pair = match (le.shear.min(le.normal), le.shear.max(le.normal)) {
        (0, 1) => 3,
        (0, 2) => 4,
        _ => 5,
    };
    let rate = v / n as f64;
    let lambda = params.collision.shear;
    let nus: Vec<f64> = (0..n)
        .map(|y| {
            let node = layer(&fluid, y);
            let (rho, u) = fluid.density_velocity(node);
            let neq = fluid.stress(node)[pair] - rho * u[le.shear] * u[le.normal];
            -(1.0 + 0.5 * lambda) * neq / (rho * rate)
        })
        .collect();
    let mean = nus.iter().sum::<f64>() / n as f64;
    let spread = nus.iter().map(|x| (x - mean).abs()).fold(0.0, f64::max);
    let p = fluid.total_momentum();
    let mass = fluid.total_mass();
    Ok(ShearedStartUp {
        start_up,
        profile,
        steady_error,
        nu_measured: (mean, spread),
        nu_input: nu,
        steps: fluid.steps(),
        mass_change: (mass - mass0) / mass0,
        cross_momentum_change: [le.normal, le.third_axis()].map(|a| (p[a] - p0[a]) / mass0),
    })
}

/// Result of [`sheared_temperature`].
#[derive(Debug, Clone, PartialEq)]
pub struct ShearedTemperature {
    /// Per layer along the normal (`y`, the distance from the sheared face below in `a`, that
    /// is `y + 1/2`): `<rho du_a^2> / kT` for the axes in the order shear, normal, third, with
    /// `du` the velocity relative to the linear profile (the peculiar velocity).
    pub layers: Vec<(f64, [BlockAverage; 3])>,
}

/// A thermal fluid (`params.kt`, all-mode noise) in a Lees-Edwards box sheared steadily by
/// `le`, started on its linear profile and thermalised: per layer along the normal, the
/// peculiar velocity's `<rho du_a^2> / kT` over `samples` samples `every` steps apart after
/// `warmup` steps, with standard errors from `blocks` blocks.
pub fn sheared_temperature<L: Lattice>(
    params: FluidParams,
    le: LeesEdwards,
    (warmup, samples, every, blocks): (u64, usize, u64, usize),
) -> Result<ShearedTemperature> {
    if params.kt <= 0.0 || params.noise != Noise::AllModes {
        return Err(Error::invalid("sheared thermal fluid", params.kt, "kT > 0 with all-mode noise"));
    }
    let mut fluid = Fluid::<L>::new(params.with_lees_edwards(le))?;
    let (n, v, rho) = (params.size[le.normal], le.velocity(0.0), params.density);
    fluid.set_equilibrium(|r| {
        let mut u = [0.0; 3];
        u[le.shear] = linear_profile(r[le.normal] as f64, n, v);
        (rho, u)
    })?;
    fluid.thermalize(params.seed ^ 0x5eed);
    fluid.run(warmup)?;
    let axes = [le.shear, le.normal, le.third_axis()];
    let across = (fluid.n_nodes() / n) as f64;
    let mut series = vec![[const { Vec::new() }; 3]; n];
    for _ in 0..samples {
        fluid.run(every)?;
        let mut sum = vec![[0.0; 3]; n];
        for node in 0..fluid.n_nodes() {
            let y = fluid.coords(node)[le.normal];
            let (rho, mut u) = fluid.density_velocity(node);
            u[le.shear] -= linear_profile(y as f64, n, v);
            for (k, &a) in axes.iter().enumerate() {
                sum[y][k] += rho * u[a] * u[a] / params.kt;
            }
        }
        for (s, layer) in series.iter_mut().zip(&sum) {
            (0..3).for_each(|k| s[k].push(layer[k] / across));
        }
    }
    let layers = series
        .iter()
        .enumerate()
        .map(|(y, s)| {
            Ok((
                y as f64 + 0.5,
                [block_average(&s[0], blocks)?, block_average(&s[1], blocks)?, block_average(&s[2], blocks)?],
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(ShearedTemperature { layers })
}
