//! A Kremer-Grest chain of `--n` beads in a solvent, in Lennard-Jones units
//! (`sigma = m = epsilon = 1`): equilibrated for `--equilibration` tau_LJ, then measured for
//! `--tau-lj` tau_LJ. Statics (R_g^2, R_e^2, the Kirkwood radius), the centre of mass diffusion
//! (its MSD by the multiple-tau correlator, `D` from blocks of the run, the periodic-box
//! correction of Hasimoto and Duenweg & Kremer 1993, `D_inf = D_L + 2.837297 kT / (6 pi eta L)`),
//! Kirkwood's estimate `D_K = kT / (N zeta_eff) + kT <1/R_h> / (6 pi eta)` (zeta_eff from the
//! kicked bead, AD98 eq. 21), the Rouse modes' relaxation times and the bead temperature.
//!
//! `--solvent` picks what moves the chain, to compare the methods a user would pick:
//! - `lb` (default): the thermal D3Q19 fluid (all-mode noise) with FDT friction `--zeta`,
//!   time-discretised by `--update` (`midpoint`: exact bead temperature for any `--tau / --dt`;
//!   the bead temperature is then that of the half-step velocities), its populations stored
//!   in `--precision` (f64, or f32: 1.3-1.5x faster, docs/accuracy-cost.md);
//! - `langevin`: a Langevin thermostat of friction `--zeta` without fluid: the same statics,
//!   Rouse dynamics (no box correction, `d_kirkwood = kT / (N zeta)`);
//! - `explicit`: WCA solvent particles at `--solvent-density` in a box of the fcc cells closest
//!   to `--grid * --a` (`explicit.rs`), Langevin of friction 1 while equilibrating, then NVE with
//!   MD step `--dt`; `--lammps-data FILE` writes its start for LAMMPS. The box correction uses
//!   `eta = --rho * --nu`, which must then be the explicit solvent's viscosity;
//! - `brownian`: Ermak-McCammon Brownian dynamics with the RPY tensor (`brownian.rs`), step
//!   `--dt` (about 5e-4 tau_LJ: the stiff KG bond relaxes in about 0.008 tau_LJ), bead radius
//!   `zeta_eff / (6 pi eta)` so that one bead diffuses as in the fluid; infinite space, so no
//!   box correction.
//!
//! Output in `--out`: `chain.csv` (`time,rg2,re2,inv_rh,kt,cx,cy,cz`, the last three the
//! unwrapped centre of mass), `msd.csv` (`lag,msd_com`),
//! `rouse.csv` (`lag,c1,c2,...` normalised, modes 1 to `MODES`), `msd.png`, and `summary.json`
//! with `rg2`, `rg2_err`, `re2`, `re2_err`, `rh`, `d_com`, `d_com_err`, `d_lag_1`, `d_lag_5`,
//! `d_lag_10`, `d_lag_20` (`MSD(t) / 6t` of the centre of mass at these lags in tau_LJ, with
//! `_err`; null where the samples do not resolve the lag), `d_hasimoto`,
//! `d_kirkwood`, `zeta_eff`, `bead_kt_ratio` (with `_err`; null in Brownian dynamics),
//! `tau_rouse_1` (and `tau_rouse_p` up to `MODES`), `wall_s_per_tau_lj` (the measured part) and
//! the parameters. Errors are standard errors of 10 block averages. Progress on stderr.
//!
//! `cargo run --release --bin polymer_chain -- --n 20 --tau-lj 2000`

mod brownian;
use crate::common;
mod explicit;

use std::path::{Path, PathBuf};
use std::time::Instant;

use brownian::Brownian;
use clap::ValueEnum;
use common::flags::{
    self, LatticeKind, Run as RunFlags, UpdateKind, at_least, from_str, non_negative, parse, positive,
};
use common::{Curve, Scale, plot, write_csv};
use indicatif::ProgressBar;
use lbmd::coupling::{FdtFriction, PlainFriction, Spreading, Update};
use lbmd::lattice::{D3Q18, D3Q19, Lattice, Precision};
use lbmd::mapping::{KickedBead, effective_friction_of};
use lbmd::observables::polymer::{
    center, diffusion_at_lag, end_to_end_sq, gyration_radius_sq, inverse_hydrodynamic_radius, rouse_mode,
};
use lbmd::observables::{Correlation, Correlator, block_average, decay_time};
use lbmd::output::{Positions, VtkSeries, XyzWriter};
use lbmd::particles::{Fene, ForceField, KremerGrest, Langevin, LennardJones, Particles};
use lbmd::scene::Scene;
use lbmd::system::{System, SystemBuilder};
use nalgebra::Vector3;

