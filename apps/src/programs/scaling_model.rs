//! Strong and weak scaling of a shared fluid (`lbmd::ranks`: bricks on the `1 x P_y x P_z`
//! grid lbmd picks, `lbmd::ranks::least_halo_grid`, or slabs of z planes, `--slabs`) to
//! `--max-ranks`, modelled from measured costs and a stated network: per LB step and rank,
//!
//! `T(P) = n / R + t_copy + max(0, t_msg - t_interior) + t_check + t_beads + t_gather`,
//!
//! with `n = nx ceil(ny / P_y) ceil(nz / P_z)` owned nodes, `R` (`--mlups`) the measured node
//! updates per second of one rank, `t_msg = alpha + b / beta` for the `b` bytes crossing the
//! brick's faces and edges (5 populations per node of a face, 1 per node of an edge, `s` bytes
//! each; all messages at once), `t_copy = 2 b / copy` for packing and unpacking, `t_interior` the
//! update of the nodes off the brick's boundary planes and rows, which hides the messages,
//! `t_check = alpha ceil(log2 P)` the step's failure check, `t_beads = rho_b (n + g) c_b` the
//! beads a rank holds (`--beads` in the `--grid`^3 box at density `rho_b` per node, `c_b` per
//! bead and LB step: `--bead-us`): its own, `rho_b n`, and its ghosts, `rho_b g`, with `g` the
//! nodes within `--reach` of the brick across its cut faces; and `t_gather` what the beads send:
//! the ghosts' motion and forces (72 bytes per ghost) to the neighbours, the nodes the beads
//! read off the brick asked of their owners (40 bytes per node: the nodes within `reach + 3/2`,
//! at most 27 per ghost), three latencies and three reductions, `3 alpha (1 + log2 P)`. A grid
//! ends at one row and one plane per rank; slabs at one plane per rank.
//!
//! Strong scaling: a `--grid`^3 box. Weak scaling: `--grid`^3 nodes per rank, as a box of
//! `grid x grid x (grid P)` (a channel) and as a cube of side `grid P^(1/3)`.
//!
//! Output in `--out`: `scaling.csv` (`ranks,strong_ms,strong_efficiency,strong_exposed_ms,
//! weak_channel_efficiency,weak_cube_efficiency,halo_bytes,slab_halo_bytes,grid_y,grid_z`: the
//! halo of the strong-scaling brick and of a slab of the same box, and the grid),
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
    /// How far outside its brick a rank holds ghosts, in lattice spacings
    /// (`max(cut-off + skin, 3a/2 + skin/2) / a`: 1.7 for WCA beads, skin 0.4 sigma, a = sigma)
    #[arg(long, value_name = "SPACINGS", default_value_t = 1.7, value_parser = non_negative)]
    reach: f64,
    /// Largest rank count modelled
    #[arg(long, value_name = "COUNT", default_value_t = 1000, value_parser = at_least::<usize, 1>)]
    max_ranks: usize,
    /// Model slabs of z planes (1 x 1 x P) instead of the grid lbmd picks
    #[arg(long)]
    slabs: bool,
    #[command(flatten)]
    output: Output,
}

/// The modelled step of one rank, seconds, and the part of its messages not hidden.
struct Step {
    seconds: f64,
    exposed: f64,
}

/// A rank's brick of a box on a grid of ranks: its owned nodes, the bytes per population it
/// sends per step, and its nodes off the boundary planes and rows.
struct Brick {
    nodes: f64,
    halo: f64,
    interior: f64,
    /// The brick's extent `[nx, ny, nz]` and whether y and z are cut.
    extent: [f64; 3],
    cut: [bool; 2],
}

