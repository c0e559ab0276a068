//! The programs' common interface: their flags ([`flags`]: one meaning and one unit per name,
//! `--help` with units), and the outputs every run writes into `--out`: CSV series, a PNG plot
//! and `summary.json`.

pub mod flags;
pub mod lammps;

pub use crate::validation;

use std::collections::BTreeMap;
use std::fmt::Display;
use std::path::Path;

use indicatif::{ProgressBar, ProgressStyle};
use plotters::prelude::*;
use serde_json::{Value, json};

/// What a run writes into `summary.json`: every flag's value (`param_NAME`) and the run's
/// headline numbers.
pub struct Summary {
    entries: BTreeMap<String, Value>,
}

impl Summary {
    /// A summary holding `parameters`.
    fn of(parameters: Vec<(String, Value)>) -> Self {
        Summary { entries: parameters.into_iter().collect() }
    }

    /// Adds a headline number.
    pub fn report(&mut self, key: &str, value: f64) {
        self.entries.insert(key.to_string(), json!(value));
    }

    /// Adds a headline text (a fingerprint, a name).
    pub fn note(&mut self, key: &str, text: String) {
        self.entries.insert(key.to_string(), json!(text));
    }

    /// Writes `summary.json` into `out` and prints it.
    pub fn write(&self, out: &Path) {
        let text = serde_json::to_string_pretty(&self.entries).expect("plain numbers and strings");
        std::fs::write(out.join("summary.json"), &text).unwrap_or_else(|e| fail(format!("summary.json: {e}")));
        println!("{text}");
    }
}

/// A progress bar on stderr for `total` steps of `what`, with the elapsed time, the ETA and a
/// message the run updates (temperature, momentum drift); hidden when stderr is not a terminal.
pub fn progress(total: u64, what: &str) -> ProgressBar {
    let style = ProgressStyle::with_template("{prefix:>12} [{bar:30}] {pos}/{len} {elapsed} ETA {eta} {msg}")
        .expect("a valid template")
        .progress_chars("=> ");
    let bar = ProgressBar::new(total).with_style(style);
    bar.set_prefix(what.to_string());
    *BAR.lock().unwrap_or_else(|e| e.into_inner()) = Some(bar.clone());
    bar
}

/// The progress bar on screen, which log lines print above.
static BAR: std::sync::Mutex<Option<ProgressBar>> = std::sync::Mutex::new(None);

/// The library's `log` messages on stderr, above the progress bar: `LBMD_LOG` = `error`, `warn`,
/// `info` (the default), `debug` or `trace`.
struct Logger;

impl log::Log for Logger {
    fn enabled(&self, metadata: &log::Metadata) -> bool {
        metadata.level() <= log::max_level()
    }
    fn log(&self, record: &log::Record) {
        if self.enabled(record.metadata()) {
            let line = format!("[{}] {}", record.level(), record.args());
            match BAR.lock().unwrap_or_else(|e| e.into_inner()).as_ref() {
                Some(bar) if !bar.is_finished() => bar.suspend(|| eprintln!("{line}")),
                _ => eprintln!("{line}"),
            }
        }
    }
    fn flush(&self) {}
}

fn install_logger() {
    let level = std::env::var("LBMD_LOG").ok().and_then(|l| l.parse().ok()).unwrap_or(log::LevelFilter::Info);
    if log::set_logger(&Logger).is_ok() {
        log::set_max_level(level);
    }
}

/// Prints `msg` and exits with status 2.
pub fn fail(msg: impl Display) -> ! {
    eprintln!("error: {msg}");
    std::process::exit(2)
}

/// Runs `program` on the ranks of this MPI job (built with the `mpi` feature and started under
/// `mpirun`; MPI is finalised when it returns), or on one process.
pub fn on_ranks(program: impl FnOnce(lbmd::ranks::Ranks)) {
    #[cfg(feature = "mpi")]
    {
        let mpi = lbmd::ranks::Mpi::init().unwrap_or_else(|e| fail(e));
        program(mpi.world());
    }
    #[cfg(not(feature = "mpi"))]
    program(lbmd::ranks::Ranks::single());
}

/// Writes a CSV file: a header naming columns and units, then one row per entry.
pub fn write_csv(path: &Path, header: &str, rows: impl IntoIterator<Item = Vec<f64>>) {
    let mut s = String::from(header);
    s.push('\n');
    for r in rows {
        let cells: Vec<String> = r.iter().map(|v| format!("{v:.10e}")).collect();
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    std::fs::write(path, s).unwrap_or_else(|e| fail(format!("{}: {e}", path.display())));
}

/// One curve of a plot: a name, points, and whether to draw it as a line or as markers.
pub struct Curve {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub markers: bool,
}

impl Curve {
    pub fn line(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Curve { name: name.into(), points, markers: false }
    }
    pub fn markers(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Curve { name: name.into(), points, markers: true }
    }
}

/// The axes of a plot; on a logarithmic axis non-positive values are left out.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Linear,
    LogY,
    LogLog,
}

