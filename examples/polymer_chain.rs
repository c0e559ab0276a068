//! A Kremer-Grest chain of `--n` beads in a thermal solvent (all-mode noise, FDT friction), in
//! Lennard-Jones units (`sigma = m = epsilon = 1`): equilibrated for `--equilibration` tau_LJ,
//! then measured for `--tau-lj` tau_LJ. Statics (R_g^2, R_e^2, the Kirkwood radius), the centre of
//! mass diffusion (its MSD by the multiple-tau correlator, `D` from blocks of the run, the
//! periodic-box correction of Hasimoto and Duenweg & Kremer 1993,
//! `D_inf = D_L + 2.837297 kT / (6 pi eta L)`), Kirkwood's estimate
//! `D_K = kT / (N zeta_eff) + kT <1/R_h> / (6 pi eta)` (zeta_eff from the kicked bead, AD98 eq. 21),
//! the slowest Rouse mode's relaxation time and the bead temperature. `--solvent langevin` runs
//! the same chain under a Langevin thermostat of friction `--zeta` without fluid (the statics
//! must agree; the dynamics are Rouse's: no box correction, `d_kirkwood = kT / (N zeta)`).
//!
//! Output in `--out`: `chain.csv` (`time,rg2,re2,inv_rh,kt`), `msd.csv` (`lag,msd_com`),
//! `rouse.csv` (`lag,c1,c2,...` normalised, modes 1 to `MODES`), `msd.png`, and `summary.json` with `rg2`, `rg2_err`, `re2`,
//! `re2_err`, `rh`, `d_com`, `d_com_err`, `d_hasimoto`, `d_kirkwood`, `zeta_eff`,
//! `bead_kt_ratio` (with `_err`), `tau_rouse_1` (and `tau_rouse_p` up to `MODES`), `wall_s_per_tau_lj` and the parameters. Errors
//! are standard errors of 10 block averages. Progress on stderr.
//!
//! `cargo run --release --example polymer_chain -- --n 20 --tau-lj 2000`

mod common;

use std::time::Instant;

use common::{Args, Curve, Scale, plot, write_csv};
use lbmd::coupling::{FdtFriction, PlainFriction};
use lbmd::lattice::{D3Q18, D3Q19, Lattice};
use lbmd::mapping::{KickedBead, effective_friction_of};
use lbmd::observables::polymer::{center, end_to_end_sq, gyration_radius_sq, inverse_hydrodynamic_radius, rouse_mode};
use lbmd::observables::{Correlation, Correlator, block_average};
use lbmd::particles::{KremerGrest, Langevin};
use lbmd::scene::Scene;
use lbmd::system::{System, SystemBuilder};

/// Hasimoto's constant of the periodic-box correction (simple cubic lattice of images).
const HASIMOTO: f64 = 2.837297;
/// Blocks of the block averages.
const BLOCKS: usize = 10;
/// Rouse modes correlated (at most `N / 2`).
const MODES: usize = 4;

/// The flags of a run.
struct Run {
    scene: Scene,
    /// A Langevin thermostat instead of the fluid (Rouse dynamics, the same statics).
    langevin: bool,
    n: usize,
    zeta: f64,
    equilibration: f64,
    measured: f64,
    every: u64,
    seed: u64,
}

/// What a run measures, in LJ units.
struct Measured {
    times: Vec<[f64; 5]>,
    com: Vec<[f64; 3]>,
    msd: Vec<(u64, f64)>,
    /// Each mode's autocorrelation, modes 1 to `MODES` (at most `N / 2`).
    rouse: Vec<Vec<(u64, f64)>>,
    wall: f64,
}

