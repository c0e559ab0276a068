//! AD98 Fig. 1: a bead kicked in a resting deterministic fluid, `V(t)/V(0)` for each friction.
//!
//! The bead relaxes first as `exp(-zeta t / m)` (the first step is the explicit map
//! `1 - zeta dt / m`, `(1 - zeta dt/m)^k` with `k` sub-steps), then follows the dragged fluid
//! with the hydrodynamic tail `(2m / 3 rho)(4 pi nu t)^(-3/2)`, and in the periodic box settles
//! on the momentum plateau `m / (m + rho L^3)`.
//!
//! Output in `--out`: `kicked_particle.csv` (`t` in LB steps, then `V/V0` for each `zeta` of
//! `--zeta-list`, then the infinite-fluid tail and the periodic-box shear prediction for
//! `--zeta`), `kicked_particle.png` (log-log), and `summary.json` for `--zeta`:
//! `first_step_ratio` and `first_step_theory`, `plateau` (average of the last two steps) and
//! `plateau_theory`, `tail_amplitude` (`A` of a least-squares fit `V/V0 - plateau = A t^(-3/2)`
//! over `--tail-from..--tail-to`) and `tail_amplitude_theory` (`(2m/3 rho)(4 pi nu)^(-3/2)`),
//! `tail_ratio_periodic` (the fitted amplitude relative to the periodic-box prediction
//! `common::validation::kicked_tail_periodic` over the same window), `zeta_eff` (Green-Kubo, eq. 21)
//! and the parameters.
//!
//! `cargo run --release --bin kicked_particle -- --zeta 0.1 --box 32 --steps 8000`

use crate::common;

use common::validation::{kicked_tail, kicked_tail_periodic};
use common::{Args, Curve, Scale, plot, write_csv};
use lbmd::coupling::PlainFriction;
use lbmd::lattice::{D3Q18, D3Q19, FluidParams, Lattice};
use lbmd::mapping::{KickedBead, effective_friction};

fn responses<L: Lattice>(base: &KickedBead, zetas: &[f64], r: [f64; 3], steps: usize) -> Vec<Vec<f64>> {
    zetas
        .iter()
        .map(|&zeta| base.with_zeta(zeta).and_then(|s| s.response::<L>(r, steps)).unwrap_or_else(|e| common::fail(e)))
        .collect()
}

/// The program (`cargo run --release --bin kicked_particle -- --help`).
pub fn main() {
    let mut args = Args::parse("AD98 Fig. 1: velocity relaxation of a bead kicked in a resting fluid.");
    let lattice = args.lattice();
    let c = args.collision(-1.75);
    let rho: f64 = args.positive("rho", 0.85, "fluid density (mass per node)");
    let l: usize = args.at_least("box", 32, 3, "cubic box edge (nodes)");
    let mass: f64 = args.positive("mass", 1.0, "bead mass (fluid mass units)");
    let zeta: f64 = args.positive("zeta", 0.1, "bare friction of the summary (mass per LB step)");
    let mut zetas = args.positive_list("zeta-list", "0.01,0.1", "frictions plotted (comma-separated)");
    let k: u32 = args.at_least("substeps", 1, 1, "MD sub-steps per LB step (tau = k dt)");
    let spreading = args.spreading();
    let update = args.update();
    let steps: usize = args.at_least("steps", 8000, 3, "LB steps");
    let frac = args.cell_fractions("position", "0.3,0.6,0.45", "bead start inside its cell");
    let from: usize = args.at_least("tail-from", 300, 1, "tail fit window start (LB steps)");
    let to: usize = args.at_least("tail-to", 1200, 2, "tail fit window end (LB steps)");
    args.threads();
    let out = args.finish("kicked_particle");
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
    let base = KickedBead { fluid: FluidParams::new([l; 3], c).with_density(rho), mass, coupling, substeps: k };
    let r = [0, 1, 2].map(|a| (l / 2) as f64 + frac[a]);
    let all = if lattice == "d3q18" {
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
    args.report("first_step_ratio", main[1]);
    args.report("first_step_theory", (1.0 - zeta / (k as f64 * mass)).powi(k as i32));
    args.report("plateau", 0.5 * (main[steps - 1] + main[steps]));
    args.report("plateau_theory", p);
    args.report("tail_amplitude", a_num / a_den);
    args.report("tail_amplitude_theory", 2.0 * mass / (3.0 * rho) * (4.0 * std::f64::consts::PI * nu).powf(-1.5));
    args.report("tail_ratio_periodic", b_num / b_den);
    args.report("zeta_eff", effective_friction(main, mass, p, update));
    args.write_summary(&out);
}
