//! Many Kremer-Grest chains in a thermal lattice-Boltzmann solvent (Lennard-Jones units, FDT
//! friction): the scene worth sharing over MPI ranks. Built with `--features mpi` and started
//! under `mpirun`, every rank owns a brick of the fluid (slabs of z planes, or bricks cut along
//! y and z: `--rank-grid`) and the run is the one process's bit for bit (`fluid_fingerprint` and `beads_fingerprint` in the summary say so).
//!
//! The start: one self-avoiding walk of `chains * length` beads through the box, cut into
//! `--chains` chains (no two beads closer than sigma), then `--equilibration`, then
//! `--tau-lj` measured with a sample every `--every` LB steps.
//!
//! Output in `--out` (rank 0 writes): `solution.csv` (`time,rg2,re2,kinetic_temperature`,
//! chain averages), `rg.png`, and `summary.json` with `rg2`, `re2` (block-averaged over the
//! chains' means, with `_err`), `kinetic_temperature`, the speed (`seconds_per_lb_step`,
//! `mlups`: fluid nodes updated per second over all ranks), the communication of rank 0
//! (`halo_bytes_per_step`, and the shares of the run spent in the halo exchange, waiting for
//! it, in the small collectives, and exchanging beads: `bead_exchange_share`), and the
//! fingerprints of the final state.
//!
//! `cargo run --release --bin polymer_solution -- --chains 64 --grid 32`, or
//! `cargo build --release --features mpi --bin polymer_solution` and
//! `mpirun -np 4 target/release/polymer_solution --chains 64 --grid 32`.

use std::path::PathBuf;

use crate::common;

use common::flags::{self, Run, at_least, from_str, non_negative, parse, positive};
use common::{Curve, Scale, plot, write_csv};
use lbmd::coupling::FdtFriction;
use lbmd::execution::Execution;
use lbmd::lattice::{D3Q19, Precision};
use lbmd::nalgebra::Vector3;
use lbmd::observables::block_average;
use lbmd::observables::polymer::{end_to_end_sq, gyration_radius_sq};
use lbmd::particles::{KremerGrest, Particles, Topology, self_avoiding_chain};
use lbmd::ranks::Ranks;
use lbmd::scene::Scene;

/// Kremer-Grest chains in a thermal LB solvent, on one process or shared over MPI ranks.
#[derive(clap::Parser, Debug)]
pub struct Flags {
    /// Chains
    #[arg(long, value_name = "COUNT", default_value_t = 16, value_parser = at_least::<usize, 1>)]
    chains: usize,
    /// Beads per chain
    #[arg(long, value_name = "COUNT", default_value_t = 20, value_parser = at_least::<usize, 2>)]
    length: usize,
    /// Cubic box edge
    #[arg(long, value_name = "NODES", default_value_t = 24, value_parser = at_least::<usize, 4>)]
    grid: usize,
    #[command(flatten)]
    spacing: flags::Spacing,
    #[command(flatten)]
    solvent: flags::Solvent,
    /// Bare friction (AD99's 20.8)
    #[arg(long, value_name = "M/TAU_LJ", default_value_t = 20.8, value_parser = positive)]
    zeta: f64,
    /// Equilibration time
    #[arg(long, value_name = "TAU_LJ", default_value_t = 1.0, value_parser = non_negative)]
    equilibration: f64,
    /// Measured time
    #[arg(long, value_name = "TAU_LJ", default_value_t = 5.0, value_parser = positive)]
    tau_lj: f64,
    /// LB steps between samples
    #[arg(long, value_name = "LB_STEPS", default_value_t = 10, value_parser = at_least::<u64, 1>)]
    every: u64,
    /// Checkpoint file, written atomically at the end of the run
    #[arg(long, value_name = "FILE")]
    checkpoint: Option<PathBuf>,
    /// Continue the run of these flags from this checkpoint (written on any rank count)
    #[arg(long, value_name = "FILE")]
    resume: Option<PathBuf>,
    /// Seed of the start, the fluid noise and the random force
    #[arg(long, value_name = "SEED", default_value_t = 1)]
    seed: u64,
    /// Storage of the fluid's populations: f64 | f32
    #[arg(long, value_name = "PRECISION", default_value = "f64", value_parser = from_str::<Precision>)]
    precision: Precision,
    #[command(flatten)]
    rank_grid: flags::RankGrid,
    /// The friction's time discretisation
    #[arg(long, value_enum, default_value_t = flags::UpdateKind::Explicit)]
    update: flags::UpdateKind,
    /// How a bead's reaction reaches the fluid
    #[arg(long, value_enum, default_value_t = flags::DepositKind::Trilinear)]
    deposit: flags::DepositKind,
    #[command(flatten)]
    run: Run,
}

/// `chains` chains of `length` beads: one self-avoiding walk through the box, cut.
fn start(chains: usize, length: usize, edge: f64, seed: u64) -> lbmd::Result<(Particles, Topology)> {
    let simbox = lbmd::particles::SimBox::cubic(edge)?;
    let walk = self_avoiding_chain(chains * length, 0.97, 1.0, &simbox, Vector3::repeat(edge / 2.0), seed)?;
    let mut p = Particles::new(simbox);
    for x in walk {
        p.add(x, Vector3::zeros(), 1.0, 0)?;
    }
    let mut topology = Topology::new();
    for c in 0..chains {
        topology.extend(Topology::linear_chain((c * length) as u64, length));
    }
    Ok((p, topology))
}

/// The program (`cargo run --release --bin polymer_solution -- --help`).
pub fn main() {
    common::on_ranks(run);
}

