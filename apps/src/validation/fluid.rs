//! The fluid's experiments: shear-wave decay (viscosity, eq. 3), sound (speed of sound) and the Kolmogorov flow
//! (body force). Each runs a quasi-one-dimensional periodic box `length x 1 x 1`, the wave
//! along x, and compares with the theory of `docs/validation.md`.

use std::f64::consts::PI;

use lbmd::error::{Error, Result};
use lbmd::lattice::{CollisionParams, Fluid, FluidParams, Lattice, ModeGroup, polynomial};
use lbmd::observables::{BlockAverage, block_average, density_fluctuation, kinetic_energy_per_node};

/// Amplitudes `(2/L) sum_x v(x) sin(k x)` and `(2/L) sum_x v(x) cos(k x)`.
fn project(values: impl Iterator<Item = f64>, k: f64, length: usize) -> (f64, f64) {
    let (mut s, mut c) = (0.0, 0.0);
    for (x, v) in values.enumerate() {
        s += v * (k * x as f64).sin();
        c += v * (k * x as f64).cos();
    }
    (2.0 * s / length as f64, 2.0 * c / length as f64)
}

/// Least-squares slope of `y` against `x`.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

/// Result of [`shear_wave`].
#[derive(Debug, Clone, PartialEq)]
pub struct ShearWave {
    /// Measured kinematic viscosity: the decay rate inverted through
    /// `-ln z = nu k^2 [1 + (1 - 6 nu)^2 k^2 / 12]` (the lattice's own O(k^2) term).
    pub nu_measured: f64,
    /// The same without the O(k^2) term: `rate / k^2`.
    pub nu_uncorrected: f64,
    /// Eq. 3.
    pub nu_theory: f64,
    /// `(step, amplitude / initial amplitude)` every step.
    pub series: Vec<(u64, f64)>,
}

/// Steps for the non-hydrodynamic transient of an equilibrium start to decay by 1e-6: the
/// slowest non-hydrodynamic mode relaxes by `|1 + lambda|` per step (10 to 2000 steps).
fn transient_steps(c: &CollisionParams) -> u64 {
    let g = [c.shear, c.bulk, c.odd_ghost, c.even_ghost].iter().map(|l| (1.0 + l).abs()).fold(1e-3, f64::max);
    ((1e-6f64.ln() / g.ln()).ceil() as u64).clamp(10, 2000)
}

/// A transverse wave `u_y = U sin(k x)`, `k = 2 pi / length`, decays as `exp(-nu k^2 t)`.
/// Runs the initial non-hydrodynamic transient out, then fits the log of the amplitude over
/// `e_folds / (nu k^2)` steps (only while it is above 1e-8 of the start, far above round-off).
pub fn shear_wave<L: Lattice>(collision: CollisionParams, length: usize, e_folds: f64) -> Result<ShearWave> {
    shear_wave_of::<L>(FluidParams::new([length, 1, 1], collision), e_folds)
}

