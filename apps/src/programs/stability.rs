//! The stability suite: every hard case either runs stably or is refused before step 1 (the
//! full versions of `tests/lbmd/hard_cases.rs` and `coupling_stability.rs`; docs/stability.md).
//!
//! Cases (each `--steps` LB steps, 1e5 by default, unless it is expected to fail), every one
//! checking finiteness, total mass and the conserved momentum against their start:
//! - `viscosity`: nu = 1e-3 and 1e-4 (lambda -1.988, -1.9988), kT = 0 and 1e-5, 8 FDT beads;
//! - `temperature`: kT = 0.25, 0.5 and 1 of the bound `0.25 c_s^2 rho w_min`, 8 FDT beads: the
//!   fraction of negative populations, the smallest density, the per-node kT against the
//!   finite-box equipartition value;
//! - `flow`: a uniform flow at 0.5 and 0.9 of `lattice::flow_limit` with noise and beads, and at
//!   1.3 (set by hand: the step it fails at);
//! - `friction`: a kicked bead at the tightest place at 0.97 and 1.03 of `friction_limit_lattice`, for
//!   m / rho = 0.1 and 10, k = 1, 3, 10, trilinear and pair deposit: the peak `|V| / |V0|`;
//! - `crowd`: 8 beads at one place at 0.97 and 1.03 of their crowd limit;
//! - `boundary`: a thermal bead started on the periodic boundary, counting its crossings;
//! - `chain`: 80 bonded beads wrapped around a 6^3 box, thermal and coupled: the longest bond;
//! - `soak`: a thermal coupled polymer (4 chains of 16 beads in 8^3 nodes) for `--soak-steps`
//!   LB steps (1e6): fluid and bead temperature and the momentum drift against time.
//!
//! Output in `--out`: `stability.csv` (one row per case: `case,parameters,steps,stable,expected,
//! failed_at,mass_drift,momentum_drift,measure,value,value_err`; drifts relative to the fluid
//! mass; stable means no error, mass within 1e-16 per step, momentum within 1e-16 per step of
//! `1 + |P0| / M`),
//! `soak.csv` (`t,kt_fluid,kt_beads,momentum_drift` every 1000 steps), `soak.png` (block means
//! of the temperatures), `soak_momentum.png` (the drift, log scale), and
//! `summary.json` with `cases`, `unexpected` (cases whose outcome was not the expected one: 0),
//! `soak_kt_fluid`, `soak_kt_beads` (means with `_err`, block averages over the soak),
//! `soak_kt_fluid_creep` and `soak_kt_beads_creep` (second half minus first half, in standard
//! errors), `soak_momentum_drift` (the largest), and the parameters.
//!
//! `cargo run --release --bin stability -- --case all`

use crate::common;

use common::flags::{LatticeKind, Run as RunFlags, at_least, parse};
use common::validation::equipartition_factor;
use common::{Curve, Scale, plot, write_csv};
use lbmd::coupling::{Coupling, Deposit, FdtFriction, PlainFriction, Spreading, SubStep, friction_limit_lattice};
use lbmd::lattice::{CollisionParams, D3Q18, D3Q19, Fluid, FluidParams, Lattice, Noise, equilibrium, flow_limit};
use lbmd::observables::{block_average, kinetic_energy_per_node};
use lbmd::particles::{Fene, ForceField, KremerGrest, LennardJones, Particles, SimBox, Topology, self_avoiding_chain};
use lbmd::system::{System, SystemBuilder};
use nalgebra::Vector3;

/// One case's outcome.
struct Row {
    case: &'static str,
    parameters: String,
    steps: u64,
    stable: bool,
    /// Whether that is what the case expects (a scene past a limit is expected to fail).
    expected: bool,
    failed_at: u64,
    mass_drift: f64,
    momentum_drift: f64,
    measure: &'static str,
    value: f64,
    /// Standard error of `value` from block averages (0 where it is not a mean).
    error: f64,
}

