//! AD98 Fig. 2: the temperature `m <V^2> / 3` of beads in a thermal fluid against the bare
//! friction, for the chosen coupling (`--coupling plain`: eqs. 9-10, the paper's Fig. 2, whose
//! temperature depends on `zeta`; `fdt`: with the random force of eqs. 17/20).
//!
//! Non-interacting beads (`--beads`, quasi-random positions) in a periodic fluid with all-mode
//! noise by default; the bead temperature is the full-step velocity Verlet `V(t)`, its error the
//! standard error of `--blocks` block averages. Output in `--out`: `particle_temperature.csv`
//! (`zeta,kt_bead_ratio,kt_bead_ratio_err,kt_half_step_ratio,kt_half_step_ratio_err`, ratios to
//! the fluid's `kT`) for `--zeta-list`, `particle_temperature.png`, and `summary.json` with
//! `kt_bead_ratio`, `kt_bead_ratio_err`, `kt_half_step_ratio`, `kt_half_step_ratio_err` for
//! `--zeta`, `kt_expected_ratio` (`1 - m/M`: equipartition with the total momentum fixed) and the
//! parameters.
//!
//! `cargo run --release --example particle_temperature -- --coupling fdt --zeta-list 0.01,0.1,1`

mod common;

use common::{Args, Curve, Scale, plot, write_csv};
use lbmd::lattice::{D3Q18, D3Q19, FluidParams};
use lbmd::observables::BlockAverage;
use lbmd::validation::{Friction, ThermalBeads, ThermalBeadsResult, thermal_beads};

/// Runs `scene` on the lattice named `lattice`.
fn run(lattice: &str, scene: &ThermalBeads) -> ThermalBeadsResult {
    let r = if lattice == "d3q18" { thermal_beads::<D3Q18>(scene) } else { thermal_beads::<D3Q19>(scene) };
    r.unwrap_or_else(|e| common::fail(e))
}

fn main() {
    let mut args = Args::parse("AD98 Fig. 2: bead temperature in a thermal fluid against the bare friction.");
    let lattice = args.lattice();
    let c = args.collision(-1.75);
    let noise = args.noise("all-modes");
    let rho: f64 = args.get("rho", 0.85, "fluid density (mass per node)");
    let kt: f64 = args.get("kt", 1e-5, "fluid temperature k_B T (lattice units)");
    let l: usize = args.get("box", 8, "cubic box edge (nodes)");
    let beads: usize = args.get("beads", 8, "number of (non-interacting) beads");
    let mass: f64 = args.get("mass", 1.0, "bead mass");
    let friction = match args.get("coupling", "plain".to_string(), "plain (eqs. 9-10) | fdt (eqs. 17, 20)").as_str() {
        "plain" => Friction::Plain,
        "fdt" => Friction::Fdt,
        other => common::fail(format!("--coupling {other}: valid are plain, fdt")),
    };
    let zeta: f64 = args.get("zeta", 0.1, "bare friction of the summary");
    let mut zetas = args.list("zeta-list", "0.01,0.03,0.1,0.3,1", "frictions of the sweep (comma-separated)");
    let spreading = args.spreading();
    let substeps: u32 = args.get("substeps", 1, "MD sub-steps per LB step (tau = k dt)");
    let steps: usize = args.get("steps", 60_000, "LB steps measured per friction");
    let equilibration: u64 = args.get("equilibration", 2000, "LB steps before measuring");
    let blocks: usize = args.get("blocks", 20, "blocks of the block average");
    let seed: u64 = args.get("seed", 1, "noise seed");
    args.threads();
    let out = args.finish("particle_temperature");
    if !zetas.contains(&zeta) {
        zetas.push(zeta);
    }
    zetas.sort_by(f64::total_cmp);
    let fluid = FluidParams::new([l; 3], c).with_density(rho).with_temperature(kt, noise).with_seed(seed);
    let scene = |zeta| ThermalBeads {
        fluid,
        beads,
        mass,
        friction,
        zeta,
        spreading,
        substeps,
        equilibration,
        steps,
        vacf_lags: 0,
        blocks,
        seed,
    };
    let results: Vec<ThermalBeadsResult> = zetas.iter().map(|&z| run(&lattice, &scene(z))).collect();
    let row = |z: f64, r: &ThermalBeadsResult| {
        let (a, b) = (r.kt_bead_ratio, r.kt_half_step_ratio);
        vec![z, a.mean, a.error, b.mean, b.error]
    };
    write_csv(
        &out.join("particle_temperature.csv"),
        "zeta,kt_bead_ratio,kt_bead_ratio_err,kt_half_step_ratio,kt_half_step_ratio_err (zeta in mass per LB step; ratios to the fluid kT)",
        zetas.iter().zip(&results).map(|(&z, r)| row(z, r)),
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
            Curve::line("fluid kT (1 - m/M)", vec![(zetas[0], expected), (zetas[zetas.len() - 1], expected)]),
        ],
        Scale::LogLog,
    );
    let main = &results[zetas.iter().position(|&z| z == zeta).expect("added above")];
    args.report("kt_bead_ratio", main.kt_bead_ratio.mean);
    args.report("kt_bead_ratio_err", main.kt_bead_ratio.error);
    args.report("kt_half_step_ratio", main.kt_half_step_ratio.mean);
    args.report("kt_half_step_ratio_err", main.kt_half_step_ratio.error);
    args.report("kt_expected_ratio", expected);
    args.write_summary(&out);
}