fn simulate<L: Lattice>(run: &Run) -> Measured {
    let fail = |e: lbmd::Error| -> ! { common::fail(e) };
    let edge = run.scene.grid[0] as f64 * run.scene.a;
    let (chain, force_field) = KremerGrest::chain(run.n, edge, run.seed).unwrap_or_else(|e| fail(e));
    let built = if run.langevin {
        // The same chain, time steps and friction under a Langevin thermostat, without fluid.
        let (units, k) = (run.scene.units(), run.scene.substeps());
        units.and_then(|u| {
            SystemBuilder::<L>::new()
                .beads(chain, force_field)
                .units(u)
                .substeps(k?)
                .thermostat(Langevin::new(run.scene.kt, run.zeta, run.seed + 1)?)
                .build()
        })
    } else {
        run.scene
            .system_on::<L, _, _>()
            .and_then(|b| b.beads(chain, force_field).coupling(FdtFriction::new(run.zeta, run.seed + 1)?).build())
    };
    let mut system: System<L> = built.unwrap_or_else(|e| fail(e));
    let steps = |t: f64| (t / run.scene.tau).round() as u64;
    let (warm, measured) = (steps(run.equilibration), steps(run.measured));
    let bar = common::progress(warm + measured, "LB steps");
    let mut done = 0;
    let mut advance = |system: &mut System<L>, n: u64| {
        system.run(n).unwrap_or_else(|e| fail(e));
        done += n;
        bar.set_position(done);
        let beads = system.particles().expect("the scene has beads");
        bar.set_message(format!("bead kT {:.3}, |P| {:.1e}", beads.temperature(), system.total_momentum().norm()));
    };
    let chunk = (warm / 100).max(1);
    (0..warm / chunk).for_each(|_| advance(&mut system, chunk));
    advance(&mut system, warm % chunk);
    let mut msd = Correlator::new(Correlation::SquareDistance, 3, 16, 2).unwrap_or_else(|e| fail(e));
    let modes = MODES.min(run.n / 2).max(1);
    let mut rouse: Vec<Correlator> =
        (0..modes).map(|_| Correlator::new(Correlation::Product, 3, 16, 2).unwrap_or_else(|e| fail(e))).collect();
    let (mut times, mut com) = (vec![], vec![]);
    let start = Instant::now();
    for k in 0..measured / run.every {
        advance(&mut system, run.every);
        let beads = system.particles().expect("the scene has beads");
        let r = beads.unwrapped_positions(0..run.n);
        let c = center(&r);
        msd.push(c.as_slice()).unwrap_or_else(|e| fail(e));
        for (p, c) in rouse.iter_mut().enumerate() {
            c.push(rouse_mode(&r, p + 1).as_slice()).unwrap_or_else(|e| fail(e));
        }
        let t = (k + 1) as f64 * run.every as f64 * run.scene.tau;
        times.push([
            t,
            gyration_radius_sq(&r),
            end_to_end_sq(&r),
            inverse_hydrodynamic_radius(&r),
            beads.temperature(),
        ]);
        com.push([c.x, c.y, c.z]);
    }
    bar.finish_and_clear();
    let rouse = rouse.iter().map(Correlator::result).collect();
    Measured { times, com, msd: msd.result(), rouse, wall: start.elapsed().as_secs_f64() }
}

/// `D` from the mean-square displacement of the centre of mass over `lag` samples within each of
/// `BLOCKS` blocks of the run (`D = <|dR|^2> / (6 lag dt)`), with its block error.
fn diffusion(com: &[[f64; 3]], lag: usize, dt: f64) -> (f64, f64) {
    let len = com.len() / BLOCKS;
    let per_block: Vec<f64> = com
        .chunks_exact(len)
        .map(|b| {
            let n = b.len() - lag;
            let s: f64 = (0..n).map(|t| (0..3).map(|a| (b[t + lag][a] - b[t][a]).powi(2)).sum::<f64>()).sum();
            s / (n as f64 * 6.0 * lag as f64 * dt)
        })
        .collect();
    let d = block_average(&per_block, BLOCKS).unwrap_or_else(|e| common::fail(e));
    (d.mean, d.error)
}

/// The lag where the normalised autocorrelation first falls below `1/e` (log-linear between the
/// correlator's points), in samples.
fn decay_time(c: &[(u64, f64)]) -> f64 {
    let c0 = c.first().map_or(1.0, |p| p.1);
    let target = (-1.0f64).exp();
    for w in c.windows(2) {
        let (a, b) = ((w[0].0 as f64, w[0].1 / c0), (w[1].0 as f64, w[1].1 / c0));
        if b.1 < target && a.1 >= target && b.1 > 0.0 {
            return a.0 + (b.0 - a.0) * (a.1 / target).ln() / (a.1 / b.1).ln();
        }
    }
    f64::NAN
}