/// The run of a scene: how far it got and how much mass and momentum moved.
struct Run {
    steps: u64,
    failed_at: Option<u64>,
    mass_drift: f64,
    momentum_drift: f64,
    /// `1 + |P0| / M`: what the fluid carries, relative to its mass.
    carried: f64,
}

/// Steps `s` for `steps` LB steps, calling `each(s, t)` after every step; stops at the first
/// error. Drifts are relative to the fluid mass.
fn run<L: Lattice>(
    s: &mut System<L, LennardJones, Fene>,
    steps: u64,
    mut each: impl FnMut(&System<L, LennardJones, Fene>, u64),
) -> Run {
    let m0 = s.fluid().map_or(1.0, |f| f.total_mass());
    let p0 = s.total_momentum();
    let (mut mass_drift, mut momentum_drift): (f64, f64) = (0.0, 0.0);
    let carried = 1.0 + p0.norm() / m0;
    let bar = common::progress(steps, L::NAME);
    for t in 1..=steps {
        if s.step().is_err() {
            bar.finish_and_clear();
            return Run { steps, failed_at: Some(t), mass_drift, momentum_drift, carried };
        }
        each(s, t);
        if t % 1000 == 0 || t == steps {
            let m = s.fluid().map_or(m0, |f| f.total_mass());
            mass_drift = mass_drift.max(((m - m0) / m0).abs());
            momentum_drift = momentum_drift.max((s.total_momentum() - p0).norm() / m0);
            let beads = s.particles().map_or(String::new(), |p| format!("bead kT {:.3e}, ", p.temperature()));
            bar.set_position(t);
            bar.set_message(format!("{beads}momentum drift {momentum_drift:.1e}"));
        }
    }
    bar.finish_and_clear();
    Run { steps, failed_at: None, mass_drift, momentum_drift, carried }
}

/// Conserved to round-off, the bound every stable case must meet: the mass to 1e-16 per step
/// (the kernel's rounding moves it by about 5.6e-17 per step, the same with and without noise or
/// beads: docs/stability.md), the momentum to 1e-16 per step of what the fluid carries,
/// `M + |P0|`, both relative to the fluid mass `M`.
fn conserving(r: &Run) -> bool {
    let per_step = 1e-16 * r.steps as f64;
    r.failed_at.is_none() && r.mass_drift < per_step && r.momentum_drift < per_step * r.carried
}

fn row(case: &'static str, parameters: String, r: &Run, expect_stable: bool, measure: &'static str, value: f64) -> Row {
    let stable = conserving(r);
    Row {
        case,
        parameters,
        steps: r.steps,
        stable,
        expected: stable == expect_stable,
        failed_at: r.failed_at.unwrap_or(0),
        mass_drift: r.mass_drift,
        momentum_drift: r.momentum_drift,
        measure,
        value,
        error: 0.0,
    }
}

/// Mean and standard error (20 block averages) of `samples` divided by `scale`.
fn mean_err(samples: &[f64], scale: f64) -> (f64, f64) {
    block_average(samples, 20).map_or((f64::NAN, f64::NAN), |b| (b.mean / scale, b.error / scale))
}

/// `PlainFriction` without the builder's check, to run scenes past the limit.
#[derive(Clone)]
struct Unchecked(PlainFriction);

impl<L: Lattice> Coupling<L> for Unchecked {
    fn couple(&mut self, f: &Fluid<L>, p: &mut Particles, d: &mut Deposit, s: SubStep) -> lbmd::Result<()> {
        self.0.couple(f, p, d, s)
    }
}

/// Eight non-interacting beads of mass 1 spread over an `n^3` box, slowly moving.
fn free_beads(n: usize) -> Particles {
    let mut p = Particles::new(SimBox::cubic(n as f64).unwrap_or_else(|e| common::fail(e)));
    for r in lbmd::mapping::cell_positions(8, [0.0; 3]) {
        let x = Vector3::from(r.map(|f| f * n as f64 * 0.999));
        p.add(x, Vector3::new(1e-3, -2e-3, 5e-4), 1.0, 0).unwrap_or_else(|e| common::fail(e));
    }
    p
}

