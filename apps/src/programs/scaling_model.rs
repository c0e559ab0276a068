//! Strong and weak scaling of a shared fluid (slabs of z planes, `lbmd::ranks`) to
//! `--max-ranks`, modelled from measured costs and a stated network: per LB step and rank,
//!
//! `T(P) = n / R + t_copy + max(0, t_msg - t_interior) + t_check + t_beads + t_gather`,
//!
//! with `n = nx ny ceil(nz / P)` owned nodes, `R` (`--mlups`) the measured node updates per second
//! of one rank, `t_msg = alpha + b / beta` for the `b = 5 nx ny s` bytes crossing each face
//! (`s` bytes per population; both faces at once), `t_copy = 4 b / copy` for packing and
//! unpacking, `t_interior = (n - 2 nx ny) / R` the interior update that hides the messages,
//! `t_check = alpha ceil(log2 P)` the step's failure check, `t_beads = N_b c_b` the beads (every
//! rank steps every bead: `--bead-us`) and `t_gather` the reduction of the 27 nodes per bead
//! (`2 * 27 N_b * 32 bytes / beta + alpha log2 P`). Slabs end at one plane per rank; the program
//! prints, beside them, the halo a cubic brick of the same nodes would send (`6 x 5 n^(2/3) s`),
//! which is where a 3D decomposition would take over.
//!
//! Strong scaling: a `--grid`^3 box. Weak scaling: `--grid`^3 nodes per rank, as a box of
//! `grid x grid x (grid P)` (a channel: the slab halo stays constant) and as a cube of side
//! `grid P^(1/3)` (the slab halo grows as `P^(2/3)`).
//!
//! Output in `--out`: `scaling.csv` (`ranks,strong_ms,strong_efficiency,strong_exposed_ms,
//! weak_channel_efficiency,weak_cube_efficiency,brick_halo_bytes,slab_halo_bytes`),
//! `efficiency.png`, and `summary.json` with the efficiencies at 2, 64, 256 and 1000 ranks.
//!
//! `cargo run --release --bin scaling_model -- --mlups 17 --alpha-us 1.5 --beta-gbs 12.5`

use crate::common;

use common::flags::{Output, at_least, non_negative, parse, positive};
use common::{Curve, Scale, plot, write_csv};

/// The model's inputs: measured costs and a stated network.
#[derive(clap::Parser, Debug)]
pub struct Flags {
    /// Box edge (strong scaling) and per-rank cube edge (weak scaling)
    #[arg(long, value_name = "NODES", default_value_t = 256, value_parser = at_least::<usize, 1>)]
    grid: usize,
    /// Node updates per second of one rank (measured)
    #[arg(long, value_name = "MLUPS", default_value_t = 17.0, value_parser = positive)]
    mlups: f64,
    /// Bytes per population (8: f64, 4: f32)
    #[arg(long, value_name = "BYTES", default_value_t = 8, value_parser = at_least::<usize, 1>)]
    bytes: usize,
    /// Message latency
    #[arg(long, value_name = "US", default_value_t = 1.5, value_parser = non_negative)]
    alpha_us: f64,
    /// Message bandwidth per rank
    #[arg(long, value_name = "GB/S", default_value_t = 12.5, value_parser = positive)]
    beta_gbs: f64,
    /// Memory copy bandwidth of one rank (packing)
    #[arg(long, value_name = "GB/S", default_value_t = 5.0, value_parser = positive)]
    copy_gbs: f64,
    /// Beads
    #[arg(long, value_name = "COUNT", default_value_t = 0)]
    beads: usize,
    /// Cost of one bead per LB step on one rank (measured)
    #[arg(long, value_name = "US", default_value_t = 6.0, value_parser = non_negative)]
    bead_us: f64,
    /// Largest rank count modelled
    #[arg(long, value_name = "COUNT", default_value_t = 1000, value_parser = at_least::<usize, 1>)]
    max_ranks: usize,
    #[command(flatten)]
    output: Output,
}

/// The modelled step of one rank, seconds, and the part of its messages not hidden.
struct Step {
    seconds: f64,
    exposed: f64,
}

