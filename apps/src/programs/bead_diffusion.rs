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

use common::validation::{BeadDiffusion, bead_diffusion};
use common::{Args, Curve, Scale, plot, write_csv};
use lbmd::scene::Scene;

/// Hasimoto's constant of the periodic-box correction (simple cubic lattice of images).
const HASIMOTO: f64 = 2.837297;
/// Blocks of the block averages.
const BLOCKS: usize = 10;

/// The program (`cargo run --release --bin bead_diffusion -- --help`).
pub fn main() {
    let mut args = Args::parse("A bead's long-time D in the thermal fluid against kT / zeta_eff, across the friction.");
    let grid: usize = args.at_least("box", 16, 6, "cubic box edge in lattice nodes (a = 1 sigma)");
    let per_axis: usize = args.at_least("per-axis", 4, 1, "beads per axis of the sublattice");
    let zetas = args.positive_list("zeta-list", "5,20,80", "bare frictions (m / tau_LJ)");
    let tau: f64 = args.positive("tau", 0.01, "LB and MD time step (tau_LJ)");
    let rho: f64 = args.positive("rho", 0.85, "solvent density (m / sigma^3)");
    let nu: f64 = args.positive("nu", 2.4, "solvent kinematic viscosity (sigma^2 / tau_LJ)");
    let kt: f64 = args.positive("kt", 1.0, "temperature k_B T (epsilon)");
    let measured: f64 = args.positive("tau-lj", 5000.0, "measured time per friction (tau_LJ)");
    let equilibration: f64 = args.non_negative("equilibration", 50.0, "equilibration time (tau_LJ)");
    let lag: f64 = args.positive("lag", 50.0, "lag of the long-time D (tau_LJ)");
    let every: u64 = args.at_least("every", 100, 1, "LB steps between samples");
    let seed: u64 = args.non_negative("seed", 1, "seed of the fluid noise and the random force");
    let update = args.update();
    args.threads();
    let out = args.finish("bead_diffusion");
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
    for &zeta in &zetas {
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
        args.report(&format!("ratio_zeta_{zeta}"), ratio);
        args.report(&format!("ratio_zeta_{zeta}_err"), ratio_err);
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
    args.report("max_deviation_sigma", worst);
    args.write_summary(&out);
}
