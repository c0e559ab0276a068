//! A bead's long-time diffusion in the thermal fluid against `kT / zeta_eff`, across the bare
//! friction (docs/validation.md 8.5): the check of the thermal side of the coupling (fluid
//! noise, random force, their balance) at the level of `D`, which the chain's diffusion rests
//! on. `zeta_eff` is the kicked bead's in the same box (AD98 eq. 21 with the FDT, cell-averaged,
//! `lbmd::mapping::effective_friction_of`), so the prediction is the box's `D_L`, Hasimoto's
//! finite-size term included; `d_inf = D_L + 2.837297 kT / (6 pi eta L)` is the infinite box's.
//!
//! `--per-axis^3` free beads on a cubic sublattice (LJ units, the AD99 solvent of `Scene::default`,
//! D3Q19, FDT friction updated by `--update`, `tau = dt`), `D = MSD(t) / 6t` at `--lag` tau_LJ, all beads pooled, with
//! the standard error of 10 blocks. Output in `--out`: `bead_diffusion.csv`
//! (`zeta,zeta_eff,d_predicted,d,d_err,d_half_lag,d_half_lag_err,ratio,ratio_err,d_inf`),
//! `bead_diffusion.png`, and `summary.json` with `ratio_zeta_Z`, `ratio_zeta_Z_err` (measured
//! over predicted) for each `Z` of `--zeta-list`, `max_deviation_sigma` and the parameters.
//!
//! `cargo run --release --bin bead_diffusion -- --zeta-list 5,20,80 --tau-lj 5000`

use crate::common;

use common::flags::{Run, Solvent, UpdateKind, at_least, non_negative, parse, positive};
use common::validation::{BeadDiffusion, bead_diffusion};
use common::{Curve, Scale, plot, write_csv};
use lbmd::scene::Scene;

/// Hasimoto's constant of the periodic-box correction (simple cubic lattice of images).
const HASIMOTO: f64 = 2.837297;
/// Blocks of the block averages.
const BLOCKS: usize = 10;

/// A bead's long-time D in the thermal fluid against kT / zeta_eff, across the friction
/// (Lennard-Jones units, a = 1 sigma).
#[derive(clap::Parser, Debug)]
pub struct Flags {
    /// Cubic box edge (a = 1 sigma)
    #[arg(long, value_name = "NODES", default_value_t = 16, value_parser = at_least::<usize, 6>)]
    grid: usize,
    /// Beads per axis of the sublattice
    #[arg(long, value_name = "COUNT", default_value_t = 4, value_parser = at_least::<usize, 1>)]
    per_axis: usize,
    /// Bare frictions
    #[arg(long, value_name = "M/TAU_LJ", value_delimiter = ',', default_value = "5,20,80", value_parser = positive)]
    zeta_list: Vec<f64>,
    /// LB and MD time step
    #[arg(long, value_name = "TAU_LJ", default_value_t = 0.01, value_parser = positive)]
    tau: f64,
    #[command(flatten)]
    solvent: Solvent,
    /// Measured time per friction
    #[arg(long, value_name = "TAU_LJ", default_value_t = 5000.0, value_parser = positive)]
    tau_lj: f64,
    /// Equilibration time
    #[arg(long, value_name = "TAU_LJ", default_value_t = 50.0, value_parser = non_negative)]
    equilibration: f64,
    /// Lag of the long-time D
    #[arg(long, value_name = "TAU_LJ", default_value_t = 50.0, value_parser = positive)]
    lag: f64,
    /// LB steps between samples
    #[arg(long, value_name = "LB_STEPS", default_value_t = 100, value_parser = at_least::<u64, 1>)]
    every: u64,
    /// Seed of the fluid noise and the random force
    #[arg(long, value_name = "SEED", default_value_t = 1)]
    seed: u64,
    /// The friction's time discretisation
    #[arg(long, value_enum, default_value_t = UpdateKind::Explicit)]
    update: UpdateKind,
    #[command(flatten)]
    run: Run,
}

/// The program (`cargo run --release --bin bead_diffusion -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("bead_diffusion", |f| f.run.output());
    let (grid, per_axis, tau, measured, equilibration, lag, every, seed, update) =
        (f.grid, f.per_axis, f.tau, f.tau_lj, f.equilibration, f.lag, f.every, f.seed, f.update.into());
    let (zetas, Solvent { rho, nu, kt }) = (&f.zeta_list, f.solvent.clone());
    let scene = Scene { grid: [grid; 3], tau, dt: tau, density: rho, viscosity: nu, kt, seed, ..Scene::default() };
    let spacing = every as f64 * tau;
    let lag_samples = (lag / spacing).round() as usize;
    let half_block = measured / BLOCKS as f64 / 2.0;
    if lag_samples == 0 || (lag_samples as f64 * spacing / lag - 1.0).abs() > 1e-6 || lag > half_block {
        common::fail(format!(
            "--lag {lag}: valid is a whole multiple of the sample spacing (--every x --tau = {spacing} tau_LJ) \
             up to half a block (--tau-lj / {BLOCKS} / 2 = {half_block} tau_LJ)"
        ));
    }
    let steps = (measured / tau).round() as u64;
    let eta = rho * nu;
    let hasimoto = HASIMOTO * kt / (6.0 * std::f64::consts::PI * eta * grid as f64);
    let bar = common::progress(zetas.len() as u64, "frictions");
    let mut rows = vec![];
    let (mut measured_points, mut predicted_points, mut worst) = (vec![], vec![], 0.0f64);
    for &zeta in zetas {
        bar.set_message(format!("zeta {zeta}"));
        let run = BeadDiffusion {
            scene,
            zeta,
            update,
            per_axis,
            equilibration: (equilibration / tau).round() as u64,
            steps,
            every,
            lag: lag_samples,
            blocks: BLOCKS,
        };
        let r = bead_diffusion(&run).unwrap_or_else(|e| common::fail(e));
        let (ratio, ratio_err) = (r.d.mean / r.predicted, r.d.error / r.predicted);
        rows.push(vec![
            zeta,
            r.zeta_eff,
            r.predicted,
            r.d.mean,
            r.d.error,
            r.d_half_lag.mean,
            r.d_half_lag.error,
            ratio,
            ratio_err,
            r.d.mean + hasimoto,
        ]);
        summary.report(&format!("ratio_zeta_{zeta}"), ratio);
        summary.report(&format!("ratio_zeta_{zeta}_err"), ratio_err);
        worst = worst.max((ratio - 1.0).abs() / ratio_err);
        measured_points.push((zeta, r.d.mean));
        predicted_points.push((zeta, r.predicted));
        bar.inc(1);
    }
    bar.finish_and_clear();
    write_csv(
        &out.join("bead_diffusion.csv"),
        "zeta,zeta_eff,d_predicted,d,d_err,d_half_lag,d_half_lag_err,ratio,ratio_err,d_inf \
         (m/tau_LJ, m/tau_LJ, sigma^2/tau_LJ x5, 1, 1, sigma^2/tau_LJ)",
        rows,
    );
    plot(
        &out.join("bead_diffusion.png"),
        &format!("Bead diffusion in {grid}^3, lag {lag} tau_LJ"),
        "bare friction zeta (m / tau_LJ)",
        "D_L (sigma^2 / tau_LJ)",
        &[
            Curve::markers("measured, MSD / 6t", measured_points),
            Curve::line("kT / zeta_eff (kicked bead)", predicted_points),
        ],
        Scale::LogLog,
    );
    summary.report("max_deviation_sigma", worst);
    summary.write(&out);
}
