//! The programs' flags, parsed by clap's derive: the groups several programs share, the value
//! parsers that check each range, and [`parse`], which every program's `main` starts with.
//!
//! Each flag name has one meaning and one unit in every program, and its value name in
//! `--help` is that unit (`--zeta <M/TAU_LJ>`; `apps/tests/example_flags.rs` checks it across
//! all programs). The units are the scene's Lennard-Jones units (sigma, m, epsilon, tau_LJ)
//! where a program builds a `Scene`; a program in lattice units (spacing `a`, LB step `tau`,
//! mass `mu` of the populations: AD98's figures) names its physical flags with `-lattice`
//! (`--zeta-lattice <MU/TAU>`). Node counts are `--grid` (nodes), lengths `--box` (sigma); LB
//! steps are `--steps`, `--every`, `--warmup`, MD steps `--md-steps`, `--md-every`,
//! `--md-warmup`.

use std::fmt::Display;
use std::path::PathBuf;
use std::str::FromStr;

use clap::{ArgMatches, Command, ValueEnum};
use lbmd::coupling::{Spreading, Update};
use lbmd::lattice::{CollisionParams, FluidParams, Noise};
use serde_json::{Value, json};

use crate::validation::{Friction, ThermalBeads};

use super::{Summary, fail, install_logger};

/// Parses the command line into the program's flags `F` (clap's messages and exit status 2 on
/// an unknown flag or a value out of range; `--help` prints and exits), and returns them with
/// the output folder (`--out`, default `out/PROGRAM`, created) and a [`Summary`] holding every
/// flag's value as `param_NAME`.
pub fn parse<F: clap::Parser>(program: &str, output: impl Fn(&F) -> Output) -> (F, PathBuf, Summary) {
    install_logger();
    // A negative number is a value (`--rho-lattice -1` is refused by its range, not read as a
    // flag `-1`; clap's test is digits and a point, so `-1e-5` still reads as a flag). Not every
    // value that starts with '-': a flag given without its value would swallow the next flag.
    let mut command = F::command()
        .name(program.to_string())
        .bin_name(format!("cargo run --release --bin {program} --"))
        .mut_args(|arg| arg.allow_negative_numbers(true));
    let matches = command.try_get_matches_from_mut(std::env::args_os()).unwrap_or_else(|e| e.exit());
    let flags = F::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    let summary = Summary::of(parameters(&command, &matches));
    let o = output(&flags);
    if let Some(n) = o.threads {
        threads(n);
    }
    let out = o.out.clone().unwrap_or_else(|| PathBuf::from(format!("out/{program}")));
    std::fs::create_dir_all(&out).unwrap_or_else(|e| fail(format!("cannot create {}: {e}", out.display())));
    (flags, out, summary)
}

/// Every flag's value (given or default) as `param_NAME`: a number where it reads as one, else
/// the text; a list as its comma-separated text.
fn parameters(command: &Command, matches: &ArgMatches) -> Vec<(String, Value)> {
    command
        .get_arguments()
        .filter_map(|arg| {
            let id = arg.get_id().as_str();
            let raw = matches.get_raw(id)?;
            let text = raw.map(|v| v.to_string_lossy().into_owned()).collect::<Vec<_>>().join(",");
            let value = text.parse::<f64>().map_or(json!(text), |x| json!(x));
            Some((format!("param_{}", id.replace('-', "_")), value))
        })
        .collect()
}