/// Hasimoto's constant of the periodic-box correction (simple cubic lattice of images).
const HASIMOTO: f64 = 2.837297;
/// Blocks of the block averages.
const BLOCKS: usize = 10;
/// Rouse modes correlated (at most `N / 2`).
const MODES: usize = 4;
/// The lags (tau_LJ) of the short-time diffusion coefficients `d_lag_*` (the lags at which runs
/// are compared with other codes: docs/validation.md 8.5).
const LAGS: [f64; 4] = [1.0, 5.0, 10.0, 20.0];

/// What moves the chain.
#[derive(Clone, Copy, PartialEq, Debug, clap::ValueEnum)]
enum Kind {
    /// The thermal lattice-Boltzmann fluid
    Lb,
    /// A Langevin thermostat (no hydrodynamics)
    Langevin,
    /// WCA solvent particles
    Explicit,
    /// Brownian dynamics with the Rotne-Prager tensor
    Brownian,
}

/// The flags of a run.
struct Run {
    scene: Scene,
    solvent: Kind,
    n: usize,
    zeta: f64,
    /// The friction's time discretisation (`--solvent lb`).
    update: Update,
    equilibration: f64,
    measured: f64,
    every: u64,
    seed: u64,
    /// Number density of the explicit solvent.
    solvent_density: f64,
    /// Where to write the explicit start as a LAMMPS data file.
    lammps_data: Option<PathBuf>,
}

/// What a run measures, in LJ units.
struct Measured {
    times: Vec<[f64; 5]>,
    com: Vec<[f64; 3]>,
    msd: Vec<(u64, f64)>,
    /// Each mode's autocorrelation, modes 1 to `MODES` (at most `N / 2`).
    rouse: Vec<Vec<(u64, f64)>>,
    wall: f64,
}

/// One way of moving the chain, advanced in samples' time units (`--tau`).
trait Solvent {
    fn advance(&mut self, steps: u64);
    /// Steps of `--tau` taken (the explicit solvent's equilibration included).
    fn steps(&self) -> u64;
    fn write_checkpoint(&self, path: &Path) -> lbmd::Result<()>;
    fn restore(&mut self, path: &Path) -> lbmd::Result<()>;
    fn write_vtk(&self, series: &mut VtkSeries) -> lbmd::Result<()>;
    fn write_xyz(&self, xyz: &mut XyzWriter) -> lbmd::Result<()>;
    /// The chain's unwrapped bead positions.
    fn chain(&self) -> Vec<Vector3<f64>>;
    /// The chain's kinetic temperature (NaN in Brownian dynamics, which has no velocities).
    fn temperature(&self) -> f64;
    /// What the progress line shows besides the temperature.
    fn status(&self) -> String;
}

/// A [`System`]: the chain in the fluid, under Langevin, or in explicit solvent (the chain is
/// particles `0..n`).
struct Md<L: Lattice> {
    system: System<L>,
    n: usize,
    /// Steps taken before this system was built (the explicit solvent's equilibration).
    offset: u64,
    /// Whether the thermal velocity is the half-step one (the midpoint coupling).
    half_step: bool,
}

impl<L: Lattice> Solvent for Md<L> {
    fn advance(&mut self, steps: u64) {
        self.system.run(steps).unwrap_or_else(|e| common::fail(e));
    }
    fn steps(&self) -> u64 {
        self.offset + self.system.steps()
    }
    fn write_checkpoint(&self, path: &Path) -> lbmd::Result<()> {
        self.system.write_checkpoint(path)
    }
    fn restore(&mut self, path: &Path) -> lbmd::Result<()> {
        self.system.restore(path)
    }
    fn write_vtk(&self, series: &mut VtkSeries) -> lbmd::Result<()> {
        let fluid = self
            .system
            .fluid()
            .ok_or_else(|| lbmd::Error::invalid("--vtk-every", "set", "a solvent with a fluid (lb)"))?;
        series.write(fluid, &self.system.units(), self.system.time()).map(|_| ())
    }
    fn write_xyz(&self, xyz: &mut XyzWriter) -> lbmd::Result<()> {
        xyz.write(self.system.particles().expect("the scene has beads"), self.system.time())
    }
    fn chain(&self) -> Vec<Vector3<f64>> {
        self.system.particles().expect("the scene has beads").unwrapped_positions(0..self.n).expect("the chain's beads")
    }
    fn temperature(&self) -> f64 {
        let p = self.system.particles().expect("the scene has beads");
        let dt = self.system.dt();
        let v = |i: usize| if self.half_step { p.half_step_velocity(i, dt) } else { p.velocities()[i] };
        let twice_kinetic: f64 = (0..self.n).map(|i| p.masses()[i] * v(i).norm_squared()).sum();
        twice_kinetic / (3.0 * self.n as f64)
    }
    fn status(&self) -> String {
        format!("|P| {:.1e}", self.system.total_momentum().norm())
    }
}

