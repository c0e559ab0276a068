//! A chain's centre-of-mass diffusion pooled over independent runs, and compared with another
//! set of runs (another code, another version, another scene): `D(t) = MSD(t) / 6t` at the lags
//! of `--lags`, R_g^2 and the bead temperature, each with two standard errors, and the test that
//! the runs are independent (docs/validation.md 8.5).
//!
//! Reads CSV files whose header names the columns `time` (or `t`), `cx`, `cy`, `cz` (the unwrapped
//! centre of mass) and, if present, `rg2` and `kt`, one row per sample at a fixed spacing: the
//! `chain.csv` of `polymer_chain`, or any other code's output in that form. `--runs` is the set
//! measured, `--against` (optional) the set it is compared with.
//!
//! The errors:
//! - `_err`: the spread of the per-run values, `s / sqrt(runs)`: right only if the runs are
//!   independent;
//! - `_err_blocks`: blocks of `--block` tau_LJ (longer than the chain's slowest relaxation) pooled
//!   over all runs.
//!
//! Independence is measured, not assumed: `pair_correlation_lag_*` is the largest correlation
//! coefficient, over the pairs of runs of a set, between their centre-of-mass displacements over
//! that lag at equal times (the three axes averaged). For independent runs it is zero within
//! about `1 / sqrt(samples / lag)`; runs whose random numbers are shifted copies of each other
//! (ESPResSo 4.2's LB coupling takes its seed as the start of its counter) give 0.3-0.5, and
//! then `_err` underestimates the error of their mean.
//!
//! Output in `--out`: `chain_diffusion.csv` (`lag,d,d_err,d_err_blocks` and the same for
//! `--against`), `chain_diffusion.png`, and `summary.json` with `d_lag_L`, `d_lag_L_err`,
//! `d_lag_L_err_blocks`, `pair_correlation_lag_L` for each lag `L` of `--lags`, `rg2`, `kt` (with
//! `_err`), the same prefixed `against_`, and `difference_sigma_lag_L` (the difference over the
//! larger errors of the two sets, added in quadrature).
//!
//! `cargo run --release --bin chain_diffusion -- --runs out/a/chain.csv,out/b/chain.csv --against esp_1.csv,esp_2.csv`

use crate::common;

use common::flags::{Output, parse, positive};
use common::{Curve, Scale, plot, write_csv};
use lbmd::observables::block_average;
use lbmd::observables::polymer::diffusion_at_lag;

/// One run: the centre of mass per sample, its spacing (tau_LJ), R_g^2 and the bead kT (if
/// given).
struct Run {
    com: Vec<[f64; 3]>,
    spacing: f64,
    rg2: Vec<f64>,
    kt: Vec<f64>,
}

fn read(path: &str) -> Run {
    let fail = |why: String| -> ! { common::fail(format!("{path}: {why}")) };
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| fail(e.to_string()));
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_else(|| fail("empty".into()));
    // lbmd's headers end in the units, in parentheses.
    let names: Vec<&str> = header.split(" (").next().unwrap_or(header).split(',').map(str::trim).collect();
    let column = |name: &str| names.iter().position(|n| *n == name);
    let need = |name: &str| column(name).unwrap_or_else(|| fail(format!("no column {name:?} in {names:?}")));
    let time = column("time").or(column("t")).unwrap_or_else(|| fail(format!("no column time or t in {names:?}")));
    let (x, y, z) = (need("cx"), need("cy"), need("cz"));
    let rows: Vec<Vec<f64>> = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(|v| v.trim().parse().unwrap_or_else(|e| fail(format!("{v:?}: {e}")))).collect())
        .collect();
    if rows.len() < 2 || rows.iter().any(|r| r.len() != names.len()) {
        fail(format!("need at least two rows of {} values", names.len()));
    }
    let spacing = rows[1][time] - rows[0][time];
    if spacing.is_nan()
        || spacing <= 0.0
        || rows.windows(2).any(|w| ((w[1][time] - w[0][time]) / spacing - 1.0).abs() > 1e-6)
    {
        fail("the samples must be evenly spaced in time".into());
    }
    let optional = |name: &str| column(name).map(|k| rows.iter().map(|r| r[k]).collect()).unwrap_or_default();
    Run { com: rows.iter().map(|r| [r[x], r[y], r[z]]).collect(), spacing, rg2: optional("rg2"), kt: optional("kt") }
}

