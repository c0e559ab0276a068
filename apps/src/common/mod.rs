//! The programs' common interface: shared flag names with the paper's
//! defaults, `--help` with units, and the outputs every run writes into `--out`: CSV series,
//! a PNG plot and `summary.json`.

#![allow(dead_code)] // each example uses the part it needs

pub mod lammps;

pub use crate::validation;

use std::collections::BTreeMap;
use std::fmt::Display;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use crate::validation::{Friction, ThermalBeads};
use clap::parser::ValueSource;
use clap::{Arg, Command};
use indicatif::{ProgressBar, ProgressStyle};
use lbmd::coupling::{Spreading, Update};
use lbmd::lattice::{CollisionParams, FluidParams, Noise};
use plotters::prelude::*;
use serde_json::{Value, json};

/// Command-line flags `--name value`, parsed by clap: each `get` declares one (with its
/// documentation, default and range for `--help`) and reads it at once, so that later flags can
/// depend on earlier ones; [`Args::finish`] parses strictly (unknown flags, `--help`).
pub struct Args {
    argv: Vec<String>,
    command: Command,
    /// Each flag read so far and the value given on the command line, if any (checked against
    /// clap's strict parse in `finish`).
    read: Vec<(String, Option<String>)>,
    summary: BTreeMap<String, Value>,
}

impl Args {
    /// Reads `std::env::args()`; `about` is the first line of `--help`.
    pub fn parse(about: &'static str) -> Self {
        install_logger();
        let command = Command::new("example").about(about).args_override_self(true);
        Args { argv: std::env::args().collect(), command, read: vec![], summary: BTreeMap::new() }
    }

    /// Flag `--name` (default `default`), documented as `doc`; recorded in `summary.json`.
    pub fn get<T: FromStr + Display + Clone>(&mut self, name: &str, default: T, doc: &str) -> T
    where
        T::Err: Display,
    {
        let arg = Arg::new(name.to_string())
            .long(name.to_string())
            .value_name("VALUE")
            .help(doc.to_string())
            .default_value(default.to_string())
            .allow_negative_numbers(true);
        self.command = std::mem::replace(&mut self.command, Command::new("example")).arg(arg);
        // The value given now (later flags are not declared yet); clap's strict parse in `finish`
        // checks it.
        let given = self.given(name);
        self.read.push((name.to_string(), given.clone()));
        let v = match given {
            Some(s) => s.parse().unwrap_or_else(|e| fail(format!("--{name} {s:?}: {e}"))),
            None => default,
        };
        let shown = v.to_string();
        self.summary.insert(
            format!("param_{}", name.replace('-', "_")),
            shown.parse::<f64>().map_or(json!(shown), |x| json!(x)),
        );
        v
    }

    /// The last value given for `--name` (as `--name value` or `--name=value`).
    fn given(&self, name: &str) -> Option<String> {
        let (flag, joined) = (format!("--{name}"), format!("--{name}="));
        let mut found = None;
        let mut it = self.argv.iter().skip(1);
        while let Some(a) = it.next() {
            if *a == flag {
                found = it.next().cloned();
            } else if let Some(v) = a.strip_prefix(&joined) {
                found = Some(v.to_string());
            }
        }
        found
    }

    /// A numeric flag that must lie in `valid` (described as `range`, shown in `--help` and in
    /// the error): every flag gets a checked range, so that no run starts on nonsense.
    fn checked<T: FromStr + Display + Clone>(
        &mut self,
        name: &str,
        default: T,
        valid: impl Fn(f64) -> bool,
        range: String,
        doc: &str,
    ) -> T
    where
        T::Err: Display,
    {
        let v = self.get(name, default, &format!("{doc}; valid: {range}"));
        let x: f64 = v.to_string().parse().unwrap_or(f64::NAN);
        if !valid(x) {
            fail(format!("--{name} {v}: valid is {range}"));
        }
        v
    }

    /// A flag `> 0` and finite.
    pub fn positive<T: FromStr + Display + Clone>(&mut self, name: &str, default: T, doc: &str) -> T
    where
        T::Err: Display,
    {
        self.checked(name, default, |x| x > 0.0 && x.is_finite(), "> 0".into(), doc)
    }

    /// A flag `>= 0` and finite.
    pub fn non_negative<T: FromStr + Display + Clone>(&mut self, name: &str, default: T, doc: &str) -> T
    where
        T::Err: Display,
    {
        self.checked(name, default, |x| x >= 0.0 && x.is_finite(), ">= 0".into(), doc)
    }

