//! AD98 Fig. 1: a bead kicked in a resting deterministic fluid, `V(t)/V(0)` for each friction.
//!
//! The bead relaxes first as `exp(-zeta t / m)` (the first step is the explicit map
//! `1 - zeta dt / m`, `(1 - zeta dt/m)^k` with `k` sub-steps), then follows the dragged fluid
//! with the hydrodynamic tail `(2m / 3 rho)(4 pi nu t)^(-3/2)`, and in the periodic box settles
//! on the momentum plateau `m / (m + rho L^3)`.
//!
//! Output in `--out`: `kicked_particle.csv` (`t` in LB steps, then `V/V0` for each `zeta` of
//! `--zeta-lattice-list`, then the infinite-fluid tail and the periodic-box shear prediction for
//! `--zeta-lattice`), `kicked_particle.png` (log-log), and `summary.json` for `--zeta-lattice`:
//! `first_step_ratio` and `first_step_theory`, `plateau` (average of the last two steps) and
//! `plateau_theory`, `tail_amplitude` (`A` of a least-squares fit `V/V0 - plateau = A t^(-3/2)`
//! over `--tail-from..--tail-to`) and `tail_amplitude_theory` (`(2m/3 rho)(4 pi nu)^(-3/2)`),
//! `tail_ratio_periodic` (the fitted amplitude relative to the periodic-box prediction
//! `common::validation::kicked_tail_periodic` over the same window), `zeta_eff` (Green-Kubo, eq. 21)
//! and the parameters.
//!
//! `cargo run --release --bin kicked_particle -- --zeta-lattice 0.1 --grid 32 --steps 8000`

use crate::common;

use common::flags::{BeadCoupling, LatticeFluid, LatticeKind, Run, at_least, fraction, parse, positive};
use common::validation::{kicked_tail, kicked_tail_periodic};
use common::{Curve, Scale, plot, write_csv};
use lbmd::coupling::PlainFriction;
use lbmd::lattice::{D3Q18, D3Q19, Lattice};
use lbmd::mapping::{KickedBead, effective_friction};

fn responses<L: Lattice>(base: &KickedBead, zetas: &[f64], r: [f64; 3], steps: usize) -> Vec<Vec<f64>> {
    zetas
        .iter()
        .map(|&zeta| base.with_zeta(zeta).and_then(|s| s.response::<L>(r, steps)).unwrap_or_else(|e| common::fail(e)))
        .collect()
}

/// AD98 Fig. 1: velocity relaxation of a bead kicked in a resting fluid (lattice units).
#[derive(clap::Parser, Debug)]
pub struct Flags {
    #[command(flatten)]
    fluid: LatticeFluid,
    /// Cubic box edge
    #[arg(long, value_name = "NODES", default_value_t = 32, value_parser = at_least::<usize, 3>)]
    grid: usize,
    /// Bead mass
    #[arg(long, value_name = "MU", default_value_t = 1.0, value_parser = positive)]
    mass_lattice: f64,
    /// Bare friction of the summary
    #[arg(long, value_name = "MU/TAU", default_value_t = 0.1, value_parser = positive)]
    zeta_lattice: f64,
    /// Bare frictions plotted
    #[arg(long, value_name = "MU/TAU", value_delimiter = ',', default_value = "0.01,0.1", value_parser = positive)]
    zeta_lattice_list: Vec<f64>,
    #[command(flatten)]
    coupling: BeadCoupling,
    /// LB steps simulated
    #[arg(long, value_name = "LB_STEPS", default_value_t = 8000, value_parser = at_least::<usize, 3>)]
    steps: usize,
    /// Bead start inside its cell, as fractions of the cell edge
    #[arg(long, value_name = "FRACTION", value_delimiter = ',', default_value = "0.3,0.6,0.45", value_parser = fraction)]
    position: Vec<f64>,
    /// Tail fit window start
    #[arg(long, value_name = "LB_STEPS", default_value_t = 300, value_parser = at_least::<usize, 1>)]
    tail_from: usize,
    /// Tail fit window end
    #[arg(long, value_name = "LB_STEPS", default_value_t = 1200, value_parser = at_least::<usize, 2>)]
    tail_to: usize,
    #[command(flatten)]
    run: Run,
}