/// Median, min and max wall seconds of `f` timed `n` times.
pub fn timed(n: usize, mut f: impl FnMut()) -> [f64; 3] {
    let mut t: Vec<f64> = (0..n)
        .map(|_| {
            let start = std::time::Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    [t[n / 2], t[0], t[n - 1]]
}

/// Draws `curves` into a PNG with axis labels and `scale`.
pub fn plot(path: &Path, title: &str, x_label: &str, y_label: &str, curves: &[Curve], scale: Scale) {
    let (log_x, log_y) = (scale == Scale::LogLog, scale != Scale::Linear);
    static FONT: std::sync::Once = std::sync::Once::new();
    FONT.call_once(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, include_bytes!("assets/DejaVuSans.ttf"))
            .unwrap_or_else(|_| fail("bundled font unreadable"));
    });
    let pts = || {
        curves
            .iter()
            .flat_map(|c| c.points.iter())
            .filter(move |p| p.0.is_finite() && p.1.is_finite() && (!log_y || p.1 > 0.0) && (!log_x || p.0 > 0.0))
    };
    let (x0, x1) = pts().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (y0, y1) = pts().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let pad = |a: f64, b: f64| if b > a { (b - a) * 0.05 } else { a.abs().max(1.0) * 0.05 };
    let (x0, x1) = if log_x { (x0 * 0.8, x1 * 1.25) } else { (x0 - pad(x0, x1), x1 + pad(x0, x1)) };
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).expect("draw");
    let mut b = ChartBuilder::on(&root);
    b.caption(title, ("sans-serif", 22)).margin(15).x_label_area_size(45).y_label_area_size(80);
    let colors = [BLUE, RED, BLACK, GREEN, MAGENTA, CYAN];
    macro_rules! draw {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .label_style(("sans-serif", 15))
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .draw()
                .expect("draw");
            for (i, c) in curves.iter().enumerate() {
                let color = colors[i % colors.len()];
                let data: Vec<(f64, f64)> = c
                    .points
                    .iter()
                    .copied()
                    .filter(|p| p.0.is_finite() && p.1.is_finite() && (!log_y || p.1 > 0.0) && (!log_x || p.0 > 0.0))
                    .collect();
                if c.markers {
                    chart
                        .draw_series(data.iter().map(|&p| Circle::new(p, 3, color.filled())))
                        .expect("draw")
                        .label(&c.name)
                        .legend(move |(x, y)| Circle::new((x + 10, y), 3, color.filled()));
                } else {
                    chart
                        .draw_series(LineSeries::new(data, color.stroke_width(2)))
                        .expect("draw")
                        .label(&c.name)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
                }
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 15))
                .draw()
                .expect("draw");
        }};
    }
    if log_x {
        draw!(b.build_cartesian_2d((x0..x1).log_scale(), (y0 * 0.8..y1 * 1.25).log_scale()).expect("axes"));
    } else if log_y {
        draw!(b.build_cartesian_2d(x0..x1, (y0 * 0.8..y1 * 1.25).log_scale()).expect("axes"));
    } else {
        let (y0, y1) = (y0 - pad(y0, y1), y1 + pad(y0, y1));
        draw!(b.build_cartesian_2d(x0..x1, y0..y1).expect("axes"));
    }
    root.present().unwrap_or_else(|e| fail(format!("{}: {e}", path.display())));
}

/// A short tick label: plain for moderate values, scientific otherwise.
fn tick(v: f64) -> String {
    let a = v.abs();
    if a < 1e-12 {
        return "0".into();
    }
    if a == 0.0 || (1e-2..1e4).contains(&a) { format!("{}", (v * 1e3).round() / 1e3) } else { format!("{v:.1e}") }
}

/// A chain's longest relaxation time: where the autocorrelation of its end-to-end vector,
/// `<R(t) . R(t + lag)> / <R^2>` averaged over the chains' series `ends` (samples `dt` apart),
/// falls to 1/e (linear between samples); NaN if it does not within half the series.
pub fn end_to_end_relaxation(ends: &[Vec<lbmd::nalgebra::Vector3<f64>>], dt: f64) -> f64 {
    let total = ends.iter().map(Vec::len).sum::<usize>();
    let norm: f64 = ends.iter().flatten().map(|e| e.norm_squared()).sum::<f64>() / total as f64;
    let lags = ends.iter().map(Vec::len).min().unwrap_or(0) / 2;
    let acf: Vec<f64> = (0..lags)
        .map(|lag| {
            let (mut sum, mut n) = (0.0, 0.0);
            for e in ends {
                for t in 0..e.len() - lag {
                    sum += e[t].dot(&e[t + lag]);
                    n += 1.0;
                }
            }
            sum / n / norm
        })
        .collect();
    let target = (-1f64).exp();
    acf.windows(2)
        .position(|w| w[1] < target)
        .map(|i| dt * (i as f64 + (acf[i] - target) / (acf[i] - acf[i + 1])))
        .unwrap_or(f64::NAN)
}

/// The `main` of a program whose flags `Flags` have `lattice` and `output` and whose body is
/// `run::<L>(&Flags, out, &mut Summary)`, generic over the velocity set: parses the flags, runs
/// the body on the chosen lattice, and writes `summary.json`.
macro_rules! main_on_lattice {
    ($program:literal) => {
        #[doc = concat!("The program (`cargo run --release --bin ", $program, " -- --help`).")]
        pub fn main() {
            let (f, out, mut summary) = common::flags::parse::<Flags>($program, |f| f.output.clone());
            match f.lattice {
                common::flags::LatticeKind::D3q18 => run::<lbmd::lattice::D3Q18>(&f, &out, &mut summary),
                common::flags::LatticeKind::D3q19 => run::<lbmd::lattice::D3Q19>(&f, &out, &mut summary),
            }
            summary.write(&out);
        }
    };
}
pub(crate) use main_on_lattice;