/// Mean and standard error `s / sqrt(n)` of independent values (NaN error for one value).
fn mean_error(values: &[f64]) -> (f64, f64) {
    match block_average(values, values.len()) {
        Ok(b) => (b.mean, b.error),
        Err(_) => (values.iter().sum::<f64>() / values.len() as f64, f64::NAN),
    }
}

/// The correlation coefficient of two runs' displacements over `lag` samples at equal times,
/// averaged over the axes.
fn pair_correlation(a: &[[f64; 3]], b: &[[f64; 3]], lag: usize) -> f64 {
    let n = a.len().min(b.len()) - lag;
    let axis = |k: usize| {
        let da: Vec<f64> = (0..n).map(|t| a[t + lag][k] - a[t][k]).collect();
        let db: Vec<f64> = (0..n).map(|t| b[t + lag][k] - b[t][k]).collect();
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
        let (ma, mb) = (mean(&da), mean(&db));
        let cov: f64 = da.iter().zip(&db).map(|(x, y)| (x - ma) * (y - mb)).sum();
        let (va, vb): (f64, f64) =
            (da.iter().map(|x| (x - ma).powi(2)).sum(), db.iter().map(|y| (y - mb).powi(2)).sum());
        cov / (va * vb).sqrt()
    };
    (0..3).map(axis).sum::<f64>() / 3.0
}

/// A set of runs at one lag: D with both errors, and the largest pair correlation.
struct AtLag {
    d: f64,
    err: f64,
    err_blocks: f64,
    pair_correlation: f64,
}

fn at_lag(runs: &[Run], lag_tau: f64, block_tau: f64) -> AtLag {
    let dt = runs[0].spacing;
    let lag = (lag_tau / dt).round() as usize;
    let block = (block_tau / dt).round() as usize;
    if lag == 0 || ((lag as f64) * dt / lag_tau - 1.0).abs() > 1e-6 || lag >= block {
        common::fail(format!(
            "--lags {lag_tau}: valid are whole multiples of the sample spacing {dt} shorter than --block {block_tau}"
        ));
    }
    let d_at = |r: &[[f64; 3]]| diffusion_at_lag(r, lag, dt).unwrap_or_else(|e| common::fail(e));
    let per_run: Vec<f64> = runs.iter().map(|r| d_at(&r.com)).collect();
    let blocks: Vec<f64> = runs.iter().flat_map(|r| r.com.chunks_exact(block).map(d_at)).collect();
    let (d, err) = mean_error(&per_run);
    let pair_correlation = (0..runs.len())
        .flat_map(|i| (i + 1..runs.len()).map(move |j| (i, j)))
        .map(|(i, j)| pair_correlation(&runs[i].com, &runs[j].com, lag))
        .fold(f64::NAN, f64::max);
    AtLag { d, err, err_blocks: mean_error(&blocks).1, pair_correlation }
}

/// A chain's centre-of-mass D(t) at fixed lags, pooled over runs, against another set.
#[derive(clap::Parser, Debug)]
pub struct Flags {
    /// CSV files of the runs (comma-separated; see the docs)
    #[arg(long, value_name = "FILE", value_delimiter = ',')]
    runs: Vec<String>,
    /// CSV files of the runs to compare with (optional)
    #[arg(long, value_name = "FILE", value_delimiter = ',')]
    against: Vec<String>,
    /// Lags of D(t)
    #[arg(long, value_name = "TAU_LJ", value_delimiter = ',', default_value = "1,5,10,20", value_parser = positive)]
    lags: Vec<f64>,
    /// Block length of the block errors
    #[arg(long, value_name = "TAU_LJ", default_value_t = 500.0, value_parser = positive)]
    block: f64,
    #[command(flatten)]
    output: Output,
}