fn build<L: Lattice>(
    fluid: FluidParams,
    beads: Particles,
    ff: ForceField<LennardJones, Fene>,
    c: impl Coupling<L> + 'static,
    k: u32,
) -> System<L, LennardJones, Fene> {
    SystemBuilder::new()
        .fluid(fluid)
        .beads(beads, ff)
        .coupling(c)
        .substeps(k)
        .build()
        .unwrap_or_else(|e| common::fail(e))
}

/// The per-node kT of the fluid over `kt`.
fn kt_ratio<L: Lattice>(f: &Fluid<L>, kt: f64) -> f64 {
    kinetic_energy_per_node(f).iter().sum::<f64>() / (3.0 * kt)
}

struct Setup {
    steps: u64,
    soak_steps: u64,
    n: usize,
    seed: u64,
}

fn viscosity<L: Lattice>(s: &Setup, rows: &mut Vec<Row>) {
    for nu in [1e-3, 1e-4] {
        for kt in [0.0, 1e-5] {
            let c = CollisionParams::new(-2.0 / (1.0 + 6.0 * nu));
            let fluid = FluidParams::new([s.n; 3], c).with_temperature(kt, Noise::AllModes).with_seed(s.seed);
            let mut sys =
                build::<L>(fluid, free_beads(s.n), ForceField::new(1), FdtFriction::new(0.3, s.seed).unwrap(), 1);
            if kt > 0.0 {
                sys.fluid_mut().unwrap().thermalize(s.seed);
            }
            let mut samples = vec![];
            let r = run(&mut sys, s.steps, |sys, t| {
                if kt > 0.0 && t % 100 == 0 {
                    samples.push(kt_ratio(sys.fluid().unwrap(), kt));
                }
            });
            let ((measure, value), error) = if kt > 0.0 {
                let (mean, err) = mean_err(&samples, equipartition_factor([s.n; 3]));
                (("kt_fluid_over_equipartition", mean), err)
            } else {
                (
                    (
                        "bead_speed_max",
                        sys.particles().unwrap().velocities().iter().map(|v| v.norm()).fold(0.0, f64::max),
                    ),
                    0.0,
                )
            };
            let mut out = row("viscosity", format!("{} nu {nu} kT {kt}", L::NAME), &r, true, measure, value);
            out.error = error;
            rows.push(out);
        }
    }
}

fn temperature<L: Lattice>(s: &Setup, rows: &mut Vec<Row>) {
    let w_min = L::WEIGHTS.iter().copied().fold(f64::INFINITY, f64::min);
    let kt_max = 0.25 * L::CS2 * w_min;
    for fraction in [0.25, 0.5, 1.0] {
        let kt = fraction * kt_max;
        let fluid = FluidParams::new([s.n; 3], CollisionParams::new(-1.5))
            .with_temperature(kt, Noise::AllModes)
            .with_seed(s.seed);
        let mut sys = build::<L>(fluid, free_beads(s.n), ForceField::new(1), FdtFriction::new(0.1, s.seed).unwrap(), 1);
        sys.fluid_mut().unwrap().thermalize(s.seed);
        let (mut negative, mut total, mut min_density, mut samples) = (0usize, 0usize, f64::INFINITY, vec![]);
        let r = run(&mut sys, s.steps, |sys, t| {
            if t % 100 == 0 {
                let f = sys.fluid().unwrap();
                for cell in 0..f.n_nodes() {
                    let p = f.populations(cell);
                    negative += p.as_ref().iter().filter(|&&x| x < 0.0).count();
                    total += p.as_ref().len();
                    min_density = min_density.min(f.density(cell));
                }
                samples.push(kt_ratio(f, kt));
            }
        });
        let parameters = format!("{} kT {kt:.3e} ({fraction} of the bound)", L::NAME);
        rows.push(row(
            "temperature",
            parameters.clone(),
            &r,
            true,
            "negative_population_fraction",
            negative as f64 / total.max(1) as f64,
        ));
        rows.push(row("temperature", parameters.clone(), &r, true, "min_density", min_density));
        let (mean, err) = mean_err(&samples, equipartition_factor([s.n; 3]));
        let mut out = row("temperature", parameters, &r, true, "kt_fluid_over_equipartition", mean);
        out.error = err;
        rows.push(out);
    }
}