/// The effective friction of one bead (lattice units -> LJ) from the kicked response, cell-averaged.
fn effective_zeta<L: Lattice>(run: &Run) -> f64 {
    let fail = |e: lbmd::Error| -> ! { common::fail(e) };
    let units = run.scene.units().unwrap_or_else(|e| fail(e));
    let fluid = run.scene.fluid::<L>().unwrap_or_else(|e| fail(e));
    let zeta = units.friction_to_lattice(run.zeta);
    let coupling = PlainFriction::new(zeta).unwrap_or_else(|e| fail(e));
    let kicked =
        KickedBead { fluid, mass: units.mass_to_lattice(1.0), coupling, substeps: run.scene.substeps().unwrap_or(1) };
    let (z, _) = effective_friction_of::<L>(&kicked, 2, 3000).unwrap_or_else(|e| fail(e));
    units.friction_from_lattice(z)
}

fn main() {
    let mut args =
        Args::parse("A Kremer-Grest chain in a thermal LB solvent (LJ units): statics, diffusion, Rouse modes.");
    let lattice = args.lattice_default("d3q19");
    let n: usize = args.at_least("n", 20, 2, "beads in the chain");
    let grid: usize = args.at_least("box", 16, 6, "cubic box edge in lattice nodes");
    let a: f64 = args.positive("a", 1.0, "lattice spacing (sigma)");
    let tau: f64 = args.positive("tau", 0.01, "LB time step (tau_LJ)");
    let dt: f64 = args.positive("dt", 0.01, "MD time step (tau_LJ); tau / dt whole");
    let rho: f64 = args.positive("rho", 0.85, "solvent density (m / sigma^3)");
    let nu: f64 = args.positive("nu", 2.4, "solvent kinematic viscosity (sigma^2 / tau_LJ)");
    let kt: f64 = args.positive("kt", 1.0, "temperature k_B T (epsilon)");
    let zeta: f64 = args.positive("zeta", 20.8, "bare friction (m / tau_LJ; AD99's 20.8)");
    let solvent = args.get("solvent", "lb".to_string(), "lb (the fluid, FDT friction) | langevin (no fluid, Rouse)");
    let langevin = match solvent.as_str() {
        "lb" => false,
        "langevin" => true,
        other => common::fail(format!("--solvent {other}: valid are lb, langevin")),
    };
    let equilibration: f64 = args.non_negative("equilibration", 100.0, "equilibration time (tau_LJ)");
    let measured: f64 = args.positive("tau-lj", 1000.0, "measured time (tau_LJ)");
    let every: u64 = args.at_least("every", 10, 1, "LB steps between samples");
    let seed: u64 = args.non_negative("seed", 1, "seed of the chain, the fluid noise and the random force");
    args.threads();
    let out = args.finish("polymer_chain");
    let scene = Scene { grid: [grid; 3], a, tau, dt, density: rho, viscosity: nu, kt, seed, ..Scene::default() };
    let run = Run { scene, langevin, n, zeta, equilibration, measured, every, seed };
    let samples = (measured / tau).round() as u64 / every;
    if samples < 20 * BLOCKS as u64 {
        common::fail(format!(
            "--tau-lj {measured}: valid is at least {} samples (20 per block) at --every {every}",
            20 * BLOCKS
        ));
    }
    let (m, zeta_eff) = match (lattice.as_str(), langevin) {
        (_, true) => (simulate::<D3Q19>(&run), zeta),
        ("d3q18", false) => (simulate::<D3Q18>(&run), effective_zeta::<D3Q18>(&run)),
        _ => (simulate::<D3Q19>(&run), effective_zeta::<D3Q19>(&run)),
    };
    let sample_dt = every as f64 * tau;
    let column = |k: usize| m.times.iter().map(|r| r[k]).collect::<Vec<f64>>();
    let average = |k: usize| block_average(&column(k), BLOCKS).unwrap_or_else(|e| common::fail(e));
    let (rg2, re2, inv_rh, bead_kt) = (average(1), average(2), average(3), average(4));
    let tau_p: Vec<f64> = m.rouse.iter().map(|c| decay_time(c) * sample_dt).collect();
    let tau_1 = tau_p[0];
    // D from displacements over a lag of three Rouse times, or a tenth of a block if that is
    // shorter or the Rouse time was not resolved (the MSD is diffusive well before either).
    let block = m.com.len() / BLOCKS;
    let tenth = (block / 10).max(1);
    let lag = if tau_1.is_finite() { ((3.0 * tau_1 / sample_dt).ceil() as usize).clamp(1, tenth) } else { tenth };
    let (d, d_err) = diffusion(&m.com, lag, sample_dt);
    let eta = rho * nu;
    let l = grid as f64 * a;
    // Without fluid there is no hydrodynamic interaction: no box correction, and Kirkwood's
    // formula is its Rouse term alone.
    let hi = if langevin { 0.0 } else { 1.0 };
    let d_hasimoto = d + hi * HASIMOTO * kt / (6.0 * std::f64::consts::PI * eta * l);
    let d_kirkwood = kt / (n as f64 * zeta_eff) + hi * kt * inv_rh.mean / (6.0 * std::f64::consts::PI * eta);
    write_csv(
        &out.join("chain.csv"),
        "time,rg2,re2,inv_rh,kt (tau_LJ, sigma^2, sigma^2, 1/sigma, epsilon)",
        m.times.iter().map(|r| r.to_vec()),
    );
    write_csv(
        &out.join("msd.csv"),
        "lag,msd_com (tau_LJ, sigma^2; multiple-tau correlator)",
        m.msd.iter().map(|&(k, v)| vec![k as f64 * sample_dt, v]),
    );
    let header = (1..=m.rouse.len()).map(|p| format!(",c{p}")).collect::<String>();
    write_csv(
        &out.join("rouse.csv"),
        &format!("lag{header} (tau_LJ; <X_p(t) . X_p(0)> / <X_p^2>)"),
        (0..m.rouse[0].len()).map(|k| {
            let mut row = vec![m.rouse[0][k].0 as f64 * sample_dt];
            row.extend(m.rouse.iter().map(|c| c[k].1 / c[0].1));
            row
        }),
    );
    let positive: Vec<(f64, f64)> =
        m.msd.iter().filter(|p| p.0 > 0 && p.1 > 0.0).map(|&(k, v)| (k as f64 * sample_dt, v)).collect();
    let span = (positive.first().map_or(1.0, |p| p.0), positive.last().map_or(1.0, |p| p.0));
    plot(
        &out.join("msd.png"),
        &format!("Centre-of-mass MSD, N = {n}, L = {l} sigma, {lattice}"),
        "lag (tau_LJ)",
        "MSD (sigma^2)",
        &[
            Curve::markers("MSD (multiple-tau correlator)", positive),
            Curve::line("6 D_L t", vec![(span.0, 6.0 * d * span.0), (span.1, 6.0 * d * span.1)]),
        ],
        Scale::LogLog,
    );
    for (key, value) in [
        ("rg2", rg2.mean),
        ("rg2_err", rg2.error),
        ("re2", re2.mean),
        ("re2_err", re2.error),
        ("rh", 1.0 / inv_rh.mean),
        ("d_com", d),
        ("d_com_err", d_err),
        ("d_hasimoto", d_hasimoto),
        ("d_kirkwood", d_kirkwood),
        ("zeta_eff", zeta_eff),
        ("bead_kt_ratio", bead_kt.mean / kt),
        ("bead_kt_ratio_err", bead_kt.error / kt),
        ("tau_rouse_1", tau_1),
        ("wall_s_per_tau_lj", m.wall / measured),
    ] {
        args.report(key, value);
    }
    for (p, t) in tau_p.iter().enumerate().skip(1) {
        args.report(&format!("tau_rouse_{}", p + 1), *t);
    }
    args.write_summary(&out);
}