    /// A whole-number flag `>= min`.
    pub fn at_least<T: FromStr + Display + Clone>(&mut self, name: &str, default: T, min: u64, doc: &str) -> T
    where
        T::Err: Display,
    {
        self.checked(name, default, |x| x >= min as f64, format!(">= {min}"), doc)
    }

    /// A whole-number flag in `min..=max`.
    pub fn in_range<T: FromStr + Display + Clone>(
        &mut self,
        name: &str,
        default: T,
        (min, max): (u64, u64),
        doc: &str,
    ) -> T
    where
        T::Err: Display,
    {
        self.checked(name, default, |x| x >= min as f64 && x <= max as f64, format!("{min} to {max}"), doc)
    }

    /// A flag in the open interval `(lo, hi)`.
    pub fn open(&mut self, name: &str, default: f64, (lo, hi): (f64, f64), doc: &str) -> f64 {
        self.checked(name, default, |x| x > lo && x < hi, format!("{lo} < {name} < {hi}"), doc)
    }

    /// A non-empty comma-separated list of numbers, each `> 0`.
    pub fn positive_list(&mut self, name: &str, default: &str, doc: &str) -> Vec<f64> {
        let v = self.list(name, default, &format!("{doc}; valid: one or more numbers > 0"));
        if v.is_empty() || v.iter().any(|x| !(*x > 0.0 && x.is_finite())) {
            fail(format!("--{name} {v:?}: valid is one or more numbers > 0, comma-separated"));
        }
        v
    }

    /// A position inside a lattice cell: three fractions, each in `[0, 1)`.
    pub fn cell_fractions(&mut self, name: &str, default: &str, doc: &str) -> [f64; 3] {
        let v = self.list(name, default, &format!("{doc}; valid: three fractions in [0, 1)"));
        match v[..] {
            [x, y, z] if v.iter().all(|f| (0.0..1.0).contains(f)) => [x, y, z],
            _ => {
                fail(format!("--{name} {v:?}: valid is three fractions of the cell edge in [0, 1), e.g. 0.3,0.6,0.45"))
            }
        }
    }

    /// The shared `--lattice` (default D3Q18, the paper's).
    pub fn lattice(&mut self) -> String {
        self.lattice_default("d3q18")
    }

    /// The shared `--lattice` with another default.
    pub fn lattice_default(&mut self, default: &str) -> String {
        let l = self.get("lattice", default.to_string(), "d3q18 | d3q19");
        if l != "d3q18" && l != "d3q19" {
            fail(format!("--lattice {l}: valid are d3q18, d3q19"));
        }
        l
    }

    /// The shared collision flags `--lambda`, `--lambda-bulk`, `--lambda-ghost`.
    pub fn collision(&mut self, lambda: f64) -> CollisionParams {
        let l = self.open("lambda", lambda, (-2.0, 0.0), "shear eigenvalue (nu = -(2/lambda + 1)/6, eq. 3)");
        let b = self.open("lambda-bulk", -1.0, (-2.0, 0.0), "bulk eigenvalue");
        let g = self.open("lambda-ghost", -1.0, (-2.0, 0.0), "kinetic (ghost) mode eigenvalue");
        CollisionParams::new(l).with_bulk(b).with_ghosts(g, g)
    }

    /// The shared `--noise`.
    pub fn noise(&mut self, default: &str) -> Noise {
        match self.get("noise", default.to_string(), "none | stress (AD98 eqs. 4-7) | all-modes").as_str() {
            "none" => Noise::None,
            "stress" => Noise::Stress,
            "all-modes" => Noise::AllModes,
            other => fail(format!("--noise {other}: valid are none, stress, all-modes")),
        }
    }

    /// The shared `--deposit` (how the bead's reaction reaches the fluid).
    pub fn spreading(&mut self) -> Spreading {
        match self.get("deposit", "trilinear".to_string(), "trilinear | pair (AD98 eq. 11)").as_str() {
            "trilinear" => Spreading::Trilinear,
            "pair" => Spreading::PairDeposit,
            other => fail(format!("--deposit {other}: valid are trilinear, pair")),
        }
    }