fn flow<L: Lattice>(s: &Setup, rows: &mut Vec<Row>) {
    let c = CollisionParams::new(-1.5);
    let limit = flow_limit::<L>(&c).unwrap_or_else(|e| common::fail(e));
    for fraction in [0.5, 0.9, 1.3] {
        let u = fraction * limit;
        let fluid = FluidParams::new([s.n; 3], c).with_temperature(1e-5, Noise::AllModes).with_seed(s.seed);
        let mut beads = free_beads(s.n);
        beads.velocities_mut().iter_mut().for_each(|v| *v = Vector3::new(u, 0.0, 0.0));
        let mut sys = build::<L>(fluid, beads, ForceField::new(1), FdtFriction::new(0.1, s.seed).unwrap(), 1);
        let f = sys.fluid_mut().unwrap();
        if fraction < 1.0 {
            f.set_equilibrium(|_| (1.0, [u, 0.0, 0.0])).unwrap_or_else(|e| common::fail(e));
        } else {
            // Refused by set_equilibrium: set by hand to see what happens.
            let past = equilibrium::<L>(1.0, [u, 0.0, 0.0]);
            (0..f.n_nodes()).for_each(|cell| f.set_populations(cell, &past));
        }
        let r = run(&mut sys, s.steps, |_, _| {});
        let speed = sys.particles().unwrap().velocities().iter().map(|v| v.x).sum::<f64>() / 8.0;
        let parameters =
            format!("{} lambda -1.5, u {fraction} x flow limit {limit:.4} (Mach {:.3})", L::NAME, u / L::CS2.sqrt());
        rows.push(row("flow", parameters, &r, fraction < 1.0, "bead_speed_over_flow", speed / u));
    }
}

/// The peak `|V| / |V0|` of a bead kicked along (1, 1, 1).
fn peak<L: Lattice>(mut sys: System<L, LennardJones, Fene>, steps: u64) -> (Run, f64) {
    let mut peak: f64 = 0.0;
    let r = run(&mut sys, steps, |sys, _| {
        peak = peak.max(sys.particles().unwrap().velocities()[0].norm() / (3f64.sqrt() * 1e-6))
    });
    let peak = if r.failed_at.is_some() { f64::INFINITY } else { peak };
    (r, peak)
}

fn kicked_beads(n: usize, at: [f64; 3], count: usize, m: f64) -> Particles {
    let mut p = Particles::new(SimBox::cubic(n as f64).unwrap());
    let r = Vector3::from(at.map(|f| (n / 2) as f64 + f));
    for _ in 0..count {
        p.add(r, Vector3::repeat(1e-6), m, 0).unwrap();
    }
    p
}