/// [`shear_wave`] in a fluid of `params` (deterministic, density 1, the wave along x over
/// `params.size[0]` nodes): another storage precision, for example.
pub fn shear_wave_of<L: Lattice>(params: FluidParams, e_folds: f64) -> Result<ShearWave> {
    // The fit stops where the wave falls below 1e-8 of its start: more e-folds would only add
    // steps (and a series sized by them), not points.
    let most = 1e8f64.ln();
    if !(e_folds > 0.0 && e_folds <= most) {
        return Err(Error::invalid(
            "e-folds",
            e_folds,
            format!("0 < e-folds <= {most:.1} (ln 1e8: the fit ends where the wave is 1e-8 of its start)"),
        ));
    }
    let (length, collision) = (params.size[0], params.collision);
    let k = 2.0 * PI / length as f64;
    let nu = collision.shear_viscosity();
    let mut fluid = Fluid::<L>::new(params)?;
    let u0 = 1e-4;
    fluid.set_equilibrium(|[x, _, _]| (1.0, [0.0, u0 * (k * x as f64).sin(), 0.0]))?;
    let skip = transient_steps(&collision);
    let steps = skip + ((e_folds / (nu * k * k)).ceil() as u64).max(20);
    let mut series = Vec::with_capacity(steps as usize + 1);
    for t in 0..=steps {
        let (a, _) = project((0..length).map(|x| fluid.velocity(x)[1]), k, length);
        series.push((t, a / u0));
        fluid.step()?;
    }
    let fit: Vec<&(u64, f64)> = series.iter().skip(skip as usize).take_while(|(_, a)| *a > 1e-8).collect();
    if fit.len() < 10 {
        return Err(Error::invalid(
            "box length",
            length,
            format!(
                "longer: at nu = {nu:.3e}, nu k^2 = {:.3} per step, the wave is no clean exponential above 1e-8 \
                 for 10 steps after the {skip}-step transient (hydrodynamics needs nu k^2 << 1)",
                nu * k * k
            ),
        ));
    }
    let t: Vec<f64> = fit.iter().map(|(t, _)| *t as f64).collect();
    let ln: Vec<f64> = fit.iter().map(|(_, a)| a.ln()).collect();
    let rate = -slope(&t, &ln);
    // Invert rate = nu k^2 [1 + (1 - 6 nu)^2 k^2 / 12] by fixed-point iteration.
    let mut nu_m = rate / (k * k);
    for _ in 0..50 {
        nu_m = rate / (k * k * (1.0 + (1.0 - 6.0 * nu_m).powi(2) * k * k / 12.0));
    }
    Ok(ShearWave { nu_measured: nu_m, nu_uncorrected: rate / (k * k), nu_theory: nu, series })
}

/// Result of [`sound_wave`].
#[derive(Debug, Clone, PartialEq)]
pub struct SoundWave {
    /// Measured speed of sound `omega / k`, from the spacing of the zero crossings.
    pub cs_measured: f64,
    /// `sqrt(c_s^2)` of the lattice.
    pub cs_theory: f64,
    /// `(step, density amplitude / initial amplitude)` every step.
    pub series: Vec<(u64, f64)>,
}

/// A density wave `rho = 1 + eps cos(k x)` oscillates at `omega = c_s k (1 + O(k^2))`.
/// Runs `periods` sound periods and measures `omega` from the zero crossings after the first.
pub fn sound_wave<L: Lattice>(collision: CollisionParams, length: usize, periods: f64) -> Result<SoundWave> {
    let k = 2.0 * PI / length as f64;
    let cs = L::CS2.sqrt();
    let mut fluid = Fluid::<L>::new(FluidParams::new([length, 1, 1], collision))?;
    let eps = 1e-4;
    fluid.set_equilibrium(|[x, _, _]| (1.0 + eps * (k * x as f64).cos(), [0.0; 3]))?;
    let steps = (periods * 2.0 * PI / (cs * k)).ceil() as u64;
    let mut series = Vec::with_capacity(steps as usize + 1);
    for t in 0..=steps {
        let (_, a) = project((0..length).map(|x| fluid.density(x) - 1.0), k, length);
        series.push((t, a / eps));
        fluid.step()?;
    }
    let crossings: Vec<f64> = series
        .windows(2)
        .filter(|w| w[0].1.signum() != w[1].1.signum())
        .map(|w| w[0].0 as f64 + w[0].1 / (w[0].1 - w[1].1))
        .collect();
    if crossings.len() < 3 {
        return Err(Error::invalid("sound periods", periods, ">= 2 (three zero crossings are needed)"));
    }
    let used = &crossings[1..];
    let spacing = (used[used.len() - 1] - used[0]) / (used.len() - 1) as f64;
    Ok(SoundWave { cs_measured: PI / spacing / k, cs_theory: cs, series })
}

/// Result of [`kolmogorov_flow`].
#[derive(Debug, Clone, PartialEq)]
pub struct KolmogorovFlow {
    /// Measured steady amplitude of the observed velocity `u_y`.
    pub amplitude: f64,
    /// `f0 / (rho nu k^2 [1 + (1 - 6 nu) k^2 / 6])`.
    pub amplitude_theory: f64,
    /// `f0 / (rho nu k^2)`, the continuum value.
    pub amplitude_continuum: f64,
    /// Largest deviation of the profile from `amplitude_theory sin(k x)`, relative to it.
    pub profile_error: f64,
    /// `(x, u_y, theory)`.
    pub profile: Vec<(usize, f64, f64)>,
}