fn run(ranks: Ranks) {
    let (f, out, mut summary) = parse::<Flags>("polymer_solution", |f| f.run.output());
    let ranks = f.rank_grid.apply(ranks);
    let fail = |e: lbmd::Error| -> ! { common::fail(e) };
    let flags::Solvent { rho, nu, kt } = f.solvent;
    let (chains, length, every) = (f.chains, f.length, f.every);
    let scene = Scene {
        grid: [f.grid; 3],
        a: f.spacing.a,
        tau: f.spacing.tau,
        dt: f.spacing.dt,
        density: rho,
        viscosity: nu,
        kt,
        seed: f.seed,
        precision: f.precision,
        ..Scene::default()
    };
    let edge = f.grid as f64 * f.spacing.a;
    let (beads, topology) = start(chains, length, edge, f.seed).unwrap_or_else(|e| fail(e));
    let mut system = scene
        .system_on::<D3Q19, _, _>()
        .and_then(|b| {
            let coupling =
                FdtFriction::new(f.zeta, f.seed + 1)?.with_update(f.update.into()).with_spreading(f.deposit.into());
            let force_field = KremerGrest::force_field(topology).with_skin(0.4);
            b.beads(beads, force_field)
                .coupling(coupling)
                .execution(Execution::default().with_ranks(ranks.clone()))
                .build()
        })
        .unwrap_or_else(|e| fail(e));
    match &f.resume {
        Some(path) => system.restore(path).unwrap_or_else(|e| fail(e)),
        None => system.fluid_mut().expect("a fluid").thermalize(f.seed + 2),
    }
    let warm = (f.equilibration / f.spacing.tau).round() as u64;
    let measured = (f.tau_lj / f.spacing.tau).round() as u64;
    let root = ranks.is_root();
    let bar = if root { common::progress(warm + measured, "LB steps") } else { indicatif::ProgressBar::hidden() };
    system.run(warm.saturating_sub(system.steps())).unwrap_or_else(|e| fail(e));
    let (mut rows, mut rg2, mut re2, mut temp) = (vec![], vec![], vec![], vec![]);
    let clock = std::time::Instant::now();
    let comm0 = system.fluid().expect("a fluid").comm_time();
    let beads0 = system.bead_comm_time();
    let first = system.steps();
    while system.steps() < warm + measured {
        system.run(every.min(warm + measured - system.steps())).unwrap_or_else(|e| fail(e));
        bar.set_position(system.steps());
        let p = system.gather_particles().expect("beads");
        let (mut g, mut e) = (0.0, 0.0);
        for c in 0..chains {
            let chain = p.unwrapped_positions(c * length..(c + 1) * length).unwrap_or_else(|e| fail(e));
            g += gyration_radius_sq(&chain).unwrap_or_else(|e| fail(e)) / chains as f64;
            e += end_to_end_sq(&chain).unwrap_or_else(|e| fail(e)) / chains as f64;
        }
        let t = p.half_step_temperature(system.dt());
        rows.push(vec![system.time(), g, e, t]);
        rg2.push(g);
        re2.push(e);
        temp.push(t);
    }
    bar.finish_and_clear();
    let seconds = clock.elapsed().as_secs_f64();
    let fluid = system.fluid().expect("a fluid");
    let comm = fluid.comm_time();
    let bead_comm = system.bead_comm_time() - beads0;
    let (fluid_print, beads_print) = (fluid.fingerprint(), system.gather_particles().expect("beads").fingerprint());
    if let Some(path) = &f.checkpoint {
        system.write_checkpoint(path).unwrap_or_else(|e| fail(e));
    }
    if !root {
        return;
    }
    let steps = (system.steps() - first).max(1) as f64;
    let nodes = (f.grid as f64).powi(3);
    write_csv(
        &out.join("solution.csv"),
        "time,rg2,re2,kinetic_temperature (tau_LJ, sigma^2, sigma^2, epsilon)",
        rows.iter().cloned(),
    );
    plot(
        &out.join("rg.png"),
        &format!("{chains} Kremer-Grest chains of {length} in LB solvent, {} ranks", ranks.count()),
        "t (tau_LJ)",
        "R_g (sigma)",
        &[Curve::line("chain mean R_g(t)", rows.iter().map(|r| (r[0], r[1].sqrt())).collect())],
        Scale::Linear,
    );
    let blocks = 10.min(rg2.len() / 2).max(2);
    let average = |x: &[f64]| {
        block_average(x, blocks)
            .unwrap_or_else(|e| common::fail(format!("{e}: a longer --tau-lj or a smaller --every")))
    };
    let (g, e, t) = (average(&rg2), average(&re2), average(&temp));
    for (key, value) in [
        ("rg2", g.mean),
        ("rg2_err", g.error),
        ("re2", e.mean),
        ("re2_err", e.error),
        ("kinetic_temperature", t.mean),
        ("kinetic_temperature_err", t.error),
        ("ranks", ranks.count() as f64),
        ("seconds_per_lb_step", seconds / steps),
        ("mlups", nodes * steps / seconds / 1e6),
        ("halo_bytes_per_step", fluid.halo_bytes() as f64),
        ("halo_share", (comm.halo - comm0.halo) / seconds),
        ("halo_waiting_share", (comm.waiting - comm0.waiting) / seconds),
        ("collectives_share", (comm.collectives - comm0.collectives) / seconds),
        ("bead_exchange_share", bead_comm / seconds),
    ] {
        summary.report(key, value);
    }
    summary.note("fluid_fingerprint", format!("{fluid_print:016x}"));
    summary.note("beads_fingerprint", format!("{beads_print:016x}"));
    summary.write(&out);
}
