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
//! `cargo run --release --bin thermal_fluid -- --noise stress --lambda -1.75 --box 16`

use crate::common;

use common::validation::{ThermalEquilibrium, equipartition_factor, thermal_equilibrium};
use common::{Args, Curve, Scale, plot, write_csv};
use lbmd::lattice::{D3Q18, D3Q19, FluidParams};

/// The program (`cargo run --release --bin thermal_fluid -- --help`).
pub fn main() {
    let mut args = Args::parse("Thermal equilibrium of the fluctuating LB fluid: kT per node and per mode.");
    let lattice = args.lattice();
    let c = args.collision(-1.75);
    let noise = args.noise("all-modes");
    let rho: f64 = args.positive("rho", 0.85, "fluid density (mass per node)");
    let kt: f64 = args.positive("kt", 1e-5, "temperature k_B T (lattice units)");
    let l: usize = args.at_least("box", 15, 2, "cubic box edge (nodes); --nx/--ny/--nz override");
    let nx: usize = args.at_least("nx", l, 2, "nodes along x (the spectrum's axis)");
    let ny: usize = args.at_least("ny", l, 1, "nodes along y");
    let nz: usize = args.at_least("nz", l, 1, "nodes along z");
    let blocks: usize = args.at_least("blocks", 20, 2, "blocks of the block average");
    let samples: usize = args.at_least("steps", 2000, 2 * blocks as u64, "number of samples (>= 2 per block)");
    let every: u64 = args.at_least("every", 10, 1, "LB steps between samples");
    let warmup: u64 = args.non_negative("warmup", 200, "LB steps before sampling");
    let seed: u64 = args.non_negative("seed", 1, "noise seed");
    args.threads();
    let out = args.finish("thermal_fluid");
    let p = FluidParams::new([nx, ny, nz], c).with_density(rho).with_temperature(kt, noise).with_seed(seed);
    let r: ThermalEquilibrium = if lattice == "d3q18" {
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
    args.report("kt_node_ratio", r.kt_node_ratio.mean);
    args.report("kt_node_ratio_err", r.kt_node_ratio.error);
    args.report("density_var_ratio", r.density_var_ratio.mean);
    args.report("density_var_ratio_err", r.density_var_ratio.error);
    args.report("equipartition_factor", equipartition_factor([nx, ny, nz]));
    args.report("s_t_smallest_k", r.spectrum[0].transverse.mean);
    args.report("s_t_smallest_k_err", r.spectrum[0].transverse.error);
    args.write_summary(&out);
}
