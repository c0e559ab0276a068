//! Zimm against Rouse from `polymer_chain` runs: the Rouse-mode relaxation times `tau_p` of
//! chains in the LB solvent and under a Langevin thermostat, against `N/p` on one log-log figure,
//! with the fitted exponents (Zimm: `3 nu`, Rouse in good solvent: `1 + 2 nu`, `nu = 0.5876`),
//! and the exponent of the corrected diffusion coefficient `D_inf ~ N^-nu` of the LB runs.
//!
//! Reads the `summary.json` of each folder of `--folders` (written by
//! `cargo run --release --bin polymer_chain -- --solvent lb|langevin --n N --out DIR`).
//! Output in `--out`: `rouse_scaling.csv` (`solvent,n,p,n_over_p,tau_p`, solvent 0 = LB,
//! 1 = Langevin), `rouse_scaling.png`, and `summary.json` with `exponent_lb`, `exponent_langevin`
//! (least-squares slopes of `log tau_p` against `log N/p` over the modes with
//! `tau_p >= --shortest` tau_LJ) and `nu_diffusion` (the slope of `-log D_inf` against `log N`).
//!
//! `cargo run --release --bin rouse_scaling -- --folders out/polymer_chain/lb_10,out/polymer_chain/lb_20`

use crate::common;

use std::path::Path;

use common::flags::{Output, non_negative, parse};
use common::{Curve, Scale, plot, write_csv};
use serde_json::Value;

/// The Flory exponent of a self-avoiding walk (Clisby, Phys. Rev. Lett. 104, 055702 (2010)).
const NU: f64 = 0.587597;

/// One run's chain length, solvent and Rouse times.
struct RunSummary {
    n: f64,
    langevin: bool,
    tau: Vec<f64>,
    d_inf: f64,
}

fn read(dir: &str) -> RunSummary {
    let path = Path::new(dir).join("summary.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| common::fail(format!("{}: {e}", path.display())));
    let v: Value = serde_json::from_str(&text).unwrap_or_else(|e| common::fail(format!("{}: {e}", path.display())));
    let number = |key: &str| v.get(key).and_then(Value::as_f64).unwrap_or(f64::NAN);
    let tau = (1..).map(|p| format!("tau_rouse_{p}")).take_while(|k| v.get(k).is_some()).map(|k| number(&k)).collect();
    let langevin = match v.get("param_solvent").and_then(Value::as_str) {
        Some("langevin") => true,
        Some("lb") => false,
        other => common::fail(format!("{}: solvent {other:?}: valid are lb and langevin runs", path.display())),
    };
    RunSummary { n: number("param_n"), langevin, tau, d_inf: number("d_hasimoto") }
}

/// Least-squares slope of `y` against `x`.
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (mx, my) = (points.iter().map(|p| p.0).sum::<f64>() / n, points.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// Zimm against Rouse: Rouse-mode times of polymer_chain runs against N/p.
#[derive(clap::Parser, Debug)]
pub struct Flags {
    /// polymer_chain output folders (comma-separated)
    #[arg(
        long,
        value_name = "DIR",
        value_delimiter = ',',
        default_value = "out/polymer_chain/lb_10,out/polymer_chain/lb_20,out/polymer_chain/lb_40,out/polymer_chain/langevin_10,out/polymer_chain/langevin_20,out/polymer_chain/langevin_40"
    )]
    folders: Vec<String>,
    /// Shortest tau_p in the fits (short modes see the bond scale)
    #[arg(long, value_name = "TAU_LJ", default_value_t = 10.0, value_parser = non_negative)]
    shortest: f64,
    #[command(flatten)]
    output: Output,
}

/// The program (`cargo run --release --bin rouse_scaling -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("rouse_scaling", |f| f.output.clone());
    let shortest = f.shortest;
    let summaries: Vec<RunSummary> = f.folders.iter().filter(|r| !r.is_empty()).map(|r| read(r)).collect();
    let mut rows = vec![];
    let mut series = [vec![], vec![]];
    for s in &summaries {
        for (k, &t) in s.tau.iter().enumerate() {
            if t.is_finite() && t > 0.0 {
                let p = (k + 1) as f64;
                rows.push(vec![s.langevin as u8 as f64, s.n, p, s.n / p, t]);
                series[s.langevin as usize].push((s.n / p, t));
            }
        }
    }
    if series.iter().any(|s| s.len() < 2) {
        common::fail("--folders: need at least two Rouse times for each solvent (lb and langevin runs)");
    }
    write_csv(
        &out.join("rouse_scaling.csv"),
        "solvent,n,p,n_over_p,tau_p (solvent 0 = LB, 1 = Langevin; tau in tau_LJ)",
        rows,
    );
    let fit = |points: &[(f64, f64)]| {
        let used: Vec<(f64, f64)> = points.iter().filter(|p| p.1 >= shortest).map(|p| (p.0.ln(), p.1.ln())).collect();
        if used.len() < 2 { f64::NAN } else { slope(&used) }
    };
    let (lb, langevin) = (fit(&series[0]), fit(&series[1]));
    let d: Vec<(f64, f64)> =
        summaries.iter().filter(|s| !s.langevin && s.d_inf > 0.0).map(|s| (s.n.ln(), -s.d_inf.ln())).collect();
    let nu_d = if d.len() >= 2 { slope(&d) } else { f64::NAN };
    // Reference lines through the first LB and Langevin points.
    let reference = |points: &[(f64, f64)], exponent: f64, name: &str| {
        let (x0, t0) = points[0];
        let span = points.iter().map(|p| p.0).fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(x), b.max(x)));
        Curve::line(name, [span.0, span.1].iter().map(|&x| (x, t0 * (x / x0).powf(exponent))).collect())
    };
    plot(
        &out.join("rouse_scaling.png"),
        "Rouse-mode relaxation times: LB solvent (Zimm) and Langevin (Rouse)",
        "N / p",
        "tau_p (tau_LJ)",
        &[
            Curve::markers("LB solvent", series[0].clone()),
            Curve::markers("Langevin, no fluid", series[1].clone()),
            reference(&series[0], 3.0 * NU, "(N/p)^(3 nu), Zimm"),
            reference(&series[1], 1.0 + 2.0 * NU, "(N/p)^(1 + 2 nu), Rouse"),
        ],
        Scale::LogLog,
    );
    summary.report("exponent_lb", lb);
    summary.report("exponent_langevin", langevin);
    summary.report("exponent_zimm", 3.0 * NU);
    summary.report("exponent_rouse", 1.0 + 2.0 * NU);
    summary.report("nu_diffusion", nu_d);
    summary.write(&out);
}