/// The program (`cargo run --release --bin kicked_particle -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("kicked_particle", |f| f.run.output());
    let (lattice, c, rho, l, mass, zeta) = (
        f.fluid.collision.lattice,
        f.fluid.collision.params(),
        f.fluid.rho_lattice,
        f.grid,
        f.mass_lattice,
        f.zeta_lattice,
    );
    let (k, spreading, update, steps, from, to) =
        (f.coupling.substeps, f.coupling.deposit.into(), f.coupling.update.into(), f.steps, f.tail_from, f.tail_to);
    let mut zetas = f.zeta_lattice_list.clone();
    let frac = match f.position[..] {
        [x, y, z] => [x, y, z],
        _ => common::fail(format!(
            "--position {:?}: valid is three fractions of the cell edge, e.g. 0.3,0.6,0.45",
            f.position
        )),
    };
    if to <= from || to > steps {
        common::fail(format!(
            "--tail-from {from} --tail-to {to} --steps {steps}: the tail window needs tail-from < tail-to <= steps"
        ));
    }
    if !zetas.contains(&zeta) {
        zetas.push(zeta);
    }
    let coupling =
        PlainFriction::new(zeta).unwrap_or_else(|e| common::fail(e)).with_spreading(spreading).with_update(update);
    let base = KickedBead { fluid: f.fluid.params(l), mass, coupling, substeps: k };
    let r = [0, 1, 2].map(|a| (l / 2) as f64 + frac[a]);
    let all = if lattice == LatticeKind::D3q18 {
        responses::<D3Q18>(&base, &zetas, r, steps)
    } else {
        responses::<D3Q19>(&base, &zetas, r, steps)
    };
    let main = &all[zetas.iter().position(|&z| z == zeta).expect("added above")];
    let (nu, p) = (c.shear_viscosity(), base.plateau());
    let inf = |t: usize| kicked_tail(mass, rho, nu, t as f64);
    let periodic = |t: usize| kicked_tail_periodic([l; 3], mass, rho, nu, t as f64);

    // Tail fits over the window: A t^(-3/2), and the ratio to the periodic-box prediction.
    let (mut a_num, mut a_den, mut b_num, mut b_den) = (0.0, 0.0, 0.0, 0.0);
    for (t, v) in main.iter().enumerate().take(to + 1).skip(from) {
        let (y, s, q) = (v - p, (t as f64).powf(-1.5), periodic(t) - p);
        a_num += y * s;
        a_den += s * s;
        b_num += y * q;
        b_den += q * q;
    }
    let shown: Vec<usize> = (1..=steps).filter(|&t| t < 100 || t % (t / 100).max(1) == 0).collect();
    let columns: Vec<String> = zetas.iter().map(|z| format!("v_over_v0_zeta_{z}")).collect();
    write_csv(
        &out.join("kicked_particle.csv"),
        &format!(
            "t,{},tail_infinite,tail_periodic (t in LB steps; V/V0 is the half-step velocity; tails for zeta {zeta})",
            columns.join(",")
        ),
        shown.iter().map(|&t| {
            let mut row = vec![t as f64];
            row.extend(all.iter().map(|v| v[t]));
            row.extend([inf(t), periodic(t)]);
            row
        }),
    );
    let mut curves: Vec<Curve> = zetas
        .iter()
        .zip(&all)
        .map(|(z, v)| Curve::line(format!("zeta = {z}"), shown.iter().map(|&t| (t as f64, v[t])).collect()))
        .collect();
    curves.push(Curve::line(
        "(2m/3rho)(4 pi nu t)^-3/2",
        shown.iter().filter(|&&t| t >= 10).map(|&t| (t as f64, inf(t))).collect(),
    ));
    curves.push(Curve::line("plateau m/(m + rho L^3)", vec![(1.0, p), (steps as f64, p)]));
    plot(
        &out.join("kicked_particle.png"),
        &format!("Kicked bead, {lattice}, lambda = {}, rho = {rho}, L = {l}", c.shear),
        "t (LB steps)",
        "V(t) / V(0)",
        &curves,
        Scale::LogLog,
    );
    summary.report("first_step_ratio", main[1]);
    summary.report("first_step_theory", (1.0 - zeta / (k as f64 * mass)).powi(k as i32));
    summary.report("plateau", 0.5 * (main[steps - 1] + main[steps]));
    summary.report("plateau_theory", p);
    summary.report("tail_amplitude", a_num / a_den);
    summary.report("tail_amplitude_theory", 2.0 * mass / (3.0 * rho) * (4.0 * std::f64::consts::PI * nu).powf(-1.5));
    summary.report("tail_ratio_periodic", b_num / b_den);
    summary.report("zeta_eff", effective_friction(main, mass, p, update));
    summary.write(&out);
}