/// Sets up the thread pool with the main thread as one of its workers, so that a step works on
/// the calling thread instead of waking the pool and waiting (docs/performance.md, "Large LB
/// time steps"); 0: one per core.
fn threads(n: usize) {
    if n > 0 {
        lbmd::execution::check_threads(n).unwrap_or_else(|e| fail(format!("--threads {n}: {e}")));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .use_current_thread()
        .build_global()
        .unwrap_or_else(|e| fail(format!("--threads {n}: {e}")));
}

/// `--threads` and `--out`, in every program that simulates.
#[derive(clap::Args, Debug, Clone)]
pub struct Run {
    /// Worker threads (0: one per core)
    #[arg(long, value_name = "COUNT", default_value_t = 0)]
    threads: usize,
    #[command(flatten)]
    output: Output,
}

impl Run {
    /// The output settings, with the thread count.
    pub fn output(&self) -> Output {
        Output { threads: Some(self.threads), ..self.output.clone() }
    }
}

/// `--out`, in every program (with the thread count of [`Run`], if the program has one).
#[derive(clap::Args, Debug, Clone)]
pub struct Output {
    /// Output folder (CSV, PNG, summary.json); default out/PROGRAM
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[arg(skip)]
    threads: Option<usize>,
}

/// `--rank-grid`, in the programs that run under `mpirun`: how the fluid is cut over the ranks.
#[derive(clap::Args, Debug, Clone)]
pub struct RankGrid {
    /// Grid of MPI ranks, 1xPYxPZ (default: the one of least halo per rank, slabs of z planes on a tie)
    #[arg(long, value_name = "1xPYxPZ", value_parser = from_str_grid)]
    rank_grid: Option<[usize; 3]>,
}

impl RankGrid {
    /// `ranks` on the grid asked for, if any (refused, ending the program, where it does not
    /// fit the rank count).
    pub fn apply(&self, ranks: lbmd::ranks::Ranks) -> lbmd::ranks::Ranks {
        match self.rank_grid {
            Some(g) => ranks.with_grid(g).unwrap_or_else(|e| fail(format!("--rank-grid: {e}"))),
            None => ranks,
        }
    }
}

fn from_str_grid(text: &str) -> Result<[usize; 3], String> {
    lbmd::ranks::parse_grid(text).map_err(|e| e.to_string())
}

/// What moves the beads of a flow program: the fluid, or a Langevin friction towards the
/// imposed flow (the control without hydrodynamic interactions).
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolventKind {
    /// The thermal lattice-Boltzmann fluid (hydrodynamic interactions)
    Lb,
    /// A Langevin friction towards the imposed flow (no hydrodynamic interactions)
    Langevin,
}

/// The velocity set.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum LatticeKind {
    /// The paper's 18 velocities
    D3q18,
    /// 19 velocities (with the rest population)
    D3q19,
}

impl Display for LatticeKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            LatticeKind::D3q18 => "d3q18",
            LatticeKind::D3q19 => "d3q19",
        })
    }
}

/// `--lattice` and the collision eigenvalues (AD98 eq. 3), in the lattice-unit programs.
#[derive(clap::Args, Debug, Clone)]
pub struct Collision {
    /// Velocity set
    #[arg(long, value_enum, default_value_t = LatticeKind::D3q18)]
    pub lattice: LatticeKind,
    /// Shear eigenvalue (nu = -(2/lambda + 1)/6, AD98 eq. 3); -2 < lambda < 0
    #[arg(long, value_name = "EIGENVALUE", default_value_t = -1.75, value_parser = eigenvalue, allow_negative_numbers = true)]
    pub lambda: f64,
    /// Bulk eigenvalue; -2 < lambda-bulk < 0
    #[arg(long, value_name = "EIGENVALUE", default_value_t = -1.0, value_parser = eigenvalue, allow_negative_numbers = true)]
    pub lambda_bulk: f64,
    /// Kinetic (ghost) mode eigenvalue; -2 < lambda-ghost < 0
    #[arg(long, value_name = "EIGENVALUE", default_value_t = -1.0, value_parser = eigenvalue, allow_negative_numbers = true)]
    pub lambda_ghost: f64,
}

impl Collision {
    /// The collision operator of these flags.
    pub fn params(&self) -> CollisionParams {
        CollisionParams::new(self.lambda).with_bulk(self.lambda_bulk).with_ghosts(self.lambda_ghost, self.lambda_ghost)
    }
}

/// A fluid in lattice units: `--lattice`, the eigenvalues and `--rho-lattice`.
#[derive(clap::Args, Debug, Clone)]
pub struct LatticeFluid {
    #[command(flatten)]
    pub collision: Collision,
    /// Fluid density
    #[arg(long, value_name = "MU/A^3", default_value_t = 0.85, value_parser = positive)]
    pub rho_lattice: f64,
}

impl LatticeFluid {
    /// A deterministic fluid of these flags in a cubic box of `grid` nodes.
    pub fn params(&self, grid: usize) -> FluidParams {
        FluidParams::new([grid; 3], self.collision.params()).with_density(self.rho_lattice)
    }
}