/// Brownian dynamics, `substeps` steps per `--tau`.
struct Bd {
    brownian: Brownian,
    substeps: u64,
    steps: u64,
    tau: f64,
}

impl Solvent for Bd {
    fn advance(&mut self, steps: u64) {
        (0..steps * self.substeps).try_for_each(|_| self.brownian.step()).unwrap_or_else(|e| common::fail(e));
        self.steps += steps;
    }
    fn steps(&self) -> u64 {
        self.steps
    }
    fn write_checkpoint(&self, _: &Path) -> lbmd::Result<()> {
        Err(lbmd::Error::invalid("--checkpoint", "brownian", "a solvent run by lbmd's System (lb, langevin)"))
    }
    fn restore(&mut self, _: &Path) -> lbmd::Result<()> {
        Err(lbmd::Error::invalid("--resume", "brownian", "a solvent run by lbmd's System (lb, langevin)"))
    }
    fn write_vtk(&self, _: &mut VtkSeries) -> lbmd::Result<()> {
        Err(lbmd::Error::invalid("--vtk-every", "brownian", "a solvent with a fluid (lb)"))
    }
    fn write_xyz(&self, xyz: &mut XyzWriter) -> lbmd::Result<()> {
        xyz.write(self.brownian.particles(), self.steps as f64 * self.tau)
    }
    fn chain(&self) -> Vec<Vector3<f64>> {
        let p = self.brownian.particles();
        p.unwrapped_positions(0..p.len()).expect("the chain's beads")
    }
    fn temperature(&self) -> f64 {
        f64::NAN
    }
    fn status(&self) -> String {
        format!("R_g^2 {:.2}", gyration_radius_sq(&self.chain()).unwrap_or(f64::NAN))
    }
}

/// The chain in the fluid with FDT friction, or under a Langevin thermostat without fluid.
fn implicit<L: Lattice>(run: &Run) -> Md<L> {
    let fail = |e: lbmd::Error| -> ! { common::fail(e) };
    let edge = run.scene.grid[0] as f64 * run.scene.a;
    let (chain, force_field) = KremerGrest::chain(run.n, edge, run.seed).unwrap_or_else(|e| fail(e));
    let built = if run.solvent == Kind::Langevin {
        // The same chain, time steps and friction under a Langevin thermostat, without fluid.
        without_fluid(run, chain, force_field, Some(run.zeta))
    } else {
        run.scene.system_on::<L, _, _>().and_then(|b| {
            let coupling = FdtFriction::new(run.zeta, run.seed + 1)?.with_update(run.update);
            b.beads(chain, force_field).coupling(coupling).build()
        })
    };
    let half_step = run.solvent == Kind::Lb && run.update == Update::Midpoint;
    Md { system: built.unwrap_or_else(|e| fail(e)), n: run.n, offset: 0, half_step }
}

/// A bead system without fluid, with a Langevin thermostat of friction `zeta` if given.
fn without_fluid<L: Lattice>(
    run: &Run,
    beads: Particles,
    force_field: ForceField<LennardJones, Fene>,
    zeta: Option<f64>,
) -> lbmd::Result<System<L>> {
    let mut builder =
        SystemBuilder::<L>::new().beads(beads, force_field).units(run.scene.units()?).substeps(run.scene.substeps()?);
    if let Some(zeta) = zeta {
        builder = builder.thermostat(Langevin::new(run.scene.kt, zeta, run.seed + 1)?);
    }
    builder.build()
}

/// The chain among WCA solvent particles: a Langevin thermostat of friction 1 for the
/// equilibration (as LAMMPS's `fix langevin ... 1.0`), then Newton's equations alone.
fn explicit_solvent(run: &Run, out: &mut Outputs, bar: &ProgressBar) -> Md<D3Q19> {
    let edge = run.scene.grid[0] as f64 * run.scene.a;
    let (beads, force_field) =
        explicit::solvated_chain(run.n, edge, run.solvent_density, run.seed).unwrap_or_else(|e| common::fail(e));
    if let Some(path) = &run.lammps_data {
        explicit::write_lammps_data(path, &beads, run.n)
            .unwrap_or_else(|e| common::fail(format!("{}: {e}", path.display())));
    }
    let mut warm = Md {
        system: without_fluid::<D3Q19>(run, beads, force_field, Some(1.0)).unwrap_or_else(|e| common::fail(e)),
        n: run.n,
        offset: 0,
        half_step: false,
    };
    equilibrate(&mut warm, run, out, bar);
    let beads = warm.system.particles().expect("the scene has beads").clone();
    let force_field = warm.system.force_field().expect("the scene has beads").clone();
    let system = without_fluid::<D3Q19>(run, beads, force_field, None).unwrap_or_else(|e| common::fail(e));
    Md { system, n: run.n, offset: warm.steps(), half_step: false }
}