fn friction<L: Lattice>(s: &Setup, rows: &mut Vec<Row>) {
    let rho = 0.85;
    let fluid = FluidParams::new([9; 3], CollisionParams::new(-1.75)).with_density(rho);
    for spreading in [Spreading::Trilinear, Spreading::PairDeposit] {
        for k in [1, 3, 10] {
            for m_over_rho in [0.1, 10.0] {
                let m = m_over_rho * rho;
                let limit = friction_limit_lattice::<L>(&fluid, spreading, m, k).unwrap_or_else(|e| common::fail(e));
                for f in [0.97, 1.03] {
                    let c = Unchecked(PlainFriction::new(f * limit.zeta).unwrap().with_spreading(spreading));
                    let (r, p) = peak(
                        build::<L>(fluid, kicked_beads(9, limit.position, 1, m), ForceField::new(1), c, k),
                        s.steps,
                    );
                    let parameters = format!(
                        "{} {spreading:?} k {k} m/rho {m_over_rho}: {f} x limit {:.4} at {:?}",
                        L::NAME,
                        limit.zeta,
                        limit.position
                    );
                    // Past the limit the bead grows by 1e3 (or the run stops with an error).
                    let grew = p > 1e3 || p.is_nan();
                    let mut out = row("friction", parameters, &r, f < 1.0, "peak_speed_over_kick", p);
                    out.stable = !grew && out.stable;
                    out.expected = out.stable == (f < 1.0);
                    rows.push(out);
                }
            }
        }
    }
    // A crowd: 8 beads at one place have the limit of one bead of 8 m and 8 zeta.
    let limit = friction_limit_lattice::<L>(&fluid, Spreading::Trilinear, 8.0 * rho, 1).unwrap();
    for f in [0.97, 1.03] {
        let c = Unchecked(PlainFriction::new(f * limit.zeta / 8.0).unwrap());
        let (r, p) =
            peak(build::<L>(fluid, kicked_beads(9, limit.position, 8, rho), ForceField::new(1), c, 1), s.steps);
        let mut out = row(
            "crowd",
            format!("{} 8 beads of m = rho: {f} x crowd limit", L::NAME),
            &r,
            f < 1.0,
            "peak_speed_over_kick",
            p,
        );
        out.stable = p <= 1e3 && out.stable;
        out.expected = out.stable == (f < 1.0);
        rows.push(out);
    }
}

fn boundary<L: Lattice>(s: &Setup, rows: &mut Vec<Row>) {
    let kt = 1e-4;
    let mut p = Particles::new(SimBox::cubic(s.n as f64).unwrap());
    p.add(Vector3::new(s.n as f64 - 1e-9, 1e-9, s.n as f64 / 2.0), Vector3::new(1e-2, -1e-2, 0.0), 1.0, 0).unwrap();
    let fluid =
        FluidParams::new([s.n; 3], CollisionParams::new(-1.5)).with_temperature(kt, Noise::AllModes).with_seed(s.seed);
    let mut sys = build::<L>(fluid, p, ForceField::new(1), FdtFriction::new(0.5, s.seed).unwrap(), 1);
    let (mut crossings, mut last) = (0usize, [0i32; 3]);
    let r = run(&mut sys, s.steps, |sys, _| {
        let now = sys.particles().unwrap().images()[0];
        crossings += (0..3).map(|a| (now[a] - last[a]).unsigned_abs() as usize).sum::<usize>();
        last = now;
    });
    rows.push(row(
        "boundary",
        format!("{} thermal bead started on the corner edge", L::NAME),
        &r,
        true,
        "crossings",
        crossings as f64,
    ));
}

/// Kremer-Grest chains (lattice spacing sigma, eps = kT) in a thermal coupled fluid.
fn polymer<L: Lattice>(
    positions: &[Vector3<f64>],
    topology: Topology,
    n: usize,
    kt: f64,
    seed: u64,
    k: u32,
) -> System<L, LennardJones, Fene> {
    let mut beads = Particles::new(SimBox::cubic(n as f64).unwrap());
    for x in positions {
        beads.add(*x, Vector3::zeros(), 1.0, 0).unwrap();
    }
    let ff = ForceField::new(1)
        .with_pair(0, 0, LennardJones::wca(kt, 1.0).unwrap())
        .with_bonds(topology, Fene::new(30.0 * kt, 1.5).unwrap());
    let fluid =
        FluidParams::new([n; 3], CollisionParams::new(-1.5)).with_temperature(kt, Noise::AllModes).with_seed(seed);
    build::<L>(fluid, beads, ff, FdtFriction::new(0.1, seed + 1).unwrap(), k)
}

