//! A fluid at rest, thermalised with the chosen noise: equipartition per node and per Fourier
//! mode.
//!
//! Started from [`lbmd::lattice::Fluid::thermalize`], the fluid is sampled every `--every`
//! steps. Output in `--out`: `spectrum.csv` (`k,s_t,s_t_err,s_l,s_l_err`: transverse and
//! longitudinal `<|j(k)|^2> / (N rho kT)` for `k = 2 pi n / L_x` along x), `spectrum.png`, and
//! `summary.json` with `kt_node_ratio` (per-node `<rho u_a^2> / kT` averaged over components and
//! nodes), `density_var_ratio` (`<delta rho^2> / (rho kT / c_s^2)`), each with `_err` (standard
//! error from block averages), `equipartition_factor` (the exact finite-box value all-mode noise
//! must give), `s_t_smallest_k` with its error, and the parameters.
//!
//! `cargo run --release --bin thermal_fluid -- --noise stress --lambda -1.75 --grid 16`

use crate::common;

use common::flags::{LatticeFluid, LatticeKind, NoiseKind, Run, at_least, parse, positive};
use common::validation::{ThermalEquilibrium, equipartition_factor, thermal_equilibrium};
use common::{Curve, Scale, plot, write_csv};
use lbmd::lattice::{D3Q18, D3Q19, FluidParams};

/// Thermal equilibrium of the fluctuating LB fluid: kT per node and per mode (lattice units).
#[derive(clap::Parser, Debug)]
pub struct Flags {
    #[command(flatten)]
    fluid: LatticeFluid,
    /// Noise model of the fluid
    #[arg(long, value_enum, default_value_t = NoiseKind::AllModes)]
    noise: NoiseKind,
    /// Fluid temperature k_B T
    #[arg(long, value_name = "MU*A^2/TAU^2", default_value_t = 1e-5, value_parser = positive)]
    kt_lattice: f64,
    /// Cubic box edge (--nx, --ny, --nz override it)
    #[arg(long, value_name = "NODES", default_value_t = 15, value_parser = at_least::<usize, 2>)]
    grid: usize,
    /// Nodes along x (the spectrum's axis); default --grid
    #[arg(long, value_name = "NODES", value_parser = at_least::<usize, 2>)]
    nx: Option<usize>,
    /// Nodes along y; default --grid
    #[arg(long, value_name = "NODES", value_parser = at_least::<usize, 1>)]
    ny: Option<usize>,
    /// Nodes along z; default --grid
    #[arg(long, value_name = "NODES", value_parser = at_least::<usize, 1>)]
    nz: Option<usize>,
    /// Blocks of the block average
    #[arg(long, value_name = "COUNT", default_value_t = 20, value_parser = at_least::<usize, 2>)]
    blocks: usize,
    /// Samples (at least 2 per block)
    #[arg(long, value_name = "COUNT", default_value_t = 2000)]
    samples: usize,
    /// LB steps between samples
    #[arg(long, value_name = "LB_STEPS", default_value_t = 10, value_parser = at_least::<u64, 1>)]
    every: u64,
    /// LB steps before sampling
    #[arg(long, value_name = "LB_STEPS", default_value_t = 200)]
    warmup: u64,
    /// Seed of the fluid noise
    #[arg(long, value_name = "SEED", default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    run: Run,
}

/// The program (`cargo run --release --bin thermal_fluid -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("thermal_fluid", |f| f.run.output());
    let (lattice, c, noise, blocks, samples) =
        (f.fluid.collision.lattice, f.fluid.collision.params(), f.noise, f.blocks, f.samples);
    if samples < 2 * blocks {
        common::fail(format!("--samples {samples}: valid is >= {} (2 per block of --blocks {blocks})", 2 * blocks));
    }
    let [nx, ny, nz] = [f.nx, f.ny, f.nz].map(|n| n.unwrap_or(f.grid));
    let (every, warmup) = (f.every, f.warmup);
    let p = FluidParams::new([nx, ny, nz], c)
        .with_density(f.fluid.rho_lattice)
        .with_temperature(f.kt_lattice, noise.into())
        .with_seed(f.seed);
    let r: ThermalEquilibrium = if lattice == LatticeKind::D3q18 {
        thermal_equilibrium::<D3Q18>(p, warmup, samples, every, blocks)
    } else {
        thermal_equilibrium::<D3Q19>(p, warmup, samples, every, blocks)
    }
    .unwrap_or_else(|e| common::fail(e));
    write_csv(
        &out.join("spectrum.csv"),
        "k,s_t,s_t_err,s_l,s_l_err (k in 1/a; S = <|j(k)|^2>/(N rho kT), 1 at equipartition)",
        r.spectrum
            .iter()
            .map(|s| vec![s.k, s.transverse.mean, s.transverse.error, s.longitudinal.mean, s.longitudinal.error]),
    );
    plot(
        &out.join("spectrum.png"),
        &format!("{lattice}, noise {noise:?}, lambda = {}", c.shear),
        "k a",
        "<|j(k)|^2> / (N rho kT)",
        &[
            Curve::markers("transverse S_T", r.spectrum.iter().map(|s| (s.k, s.transverse.mean)).collect()),
            Curve::markers("longitudinal S_L", r.spectrum.iter().map(|s| (s.k, s.longitudinal.mean)).collect()),
            Curve::line("equipartition", r.spectrum.iter().map(|s| (s.k, 1.0)).collect()),
        ],
        Scale::Linear,
    );
    summary.report("kt_node_ratio", r.kt_node_ratio.mean);
    summary.report("kt_node_ratio_err", r.kt_node_ratio.error);
    summary.report("density_var_ratio", r.density_var_ratio.mean);
    summary.report("density_var_ratio_err", r.density_var_ratio.error);
    summary.report("equipartition_factor", equipartition_factor([nx, ny, nz]));
    summary.report("s_t_smallest_k", r.spectrum[0].transverse.mean);
    summary.report("s_t_smallest_k_err", r.spectrum[0].transverse.error);
    summary.write(&out);
}