/// Brownian dynamics of the chain with RPY hydrodynamic interaction, beads of the hydrodynamic
/// radius that gives one bead the fluid's effective friction, in a box the chain cannot span.
fn brownian(run: &Run, zeta_eff: f64) -> Bd {
    let edge = 1.5 * run.n as f64 + 4.0;
    let (chain, force_field) = KremerGrest::chain(run.n, edge, run.seed).unwrap_or_else(|e| common::fail(e));
    let eta = run.scene.density * run.scene.viscosity;
    let radius = zeta_eff / (6.0 * std::f64::consts::PI * eta);
    let substeps = run.scene.substeps().unwrap_or_else(|e| common::fail(e));
    let brownian = Brownian::new(chain, force_field, radius, eta, run.scene.kt, run.scene.dt, run.seed + 1);
    Bd { brownian, substeps: substeps.into(), steps: 0, tau: run.scene.tau }
}

/// Periodic output while the chain runs (intervals in steps of `--tau`, 0 = off): checkpoints
/// of the system, VTK frames of the fluid, XYZ frames of the beads.
struct Outputs {
    checkpoint_every: u64,
    checkpoint: Option<PathBuf>,
    vtk_every: u64,
    vtk: Option<VtkSeries>,
    xyz_every: u64,
    xyz: Option<XyzWriter>,
    /// The step of the last checkpoint written.
    checkpointed: Option<u64>,
}

impl Outputs {
    fn intervals(&self) -> [u64; 3] {
        [if self.checkpoint.is_some() { self.checkpoint_every } else { 0 }, self.vtk_every, self.xyz_every]
    }
    /// The first step after `now` at which something is due.
    fn next_due(&self, now: u64) -> u64 {
        self.intervals().into_iter().filter(|&e| e > 0).map(|e| (now / e + 1) * e).min().unwrap_or(u64::MAX)
    }
    fn write_due(&mut self, solvent: &dyn Solvent) {
        let now = solvent.steps();
        let due = self.intervals().map(|e| e > 0 && now.is_multiple_of(e));
        let fail = |e: lbmd::Error| -> ! { common::fail(e) };
        if due[0] {
            self.checkpoint(solvent);
        }
        if let (true, Some(series)) = (due[1], self.vtk.as_mut()) {
            solvent.write_vtk(series).unwrap_or_else(|e| fail(e));
        }
        if let (true, Some(xyz)) = (due[2], self.xyz.as_mut()) {
            solvent.write_xyz(xyz).unwrap_or_else(|e| fail(e));
        }
    }
    /// Writes the checkpoint (if one was asked for and this step has none yet).
    fn checkpoint(&mut self, solvent: &dyn Solvent) {
        if let Some(path) = &self.checkpoint
            && self.checkpointed != Some(solvent.steps())
        {
            solvent.write_checkpoint(path).unwrap_or_else(|e| common::fail(e));
            self.checkpointed = Some(solvent.steps());
        }
    }
}

/// Advances `solvent` to step `target`, stopping where output falls due.
fn advance_to(solvent: &mut dyn Solvent, target: u64, out: &mut Outputs, bar: &ProgressBar) {
    while solvent.steps() < target {
        let next = out.next_due(solvent.steps()).min(target);
        solvent.advance(next - solvent.steps());
        bar.set_position(next);
        out.write_due(solvent);
    }
}

/// The equilibration, in 100 pieces for the progress line (a resumed run skips what is done).
fn equilibrate(solvent: &mut dyn Solvent, run: &Run, out: &mut Outputs, bar: &ProgressBar) {
    let warm = (run.equilibration / run.scene.tau).round() as u64;
    for piece in 1..=100 {
        advance_to(solvent, warm * piece / 100, out, bar);
        bar.set_message(format!("bead kT {:.3}, {}", solvent.temperature(), solvent.status()));
    }
}