impl Flags {
    /// One LB step of a `[nx, ny, nz]` box on `p` ranks (`None` past one plane per rank).
    fn step(&self, size: [usize; 3], p: usize) -> Option<Step> {
        let [nx, ny, nz] = size.map(|n| n as f64);
        if p > size[2] {
            return None;
        }
        let rate = self.mlups * 1e6;
        let n = nx * ny * (nz / p as f64).ceil();
        let beads = self.beads as f64 * self.bead_us * 1e-6;
        if p == 1 {
            return Some(Step { seconds: n / rate + beads, exposed: 0.0 });
        }
        let (alpha, beta) = (self.alpha_us * 1e-6, self.beta_gbs * 1e9);
        let b = 5.0 * nx * ny * self.bytes as f64;
        let log_p = (p as f64).log2().ceil();
        let message = alpha + b / beta;
        let interior = (n - 2.0 * nx * ny).max(0.0) / rate;
        let exposed = (message - interior).max(0.0);
        let copy = 4.0 * b / (self.copy_gbs * 1e9);
        let gather = if self.beads > 0 { 2.0 * 27.0 * self.beads as f64 * 32.0 / beta + alpha * log_p } else { 0.0 };
        Some(Step { seconds: n / rate + copy + exposed + alpha * log_p + beads + gather, exposed })
    }
}

/// The program (`cargo run --release --bin scaling_model -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("scaling_model", |f| f.output.clone());
    let g = f.grid;
    let one = f.step([g; 3], 1).expect("one rank").seconds;
    let mut ranks: Vec<usize> = (0..=30).map(|k| 2f64.powf(k as f64 / 3.0).round() as usize).collect();
    ranks.extend([1000, g, f.max_ranks]);
    ranks.retain(|&p| p <= f.max_ranks);
    ranks.sort_unstable();
    ranks.dedup();
    let mut rows = vec![];
    for &p in &ranks {
        let strong = f.step([g; 3], p);
        let channel = f.step([g, g, g * p], p).expect("one slab of g planes per rank");
        let side = (g as f64 * (p as f64).cbrt()).round() as usize;
        let cube = f.step([side; 3], p);
        let brick = 6.0 * 5.0 * ((g as f64).powi(3) / p as f64).powf(2.0 / 3.0) * f.bytes as f64;
        let slab = 2.0 * 5.0 * (g * g) as f64 * f.bytes as f64;
        let nan = f64::NAN;
        rows.push(vec![
            p as f64,
            strong.as_ref().map_or(nan, |s| s.seconds * 1e3),
            strong.as_ref().map_or(nan, |s| one / (p as f64 * s.seconds)),
            strong.as_ref().map_or(nan, |s| s.exposed * 1e3),
            one / channel.seconds,
            cube.as_ref().map_or(nan, |s| {
                let nodes = (side as f64).powi(3) / p as f64;
                one * nodes / (g as f64).powi(3) / s.seconds
            }),
            brick,
            slab,
        ]);
    }
    println!("ranks  strong ms/step  strong eff  exposed ms  weak channel eff  weak cube eff  halo B: brick / slab");
    for r in &rows {
        println!(
            "{:5}  {:14.3}  {:10.3}  {:10.4}  {:16.3}  {:13.3}  {:.3e} / {:.3e}",
            r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7]
        );
    }
    write_csv(
        &out.join("scaling.csv"),
        "ranks,strong_ms,strong_efficiency,strong_exposed_ms,weak_channel_efficiency,weak_cube_efficiency,\
         brick_halo_bytes,slab_halo_bytes",
        rows.iter().cloned(),
    );
    let curve = |name: &str, k: usize| {
        Curve::line(name, rows.iter().filter(|r| r[k].is_finite()).map(|r| (r[0], r[k])).collect())
    };
    plot(
        &out.join("efficiency.png"),
        &format!("slabs of z planes, {g}^3, {} MLUPS per rank", f.mlups),
        "ranks",
        "parallel efficiency",
        &[curve("strong", 2), curve("weak, channel", 4), curve("weak, cube", 5)],
        Scale::LogLog,
    );
    for p in [2, 64, 256, 1000] {
        if let Some(r) = rows.iter().find(|r| r[0] as usize == p) {
            summary.report(&format!("strong_efficiency_{p}"), r[2]);
            summary.report(&format!("weak_channel_efficiency_{p}"), r[4]);
            summary.report(&format!("weak_cube_efficiency_{p}"), r[5]);
        }
    }
    summary.write(&out);
}