/// Steady flow under the body force `f_y = f0 sin(k x)` (periodic, no walls), run for
/// `e_folds` viscous times `1 / (nu k^2)`.
pub fn kolmogorov_flow<L: Lattice>(
    collision: CollisionParams,
    length: usize,
    f0: f64,
    e_folds: f64,
) -> Result<KolmogorovFlow> {
    let k = 2.0 * PI / length as f64;
    let nu = collision.shear_viscosity();
    let mut fluid = Fluid::<L>::new(FluidParams::new([length, 1, 1], collision))?;
    fluid.set_external_force_density(|[x, _, _]| [0.0, f0 * (k * x as f64).sin(), 0.0])?;
    fluid.run((e_folds / (nu * k * k)).ceil() as u64)?;
    let continuum = f0 / (nu * k * k);
    let theory = continuum / (1.0 + (1.0 - 6.0 * nu) * k * k / 6.0);
    let (amplitude, _) = project((0..length).map(|x| fluid.velocity(x)[1]), k, length);
    let profile: Vec<(usize, f64, f64)> =
        (0..length).map(|x| (x, fluid.velocity(x)[1], theory * (k * x as f64).sin())).collect();
    let profile_error = profile.iter().map(|(_, u, t)| (u - t).abs()).fold(0.0, f64::max) / theory;
    Ok(KolmogorovFlow { amplitude, amplitude_theory: theory, amplitude_continuum: continuum, profile_error, profile })
}

/// Result of [`thermal_equilibrium`].
#[derive(Debug, Clone, PartialEq)]
pub struct ThermalEquilibrium {
    /// Node average of `rho u_a^2 / kT` over components and nodes, with its standard error.
    pub kt_node_ratio: BlockAverage,
    /// `<delta rho^2> / (rho kT / c_s^2)` per node, with its standard error.
    pub density_var_ratio: BlockAverage,
    /// Per wave number `k = 2 pi n / L_x` along x (`n = 1 ..= L_x / 2`): transverse
    /// `S_T = <|j_y(k)|^2 + |j_z(k)|^2> / (2 N rho kT)` and longitudinal
    /// `S_L = <|j_x(k)|^2> / (N rho kT)`, each with its standard error, for the modes
    /// `(n, 0, 0)`. Equipartition gives 1.
    pub spectrum: Vec<SpectrumPoint>,
    /// Excess kurtosis `<x^4> / <x^2>^2 - 3` of a node's `u_x` over nodes and samples, per block
    /// (so the estimate's small-sample bias is that of a whole block). Gaussian: 0.
    pub velocity_kurtosis: BlockAverage,
    /// The same for the first even ghost mode of a node's (streamed) populations.
    pub ghost_kurtosis: BlockAverage,
}

/// Excess kurtosis from per-sample second and fourth moments, one estimate per block.
fn kurtosis(m2: &[f64], m4: &[f64], blocks: usize) -> Result<BlockAverage> {
    let per = m2.len() / blocks;
    let k: Vec<f64> = (0..blocks)
        .map(|b| {
            let (s2, s4) =
                (m2[b * per..(b + 1) * per].iter().sum::<f64>(), m4[b * per..(b + 1) * per].iter().sum::<f64>());
            s4 * per as f64 / (s2 * s2) - 3.0
        })
        .collect();
    block_average(&k, blocks)
}

/// One wave number of [`ThermalEquilibrium::spectrum`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectrumPoint {
    /// `k = 2 pi n / L_x`.
    pub k: f64,
    /// Transverse spectrum.
    pub transverse: BlockAverage,
    /// Longitudinal spectrum.
    pub longitudinal: BlockAverage,
}

/// The exact equipartition factor of the node-averaged `rho u_a^2 / kT` under all-mode noise
/// in a periodic box with total momentum zero and, along even axes, the staggered momentum at
/// zero (as [`Fluid::thermalize`] leaves it): per component `1 - 1/N - [L_a even]/N`, averaged
/// over the three components. The density variance carries `1 - 1/N`.
pub fn equipartition_factor(size: [usize; 3]) -> f64 {
    let n = size.iter().product::<usize>() as f64;
    let even = size.iter().filter(|&&l| l % 2 == 0).count() as f64;
    1.0 - 1.0 / n - even / (3.0 * n)
}

