//! AD98 Fig. 2: the temperature `m <V^2> / 3` of beads in a thermal fluid against the bare
//! friction, for the chosen coupling (`--coupling plain`: eqs. 9-10, the paper's Fig. 2, whose
//! temperature depends on `zeta`; `fdt`: with the random force of eqs. 17/20).
//!
//! Non-interacting beads (`--beads`, quasi-random positions) in a periodic fluid with all-mode
//! noise by default; the bead temperature is the full-step velocity Verlet `V(t)`, its error the
//! standard error of `--blocks` block averages. Output in `--out`: `particle_temperature.csv`
//! (`zeta,kt_bead_ratio,kt_bead_ratio_err,kt_half_step_ratio,kt_half_step_ratio_err,kt_predicted,
//! kt_half_step_predicted`, ratios to the fluid's `kT`) for `--zeta-lattice-list`, `particle_temperature.png`, and `summary.json` with
//! `kt_bead_ratio`, `kt_bead_ratio_err`, `kt_half_step_ratio`, `kt_half_step_ratio_err` for
//! `--zeta-lattice`, `kt_expected_ratio` (`1 - m/M`: equipartition with the total momentum fixed),
//! `kt_predicted_ratio` and `kt_half_step_predicted_ratio` (the linear-response prediction of the
//! discrete scheme, `PlainFriction::bead_temperature_lattice` / `FdtFriction::bead_temperature_lattice`, cell-averaged on a `(2 grid)^3` midpoint
//! grid, `--predict-grid`; all-mode noise only; the CSV has them as
//! `kt_predicted,kt_half_step_predicted`) and the parameters.
//!
//! `cargo run --release --bin particle_temperature -- --coupling fdt --zeta-lattice-list 0.01,0.1,1`
//! (`--zeta-lattice` is the friction of the summary; it joins the sweep.)

use crate::common;

use common::flags::{LatticeKind, Run, ThermalBeadFlags, at_least, parse, positive};
use common::validation::{Friction, ThermalBeads, ThermalBeadsResult, thermal_beads};
use common::{Curve, Scale, plot, write_csv};
use lbmd::coupling::BeadTemperature;
use lbmd::lattice::{D3Q18, D3Q19, Noise};
use lbmd::observables::BlockAverage;

/// Runs `scene` on the lattice named `lattice`.
fn run(lattice: LatticeKind, scene: &ThermalBeads) -> ThermalBeadsResult {
    let r = if lattice == LatticeKind::D3q18 { thermal_beads::<D3Q18>(scene) } else { thermal_beads::<D3Q19>(scene) };
    r.unwrap_or_else(|e| common::fail(e))
}

/// The linear-response prediction for `scene` (all-mode noise), or NaN.
fn predict(lattice: LatticeKind, scene: &ThermalBeads, grid: usize) -> BeadTemperature {
    if grid == 0 || scene.fluid.noise != Noise::AllModes {
        return BeadTemperature { full_step: f64::NAN, half_step: f64::NAN };
    }
    let r = if lattice == LatticeKind::D3q18 { scene.predicted::<D3Q18>(grid) } else { scene.predicted::<D3Q19>(grid) };
    r.unwrap_or_else(|e| common::fail(e))
}

/// AD98 Fig. 2: bead temperature in a thermal fluid against the bare friction (lattice units).
#[derive(clap::Parser, Debug)]
pub struct Flags {
    #[command(flatten)]
    scene: ThermalBeadFlags,
    /// The coupling
    #[arg(long, value_enum, default_value_t = Friction::Plain)]
    coupling: Friction,
    /// LB steps measured
    #[arg(long, value_name = "LB_STEPS", default_value_t = 60_000, value_parser = at_least::<usize, 2>)]
    steps: usize,
    /// Bare frictions of the sweep
    #[arg(long, value_name = "MU/TAU", value_delimiter = ',', default_value = "0.01,0.03,0.1,0.3,1", value_parser = positive)]
    zeta_lattice_list: Vec<f64>,
    /// Positions per half cell edge of the prediction (0: none)
    #[arg(long, value_name = "COUNT", default_value_t = 4)]
    predict_grid: usize,
    #[command(flatten)]
    run: Run,
}

/// The program (`cargo run --release --bin particle_temperature -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("particle_temperature", |f| f.run.output());
    let (lattice, base, grid) = (f.scene.fluid.collision.lattice, f.scene.scene(f.coupling, f.steps), f.predict_grid);
    let mut zetas = f.zeta_lattice_list.clone();
    let (zeta, friction, c, kt) = (base.zeta, base.friction, base.fluid.collision, base.fluid.kt);
    if !zetas.contains(&zeta) {
        zetas.push(zeta);
    }
    zetas.sort_by(f64::total_cmp);
    let scene = |zeta| ThermalBeads { zeta, ..base };
    let bar = common::progress(zetas.len() as u64, "frictions");
    let results: Vec<ThermalBeadsResult> = zetas
        .iter()
        .map(|&z| {
            bar.set_message(format!("zeta {z}"));
            let r = run(lattice, &scene(z));
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    let predicted: Vec<BeadTemperature> = zetas.iter().map(|&z| predict(lattice, &scene(z), grid)).collect();
    let row = |i: usize| {
        let (a, b, p) = (results[i].kt_bead_ratio, results[i].kt_half_step_ratio, predicted[i]);
        vec![zetas[i], a.mean, a.error, b.mean, b.error, p.full_step, p.half_step]
    };
    write_csv(
        &out.join("particle_temperature.csv"),
        "zeta,kt_bead_ratio,kt_bead_ratio_err,kt_half_step_ratio,kt_half_step_ratio_err,kt_predicted,kt_half_step_predicted \
         (zeta in mass per LB step; ratios to the fluid kT; predicted: linear response of the scheme)",
        (0..zetas.len()).map(row),
    );
    let points = |f: fn(&ThermalBeadsResult) -> BlockAverage| {
        zetas.iter().zip(&results).map(|(&z, r)| (z, f(r).mean)).collect::<Vec<_>>()
    };
    let expected = results[0].kt_expected_ratio;
    plot(
        &out.join("particle_temperature.png"),
        &format!("Bead temperature, {friction:?} friction, {lattice}, lambda = {}, kT = {kt}", c.shear),
        "bare friction zeta (mass / LB step)",
        "bead kT / fluid kT",
        &[
            Curve::markers("full-step V", points(|r| r.kt_bead_ratio)),
            Curve::markers("half-step V + F dt/2m", points(|r| r.kt_half_step_ratio)),
            Curve::line("predicted, full step", zetas.iter().zip(&predicted).map(|(&z, p)| (z, p.full_step)).collect()),
            Curve::line("predicted, half step", zetas.iter().zip(&predicted).map(|(&z, p)| (z, p.half_step)).collect()),
            Curve::line("fluid kT (1 - m/M)", vec![(zetas[0], expected), (zetas[zetas.len() - 1], expected)]),
        ],
        Scale::LogLog,
    );
    let at = zetas.iter().position(|&z| z == zeta).expect("added above");
    let main = &results[at];
    summary.report("kt_bead_ratio", main.kt_bead_ratio.mean);
    summary.report("kt_bead_ratio_err", main.kt_bead_ratio.error);
    summary.report("kt_half_step_ratio", main.kt_half_step_ratio.mean);
    summary.report("kt_half_step_ratio_err", main.kt_half_step_ratio.error);
    summary.report("kt_expected_ratio", expected);
    summary.report("kt_predicted_ratio", predicted[at].full_step);
    summary.report("kt_half_step_predicted_ratio", predicted[at].half_step);
    summary.write(&out);
}