/// Equilibrates (unless done already) and measures; a resumed run measures from where it is.
fn measure(solvent: &mut dyn Solvent, run: &Run, out: &mut Outputs, bar: &ProgressBar, equilibrated: bool) -> Measured {
    if !equilibrated {
        equilibrate(solvent, run, out, bar);
    }
    let warm = (run.equilibration / run.scene.tau).round() as u64;
    let measured = (run.measured / run.scene.tau).round() as u64;
    let mut msd = Correlator::new(Correlation::SquareDistance, 3, 16, 2).unwrap_or_else(|e| common::fail(e));
    let modes = MODES.min(run.n / 2).max(1);
    let mut rouse: Vec<Correlator> = (0..modes)
        .map(|_| Correlator::new(Correlation::Product, 3, 16, 2).unwrap_or_else(|e| common::fail(e)))
        .collect();
    let (mut times, mut com) = (vec![], vec![]);
    let start = Instant::now();
    for k in 0..measured / run.every {
        let target = warm + (k + 1) * run.every;
        if target <= solvent.steps() {
            continue;
        }
        advance_to(solvent, target, out, bar);
        let r = solvent.chain();
        let mut measured = || -> lbmd::Result<(Vector3<f64>, [f64; 3])> {
            let c = center(&r)?;
            msd.push(c.as_slice())?;
            for (p, c) in rouse.iter_mut().enumerate() {
                c.push(rouse_mode(&r, p + 1)?.as_slice())?;
            }
            Ok((c, [gyration_radius_sq(&r)?, end_to_end_sq(&r)?, inverse_hydrodynamic_radius(&r)?]))
        };
        let (c, [rg2, re2, inv_rh]) = measured().unwrap_or_else(|e| common::fail(e));
        let t = (k + 1) as f64 * run.every as f64 * run.scene.tau;
        let kt = solvent.temperature();
        times.push([t, rg2, re2, inv_rh, kt]);
        com.push([c.x, c.y, c.z]);
        if k % 100 == 0 {
            bar.set_message(format!("bead kT {kt:.3}, {}", solvent.status()));
        }
    }
    bar.finish_and_clear();
    out.checkpoint(solvent);
    let rouse = rouse.iter().map(Correlator::result).collect();
    Measured { times, com, msd: msd.result(), rouse, wall: start.elapsed().as_secs_f64() }
}

/// `D` from the mean-square displacement of the centre of mass over `lag` samples within each of
/// `BLOCKS` blocks of the run (`D = <|dR|^2> / (6 lag dt)`), with its block error.
fn diffusion(com: &[[f64; 3]], lag: usize, dt: f64) -> (f64, f64) {
    let len = com.len() / BLOCKS;
    let per_block: Vec<f64> =
        com.chunks_exact(len).map(|b| diffusion_at_lag(b, lag, dt).unwrap_or_else(|e| common::fail(e))).collect();
    let d = block_average(&per_block, BLOCKS).unwrap_or_else(|e| common::fail(e));
    (d.mean, d.error)
}

/// The effective friction of one bead (lattice units -> LJ) from the kicked response,
/// cell-averaged. Brownian dynamics and explicit solvent take the fluid's with one MD step per LB
/// step (their own `--dt` is not the coupling's).
fn effective_zeta<L: Lattice>(run: &Run) -> f64 {
    let fail = |e: lbmd::Error| -> ! { common::fail(e) };
    let units = run.scene.units().unwrap_or_else(|e| fail(e));
    let fluid = run.scene.fluid::<L>().unwrap_or_else(|e| fail(e));
    if run.update == Update::Explicit && run.solvent == Kind::Lb {
        // Refused in the flags' units before the mapping's lattice-unit scene refuses it in its own.
        let limit = run.scene.friction_limit::<L>(Spreading::Trilinear, 1.0).unwrap_or_else(|e| fail(e));
        if run.zeta >= limit.zeta {
            common::fail(format!(
                "--zeta {}: valid is < {:.4} m/tau_LJ, the explicit update's stability limit for a bead of mass 1 \
                 at --tau {} (--update midpoint has a wider range)",
                run.zeta, limit.zeta, run.scene.tau
            ));
        }
    }
    let zeta = units.friction_to_lattice(run.zeta);
    let coupling = PlainFriction::new(zeta).unwrap_or_else(|e| fail(e)).with_update(run.update);
    let substeps = if run.solvent == Kind::Lb { run.scene.substeps().unwrap_or_else(|e| fail(e)) } else { 1 };
    let kicked = KickedBead { fluid, mass: units.mass_to_lattice(1.0), coupling, substeps };
    let (z, _) = effective_friction_of::<L>(&kicked, 2, 3000).unwrap_or_else(|e| fail(e));
    units.friction_from_lattice(z)
}