/// Samples a thermal fluid (started with [`Fluid::thermalize`]) every `every` steps, `samples`
/// times, after `warmup` steps; errors from `blocks` block averages.
pub fn thermal_equilibrium<L: Lattice>(
    params: FluidParams,
    warmup: u64,
    samples: usize,
    every: u64,
    blocks: usize,
) -> Result<ThermalEquilibrium> {
    let mut fluid = Fluid::<L>::new(params)?;
    fluid.thermalize(params.seed ^ 0x5eed);
    fluid.run(warmup)?;
    let [nx, ny, nz] = params.size;
    let n = (nx * ny * nz) as f64;
    let (rho, kt) = (params.density, params.kt);
    let modes = nx / 2;
    let mut energy = Vec::with_capacity(samples);
    let mut density = Vec::with_capacity(samples);
    let mut st = vec![Vec::with_capacity(samples); modes];
    let mut sl = vec![Vec::with_capacity(samples); modes];
    let mut plane = vec![[0.0f64; 3]; nx];
    let ghost = L::MODES.iter().find(|m| m.group == ModeGroup::EvenGhost).expect("every lattice has even ghosts");
    let ghost_weights: Vec<f64> = L::VELOCITIES.iter().map(|&c| polynomial(ghost.slot, c, L::CS2)).collect();
    let (mut u2, mut u4, mut g2, mut g4) = (vec![], vec![], vec![], vec![]);
    for _ in 0..samples {
        fluid.run(every)?;
        let (mut su2, mut su4, mut sg2, mut sg4) = (0.0, 0.0, 0.0, 0.0);
        for cell in 0..fluid.n_nodes() {
            let u = fluid.velocity(cell)[0];
            let g: f64 = fluid.populations(cell).as_ref().iter().zip(&ghost_weights).map(|(f, w)| f * w).sum();
            (su2, su4, sg2, sg4) = (su2 + u * u, su4 + u.powi(4), sg2 + g * g, sg4 + g.powi(4));
        }
        for (series, sum) in [(&mut u2, su2), (&mut u4, su4), (&mut g2, sg2), (&mut g4, sg4)] {
            series.push(sum / n);
        }
        energy.push(kinetic_energy_per_node(&fluid).iter().sum::<f64>() / (3.0 * kt));
        density.push(density_fluctuation(&fluid) / (rho * kt / L::CS2));
        plane.iter_mut().for_each(|p| *p = [0.0; 3]);
        for cell in 0..fluid.n_nodes() {
            let x = fluid.coords(cell)[0];
            let (r, u) = (fluid.density(cell), fluid.velocity(cell));
            (0..3).for_each(|a| plane[x][a] += r * u[a]);
        }
        for m in 1..=modes {
            let k = 2.0 * PI * m as f64 / nx as f64;
            let mut power = [0.0; 3];
            for (a, p) in power.iter_mut().enumerate() {
                let (s, c) = plane.iter().enumerate().fold((0.0, 0.0), |(s, c), (x, j)| {
                    (s + j[a] * (k * x as f64).sin(), c + j[a] * (k * x as f64).cos())
                });
                *p = s * s + c * c;
            }
            st[m - 1].push((power[1] + power[2]) / (2.0 * n * rho * kt));
            sl[m - 1].push(power[0] / (n * rho * kt));
        }
    }
    let spectrum = (1..=modes)
        .map(|m| {
            Ok(SpectrumPoint {
                k: 2.0 * PI * m as f64 / nx as f64,
                transverse: block_average(&st[m - 1], blocks)?,
                longitudinal: block_average(&sl[m - 1], blocks)?,
            })
        })
        .collect::<Result<_>>()?;
    Ok(ThermalEquilibrium {
        kt_node_ratio: block_average(&energy, blocks)?,
        density_var_ratio: block_average(&density, blocks)?,
        spectrum,
        velocity_kurtosis: kurtosis(&u2, &u4, blocks)?,
        ghost_kurtosis: kurtosis(&g2, &g4, blocks)?,
    })
}
