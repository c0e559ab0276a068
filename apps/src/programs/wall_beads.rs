//! Fluctuation-dissipation next to a wall: free beads in a thermal slit (Lennard-Jones units),
//! coupled by the FDT friction, each kept in the slit by a WCA wall of `--sigma-wall`; the bead
//! temperature `m <V_a^2> / kT` of every component of the half-step velocity, binned by the distance from the nearer
//! wall, against the bead temperature this friction and time step give far from any wall
//! (the linear-response prediction; 1 in the limit of small `zeta tau / (rho a^3)`), and 1
//! (docs/validation.md, "Walls").
//!
//! Output in `--out`: `bead_temperature.csv`, `bead_temperature.png`, `summary.json`.
//!
//! `cargo run --release --bin wall_beads -- --width 8 --zeta 20.8 --tau-lj 2000`

use crate::common;

use common::flags::{Output, UpdateKind, at_least, parse, positive};
use common::validation::walls::wall_bead_temperature;
use common::{Curve, Scale, plot, write_csv};
use lbmd::scene::Scene;

/// Bead temperature against the distance from a wall (FDT friction, thermal slit).
#[derive(clap::Parser, Debug)]
pub struct Flags {
    /// Nodes across the slit along x and y
    #[arg(long, value_name = "NODES", default_value_t = 8, value_parser = at_least::<usize, 4>)]
    grid: usize,
    /// Fluid layers between the walls (the slit's width in a)
    #[arg(long, value_name = "NODES", default_value_t = 8, value_parser = at_least::<usize, 4>)]
    width: usize,
    /// Beads (no forces between them)
    #[arg(long, value_name = "COUNT", default_value_t = 64, value_parser = at_least::<usize, 1>)]
    beads: usize,
    /// Bead mass
    #[arg(long, value_name = "M", default_value_t = 1.0, value_parser = positive)]
    mass: f64,
    /// Bare friction
    #[arg(long, value_name = "M/TAU_LJ", default_value_t = 20.8, value_parser = positive)]
    zeta: f64,
    /// The friction's time discretisation
    #[arg(long, value_enum, default_value_t = UpdateKind::Explicit)]
    update: UpdateKind,
    /// Diameter of the WCA wall potential (bead centres stay about this far from the wall)
    #[arg(long, value_name = "SIGMA", default_value_t = 0.5, value_parser = positive)]
    sigma_wall: f64,
    /// Temperature
    #[arg(long, value_name = "EPSILON", default_value_t = 1.0, value_parser = positive)]
    kt: f64,
    /// LB time step (a = 1 sigma; the MD step equals it)
    #[arg(long, value_name = "TAU_LJ", default_value_t = 0.01, value_parser = positive)]
    tau: f64,
    /// Equilibration time
    #[arg(long, value_name = "TAU_LJ", default_value_t = 20.0, value_parser = positive)]
    equilibration: f64,
    /// Measured time
    #[arg(long, value_name = "TAU_LJ", default_value_t = 1000.0, value_parser = positive)]
    tau_lj: f64,
    /// Distance bins over the half-width
    #[arg(long, value_name = "COUNT", default_value_t = 8, value_parser = at_least::<usize, 1>)]
    bins: usize,
    /// Seed of the fluid and the bead noise
    #[arg(long, value_name = "SEED", default_value_t = 26)]
    seed: u64,
    #[command(flatten)]
    output: Output,
}

/// The program (`cargo run --release --bin wall_beads -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("wall_beads", |f| f.output.clone());
    let scene = Scene {
        grid: [f.grid, f.grid, f.width + 2],
        tau: f.tau,
        dt: f.tau,
        kt: f.kt,
        seed: f.seed,
        ..Scene::default()
    };
    let steps = |t: f64| (t / f.tau).round().max(1.0) as u64;
    let r = wall_bead_temperature(
        &scene,
        f.beads,
        (f.mass, f.zeta, f.sigma_wall),
        f.update.into(),
        f.bins,
        (steps(f.equilibration), steps(f.tau_lj) as usize, 20),
    )
    .unwrap_or_else(|e| common::fail(e));
    write_csv(
        &out.join("bead_temperature.csv"),
        "d,tx,tx_error,ty,ty_error,tz,tz_error,samples,tx_full,ty_full,tz_full,tz_full_error (d: distance from the \
         nearer wall, sigma; t_a = m <V_a^2> / kT of the half-step velocity, *_full of the full-step velocity; \
         errors from 20 block averages)",
        r.bins.iter().zip(&r.full_step).map(|((d, b, n), w)| {
            vec![
                *d, b[0].mean, b[0].error, b[1].mean, b[1].error, b[2].mean, b[2].error, *n as f64, w[0].mean,
                w[1].mean, w[2].mean, w[2].error,
            ]
        }),
    );
    let names = ["x (parallel)", "y (parallel)", "z (normal)"];
    let mut curves: Vec<Curve> =
        (0..3).map(|a| Curve::markers(names[a], r.bins.iter().map(|(d, b, _)| (*d, b[a].mean)).collect())).collect();
    curves.push(Curve::line("fluid kT", r.bins.iter().map(|(d, _, _)| (*d, r.expected)).collect()));
    curves.push(Curve::line(
        "bulk prediction (explicit update)",
        r.bins.iter().map(|(d, _, _)| (*d, r.bulk_predicted)).collect(),
    ));
    plot(
        &out.join("bead_temperature.png"),
        &format!("Bead temperature next to a wall, FDT friction, zeta = {}", f.zeta),
        "distance from the wall (sigma)",
        "m <V^2> / kT",
        &curves,
        Scale::Linear,
    );
    let worst = r
        .bins
        .iter()
        .flat_map(|(_, b, _)| (0..3).map(move |a| ((b[a].mean - r.bulk_predicted) / b[a].error).abs()))
        .fold(0.0, f64::max);
    let pooled: f64 = r.bins.iter().map(|(_, b, n)| *n as f64 * (b[0].mean + b[1].mean + b[2].mean) / 3.0).sum::<f64>()
        / r.bins.iter().map(|(_, _, n)| *n as f64).sum::<f64>();
    summary.report("bulk_predicted_bead_temperature", r.bulk_predicted);
    summary.report("worst_bin_deviation_from_bulk_in_errors", worst);
    summary.report("pooled_bead_temperature", pooled);
    summary.write(&out);
}