    /// The flags of a thermal-bead scene (`lbmd::validation::thermal_beads`, AD98 section 3.2)
    /// with the paper's defaults: returns the lattice name and the scene (no VACF).
    pub fn thermal_beads(&mut self, coupling: &str, steps: usize) -> (String, ThermalBeads) {
        let lattice = self.lattice();
        let c = self.collision(-1.75);
        let noise = self.noise("all-modes");
        let rho: f64 = self.positive("rho", 0.85, "fluid density (mass per node)");
        let kt: f64 = self.positive("kt", 1e-5, "fluid temperature k_B T (lattice units)");
        let l: usize = self.at_least("box", 8, 3, "cubic box edge (nodes)");
        let beads: usize = self.at_least("beads", 8, 1, "number of (non-interacting) beads");
        let mass: f64 = self.positive("mass", 1.0, "bead mass");
        let friction =
            match self.get("coupling", coupling.to_string(), "plain (eqs. 9-10) | fdt (eqs. 17, 20)").as_str() {
                "plain" => Friction::Plain,
                "fdt" => Friction::Fdt,
                other => fail(format!("--coupling {other}: valid are plain, fdt")),
            };
        let zeta: f64 = self.positive("zeta", 0.1, "bare friction (mass per LB step)");
        let spreading = self.spreading();
        let update = self.update();
        let substeps: u32 = self.at_least("substeps", 1, 1, "MD sub-steps per LB step (tau = k dt)");
        let blocks: usize = self.at_least("blocks", 20, 2, "blocks of the block average");
        let steps: usize = self.at_least("steps", steps, 2 * blocks as u64, "LB steps measured (>= 2 per block)");
        let equilibration: u64 = self.non_negative("equilibration", 2000, "LB steps before measuring");
        let seed: u64 = self.get("seed", 1, "noise seed");
        let fluid = FluidParams::new([l; 3], c).with_density(rho).with_temperature(kt, noise).with_seed(seed);
        let scene = ThermalBeads {
            fluid,
            beads,
            mass,
            friction,
            zeta,
            spreading,
            update,
            substeps,
            equilibration,
            steps,
            vacf_lags: 0,
            blocks,
            seed,
        };
        (lattice, scene)
    }

    /// The shared `--update` (the friction's time discretisation).
    pub fn update(&mut self) -> Update {
        match self
            .get(
                "update",
                "explicit".to_string(),
                "explicit (AD98) | midpoint (exact FDT of the half-step velocity, any k)",
            )
            .as_str()
        {
            "explicit" => Update::Explicit,
            "midpoint" => Update::Midpoint,
            other => fail(format!("--update {other}: valid are explicit, midpoint")),
        }
    }

    /// A comma-separated list flag, for example `--zeta-list 0.01,0.1`.
    pub fn list(&mut self, name: &str, default: &str, doc: &str) -> Vec<f64> {
        let s: String = self.get(name, default.to_string(), doc);
        s.split(',')
            .filter(|x| !x.trim().is_empty())
            .map(|x| x.trim().parse().unwrap_or_else(|e| fail(format!("--{name} {x:?}: {e}"))))
            .collect()
    }

    /// The shared `--threads` (0: all cores); sets up the thread pool with the main thread as
    /// one of its workers, so that a step works on the calling thread instead of waking the
    /// pool and waiting (docs/performance.md, "Large LB time steps").
    pub fn threads(&mut self) {
        let n: usize = self.get("threads", 0, "worker threads (0: one per core)");
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .use_current_thread()
            .build_global()
            .expect("thread pool set up once");
    }

    /// Ends parsing: prints `--help` and exits, or refuses unknown flags (clap's messages, exit
    /// status 2); returns `--out` (created).
    pub fn finish(&mut self, example: &str) -> PathBuf {
        let out: String = self.get("out", format!("out/{example}"), "output folder (CSV, PNG, summary.json)");
        let command =
            self.command.clone().name(example.to_string()).bin_name(format!("cargo run --release --bin {example} --"));
        let matches = command.try_get_matches_from(&self.argv).unwrap_or_else(|e| e.exit());
        for (name, given) in &self.read {
            let parsed = (matches.value_source(name) == Some(ValueSource::CommandLine))
                .then(|| matches.get_one::<String>(name).cloned())
                .flatten();
            if parsed != *given {
                fail(format!("--{name}: read as {given:?} but parsed as {parsed:?}; give it as --{name} VALUE"));
            }
        }
        let out = PathBuf::from(out);
        std::fs::create_dir_all(&out).unwrap_or_else(|e| fail(format!("cannot create {}: {e}", out.display())));
        out
    }

    /// Adds a headline number to `summary.json`.
    pub fn report(&mut self, key: &str, value: f64) {
        self.summary.insert(key.to_string(), json!(value));
    }

    /// Writes `summary.json` (parameters and headline numbers) and prints it.
    pub fn write_summary(&self, out: &Path) {
        let text = serde_json::to_string_pretty(&self.summary).expect("plain numbers and strings");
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