/// The program (`cargo run --release --bin chain_diffusion -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("chain_diffusion", |f| f.output.clone());
    let (lags, block) = (&f.lags, f.block);
    let load = |list: &[String]| -> Vec<Run> { list.iter().filter(|f| !f.is_empty()).map(|f| read(f)).collect() };
    let (runs, against) = (load(&f.runs), load(&f.against));
    if runs.is_empty() {
        common::fail("--runs: valid is at least one CSV file");
    }
    for set in [&runs, &against] {
        if set.iter().any(|r| (r.spacing / set[0].spacing - 1.0).abs() > 1e-6) {
            common::fail("every run of a set must have the same sample spacing");
        }
    }
    let sets: Vec<(&str, &Vec<Run>)> =
        [("", &runs), ("against_", &against)].into_iter().filter(|(_, s)| !s.is_empty()).collect();
    let results: Vec<Vec<AtLag>> =
        sets.iter().map(|(_, set)| lags.iter().map(|&lag| at_lag(set, lag, block)).collect()).collect();
    let mut table: Vec<Vec<f64>> = lags.iter().map(|&lag| vec![lag]).collect();
    let mut curves = vec![];
    for (&(prefix, set), results) in sets.iter().zip(&results) {
        for (k, (&lag, r)) in lags.iter().zip(results).enumerate() {
            table[k].extend([r.d, r.err, r.err_blocks]);
            summary.report(&format!("{prefix}d_lag_{lag}"), r.d);
            summary.report(&format!("{prefix}d_lag_{lag}_err"), r.err);
            summary.report(&format!("{prefix}d_lag_{lag}_err_blocks"), r.err_blocks);
            summary.report(&format!("{prefix}pair_correlation_lag_{lag}"), r.pair_correlation);
        }
        for (name, values) in [
            ("rg2", set.iter().map(|r| &r.rg2[..]).collect::<Vec<_>>()),
            ("kt", set.iter().map(|r| &r.kt[..]).collect()),
        ] {
            let per_run: Vec<f64> =
                values.iter().filter(|v| !v.is_empty()).map(|v| v.iter().sum::<f64>() / v.len() as f64).collect();
            let (mean, err) = if per_run.is_empty() { (f64::NAN, f64::NAN) } else { mean_error(&per_run) };
            summary.report(&format!("{prefix}{name}"), mean);
            summary.report(&format!("{prefix}{name}_err"), err);
        }
        summary.report(&format!("{prefix}runs"), set.len() as f64);
        let label = if prefix.is_empty() { "--runs" } else { "--against" };
        let band =
            |sign: f64| lags.iter().zip(results).map(|(&l, r)| (l, r.d + sign * r.err.max(r.err_blocks))).collect();
        curves.push(Curve::markers(format!("{label} ({} runs)", set.len()), band(0.0)));
        curves.push(Curve::line(format!("{label} + error"), band(1.0)));
        curves.push(Curve::line(format!("{label} - error"), band(-1.0)));
    }
    if let [mine, other] = &results[..] {
        let sigma = |a: &AtLag| a.err.max(a.err_blocks);
        for ((&lag, a), b) in lags.iter().zip(mine).zip(other) {
            summary.report(
                &format!("difference_sigma_lag_{lag}"),
                (a.d - b.d) / (sigma(a).powi(2) + sigma(b).powi(2)).sqrt(),
            );
        }
    }
    let header = if against.is_empty() {
        "lag,d,d_err,d_err_blocks (tau_LJ, sigma^2/tau_LJ)"
    } else {
        "lag,d,d_err,d_err_blocks,against_d,against_d_err,against_d_err_blocks (tau_LJ, sigma^2/tau_LJ)"
    };
    write_csv(&out.join("chain_diffusion.csv"), header, table);
    plot(
        &out.join("chain_diffusion.png"),
        "Centre-of-mass D(t) = MSD(t) / 6t",
        "lag t (tau_LJ)",
        "D(t) (sigma^2 / tau_LJ)",
        &curves,
        Scale::LogLog,
    );
    summary.write(&out);
}