fn chain<L: Lattice>(s: &Setup, rows: &mut Vec<Row>) {
    let simbox = SimBox::cubic(6.0).unwrap();
    let r =
        self_avoiding_chain(80, 0.97, 1.0, &simbox, Vector3::repeat(3.0), s.seed).unwrap_or_else(|e| common::fail(e));
    let mut sys = polymer::<L>(&r, Topology::linear_chain(0, 80), 6, 1e-4, s.seed, 2);
    let mut longest: f64 = 0.0;
    let run = run(&mut sys, s.steps, |sys, t| {
        if t % 100 == 0 {
            let p = sys.particles().unwrap();
            longest = (1..80).map(|i| (p.unwrapped(i) - p.unwrapped(i - 1)).norm()).fold(longest, f64::max);
        }
    });
    rows.push(row(
        "chain",
        format!("{} 80 beads wrapped around 6^3, k = 2", L::NAME),
        &run,
        true,
        "longest_bond",
        longest,
    ));
}

/// The soak: returns its time series `(t, kt_fluid, kt_beads, momentum_drift)`.
fn soak<L: Lattice>(s: &Setup, rows: &mut Vec<Row>) -> Vec<[f64; 4]> {
    let kt = 1e-4;
    let (melt, ff) = KremerGrest::melt(4, 16, 1.0).unwrap();
    let mut sys = polymer::<L>(melt.positions(), ff.topology().clone(), 8, kt, s.seed, 1);
    let (m0, p0) = (sys.fluid().unwrap().total_mass(), sys.total_momentum());
    let mut series = vec![];
    let r = run(&mut sys, s.soak_steps, |sys, t| {
        if t % 1000 == 0 {
            let drift = (sys.total_momentum() - p0).norm() / m0;
            series.push([
                t as f64,
                kt_ratio(sys.fluid().unwrap(), kt),
                sys.particles().unwrap().temperature() / kt,
                drift,
            ]);
        }
    });
    rows.push(row(
        "soak",
        format!("{} 4 chains of 16 beads in 8^3, kT 1e-4", L::NAME),
        &r,
        true,
        "momentum_drift",
        r.momentum_drift,
    ));
    series
}

fn all<L: Lattice>(s: &Setup, case: &str) -> (Vec<Row>, Vec<[f64; 4]>) {
    let mut rows = vec![];
    let mut series = vec![];
    let pick = |name: &str| case == "all" || case == name;
    let timed = |name: &str, f: &mut dyn FnMut()| {
        if pick(name) {
            let t = std::time::Instant::now();
            f();
            eprintln!("{name}: {:.1} s", t.elapsed().as_secs_f64());
        }
    };
    timed("viscosity", &mut || viscosity::<L>(s, &mut rows));
    timed("temperature", &mut || temperature::<L>(s, &mut rows));
    timed("flow", &mut || flow::<L>(s, &mut rows));
    timed("friction", &mut || friction::<L>(s, &mut rows));
    timed("boundary", &mut || boundary::<L>(s, &mut rows));
    timed("chain", &mut || chain::<L>(s, &mut rows));
    timed("soak", &mut || series = soak::<L>(s, &mut rows));
    (rows, series)
}

/// The stability suite: hard cases run stably or are refused (docs/stability.md).
#[derive(clap::Parser, Debug)]
pub struct Flags {
    /// Velocity set
    #[arg(long, value_enum, default_value_t = LatticeKind::D3q18)]
    lattice: LatticeKind,
    /// The cases run (friction runs with the crowd)
    #[arg(long, default_value = "all", value_parser = ["all", "viscosity", "temperature", "flow", "friction", "boundary", "chain", "soak"])]
    case: String,
    /// LB steps of each case
    #[arg(long, value_name = "LB_STEPS", default_value_t = 100_000, value_parser = at_least::<u64, 1000>)]
    steps: u64,
    /// LB steps of the soak
    #[arg(long, value_name = "LB_STEPS", default_value_t = 1_000_000, value_parser = at_least::<u64, 20_000>)]
    soak_steps: u64,
    /// Cubic box edge of the fluid cases
    #[arg(long, value_name = "NODES", default_value_t = 8, value_parser = at_least::<usize, 4>)]
    grid: usize,
    /// Seed of the noise
    #[arg(long, value_name = "SEED", default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    run: RunFlags,
}

