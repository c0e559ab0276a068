//! One Kremer-Grest chain (WCA + FENE, Lennard-Jones units) in implicit solvent: velocity
//! Verlet at `--dt` with a Langevin thermostat, no fluid.
//!
//! Output in `--out`: `chain.csv` (`time,rg2,re2,mean_bond`), `rg.png` (`R_g(t)`), and
//! `summary.json` with `mean_bond` and `mean_bond_err`, `rg2` and `rg2_err`, `re2` and
//! `re2_err`, `re2_over_rg2`, `kinetic_temperature` (with `_err`), and the parameters.
//! Errors are standard errors from 20 block averages after `--warmup`.
//!
//! `cargo run --release --bin kremer_grest_chain -- --n 50 --steps 200000`

use crate::common;

use common::{Args, Curve, Scale, plot, write_csv};
use lbmd::observables::block_average;
use lbmd::observables::polymer::gyration_radius_sq;
use lbmd::particles::{KremerGrest, Langevin, integrator};

/// The program (`cargo run --release --bin kremer_grest_chain -- --help`).
pub fn main() {
    let mut args = Args::parse("A Kremer-Grest bead-spring chain with a Langevin thermostat (plain MD).");
    let n: usize = args.at_least("n", 30, 2, "beads in the chain");
    let steps: u64 = args.at_least("steps", 100_000, 1, "MD steps");
    let warmup: u64 = args.non_negative("warmup", 20_000, "MD steps before sampling");
    let dt: f64 = args.positive("dt", 0.01, "MD time step (tau_LJ)");
    let kt: f64 = args.positive("kt", 1.0, "temperature k_B T (epsilon)");
    let zeta: f64 = args.positive("zeta", 0.5, "Langevin friction (m / tau_LJ)");
    let box_length: f64 = args.non_negative("box", 0.0, "cubic box edge (sigma); 0: 2 N^0.6 + 10");
    let every: u64 = args.at_least("every", 100, 1, "MD steps between samples");
    let seed: u64 = args.non_negative("seed", 1, "seed of the chain and of the thermostat");
    let out = args.finish("kremer_grest_chain");
    let l = if box_length > 0.0 { box_length } else { 2.0 * (n as f64).powf(0.6) + 10.0 };
    let (mut p, mut ff) = KremerGrest::chain(n, l, seed).unwrap_or_else(|e| common::fail(e));
    let thermostat = Langevin::new(kt, zeta, seed).unwrap_or_else(|e| common::fail(e));
    ff.compute(&mut p, 0).unwrap_or_else(|e| common::fail(e));
    let (mut rows, mut rg2, mut re2, mut bond, mut temp) = (vec![], vec![], vec![], vec![], vec![]);
    let bar = common::progress(warmup + steps, "MD steps");
    for s in 0..warmup + steps {
        integrator::step(&mut p, &mut ff, dt, Some(&thermostat), s).unwrap_or_else(|e| common::fail(e));
        if s % 1000 == 0 {
            bar.set_position(s);
            bar.set_message(format!("kT {:.3}, |P| {:.2e}", p.temperature(), p.total_momentum().norm()));
        }
        if s >= warmup && (s - warmup).is_multiple_of(every) {
            let g = gyration_radius_sq(&p.unwrapped_positions(0..n));
            let e = p.end_to_end(0, n - 1).norm_squared();
            let b = (1..n).map(|i| (p.unwrapped(i) - p.unwrapped(i - 1)).norm()).sum::<f64>() / (n - 1) as f64;
            rows.push(vec![(s - warmup) as f64 * dt, g, e, b]);
            rg2.push(g);
            re2.push(e);
            bond.push(b);
            temp.push(p.temperature());
        }
    }
    bar.finish_and_clear();
    write_csv(&out.join("chain.csv"), "time,rg2,re2,mean_bond (tau_LJ, sigma^2, sigma^2, sigma)", rows.iter().cloned());
    plot(
        &out.join("rg.png"),
        &format!("Kremer-Grest chain, N = {n}, kT = {kt}"),
        "t (tau_LJ)",
        "R_g (sigma)",
        &[Curve::line("R_g(t)", rows.iter().map(|r| (r[0], r[1].sqrt())).collect())],
        Scale::Linear,
    );
    let blocks = 20.min(rg2.len() / 2).max(2);
    let average = |x: &[f64]| {
        block_average(x, blocks).unwrap_or_else(|e| common::fail(format!("{e}: more --steps or fewer --every")))
    };
    let (g, e, b, t) = (average(&rg2), average(&re2), average(&bond), average(&temp));
    args.report("mean_bond", b.mean);
    args.report("mean_bond_err", b.error);
    args.report("rg2", g.mean);
    args.report("rg2_err", g.error);
    args.report("re2", e.mean);
    args.report("re2_err", e.error);
    args.report("re2_over_rg2", e.mean / g.mean);
    args.report("kinetic_temperature", t.mean);
    args.report("kinetic_temperature_err", t.error);
    args.write_summary(&out);
}