/// A Kremer-Grest chain in a solvent (LJ units): statics, diffusion, Rouse modes; LB and its
/// alternatives.
#[derive(clap::Parser, Debug)]
pub struct Flags {
    /// Velocity set
    #[arg(long, value_enum, default_value_t = LatticeKind::D3q19)]
    lattice: LatticeKind,
    /// Beads in the chain
    #[arg(long, value_name = "COUNT", default_value_t = 20, value_parser = at_least::<usize, 2>)]
    n: usize,
    /// Cubic box edge
    #[arg(long, value_name = "NODES", default_value_t = 16, value_parser = at_least::<usize, 6>)]
    grid: usize,
    #[command(flatten)]
    spacing: flags::Spacing,
    #[command(flatten)]
    solvent_flags: flags::Solvent,
    /// Bare friction (AD99's 20.8)
    #[arg(long, value_name = "M/TAU_LJ", default_value_t = 20.8, value_parser = positive)]
    zeta: f64,
    /// The friction's time discretisation
    #[arg(long, value_enum, default_value_t = UpdateKind::Explicit)]
    update: UpdateKind,
    /// What moves the chain (see the docs)
    #[arg(long, value_enum, default_value_t = Kind::Lb)]
    solvent: Kind,
    /// Explicit solvent number density
    #[arg(long, value_name = "1/SIGMA^3", default_value_t = 0.864, value_parser = positive)]
    solvent_density: f64,
    /// Write the explicit start as a LAMMPS data file
    #[arg(long, value_name = "FILE")]
    lammps_data: Option<PathBuf>,
    /// Equilibration time
    #[arg(long, value_name = "TAU_LJ", default_value_t = 100.0, value_parser = non_negative)]
    equilibration: f64,
    /// Measured time
    #[arg(long, value_name = "TAU_LJ", default_value_t = 1000.0, value_parser = positive)]
    tau_lj: f64,
    /// LB steps between samples
    #[arg(long, value_name = "LB_STEPS", default_value_t = 10, value_parser = at_least::<u64, 1>)]
    every: u64,
    /// LB steps between checkpoints (0: only at the end of the run)
    #[arg(long, value_name = "LB_STEPS", default_value_t = 0)]
    checkpoint_every: u64,
    /// Checkpoint file, written atomically (lb, langevin)
    #[arg(long, value_name = "FILE")]
    checkpoint: Option<PathBuf>,
    /// Continue the run of these flags from this checkpoint
    #[arg(long, value_name = "FILE")]
    resume: Option<PathBuf>,
    /// LB steps between VTK frames of the fluid (OUT/vtk/fluid.pvd; 0: none)
    #[arg(long, value_name = "LB_STEPS", default_value_t = 0)]
    vtk_every: u64,
    /// LB steps between extended-XYZ frames of the beads (OUT/beads.xyz, unwrapped; 0: none)
    #[arg(long, value_name = "LB_STEPS", default_value_t = 0)]
    xyz_every: u64,
    /// Seed of the chain, the fluid noise and the random force
    #[arg(long, value_name = "SEED", default_value_t = 1)]
    seed: u64,
    /// Storage of the fluid's populations: f64 | f32
    #[arg(long, value_name = "PRECISION", default_value = "f64", value_parser = from_str::<Precision>)]
    precision: Precision,
    #[command(flatten)]
    run: RunFlags,
}