/// The solvent of a scene in Lennard-Jones units: `--rho`, `--nu`, `--kt` (AD99's defaults).
#[derive(clap::Args, Debug, Clone)]
pub struct Solvent {
    /// Solvent density
    #[arg(long, value_name = "M/SIGMA^3", default_value_t = 0.85, value_parser = positive)]
    pub rho: f64,
    /// Solvent kinematic viscosity
    #[arg(long, value_name = "SIGMA^2/TAU_LJ", default_value_t = 2.4, value_parser = positive)]
    pub nu: f64,
    /// Temperature k_B T
    #[arg(long, value_name = "EPSILON", default_value_t = 1.0, value_parser = positive)]
    pub kt: f64,
}

/// The lattice spacing and the two time steps of a scene in Lennard-Jones units: `--a`,
/// `--tau`, `--dt`.
#[derive(clap::Args, Debug, Clone)]
pub struct Spacing {
    /// Lattice spacing
    #[arg(long, value_name = "SIGMA", default_value_t = 1.0, value_parser = positive)]
    pub a: f64,
    /// LB time step
    #[arg(long, value_name = "TAU_LJ", default_value_t = 0.01, value_parser = positive)]
    pub tau: f64,
    /// MD time step; tau / dt whole
    #[arg(long, value_name = "TAU_LJ", default_value_t = 0.01, value_parser = positive)]
    pub dt: f64,
}

/// The fluid's noise model.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoiseKind {
    /// No fluctuations
    None,
    /// Fluctuating stress (AD98 eqs. 4-7)
    Stress,
    /// Noise on every non-conserved mode
    AllModes,
}

impl From<NoiseKind> for Noise {
    fn from(n: NoiseKind) -> Noise {
        match n {
            NoiseKind::None => Noise::None,
            NoiseKind::Stress => Noise::Stress,
            NoiseKind::AllModes => Noise::AllModes,
        }
    }
}

/// How the bead's reaction reaches the fluid.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum DepositKind {
    /// The interpolation's weights
    Trilinear,
    /// AD98 eq. 11
    Pair,
}

impl From<DepositKind> for Spreading {
    fn from(d: DepositKind) -> Spreading {
        match d {
            DepositKind::Trilinear => Spreading::Trilinear,
            DepositKind::Pair => Spreading::PairDeposit,
        }
    }
}

/// The friction's time discretisation.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum UpdateKind {
    /// AD98's
    Explicit,
    /// Exact FDT of the half-step velocity, any number of sub-steps
    Midpoint,
}

impl From<UpdateKind> for Update {
    fn from(u: UpdateKind) -> Update {
        match u {
            UpdateKind::Explicit => Update::Explicit,
            UpdateKind::Midpoint => Update::Midpoint,
        }
    }
}

/// `--deposit`, `--update` and `--substeps`: how a bead couples, in the lattice-unit programs.
#[derive(clap::Args, Debug, Clone)]
pub struct BeadCoupling {
    /// How the bead's reaction reaches the fluid
    #[arg(long, value_enum, default_value_t = DepositKind::Trilinear)]
    pub deposit: DepositKind,
    /// The friction's time discretisation
    #[arg(long, value_enum, default_value_t = UpdateKind::Explicit)]
    pub update: UpdateKind,
    /// MD sub-steps per LB step (tau = k dt)
    #[arg(long, value_name = "COUNT", default_value_t = 1, value_parser = at_least::<u32, 1>)]
    pub substeps: u32,
}

/// A number `> 0` and finite.
pub fn positive(s: &str) -> Result<f64, String> {
    checked(s, |x| x > 0.0 && x.is_finite(), "> 0")
}

/// A number `>= 0` and finite.
pub fn non_negative(s: &str) -> Result<f64, String> {
    checked(s, |x| x >= 0.0 && x.is_finite(), ">= 0")
}

/// A collision eigenvalue, `-2 < lambda < 0` (the linear stability range).
pub fn eigenvalue(s: &str) -> Result<f64, String> {
    checked(s, |x| x > -2.0 && x < 0.0, "-2 < lambda < 0")
}

/// A fraction of the cell edge, `[0, 1)`.
pub fn fraction(s: &str) -> Result<f64, String> {
    checked(s, |x| (0.0..1.0).contains(&x), "a fraction of the cell edge in [0, 1)")
}

