//! AD98 Fig. 3: the velocity autocorrelation of a bead in a thermal fluid next to the response
//! of a bead kicked in the resting fluid. By the fluctuation-dissipation theorem they coincide
//! for the FDT-correct coupling (`--coupling fdt`, default); the plain coupling breaks it.
//!
//! The VACF `<V(t) V(0)> / <V^2>` is of the half-step velocity (the one the friction acts on; its
//! normalised frozen-bath VACF is exactly the kicked response), averaged over `--beads`
//! non-interacting beads, with the standard error of `--blocks` blocks; the kicked response is
//! averaged over `--positions` bead positions spread over a cell (the thermal beads visit every
//! part of it). Output in `--out`: `vacf.csv` (`t,vacf,vacf_err,kicked`, t in LB steps),
//! `vacf.png`, and `summary.json` with `max_abs_deviation_sigma` (largest `|VACF - kicked|/err`
//! over the lags), `vacf_at_10` / `kicked_at_10`, `kt_bead_ratio` and `kt_bead_ratio_err`, and
//! the parameters.
//!
//! `cargo run --release --bin vacf -- --zeta-lattice 0.03 --max-lag 100`

use crate::common;

use common::flags::{LatticeKind, Run, ThermalBeadFlags, at_least, parse};
use common::validation::{Friction, ThermalBeads, ThermalBeadsResult, thermal_beads};
use common::{Curve, Scale, plot, write_csv};
use lbmd::coupling::PlainFriction;
use lbmd::lattice::{D3Q18, D3Q19, FluidParams, Lattice, Noise};
use lbmd::mapping::{KickedBead, cell_positions};

fn run<L: Lattice>(scene: &ThermalBeads, kicked: &KickedBead, positions: usize) -> (ThermalBeadsResult, Vec<f64>) {
    let thermal = thermal_beads::<L>(scene).unwrap_or_else(|e| common::fail(e));
    let cells = cell_positions(positions, [scene.fluid.size[0] as f64 / 2.0; 3]);
    let mut response = vec![0.0; scene.vacf_lags + 1];
    for &r in &cells {
        let v = kicked.response::<L>(r, scene.vacf_lags).unwrap_or_else(|e| common::fail(e));
        response.iter_mut().zip(v).for_each(|(a, b)| *a += b / cells.len() as f64);
    }
    (thermal, response)
}

/// AD98 Fig. 3: thermal VACF of a bead against the kicked-bead response (lattice units).
#[derive(clap::Parser, Debug)]
pub struct Flags {
    #[command(flatten)]
    scene: ThermalBeadFlags,
    /// The coupling
    #[arg(long, value_enum, default_value_t = Friction::Fdt)]
    coupling: Friction,
    /// LB steps measured
    #[arg(long, value_name = "LB_STEPS", default_value_t = 100_000, value_parser = at_least::<usize, 2>)]
    steps: usize,
    /// Largest lag of the VACF
    #[arg(long, value_name = "LB_STEPS", default_value_t = 100, value_parser = at_least::<usize, 1>)]
    max_lag: usize,
    /// Kicked-bead positions averaged over a cell
    #[arg(long, value_name = "COUNT", default_value_t = 8, value_parser = at_least::<usize, 1>)]
    positions: usize,
    #[command(flatten)]
    run: Run,
}

/// The program (`cargo run --release --bin vacf -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("vacf", |f| f.run.output());
    let lattice = f.scene.fluid.collision.lattice;
    let scene = ThermalBeads { vacf_lags: f.max_lag, ..f.scene.scene(f.coupling, f.steps) };
    let positions = f.positions;
    let (lags, c, zeta, friction) = (scene.vacf_lags, scene.fluid.collision, scene.zeta, scene.friction);
    let kicked = KickedBead {
        fluid: FluidParams { kt: 0.0, noise: Noise::None, ..scene.fluid },
        mass: scene.mass,
        coupling: PlainFriction::new(zeta)
            .unwrap_or_else(|e| common::fail(e))
            .with_spreading(scene.spreading)
            .with_update(scene.update),
        substeps: scene.substeps,
    };
    let (thermal, response) = if lattice == LatticeKind::D3q18 {
        run::<D3Q18>(&scene, &kicked, positions)
    } else {
        run::<D3Q19>(&scene, &kicked, positions)
    };
    write_csv(
        &out.join("vacf.csv"),
        "t,vacf,vacf_err,kicked (t in LB steps; vacf = <V(t)V(0)>/<V^2>, kicked = V(t)/V(0) in the resting fluid)",
        (0..=lags).map(|t| vec![t as f64, thermal.vacf[t].mean, thermal.vacf[t].error, response[t]]),
    );
    let deviation =
        (1..=lags).map(|t| ((thermal.vacf[t].mean - response[t]) / thermal.vacf[t].error).abs()).fold(0.0, f64::max);
    plot(
        &out.join("vacf.png"),
        &format!("VACF vs kicked response, {friction:?} friction, zeta = {zeta}, {lattice}, lambda = {}", c.shear),
        "t (LB steps)",
        "normalised VACF, V(t)/V(0)",
        &[
            Curve::markers("thermal VACF", (0..=lags).map(|t| (t as f64, thermal.vacf[t].mean)).collect()),
            Curve::line("kicked bead", (0..=lags).map(|t| (t as f64, response[t])).collect()),
        ],
        Scale::LogY,
    );
    let at = 10.min(lags);
    summary.report("max_abs_deviation_sigma", deviation);
    summary.report("vacf_at_10", thermal.vacf[at].mean);
    summary.report("vacf_at_10_err", thermal.vacf[at].error);
    summary.report("kicked_at_10", response[at]);
    summary.report("kt_bead_ratio", thermal.kt_bead_ratio.mean);
    summary.report("kt_bead_ratio_err", thermal.kt_bead_ratio.error);
    summary.write(&out);
}
