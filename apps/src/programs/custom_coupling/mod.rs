//! A coupling written outside the crate, with the public API only: friction through Peskin's
//! regularised delta functions (the 3-point and 4-point kernels of Peskin, Acta Numerica 11, 479
//! (2002), which LAMMPS `fix lb/fluid` and Ludwig offer) instead of trilinear interpolation,
//! plain or with the random force of AD98 eq. 17, and the reaction spread with the same weights.
//! It is calibrated with the crate's generic tools (`lbmd::mapping`) beside trilinear
//! interpolation (the same coupling with the 2-point kernel `1 - |r|`, and the built-in
//! `PlainFriction` as a check that both agree).
//!
//! Per kernel, one run measures:
//! - `g` of `1/zeta_eff - 1/zeta = 1/(g eta a) - xi/(6 pi eta L)` (`effective_friction_of`,
//!   cell-averaged by the `--quadrature` rule; AD98 eq. 21 and section 3.3);
//! - the spread of `zeta_eff` over the bead's position in its cell (node, edge, face and cell
//!   centres and the diagonal between): trilinear `sum w^2` runs from 1/8 to 1 across a cell,
//!   Peskin's kernels keep it constant (`sum_j phi(r - j)^2` is 1/2 and 3/8 for every `r`);
//! - the bead temperature of the FDT version in a thermal fluid (`measured_bead_temperature`,
//!   `--thermal-steps`, at `--thermal-zeta-lattice`, where trilinear is measurably hot);
//! - the stability limit of the explicit update (`measured_friction_limit`, a bead on a node);
//! - the cost per bead and MD step (medians of `--repeats` timed runs of `--cost-beads` beads in a
//!   32^3 fluid, minus the same fluid with the beads uncoupled).
//!
//! Output in `--out`: `custom_coupling.csv` (one row per kernel), `zeta_eff_position.csv` and
//! `.png` (`zeta_eff` along the path node -> edge -> face -> cell centre), `summary.json`.
//!
//! The coupling itself is `kernel.rs` (about 130 lines); `tests/lbmd/custom_coupling.rs` checks it.
//!
//! `cargo run --release --bin custom_coupling`

use crate::common;
pub mod kernel;

use std::time::Instant;

use kernel::{Kernel, KernelFriction};

use common::flags::{LatticeFluid, LatticeKind, Run, at_least, in_range, parse, positive};
use common::{Curve, Scale, plot, write_csv};
use lbmd::coupling::{Coupling, PlainFriction, friction_limit_lattice};
use lbmd::lattice::{D3Q18, D3Q19, FluidParams, Lattice, Noise};
use lbmd::mapping::{
    KickedBead, effective_friction, effective_friction_of, measured_bead_temperature, measured_friction_limit,
};
use lbmd::nalgebra::Vector3;
use lbmd::particles::{ForceField, Particles, SimBox};
use lbmd::system::{System, SystemBuilder};

/// The path through a cell of the position study: node, along an edge to its centre, across a
/// face to its centre, then to the cell centre (fractions of the cell edge).
fn path(points: usize) -> Vec<(f64, [f64; 3])> {
    let mut out = vec![];
    for k in 0..=points {
        let t = 0.5 * k as f64 / points as f64;
        out.push((t, [t, 0.0, 0.0]));
    }
    for k in 1..=points {
        let t = 0.5 * k as f64 / points as f64;
        out.push((0.5 + t, [0.5, t, 0.0]));
    }
    for k in 1..=points {
        let t = 0.5 * k as f64 / points as f64;
        out.push((1.0 + t, [0.5, 0.5, t]));
    }
    out
}

/// What one kernel measures.
struct Row {
    zeta_eff: f64,
    g: f64,
    g_err: f64,
    spread: f64,
    along_path: Vec<(f64, f64)>,
    kt: (f64, f64),
    limit: f64,
    cost_us: f64,
}

/// Parameters of the study.
struct Study {
    fluid: FluidParams,
    zeta: f64,
    order: usize,
    steps: usize,
    points: usize,
    thermal: (f64, usize, f64),
    cost: (usize, usize),
}