/// The program (`cargo run --release --bin stability -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("stability", |f| f.run.output());
    let (lattice, case, steps, soak_steps, n, seed) =
        (f.lattice, f.case.clone(), f.steps, f.soak_steps, f.grid, f.seed);
    let setup = Setup { steps, soak_steps, n, seed };
    let (rows, series) =
        if lattice == LatticeKind::D3q18 { all::<D3Q18>(&setup, &case) } else { all::<D3Q19>(&setup, &case) };
    let mut text = String::from(
        "case,parameters,steps,stable,expected,failed_at,mass_drift,momentum_drift,measure,value,value_err (drifts relative to the fluid mass; failed_at 0: ran to the end; value_err: block-average standard error, 0 where value is no mean)\n",
    );
    for r in &rows {
        text += &format!(
            "{},\"{}\",{},{},{},{},{:.3e},{:.3e},{},{:.6e},{:.2e}\n",
            r.case,
            r.parameters,
            r.steps,
            r.stable as u8,
            r.expected as u8,
            r.failed_at,
            r.mass_drift,
            r.momentum_drift,
            r.measure,
            r.value,
            r.error
        );
        eprintln!(
            "{:<11} {:<70} stable {} expected {} failed_at {:>6} {} = {:.4e}",
            r.case, r.parameters, r.stable, r.expected, r.failed_at, r.measure, r.value
        );
    }
    std::fs::write(out.join("stability.csv"), text).unwrap_or_else(|e| common::fail(e));
    summary.report("cases", rows.len() as f64);
    summary.report("unexpected", rows.iter().filter(|r| !r.expected).count() as f64);
    if !series.is_empty() {
        write_csv(
            &out.join("soak.csv"),
            "t,kt_fluid,kt_beads,momentum_drift (t in LB steps; temperatures over the fluid kT; drift |P - P0| / M)",
            series.iter().map(|r| r.to_vec()),
        );
        // Means of 50 consecutive blocks, so that a creep would show above the fluctuations.
        let len = (series.len() / 50).max(1);
        let blocks = |i: usize| -> Vec<(f64, f64)> {
            series
                .chunks(len)
                .map(|c| (c[c.len() / 2][0], c.iter().map(|r| r[i]).sum::<f64>() / c.len() as f64))
                .collect()
        };
        plot(
            &out.join("soak.png"),
            &format!("Soak: thermal coupled polymer, {lattice}, 4 x 16 beads in 8^3 (block means)"),
            "t (LB steps)",
            "kT / kT_fluid",
            &[Curve::line("fluid, per node", blocks(1)), Curve::line("beads", blocks(2))],
            Scale::Linear,
        );
        plot(
            &out.join("soak_momentum.png"),
            &format!("Soak: total momentum drift, {lattice}"),
            "t (LB steps)",
            "|P(t) - P(0)| / M",
            &[Curve::line("momentum drift", series.iter().map(|r| (r[0], r[3])).collect())],
            Scale::LogY,
        );
        for (name, i) in [("soak_kt_fluid", 1), ("soak_kt_beads", 2)] {
            let x: Vec<f64> = series.iter().map(|r| r[i]).collect();
            let all = block_average(&x, 20).unwrap_or_else(|e| common::fail(e));
            let (a, b) = x.split_at(x.len() / 2);
            let (a, b) = (block_average(a, 10).unwrap(), block_average(b, 10).unwrap());
            summary.report(name, all.mean);
            summary.report(&format!("{name}_err"), all.error);
            summary.report(&format!("{name}_creep"), (b.mean - a.mean) / (a.error.powi(2) + b.error.powi(2)).sqrt());
        }
        summary.report("soak_momentum_drift", series.iter().map(|r| r[3]).fold(0.0, f64::max));
    }
    summary.write(&out);
}
