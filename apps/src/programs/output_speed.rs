//! What restarts and output cost: a thermal D3Q19 fluid of `--grid`^3 nodes coupled (FDT
//! friction) to `--beads` beads of a WCA force field on a simple cubic lattice, run for
//! `--steps` LB steps, then each of the following `--repeats` times, median and range:
//! - a checkpoint written (`System::write_checkpoint`: encode, fsync, rename) and restored
//!   (`System::restore`: read, check, decode);
//! - a VTK frame of the fluid (`VtkSeries::write`) and an extended-XYZ frame of the beads
//!   (`XyzWriter::write`).
//!
//! Output in `--out`: `output_speed.csv` (`what,bytes,median_s,min_s,max_s`), `speed.png` and
//! `summary.json` with `checkpoint_bytes`, `checkpoint_bytes_per_node`, `checkpoint_bytes_per_bead`,
//! `write_s`, `restore_s`, `write_mb_per_s`, `restore_mb_per_s`, `vtk_bytes`, `vtk_s`, `xyz_bytes`, `xyz_s`.
//!
//! `cargo run --release --bin output_speed -- --grid 128 --beads 10000`

use crate::common;

use common::flags::{Run, at_least, parse};
use common::{Curve, Scale, plot, timed, write_csv};
use lbmd::output::{Positions, VtkSeries, XyzWriter};
use lbmd::prelude::*;

/// Checkpoint, VTK and XYZ cost for a large coupled scene.
#[derive(clap::Parser, Debug)]
pub struct Flags {
    /// Cubic box edge
    #[arg(long, value_name = "NODES", default_value_t = 128, value_parser = at_least::<usize, 8>)]
    grid: usize,
    /// Beads (on a simple cubic lattice)
    #[arg(long, value_name = "COUNT", default_value_t = 10_000, value_parser = at_least::<usize, 1>)]
    beads: usize,
    /// LB steps before timing
    #[arg(long, value_name = "LB_STEPS", default_value_t = 2)]
    steps: u64,
    /// Timed repeats (median)
    #[arg(long, value_name = "COUNT", default_value_t = 3, value_parser = at_least::<usize, 1>)]
    repeats: usize,
    #[command(flatten)]
    run: Run,
}

/// The program (`cargo run --release --bin output_speed -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("output_speed", |f| f.run.output());
    let (grid, beads, steps, repeat) = (f.grid, f.beads, f.steps, f.repeats);
    let fail = |e: lbmd::Error| -> ! { common::fail(e) };
    let scene = Scene { grid: [grid; 3], ..Scene::default() };
    let edge = grid as f64 * scene.a;
    let side = (beads as f64).cbrt().ceil() as usize;
    let spacing = edge / side as f64;
    let mut particles = Particles::new(scene.simbox().unwrap_or_else(|e| fail(e)));
    for k in 0..beads {
        let (i, j, l) = (k % side, (k / side) % side, k / (side * side));
        let x = Vector3::new(i as f64 + 0.5, j as f64 + 0.5, l as f64 + 0.5) * spacing;
        particles.add(x, Vector3::zeros(), 1.0, 0).unwrap_or_else(|e| fail(e));
    }
    let wca = LennardJones::wca(1.0, 1.0).unwrap_or_else(|e| fail(e));
    let force_field = ForceField::<LennardJones, Fene>::new(1).with_pair(0, 0, wca);
    let build = || {
        scene
            .system()
            .and_then(|b| b.beads(particles.clone(), force_field.clone()).coupling(FdtFriction::new(20.0, 2)?).build())
            .unwrap_or_else(|e| fail(e))
    };
    let mut system = build();
    system.run(steps).unwrap_or_else(|e| fail(e));
    let file = out.join("state.ckpt");
    let write = timed(repeat, || system.write_checkpoint(&file).unwrap_or_else(|e| fail(e)));
    let bytes = std::fs::metadata(&file).map(|m| m.len()).unwrap_or(0) as f64;
    let mut restored = build();
    let restore = timed(repeat, || restored.restore(&file).unwrap_or_else(|e| fail(e)));
    let mut series = VtkSeries::new(out.join("vtk"), "fluid").unwrap_or_else(|e| fail(e));
    let fluid = system.fluid().expect("the scene has a fluid");
    let vtk = timed(repeat, || {
        series.write(fluid, &system.units(), system.time()).unwrap_or_else(|e| fail(e));
    });
    let vtk_bytes = std::fs::metadata(out.join("vtk/fluid_000000.vti")).map(|m| m.len()).unwrap_or(0) as f64;
    let xyz_path = out.join("beads.xyz");
    let mut xyz = XyzWriter::create(&xyz_path, Positions::Unwrapped).unwrap_or_else(|e| fail(e));
    let beads_now = system.particles().expect("the scene has beads");
    let xyz_time = timed(repeat, || xyz.write(beads_now, system.time()).unwrap_or_else(|e| fail(e)));
    let xyz_bytes = std::fs::metadata(&xyz_path).map(|m| m.len()).unwrap_or(0) as f64 / repeat as f64;
    std::fs::remove_file(&file).ok();

    let nodes = (grid * grid * grid) as f64;
    // Per node: 19 populations and the carried force density (3); the rest is the beads'.
    let per_node = 8.0 * (19.0 + 3.0);
    let per_bead = (bytes - per_node * nodes) / beads as f64;
    let rows = [
        ("checkpoint write", bytes, write),
        ("checkpoint restore", bytes, restore),
        ("vtk frame", vtk_bytes, vtk),
        ("xyz frame", xyz_bytes, xyz_time),
    ];
    println!("| what | MB | median s | range s | MB/s |\n| --- | ---: | ---: | --- | ---: |");
    for (what, b, t) in &rows {
        println!("| {what} | {:.1} | {:.3} | {:.3}-{:.3} | {:.0} |", b / 1e6, t[0], t[1], t[2], b / 1e6 / t[0]);
    }
    write_csv(
        &out.join("output_speed.csv"),
        "what,bytes,median_s,min_s,max_s (0 write, 1 restore, 2 vtk, 3 xyz)",
        rows.iter().enumerate().map(|(k, (_, b, t))| vec![k as f64, *b, t[0], t[1], t[2]]),
    );
    plot(
        &out.join("speed.png"),
        &format!("Output of a {grid}^3 fluid with {beads} beads"),
        "bytes",
        "median seconds",
        &[Curve::markers("write, restore, vtk, xyz", rows.iter().map(|(_, b, t)| (*b, t[0])).collect())],
        Scale::LogLog,
    );
    for (key, value) in [
        ("checkpoint_bytes", bytes),
        ("checkpoint_bytes_per_node", per_node),
        ("checkpoint_bytes_per_bead", per_bead),
        ("write_s", write[0]),
        ("restore_s", restore[0]),
        ("write_mb_per_s", bytes / 1e6 / write[0]),
        ("restore_mb_per_s", bytes / 1e6 / restore[0]),
        ("vtk_bytes", vtk_bytes),
        ("vtk_s", vtk[0]),
        ("xyz_bytes", xyz_bytes),
        ("xyz_s", xyz_time[0]),
    ] {
        summary.report(key, value);
    }
    summary.write(&out);
}