fn checked(s: &str, valid: impl Fn(f64) -> bool, range: &str) -> Result<f64, String> {
    let x: f64 = s.trim().parse().map_err(|e| format!("{e}; valid is {range}"))?;
    if valid(x) { Ok(x) } else { Err(format!("valid is {range}")) }
}

/// A whole number `>= MIN`.
pub fn at_least<T: TryFrom<u64>, const MIN: u64>(s: &str) -> Result<T, String> {
    let n: u64 = s.trim().parse().map_err(|e| format!("{e}; valid is a whole number >= {MIN}"))?;
    if n < MIN {
        return Err(format!("valid is >= {MIN}"));
    }
    T::try_from(n).map_err(|_| format!("{n} is too large"))
}

/// A whole number in `MIN..=MAX`.
pub fn in_range<const MIN: u64, const MAX: u64>(s: &str) -> Result<usize, String> {
    let n: usize = at_least::<usize, MIN>(s)?;
    if n as u64 > MAX { Err(format!("valid is {MIN} to {MAX}")) } else { Ok(n) }
}

/// A value through its `FromStr` (the crate's own parsers, such as `Precision`).
pub fn from_str<T: FromStr>(s: &str) -> Result<T, String>
where
    T::Err: Display,
{
    s.parse().map_err(|e: T::Err| e.to_string())
}

/// The flags of a thermal-bead scene ([`crate::validation::thermal_beads`], AD98 section 3.2)
/// in lattice units, with the paper's defaults; the friction kind and the steps measured are
/// the program's.
#[derive(clap::Args, Debug, Clone)]
pub struct ThermalBeadFlags {
    #[command(flatten)]
    pub fluid: LatticeFluid,
    /// Noise model of the fluid
    #[arg(long, value_enum, default_value_t = NoiseKind::AllModes)]
    pub noise: NoiseKind,
    /// Fluid temperature k_B T
    #[arg(long, value_name = "MU*A^2/TAU^2", default_value_t = 1e-5, value_parser = positive)]
    pub kt_lattice: f64,
    /// Cubic box edge
    #[arg(long, value_name = "NODES", default_value_t = 8, value_parser = at_least::<usize, 3>)]
    pub grid: usize,
    /// Number of (non-interacting) beads
    #[arg(long, value_name = "COUNT", default_value_t = 8, value_parser = at_least::<usize, 1>)]
    pub beads: usize,
    /// Bead mass
    #[arg(long, value_name = "MU", default_value_t = 1.0, value_parser = positive)]
    pub mass_lattice: f64,
    /// Bare friction
    #[arg(long, value_name = "MU/TAU", default_value_t = 0.1, value_parser = positive)]
    pub zeta_lattice: f64,
    #[command(flatten)]
    pub coupling: BeadCoupling,
    /// Blocks of the block average
    #[arg(long, value_name = "COUNT", default_value_t = 20, value_parser = at_least::<usize, 2>)]
    pub blocks: usize,
    /// LB steps before measuring
    #[arg(long, value_name = "LB_STEPS", default_value_t = 2000, value_parser = at_least::<u64, 0>)]
    pub warmup: u64,
    /// Seed of the fluid noise and the random force
    #[arg(long, value_name = "SEED", default_value_t = 1)]
    pub seed: u64,
}

impl ThermalBeadFlags {
    /// The scene, with `friction`, measuring `steps` LB steps (refused below 2 per block).
    pub fn scene(&self, friction: Friction, steps: usize) -> ThermalBeads {
        if steps < 2 * self.blocks {
            fail(format!("--steps {steps}: valid is >= {} (2 per block of --blocks {})", 2 * self.blocks, self.blocks));
        }
        let fluid =
            (self.fluid.params(self.grid)).with_temperature(self.kt_lattice, self.noise.into()).with_seed(self.seed);
        ThermalBeads {
            fluid,
            beads: self.beads,
            mass: self.mass_lattice,
            friction,
            zeta: self.zeta_lattice,
            spreading: self.coupling.deposit.into(),
            update: self.coupling.update.into(),
            substeps: self.coupling.substeps,
            equilibration: self.warmup,
            steps,
            vacf_lags: 0,
            blocks: self.blocks,
            seed: self.seed,
        }
    }
}
