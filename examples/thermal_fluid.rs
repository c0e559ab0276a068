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
//! `cargo run --release --example thermal_fluid -- --noise stress --lambda -1.75 --box 16`

mod common;

use common::{Args, Curve, Scale, plot, write_csv};
use lbmd::lattice::{D3Q18, D3Q19, FluidParams};
use lbmd::validation::{ThermalEquilibrium, equipartition_factor, thermal_equilibrium};

fn main() {
    let mut args = Args::parse("Thermal equilibrium of the fluctuating LB fluid: kT per node and per mode.");
    let lattice = args.lattice();
    let c = args.collision(-1.75);
    let noise = args.noise("all-modes");
    let rho: f64 = args.get("rho", 0.85, "fluid density (mass per node)");
    let kt: f64 = args.get("kt", 1e-5, "temperature k_B T (lattice units)");
    let l: usize = args.get("box", 15, "cubic box edge (nodes); --nx/--ny/--nz override");
    let nx: usize = args.get("nx", l, "nodes along x");
    let ny: usize = args.get("ny", l, "nodes along y");
    let nz: usize = args.get("nz", l, "nodes along z");
    let samples: usize = args.get("steps", 2000, "number of samples");
    let every: u64 = args.get("every", 10, "LB steps between samples");
    let warmup: u64 = args.get("warmup", 200, "LB steps before sampling");
    let seed: u64 = args.get("seed", 1, "noise seed");
    args.threads();
    let out = args.finish("thermal_fluid");
    if nx < 2 {
        common::fail("--nx must be >= 2 for a spectrum");
    }
    let p = FluidParams::new([nx, ny, nz], c).with_density(rho).with_temperature(kt, noise).with_seed(seed);
    let blocks = 20.min(samples / 2).max(2);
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
