//! One Kremer-Grest chain (WCA + FENE, Lennard-Jones units) in implicit solvent: velocity
//! Verlet at `--dt` with a Langevin thermostat, no fluid.
//!
//! Output in `--out`: `chain.csv` (`time,rg2,re2,mean_bond`), `rg.png` (`R_g(t)`), and
//! `summary.json` with `mean_bond` and `mean_bond_err`, `rg2` and `rg2_err`, `re2` and
//! `re2_err`, `re2_over_rg2`, `kinetic_temperature` (with `_err`), and the parameters.
//! Errors are standard errors from 20 block averages after `--md-warmup`.
//!
//! `cargo run --release --bin kremer_grest_chain -- --n 50 --md-steps 200000`

use crate::common;

use common::flags::{Output, at_least, non_negative, parse, positive};
use common::{Curve, Scale, plot, write_csv};
use lbmd::observables::block_average;
use lbmd::observables::polymer::{end_to_end_sq, gyration_radius_sq};
use lbmd::particles::{KremerGrest, Langevin, integrator};

/// A Kremer-Grest bead-spring chain with a Langevin thermostat (plain MD, LJ units).
#[derive(clap::Parser, Debug)]
pub struct Flags {
    /// Beads in the chain
    #[arg(long, value_name = "COUNT", default_value_t = 30, value_parser = at_least::<usize, 2>)]
    n: usize,
    /// MD steps
    #[arg(long, value_name = "MD_STEPS", default_value_t = 100_000, value_parser = at_least::<u64, 1>)]
    md_steps: u64,
    /// MD steps before sampling
    #[arg(long, value_name = "MD_STEPS", default_value_t = 20_000)]
    md_warmup: u64,
    /// MD time step
    #[arg(long, value_name = "TAU_LJ", default_value_t = 0.01, value_parser = positive)]
    dt: f64,
    /// Temperature k_B T
    #[arg(long, value_name = "EPSILON", default_value_t = 1.0, value_parser = positive)]
    kt: f64,
    /// Langevin friction
    #[arg(long, value_name = "M/TAU_LJ", default_value_t = 0.5, value_parser = positive)]
    zeta: f64,
    /// Cubic box edge (0: 2 N^0.6 + 10)
    #[arg(long, value_name = "SIGMA", default_value_t = 0.0, value_parser = non_negative)]
    r#box: f64,
    /// MD steps between samples
    #[arg(long, value_name = "MD_STEPS", default_value_t = 100, value_parser = at_least::<u64, 1>)]
    md_every: u64,
    /// Seed of the chain and of the thermostat
    #[arg(long, value_name = "SEED", default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    output: Output,
}

/// The program (`cargo run --release --bin kremer_grest_chain -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("kremer_grest_chain", |f| f.output.clone());
    let (n, steps, warmup, dt, kt, zeta, box_length, every, seed) =
        (f.n, f.md_steps, f.md_warmup, f.dt, f.kt, f.zeta, f.r#box, f.md_every, f.seed);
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
            let chain = p.unwrapped_positions(0..n).unwrap_or_else(|e| common::fail(e));
            let (g, e) = (gyration_radius_sq(&chain), end_to_end_sq(&chain));
            let (g, e) = g.and_then(|g| Ok((g, e?))).unwrap_or_else(|e| common::fail(e));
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
        block_average(x, blocks)
            .unwrap_or_else(|e| common::fail(format!("{e}: more --md-steps or a smaller --md-every")))
    };
    let (g, e, b, t) = (average(&rg2), average(&re2), average(&bond), average(&temp));
    summary.report("mean_bond", b.mean);
    summary.report("mean_bond_err", b.error);
    summary.report("rg2", g.mean);
    summary.report("rg2_err", g.error);
    summary.report("re2", e.mean);
    summary.report("re2_err", e.error);
    summary.report("re2_over_rg2", e.mean / g.mean);
    summary.report("kinetic_temperature", t.mean);
    summary.report("kinetic_temperature_err", t.error);
    summary.write(&out);
}