/// The program (`cargo run --release --bin polymer_chain -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("polymer_chain", |f| f.run.output());
    let (lattice, n, grid, a, tau, dt, zeta, update, kind) =
        (f.lattice, f.n, f.grid, f.spacing.a, f.spacing.tau, f.spacing.dt, f.zeta, f.update.into(), f.solvent);
    let flags::Solvent { rho, nu, kt } = f.solvent_flags;
    let (solvent_density, equilibration, measured, every, seed, precision) =
        (f.solvent_density, f.equilibration, f.tau_lj, f.every, f.seed, f.precision);
    let (checkpoint_every, vtk_every, xyz_every) = (f.checkpoint_every, f.vtk_every, f.xyz_every);
    let (lammps_data, checkpoint, resume) = (f.lammps_data.clone(), f.checkpoint.clone(), f.resume.clone());
    let solvent = kind.to_possible_value().expect("no skipped kind").get_name().to_string();
    let scene =
        Scene { grid: [grid; 3], a, tau, dt, density: rho, viscosity: nu, kt, seed, precision, ..Scene::default() };
    let run = Run {
        scene,
        solvent: kind,
        n,
        zeta,
        update,
        equilibration,
        measured,
        every,
        seed,
        solvent_density,
        lammps_data,
    };
    let samples = (measured / tau).round() as u64 / every;
    if samples < 20 * BLOCKS as u64 {
        common::fail(format!(
            "--tau-lj {measured}: valid is at least {} samples (20 per block) at --every {every}",
            20 * BLOCKS
        ));
    }
    if matches!(kind, Kind::Explicit | Kind::Brownian) && (checkpoint.is_some() || resume.is_some()) {
        common::fail(format!("--checkpoint / --resume with --solvent {solvent}: valid with lb and langevin"));
    }
    if checkpoint_every > 0 && checkpoint.is_none() {
        common::fail(format!("--checkpoint-every {checkpoint_every}: valid with --checkpoint FILE (where to write)"));
    }
    if f.lammps_data.is_some() && kind != Kind::Explicit {
        common::fail(format!("--lammps-data with --solvent {solvent}: valid with explicit (the start it writes)"));
    }
    if kind != Kind::Lb && vtk_every > 0 {
        common::fail(format!(
            "--vtk-every {vtk_every} with --solvent {solvent}: valid with lb (the solvent with a fluid)"
        ));
    }
    if resume.is_some() {
        // A resumed run's frames start again at 0: into the first segment's folder they would
        // overwrite its frames (and truncate its trajectory) before a step is run.
        let earlier = [(vtk_every, out.join("vtk").join("fluid.pvd")), (xyz_every, out.join("beads.xyz"))];
        if let Some((_, file)) = earlier.iter().find(|(every, file)| *every > 0 && file.exists()) {
            common::fail(format!(
                "--resume into --out {}: it holds {} from an earlier segment, which this run's output would \
                 overwrite: valid is another --out folder for each segment",
                out.display(),
                file.display()
            ));
        }
    }
    if let Some(path) = &checkpoint {
        // Found now, not at the end of the run: a checkpoint path that cannot be written.
        let mut probe = path.as_os_str().to_owned();
        probe.push(".tmp"); // the name the checkpoint is written under before its rename
        let probe = std::path::PathBuf::from(probe);
        std::fs::write(&probe, b"").unwrap_or_else(|e| {
            common::fail(format!("--checkpoint {}: {e}: valid is a file in a writable folder", path.display()))
        });
        let _ = std::fs::remove_file(&probe);
    }
    let fail = |e: lbmd::Error| -> ! { common::fail(e) };
    let mut outputs = Outputs {
        checkpoint_every,
        checkpoint,
        vtk_every,
        vtk: (vtk_every > 0).then(|| VtkSeries::new(out.join("vtk"), "fluid").unwrap_or_else(|e| fail(e))),
        xyz_every,
        xyz: (xyz_every > 0)
            .then(|| XyzWriter::create(out.join("beads.xyz"), Positions::Unwrapped).unwrap_or_else(|e| fail(e))),
        checkpointed: None,
    };
    let zeta_eff = match (kind, lattice) {
        (Kind::Langevin, _) => zeta,
        (_, LatticeKind::D3q18) => effective_zeta::<D3Q18>(&run),
        _ => effective_zeta::<D3Q19>(&run),
    };
    let steps = ((equilibration + measured) / tau).round() as u64;
    let bar = common::progress(steps, "steps of tau");
    let o = &mut outputs;
    let mut solvent: Box<dyn Solvent> = match (kind, lattice) {
        (Kind::Explicit, _) => Box::new(explicit_solvent(&run, o, &bar)),
        (Kind::Brownian, _) => Box::new(brownian(&run, zeta_eff)),
        (_, LatticeKind::D3q18) => Box::new(implicit::<D3Q18>(&run)),
        _ => Box::new(implicit::<D3Q19>(&run)),
    };
    if let Some(path) = &resume {
        solvent.restore(path).unwrap_or_else(|e| fail(e));
        if solvent.steps() >= steps {
            common::fail(format!(
                "--resume {}: the checkpoint is at step {} of --tau, where this run ends (--equilibration + \
                 --tau-lj = {steps} steps): nothing is left to run; a longer --tau-lj continues it",
                path.display(),
                solvent.steps()
            ));
        }
        bar.set_position(solvent.steps());
    }
    let m = measure(solvent.as_mut(), &run, o, &bar, kind == Kind::Explicit);
    let sample_dt = every as f64 * tau;
    let column = |k: usize| m.times.iter().map(|r| r[k]).collect::<Vec<f64>>();
    let average = |k: usize| block_average(&column(k), BLOCKS).unwrap_or_else(|e| common::fail(e));
    let (rg2, re2, inv_rh, bead_kt) = (average(1), average(2), average(3), average(4));
    let tau_p: Vec<f64> = m.rouse.iter().map(|c| decay_time(c).unwrap_or(f64::NAN) * sample_dt).collect();
    let tau_1 = tau_p[0];
    // D from displacements over a lag of three Rouse times, or a tenth of a block if that is
    // shorter or the Rouse time was not resolved (the MSD is diffusive well before either).
    let block = m.com.len() / BLOCKS;
    let tenth = (block / 10).max(1);
    let lag = if tau_1.is_finite() { ((3.0 * tau_1 / sample_dt).ceil() as usize).clamp(1, tenth) } else { tenth };
    let (d, d_err) = diffusion(&m.com, lag, sample_dt);
    let eta = rho * nu;
    let l = match kind {
        Kind::Explicit => explicit::fcc_box(grid as f64 * a, solvent_density).1,
        _ => grid as f64 * a,
    };
    // Langevin has no hydrodynamic interaction (Kirkwood's formula is its Rouse term alone),
    // Brownian dynamics no periodic box.
    let oseen = if kind == Kind::Langevin { 0.0 } else { 1.0 };
    let periodic = if matches!(kind, Kind::Lb | Kind::Explicit) { 1.0 } else { 0.0 };
    let d_hasimoto = d + periodic * HASIMOTO * kt / (6.0 * std::f64::consts::PI * eta * l);
    let d_kirkwood = kt / (n as f64 * zeta_eff) + oseen * kt * inv_rh.mean / (6.0 * std::f64::consts::PI * eta);
    write_csv(
        &out.join("chain.csv"),
        "time,rg2,re2,inv_rh,kt,cx,cy,cz (tau_LJ, sigma^2, sigma^2, 1/sigma, epsilon, sigma; centre of mass unwrapped)",
        m.times.iter().zip(&m.com).map(|(r, c)| r.iter().chain(c).copied().collect()),
    );
    write_csv(
        &out.join("msd.csv"),
        "lag,msd_com (tau_LJ, sigma^2; multiple-tau correlator)",
        m.msd.iter().map(|&(k, v)| vec![k as f64 * sample_dt, v]),
    );
    let header = (1..=m.rouse.len()).map(|p| format!(",c{p}")).collect::<String>();
    write_csv(
        &out.join("rouse.csv"),
        &format!("lag{header} (tau_LJ; <X_p(t) . X_p(0)> / <X_p^2>)"),
        (0..m.rouse[0].len()).map(|k| {
            let mut row = vec![m.rouse[0][k].0 as f64 * sample_dt];
            row.extend(m.rouse.iter().map(|c| c[k].1 / c[0].1));
            row
        }),
    );
    let positive: Vec<(f64, f64)> =
        m.msd.iter().filter(|p| p.0 > 0 && p.1 > 0.0).map(|&(k, v)| (k as f64 * sample_dt, v)).collect();
    let span = (positive.first().map_or(1.0, |p| p.0), positive.last().map_or(1.0, |p| p.0));
    plot(
        &out.join("msd.png"),
        &format!("Centre-of-mass MSD, N = {n}, L = {l} sigma, {lattice}"),
        "lag (tau_LJ)",
        "MSD (sigma^2)",
        &[
            Curve::markers("MSD (multiple-tau correlator)", positive),
            Curve::line("6 D_L t", vec![(span.0, 6.0 * d * span.0), (span.1, 6.0 * d * span.1)]),
        ],
        Scale::LogLog,
    );
    for (key, value) in [
        ("rg2", rg2.mean),
        ("rg2_err", rg2.error),
        ("re2", re2.mean),
        ("re2_err", re2.error),
        ("rh", 1.0 / inv_rh.mean),
        ("d_com", d),
        ("d_com_err", d_err),
        ("d_hasimoto", d_hasimoto),
        ("d_kirkwood", d_kirkwood),
        ("zeta_eff", zeta_eff),
        ("bead_kt_ratio", bead_kt.mean / kt),
        ("bead_kt_ratio_err", bead_kt.error / kt),
        ("tau_rouse_1", tau_1),
        ("wall_s_per_tau_lj", m.wall / measured),
    ] {
        summary.report(key, value);
    }
    for (p, t) in tau_p.iter().enumerate().skip(1) {
        summary.report(&format!("tau_rouse_{}", p + 1), *t);
    }
    // D(t) = MSD(t) / 6t at the fixed lags, where the sampling resolves them (null otherwise).
    for lag in LAGS {
        let samples = lag / sample_dt;
        let whole = samples.round() as usize;
        let (d, err) = if whole >= 1 && (samples - whole as f64).abs() < 1e-9 && whole <= tenth {
            diffusion(&m.com, whole, sample_dt)
        } else {
            (f64::NAN, f64::NAN)
        };
        summary.report(&format!("d_lag_{lag}"), d);
        summary.report(&format!("d_lag_{lag}_err"), err);
    }
    summary.write(&out);
}