/// Seconds per LB step of `system` over `steps` steps, median of `repeats`.
fn seconds_per_step<L: Lattice>(system: &mut System<L>, steps: u64, repeats: usize) -> f64 {
    let mut t: Vec<f64> = (0..repeats)
        .map(|_| {
            let start = Instant::now();
            system.run(steps).unwrap_or_else(|e| common::fail(e));
            start.elapsed().as_secs_f64() / steps as f64
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[repeats / 2]
}

/// `beads` beads spread over a 32^3 fluid, coupled by `coupling` or not at all.
fn cost_scene<L: Lattice>(
    fluid: &FluidParams,
    beads: usize,
    coupling: Option<impl Coupling<L> + 'static>,
) -> System<L> {
    let fluid = FluidParams { size: [32; 3], kt: 0.0, noise: Noise::None, ..*fluid };
    let mut p = Particles::new(SimBox::cubic(32.0).unwrap_or_else(|e| common::fail(e)));
    for r in lbmd::mapping::cell_positions(beads, [0.0; 3]) {
        p.add(Vector3::from(r.map(|x| x * 32.0)), Vector3::new(1e-3, 0.0, 0.0), 1.0, 0)
            .unwrap_or_else(|e| common::fail(e));
    }
    let builder = SystemBuilder::new().fluid(fluid).beads(p, ForceField::new(1));
    let builder = match coupling {
        Some(c) => builder.coupling(c),
        None => builder,
    };
    builder.build().unwrap_or_else(|e| common::fail(e))
}

/// Cost per bead and MD step of `coupling` (us), against the same fluid with uncoupled beads.
fn cost<L: Lattice>(
    fluid: &FluidParams,
    (beads, repeats): (usize, usize),
    coupling: impl Coupling<L> + 'static,
) -> f64 {
    let steps = 10;
    let mut bare = cost_scene::<L>(fluid, beads, None::<PlainFriction>);
    let mut coupled = cost_scene::<L>(fluid, beads, Some(coupling));
    let (t0, t1) = (seconds_per_step(&mut bare, steps, repeats), seconds_per_step(&mut coupled, steps, repeats));
    1e6 * (t1 - t0) / beads as f64
}

fn measure<L: Lattice>(s: &Study, kernel: Kernel) -> Row {
    let fail = |e: lbmd::Error| -> ! { common::fail(e) };
    let scene =
        KickedBead { fluid: s.fluid, mass: 1.0, coupling: KernelFriction::new(kernel, s.zeta, None), substeps: 1 };
    let (zeta_eff, err) = effective_friction_of::<L>(&scene, s.order, s.steps).unwrap_or_else(|e| fail(e));
    let eta = s.fluid.density * s.fluid.collision.shear_viscosity();
    let hasimoto = 2.837297 / (6.0 * std::f64::consts::PI * eta * s.fluid.size[0] as f64);
    let g = 1.0 / (eta * (1.0 / zeta_eff - 1.0 / s.zeta + hasimoto));
    let origin = scene.middle_cell();
    let along_path: Vec<(f64, f64)> = path(s.points)
        .into_iter()
        .map(|(t, f)| {
            let r = std::array::from_fn(|a| origin[a] + f[a]);
            let response = scene.response::<L>(r, s.steps).unwrap_or_else(|e| fail(e));
            (t, effective_friction(&response, 1.0, scene.plateau(), lbmd::coupling::Update::Explicit))
        })
        .collect();
    let z: Vec<f64> = along_path.iter().map(|p| p.1).collect();
    let mean = z.iter().sum::<f64>() / z.len() as f64;
    let spread =
        (z.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - z.iter().cloned().fold(f64::INFINITY, f64::min)) / mean;
    let (kt, thermal_steps, thermal_zeta) = s.thermal;
    let thermal = FluidParams { kt, noise: Noise::AllModes, size: [8; 3], seed: 3, ..s.fluid };
    let fdt = KernelFriction::new(kernel, thermal_zeta, Some(7));
    let t = measured_bead_temperature::<L>(&thermal, fdt, 1.0, (8, 1), thermal_steps).unwrap_or_else(|e| fail(e));
    let on_node = KickedBead { fluid: FluidParams { size: [8; 3], ..s.fluid }, ..scene.clone() };
    let node = on_node.middle_cell();
    let limit = measured_friction_limit::<L>(&on_node, node, 2000).unwrap_or_else(|e| fail(e));
    let cost_us = cost::<L>(&s.fluid, s.cost, KernelFriction::new(kernel, s.zeta, None));
    Row {
        zeta_eff,
        g,
        g_err: g * g * eta * err / (zeta_eff * zeta_eff),
        spread,
        along_path,
        kt: (t.mean, t.error),
        limit,
        cost_us,
    }
}

/// A user's coupling (Peskin kernels) calibrated with the crate's generic tools (lattice units).
#[derive(clap::Parser, Debug)]
pub struct Flags {
    #[command(flatten)]
    fluid: LatticeFluid,
    /// Cubic box edge of the kicked-bead runs
    #[arg(long, value_name = "NODES", default_value_t = 16, value_parser = at_least::<usize, 6>)]
    grid: usize,
    /// Bare friction of the kicked-bead runs
    #[arg(long, value_name = "MU/TAU", default_value_t = 0.1, value_parser = positive)]
    zeta_lattice: f64,
    /// LB steps of each kicked response
    #[arg(long, value_name = "LB_STEPS", default_value_t = 3000, value_parser = at_least::<usize, 10>)]
    steps: usize,
    /// Gauss-Legendre points per axis of the cell average
    #[arg(long, value_name = "COUNT", default_value_t = 3, value_parser = in_range::<2, 4>)]
    quadrature: usize,
    /// Positions per leg of the node -> edge -> face -> centre path
    #[arg(long, value_name = "COUNT", default_value_t = 4, value_parser = at_least::<usize, 1>)]
    points: usize,
    /// Fluid temperature k_B T of the bead-temperature runs
    #[arg(long, value_name = "MU*A^2/TAU^2", default_value_t = 1e-4, value_parser = positive)]
    kt_lattice: f64,
    /// Bare friction of the bead-temperature runs
    #[arg(long, value_name = "MU/TAU", default_value_t = 0.3, value_parser = positive)]
    thermal_zeta_lattice: f64,
    /// LB steps of the bead-temperature runs
    #[arg(long, value_name = "LB_STEPS", default_value_t = 100_000, value_parser = at_least::<usize, 40>)]
    thermal_steps: usize,
    /// Beads of the cost runs (32^3 fluid)
    #[arg(long, value_name = "COUNT", default_value_t = 4096, value_parser = at_least::<usize, 1>)]
    cost_beads: usize,
    /// Timed repeats of the cost runs (median)
    #[arg(long, value_name = "COUNT", default_value_t = 5, value_parser = at_least::<usize, 1>)]
    repeats: usize,
    #[command(flatten)]
    run: Run,
}

/// The program (`cargo run --release --bin custom_coupling -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("custom_coupling", |f| f.run.output());
    let (lattice, l, zeta, steps, order) = (f.fluid.collision.lattice, f.grid, f.zeta_lattice, f.steps, f.quadrature);
    let study = Study {
        fluid: f.fluid.params(l),
        zeta,
        order,
        steps,
        points: f.points,
        thermal: (f.kt_lattice, f.thermal_steps, f.thermal_zeta_lattice),
        cost: (f.cost_beads, f.repeats),
    };
    let run = |kernel| {
        if lattice == LatticeKind::D3q18 { measure::<D3Q18>(&study, kernel) } else { measure::<D3Q19>(&study, kernel) }
    };
    let bar = common::progress(Kernel::ALL.len() as u64, "kernels");
    let rows: Vec<(Kernel, Row)> = Kernel::ALL
        .iter()
        .map(|&k| {
            bar.set_message(k.name());
            let row = (k, run(k));
            bar.inc(1);
            row
        })
        .collect();
    bar.finish_and_clear();
    // The built-in trilinear friction, for the check and the cost comparison.
    let builtin = PlainFriction::new(zeta).unwrap_or_else(|e| common::fail(e));
    let scene = KickedBead { fluid: study.fluid, mass: 1.0, coupling: builtin.clone(), substeps: 1 };
    let (builtin_zeta_eff, builtin_limit, builtin_cost) = if lattice == LatticeKind::D3q18 {
        let z = effective_friction_of::<D3Q18>(&scene, order, steps).unwrap_or_else(|e| common::fail(e)).0;
        let lim =
            friction_limit_lattice::<D3Q18>(&FluidParams { size: [8; 3], ..study.fluid }, Default::default(), 1.0, 1);
        (z, lim.unwrap_or_else(|e| common::fail(e)).zeta, cost::<D3Q18>(&study.fluid, study.cost, builtin))
    } else {
        let z = effective_friction_of::<D3Q19>(&scene, order, steps).unwrap_or_else(|e| common::fail(e)).0;
        let lim =
            friction_limit_lattice::<D3Q19>(&FluidParams { size: [8; 3], ..study.fluid }, Default::default(), 1.0, 1);
        (z, lim.unwrap_or_else(|e| common::fail(e)).zeta, cost::<D3Q19>(&study.fluid, study.cost, builtin))
    };
    write_csv(
        &out.join("custom_coupling.csv"),
        "kernel,g,g_err,zeta_eff_spread,kt_ratio,kt_ratio_err,friction_limit_lattice,cost_us_per_bead (kernel: 0 trilinear, 1 peskin3, 2 peskin4)",
        rows.iter()
            .enumerate()
            .map(|(i, (_, r))| vec![i as f64, r.g, r.g_err, r.spread, r.kt.0, r.kt.1, r.limit, r.cost_us]),
    );
    write_csv(
        &out.join("zeta_eff_position.csv"),
        "path,trilinear,peskin3,peskin4 (path: 0 node, 0.5 edge centre, 1 face centre, 1.5 cell centre; zeta_eff in mass per LB step)",
        (0..rows[0].1.along_path.len()).map(|k| {
            let mut row = vec![rows[0].1.along_path[k].0];
            row.extend(rows.iter().map(|(_, r)| r.along_path[k].1));
            row
        }),
    );
    plot(
        &out.join("zeta_eff_position.png"),
        &format!("zeta_eff across a cell, {lattice}, zeta = {zeta}, L = {l}"),
        "node -> edge centre -> face centre -> cell centre",
        "effective friction (mass / LB step)",
        &rows.iter().map(|(k, r)| Curve::line(k.name(), r.along_path.clone())).collect::<Vec<_>>(),
        Scale::Linear,
    );
    println!("kernel      g        spread    bead kT / kT        limit   us per bead");
    for (k, r) in &rows {
        println!(
            "{:<10} {:>7.3}  {:>8.4}  {:.4} +- {:.4}  {:>8.3}  {:>8.3}",
            k.name(),
            r.g,
            r.spread,
            r.kt.0,
            r.kt.1,
            r.limit,
            r.cost_us
        );
        summary.report(&format!("{}_g", k.name()), r.g);
        summary.report(&format!("{}_g_err", k.name()), r.g_err);
        summary.report(&format!("{}_zeta_eff_spread", k.name()), r.spread);
        summary.report(&format!("{}_kt_ratio", k.name()), r.kt.0);
        summary.report(&format!("{}_kt_ratio_err", k.name()), r.kt.1);
        summary.report(&format!("{}_friction_limit", k.name()), r.limit);
        summary.report(&format!("{}_cost_us_per_bead", k.name()), r.cost_us);
    }
    println!(
        "built-in PlainFriction: zeta_eff {builtin_zeta_eff:.6}, limit {builtin_limit:.3} (linear response), {builtin_cost:.3} us per bead"
    );
    summary.report("builtin_zeta_eff", builtin_zeta_eff);
    summary.report("builtin_friction_limit", builtin_limit);
    summary.report("builtin_cost_us_per_bead", builtin_cost);
    summary.report("custom_trilinear_zeta_eff", rows[0].1.zeta_eff);
    summary.write(&out);
}