impl Brick {
    fn new(size: [usize; 3], grid: [usize; 3]) -> Self {
        let [nx, ny, nz] = [0, 1, 2].map(|a| size[a].div_ceil(grid[a]) as f64);
        let (cut_y, cut_z) = (grid[1] > 1, grid[2] > 1);
        let faces = if cut_z { 2.0 * nx * ny } else { 0.0 } + if cut_y { 2.0 * nx * nz } else { 0.0 };
        let edges = if cut_y && cut_z { 4.0 * nx } else { 0.0 };
        let inner = |n: f64, cut: bool| if cut { (n - 2.0).max(0.0) } else { n };
        Brick {
            nodes: nx * ny * nz,
            halo: 5.0 * faces + edges,
            interior: nx * inner(ny, cut_y) * inner(nz, cut_z),
            extent: [nx, ny, nz],
            cut: [cut_y, cut_z],
        }
    }

    /// The nodes within `reach` of the brick across its cut faces (and edges).
    fn shell(&self, reach: f64) -> f64 {
        let [nx, ny, nz] = self.extent;
        let grow = |n: f64, cut: bool| if cut { n + 2.0 * reach } else { n };
        nx * grow(ny, self.cut[0]) * grow(nz, self.cut[1]) - self.nodes
    }
}

impl Flags {
    /// The grid of ranks a `[nx, ny, nz]` box is cut into on `p` ranks (`None` if none fits).
    fn grid_of(&self, size: [usize; 3], p: usize) -> Option<[usize; 3]> {
        match self.slabs {
            true => (p <= size[2]).then_some([1, 1, p]),
            false => lbmd::ranks::least_halo_grid(size, p),
        }
    }

    /// One LB step of a `[nx, ny, nz]` box on `p` ranks (`None` where no grid fits).
    fn step(&self, size: [usize; 3], p: usize) -> Option<Step> {
        let brick = Brick::new(size, self.grid_of(size, p)?);
        let rate = self.mlups * 1e6;
        let n = brick.nodes;
        let density = self.beads as f64 / (self.grid as f64).powi(3);
        let per_bead = self.bead_us * 1e-6;
        if p == 1 {
            return Some(Step { seconds: n / rate + density * n * per_bead, exposed: 0.0 });
        }
        let ghosts = density * brick.shell(self.reach);
        let beads = density * n * per_bead + ghosts * per_bead;
        let (alpha, beta) = (self.alpha_us * 1e-6, self.beta_gbs * 1e9);
        let b = brick.halo * self.bytes as f64;
        let log_p = (p as f64).log2().ceil();
        let message = alpha + b / beta;
        let exposed = (message - brick.interior / rate).max(0.0);
        let copy = 2.0 * b / (self.copy_gbs * 1e9);
        let gather = if self.beads > 0 {
            let nodes = (density * brick.shell(self.reach + 1.5) * 27.0).min(brick.shell(self.reach + 1.5));
            (72.0 * ghosts + 40.0 * nodes) / beta + 3.0 * alpha * (1.0 + log_p)
        } else {
            0.0
        };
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
        let grid = f.grid_of([g; 3], p);
        let halo = grid.map_or(f64::NAN, |grid| Brick::new([g; 3], grid).halo * f.bytes as f64);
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
            halo,
            slab,
            grid.map_or(nan, |g| g[1] as f64),
            grid.map_or(nan, |g| g[2] as f64),
        ]);
    }
    println!(
        "ranks  grid        strong ms/step  strong eff  exposed ms  weak channel eff  weak cube eff  halo B: brick / slab"
    );
    for r in &rows {
        let grid = format!("1x{}x{}", r[8], r[9]);
        println!(
            "{:5}  {grid:10}  {:14.3}  {:10.3}  {:10.4}  {:16.3}  {:13.3}  {:.3e} / {:.3e}",
            r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7]
        );
    }
    write_csv(
        &out.join("scaling.csv"),
        "ranks,strong_ms,strong_efficiency,strong_exposed_ms,weak_channel_efficiency,weak_cube_efficiency,\
         halo_bytes,slab_halo_bytes,grid_y,grid_z",
        rows.iter().cloned(),
    );
    let curve = |name: &str, k: usize| {
        Curve::line(name, rows.iter().filter(|r| r[k].is_finite()).map(|r| (r[0], r[k])).collect())
    };
    plot(
        &out.join("efficiency.png"),
        &format!("{}, {g}^3, {} MLUPS per rank", if f.slabs { "slabs of z planes" } else { "bricks" }, f.mlups),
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
