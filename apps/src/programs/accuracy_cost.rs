//! What accuracy costs in time, knob by knob: for each setting of a knob, the error against a
//! known answer and the wall time per unit of simulated physical time (tau_LJ), measured side by
//! side in one run, with the Pareto front marked (no other setting of the knob is both more
//! accurate and cheaper). The scene is the polymer runs' solvent in Lennard-Jones units:
//! D3Q19, rho 0.85, nu 2.4, kT 1, a = 1 sigma, tau = dt = 0.01 tau_LJ unless the knob varies it.
//!
//! `--knob` picks one or `all`:
//! - `resolution` (`--a-list`, sigma): a 16 sigma box, lattice spacing a, diffusive scaling
//!   `tau = 0.01 a^2` (so lambda stays -1.748). Error: the shear wave of wavelength 16 sigma,
//!   its decay rate against `nu k^2` (the lattice's O(k^2 a^2) term). In the CSV's extras: a
//!   bead (mass 1, bare friction `--zeta`) kicked in the same deterministic box, its mean
//!   `V / V0` over 1-3 tau_LJ against the periodic box's point-bead prediction with and
//!   without the sound modes (docs/accuracy-cost.md says why this is not an error measure of the
//!   grid). Cost: the thermal 3D box.
//! - `tau` (`--tau-list`, tau_LJ): a = 1, nu fixed, so `lambda = -2 / (6 nu tau / a^2 + 1)` moves
//!   towards -2 as tau shrinks. Error: the same shear wave. The stability margin `2 + lambda` is
//!   in the CSV. A tau the thermal scene refuses (above 0.044 tau_LJ the lattice temperature
//!   `kT tau^2 / rho a^5` leaves the fluid's range) is skipped with the refusal on stderr, in
//!   this knob and in `substeps`.
//! - `substeps` (`--k-list`): tau = k dt with dt = 0.01, FDT friction `--zeta` 20.8. Error: the
//!   free bead's temperature from linear response (`FdtFriction::bead_temperature_lattice`, validated
//!   in docs/validation.md 7.3b), explicit and midpoint update. Cost: a 20-bead KG chain in 16^3.
//! - `md-step` (`--dt-list`, tau_LJ): the LB step fixed at 0.04, dt = 0.04 / k, midpoint
//!   update. Error: the 20-bead chain's half-step temperature over 200 tau_LJ (free beads are
//!   exact, so this is the MD step's error on the stiff bond, docs/theory.md 6.7); in the CSV's
//!   extras the mean bond length and the energy drift per bead of the same chain run on without
//!   fluid (NVE) for 200 tau_LJ (its rms fluctuation on stderr). Cost: the coupled run. A dt the chain does not survive is
//!   skipped with the error on stderr.
//! - `coupling`: update (explicit, midpoint) x spreading (trilinear, pair deposit) at tau 0.04,
//!   k = 4, the same error and cost.
//! - `noise` (stress, all): a thermal 15^3 fluid. Error: `|S_T(k) - 1|` of the transverse
//!   spectrum at the shortest wavelength along x (`k = 14 pi / 15`, where stress-only noise
//!   leaves the fluid coldest), with its standard error (S_L there on stderr), and in the CSV
//!   the excess kurtosis of a node velocity component. Cost: the LB step.
//! - `variates` (uniform, Gaussian): the same fluid with all-mode noise. Error: the node kT
//!   against equipartition; in the CSV the excess kurtosis of `u_x` and of an even ghost mode
//!   (Gaussian: 0). Cost: the LB step.
//! - `precision` (f64, f32 populations): the same fluid with all-mode noise. Error: the node kT
//!   against equipartition over 20 000 steps; in the CSV the shear wave's viscosity against
//!   eq. 3 (16 nodes, the scene's lambda) and the kicked bead's tail over its theory (as in
//!   `resolution` at a = 1). Cost: the thermal step of a 96^3 box (one that does not fit in
//!   the cache, where f32's halved traffic shows).
//! - `skin` (`--skin-list`, sigma): a KG melt (`--melt-chains` of 20 beads at density 0.85),
//!   NVE at dt 0.005. Error: the largest relative difference of the pair energy from skin 0 (a
//!   list rebuilt every step) over the run. Cost per tau_LJ.
//!
//! Output in `--out`: `accuracy_cost.csv` (`knob,series,setting,error,error_err,cost,pareto,extra1,extra2`;
//! knob and series as indices, named in the header), `accuracy_cost_<knob>.png` per knob and
//! `accuracy_cost.png` with all (error against cost, log-log, Pareto points marked, errors
//! below 1e-5 drawn at 1e-5), `summary.json` with, per knob, the cheapest setting whose
//! error is at most `--target` (default 1 %; within two standard errors where the error is a
//! statistical measurement) and its cost. Timings are medians of
//! `--repeats` runs. Progress on stderr.
//!
//! `cargo run --release --bin accuracy_cost -- --knob all`

use crate::common;

use common::flags::{Run, at_least, non_negative, parse, positive};
use common::{Curve, Scale, plot, validation, write_csv};
use lbmd::coupling::{FdtFriction, FrictionCoupling, PlainFriction, Spreading, Update};
use lbmd::lattice::{CollisionParams, D3Q19, Fluid, FluidParams, Noise, Precision, Variates};
use lbmd::mapping::KickedBead;
use lbmd::particles::{Fene, ForceField, KremerGrest, LennardJones, Particles};
use lbmd::scene::Scene;
use lbmd::system::SystemBuilder;

const KNOBS: [&str; 9] =
    ["resolution", "tau", "substeps", "md-step", "coupling", "noise", "variates", "precision", "skin"];

/// One setting of a knob.
struct Row {
    knob: usize,
    /// Which curve of the knob (for example the update of `substeps`).
    series: &'static str,
    setting: f64,
    error: f64,
    error_err: f64,
    /// Wall seconds per tau_LJ.
    cost: f64,
    /// Up to two more numbers the knob reports (stability margin, kurtosis, ...; NaN if none).
    extra: [f64; 2],
}

/// The median of `repeats` wall times of `f`, after one untimed call.
fn median_time(repeats: usize, mut f: impl FnMut()) -> f64 {
    f();
    common::timed(repeats, f)[0]
}

/// A thermal (all-mode) D3Q19 fluid of `n^3` nodes with `lambda`, density 1.
fn thermal(n: usize, lambda: f64) -> FluidParams {
    FluidParams::new([n; 3], CollisionParams::new(lambda)).with_density(1.0).with_temperature(1e-4, Noise::AllModes)
}

/// Wall seconds per LB step of a D3Q19 fluid with `params`.
fn fluid_step_cost(params: FluidParams, repeats: usize) -> f64 {
    let mut fluid = Fluid::<D3Q19>::new(params).unwrap_or_else(|e| common::fail(e));
    let steps = (200_000 / fluid.n_nodes()).clamp(2, 200) as u64;
    median_time(repeats, || fluid.run(steps).unwrap_or_else(|e| common::fail(e))) / steps as f64
}

/// `lambda` of viscosity `nu` (sigma^2/tau_LJ) at spacing `a` and step `tau` (eq. 3).
fn shear_eigenvalue(nu: f64, a: f64, tau: f64) -> f64 {
    -2.0 / (6.0 * nu * tau / (a * a) + 1.0)
}

/// The shear wave of wavelength `nodes` lattice nodes: `|rate / (nu k^2) - 1|`.
fn shear_wave_error(lambda: f64, nodes: usize) -> f64 {
    let w =
        validation::shear_wave::<D3Q19>(CollisionParams::new(lambda), nodes, 2.0).unwrap_or_else(|e| common::fail(e));
    (w.nu_uncorrected / w.nu_theory - 1.0).abs()
}

/// The kicked-tail window, tau_LJ: long after the bead's own relaxation (m / zeta = 0.05), and
/// over several periods of the slowest sound mode (0.55 tau_LJ at a = 2).
const TAIL_WINDOW: (f64, f64) = (1.0, 3.0);

/// A bead of mass 1 and bare friction `zeta` (m / tau_LJ) kicked in the deterministic fluid of
/// the resolution knob (spacing `a`, LB step `tau`, shear eigenvalue `lambda`, `nodes` per
/// edge): the mean of `V / V0` minus the momentum plateau over [`TAIL_WINDOW`] (200 instants),
/// divided by the same mean of the periodic box's prediction with the sound modes and without;
/// the populations stored in `precision`.
fn kicked_tail_ratios(a: f64, tau: f64, lambda: f64, nodes: usize, zeta: f64, precision: Precision) -> [f64; 2] {
    let fail = |e: lbmd::Error| -> ! { common::fail(e) };
    let collision = CollisionParams::new(lambda);
    let rho = 0.85 * a * a * a;
    let bead = KickedBead {
        fluid: FluidParams::new([nodes; 3], collision).with_density(rho).with_precision(precision),
        mass: 1.0,
        coupling: PlainFriction::new(zeta * tau).unwrap_or_else(|e| fail(e)),
        substeps: 1,
    };
    let corner = bead.middle_cell();
    let start = [corner[0] + 0.3, corner[1] + 0.6, corner[2] + 0.45];
    let response = bead.response::<D3Q19>(start, (TAIL_WINDOW.1 / tau).ceil() as usize).unwrap_or_else(|e| fail(e));
    let plateau = bead.plateau();
    let nu = collision.shear_viscosity();
    let viscosities = (nu, collision.bulk_viscosity::<D3Q19>(), 1.0 / 3.0);
    let (mut measured, mut sound, mut shear) = (0.0, 0.0, 0.0);
    for i in 0..200 {
        let t = TAIL_WINDOW.0 + (TAIL_WINDOW.1 - TAIL_WINDOW.0) * i as f64 / 199.0;
        let step = (t / tau).round() as usize;
        measured += response[step] - plateau;
        sound +=
            validation::kicked_tail_periodic_with_sound([nodes; 3], (1.0, rho), viscosities, step as f64) - plateau;
        shear += validation::kicked_tail_periodic([nodes; 3], 1.0, rho, nu, step as f64) - plateau;
    }
    [measured / sound, measured / shear]
}

fn resolution(knob: usize, a_list: &[f64], (box_sigma, nu, zeta, repeats): (f64, f64, f64, usize)) -> Vec<Row> {
    a_list
        .iter()
        .map(|&a| {
            let nodes = (box_sigma / a).round() as usize;
            let tau = 0.01 * a * a;
            let lambda = shear_eigenvalue(nu, a, tau);
            let error = shear_wave_error(lambda, nodes);
            let tail = kicked_tail_ratios(a, tau, lambda, nodes, zeta, Precision::F64);
            let cost = fluid_step_cost(thermal(nodes, lambda), repeats) / tau;
            eprintln!(
                "resolution a = {a}: {nodes} nodes per edge, viscosity error {error:.2e}, kicked tail / theory {:.3} \
                 (shear modes only: {:.3}), {cost:.3e} s/tau_LJ",
                tail[0], tail[1]
            );
            Row { knob, series: "shear wave", setting: a, error, error_err: 0.0, cost, extra: tail }
        })
        .collect()
}

fn tau_knob(knob: usize, tau_list: &[f64], (box_sigma, nu, repeats): (f64, f64, usize)) -> Vec<Row> {
    let nodes = box_sigma.round() as usize;
    tau_list
        .iter()
        .filter(|&&tau| refused(tau).is_none())
        .map(|&tau| {
            let lambda = shear_eigenvalue(nu, 1.0, tau);
            let error = shear_wave_error(lambda, nodes);
            let cost = fluid_step_cost(thermal(nodes, lambda), repeats) / tau;
            eprintln!("tau = {tau}: lambda {lambda:.4}, error {error:.2e}, {cost:.3e} s/tau_LJ");
            Row {
                knob,
                series: "shear wave",
                setting: tau,
                error,
                error_err: 0.0,
                cost,
                extra: [2.0 + lambda, f64::NAN],
            }
        })
        .collect()
}

/// Why the thermal LJ scene (kT 1) refuses an LB step `tau`, if it does (printed): the lattice
/// temperature `kT tau^2 / (rho a^5)` must stay in the fluid's range, so `tau <= 0.044 tau_LJ`.
fn refused(tau: f64) -> Option<lbmd::Error> {
    let refusal = Scene { tau, dt: tau, ..Scene::default() }.fluid::<D3Q19>().err();
    if let Some(e) = &refusal {
        eprintln!("tau = {tau} skipped: {e}");
    }
    refusal
}

/// The predicted free-bead temperature error `|T / (1 - m/M) - 1|` and the cost of a 20-bead KG
/// chain in 16^3 per tau_LJ, for `update`, `spreading` and `k` sub-steps of dt = 0.01.
fn coupled(update: Update, spreading: Spreading, k: u32, zeta: f64, repeats: usize) -> (f64, f64) {
    let scene = Scene { tau: 0.01 * k as f64, ..Scene::default() };
    let fail = |e: lbmd::Error| -> ! { common::fail(e) };
    let units = scene.units().unwrap_or_else(|e| fail(e));
    let fluid = scene.fluid::<D3Q19>().unwrap_or_else(|e| fail(e));
    let (m, z) = (units.mass_to_lattice(1.0), units.friction_to_lattice(zeta));
    let friction = FdtFriction::new(z, 1).unwrap_or_else(|e| fail(e)).with_update(update).with_spreading(spreading);
    let t = friction.bead_temperature_lattice::<D3Q19>(&fluid, m, k, 2).unwrap_or_else(|e| fail(e));
    let nodes: usize = fluid.size.iter().product();
    let kt = if update == Update::Midpoint { t.half_step } else { t.full_step };
    let error = (kt / (1.0 - m / (fluid.density * nodes as f64 + m)) - 1.0).abs();
    let (chain, force_field) = KremerGrest::chain(20, 16.0, 1).unwrap_or_else(|e| fail(e));
    let coupling = FdtFriction::new(zeta, 2).unwrap_or_else(|e| fail(e)).with_update(update).with_spreading(spreading);
    let mut system =
        scene.system().and_then(|b| b.beads(chain, force_field).coupling(coupling).build()).unwrap_or_else(|e| fail(e));
    system.run(200).unwrap_or_else(|e| fail(e));
    let steps = (2.0 / scene.tau).round() as u64; // 2 tau_LJ
    let cost = median_time(repeats, || system.run(steps).unwrap_or_else(|e| fail(e))) / 2.0;
    (error, cost)
}

fn substeps(knob: usize, k_list: &[f64], zeta: f64, repeats: usize) -> Vec<Row> {
    let mut rows = vec![];
    for (update, series) in [(Update::Explicit, "explicit"), (Update::Midpoint, "midpoint")] {
        for &k in k_list.iter().filter(|&&k| refused(0.01 * k).is_none()) {
            let (error, cost) = coupled(update, Spreading::Trilinear, k as u32, zeta, repeats);
            eprintln!("k = {k} {series}: bead kT error {error:.2e}, {cost:.3e} s/tau_LJ");
            rows.push(Row { knob, series, setting: k, error, error_err: 0.0, cost, extra: [f64::NAN; 2] });
        }
    }
    rows
}

/// The energy of the chain `particles` run without fluid (NVE, velocity Verlet at `dt`) for 200
/// tau_LJ: its drift (least-squares slope) and its rms fluctuation, both per bead, in kT = 1; an
/// error where the chain does not survive without the fluid's friction.
fn nve_energy(particles: Particles, force_field: ForceField<LennardJones, Fene>, dt: f64) -> lbmd::Result<(f64, f64)> {
    let n = particles.len() as f64;
    let units = lbmd::units::Units::new(1.0, dt, 1.0)?;
    let mut system = SystemBuilder::<D3Q19>::new().beads(particles, force_field).units(units).build()?;
    let (mut t, mut e) = (vec![], vec![]);
    let steps = (200.0 / dt).round() as u64;
    system.run_with(steps, 1, |s| {
        t.push(s.time());
        e.push((s.particles().expect("beads").kinetic_energy() + s.potential_energy()) / n);
    })?;
    let m = e.len() as f64;
    let (mt, me) = (t.iter().sum::<f64>() / m, e.iter().sum::<f64>() / m);
    let sxy: f64 = t.iter().zip(&e).map(|(a, b)| (a - mt) * (b - me)).sum();
    let sxx: f64 = t.iter().map(|a| (a - mt).powi(2)).sum();
    let rms = (e.iter().map(|x| (x - me).powi(2)).sum::<f64>() / m).sqrt();
    Ok((sxy / sxx, rms))
}

/// The MD step at a fixed LB step of 0.04 tau_LJ (k = 0.04 / dt), midpoint update: the chain's
/// half-step temperature over 200 tau_LJ (exact for free beads, so what is left is the MD step's
/// error on the stiff bond), its mean bond length and the energy drift of the same chain
/// without fluid ([`nve_energy`]) in `extra`, and the cost of the coupled run.
fn md_step(knob: usize, dt_list: &[f64], zeta: f64) -> Vec<Row> {
    let fail = |e: lbmd::Error| -> ! { common::fail(e) };
    let mut rows = vec![];
    for &dt in dt_list {
        let scene = Scene { tau: 0.04, dt, ..Scene::default() };
        let (chain, force_field) = KremerGrest::chain(20, 16.0, 1).unwrap_or_else(|e| fail(e));
        let coupling = FdtFriction::new(zeta, 2).unwrap_or_else(|e| fail(e)).with_update(Update::Midpoint);
        let built = scene.system().and_then(|b| b.beads(chain, force_field.clone()).coupling(coupling).build());
        let mut system = match built {
            Ok(s) => s,
            Err(e) => {
                eprintln!("dt = {dt} skipped: {e}");
                continue;
            }
        };
        let (mut kt, mut bond) = (vec![], vec![]);
        let mut sample = |s: &lbmd::system::System| {
            let p = s.particles().expect("beads");
            kt.push(p.half_step_temperature(s.dt()));
            let bonds = s.force_field().expect("beads").topology().bonds();
            let mean: f64 = bonds
                .iter()
                .map(|b| {
                    p.simbox()
                        .minimum_image(
                            &p.positions()[p.index_of(b.i).expect("bonded bead")],
                            &p.positions()[p.index_of(b.j).expect("bonded bead")],
                        )
                        .norm()
                })
                .sum();
            bond.push(mean / bonds.len() as f64);
        };
        let run = system.run(500).and_then(|_| {
            let start = std::time::Instant::now();
            system.run_with(5000, 1, &mut sample).map(|_| start.elapsed().as_secs_f64() / 200.0)
        });
        match run {
            Ok(cost) => {
                let t = lbmd::observables::block_average(&kt, 20).unwrap_or_else(|e| fail(e));
                let b = bond.iter().sum::<f64>() / bond.len() as f64;
                let nve = nve_energy(system.particles().expect("beads").clone(), force_field, dt);
                let (drift, nve) = match nve {
                    Ok((drift, rms)) => (drift, format!("drift {drift:.2e} kT/tau_LJ, rms {rms:.2e} kT")),
                    Err(e) => (f64::NAN, format!("unstable without the fluid ({e})")),
                };
                eprintln!(
                    "dt = {dt} (k {}): chain kT {:.4} +- {:.4}, mean bond {b:.4}, NVE energy per bead: {nve}; \
                     {cost:.3e} s/tau_LJ",
                    (0.04 / dt).round(),
                    t.mean,
                    t.error
                );
                rows.push(Row {
                    knob,
                    series: "chain, midpoint",
                    setting: dt,
                    error: (t.mean - 1.0).abs(),
                    error_err: t.error,
                    cost,
                    extra: [b, drift],
                });
            }
            Err(e) => eprintln!("dt = {dt} skipped: {e}"),
        }
    }
    rows
}

fn coupling(knob: usize, zeta: f64, repeats: usize) -> Vec<Row> {
    let cases = [
        (Update::Explicit, Spreading::Trilinear, "explicit trilinear"),
        (Update::Midpoint, Spreading::Trilinear, "midpoint trilinear"),
        (Update::Explicit, Spreading::PairDeposit, "explicit pair"),
        (Update::Midpoint, Spreading::PairDeposit, "midpoint pair"),
    ];
    cases
        .iter()
        .enumerate()
        .map(|(i, &(update, spreading, series))| {
            let (error, cost) = coupled(update, spreading, 4, zeta, repeats);
            eprintln!("coupling {series} (tau 0.04, k 4): bead kT error {error:.2e}, {cost:.3e} s/tau_LJ");
            Row { knob, series, setting: i as f64, error, error_err: 0.0, cost, extra: [f64::NAN; 2] }
        })
        .collect()
}

/// The thermal 15^3 fluid of the noise, variates and precision knobs with `noise`, `variates`
/// and `precision`, and its equilibrium over `samples` samples (every 5 LB steps, 20 blocks).
fn noise_scene(
    noise: Noise,
    variates: Variates,
    precision: Precision,
    samples: usize,
) -> (FluidParams, validation::ThermalEquilibrium) {
    let params = thermal(15, shear_eigenvalue(2.4, 1.0, 0.01))
        .with_temperature(1e-4, noise)
        .with_variates(variates)
        .with_precision(precision)
        .with_seed(3);
    let eq = validation::thermal_equilibrium::<D3Q19>(params, 500, samples, 5, 20).unwrap_or_else(|e| common::fail(e));
    (params, eq)
}

fn noise(knob: usize, samples: usize, repeats: usize) -> Vec<Row> {
    let mut rows = vec![];
    for (i, (model, series)) in [(Noise::Stress, "stress"), (Noise::AllModes, "all modes")].into_iter().enumerate() {
        let (params, eq) = noise_scene(model, Variates::Uniform, Precision::F64, samples);
        // The shortest wavelength, where stress-only noise leaves the fluid coldest (AD98 Fig. 4).
        let shortest = eq.spectrum.last().expect("a box of 15 has 7 wave numbers");
        let (error, error_err) = ((shortest.transverse.mean - 1.0).abs(), shortest.transverse.error);
        let longitudinal = shortest.longitudinal;
        let kurtosis = eq.velocity_kurtosis;
        let cost = fluid_step_cost(params, repeats) / 0.01;
        eprintln!(
            "noise {series}: |S_T(k_max) - 1| {error:.3} +- {error_err:.3}, S_L(k_max) - 1 {:.3} +- {:.3}, \
             excess kurtosis of u_x {:.3} +- {:.3}, {cost:.3e} s/tau_LJ",
            longitudinal.mean - 1.0,
            longitudinal.error,
            kurtosis.mean,
            kurtosis.error
        );
        rows.push(Row { knob, series, setting: i as f64, error, error_err, cost, extra: [kurtosis.mean, f64::NAN] });
    }
    rows
}

/// Uniform against Gaussian variates, all-mode noise on the noise knob's 15^3 fluid. Error: the
/// node kT against its exact equipartition factor. Extras: the excess kurtosis of `u_x` and of
/// an even ghost mode (Gaussian: 0).
fn variates(knob: usize, samples: usize, repeats: usize) -> Vec<Row> {
    let mut rows = vec![];
    for (i, (v, series)) in [(Variates::Uniform, "uniform"), (Variates::Gaussian, "Gaussian")].into_iter().enumerate() {
        let (params, eq) = noise_scene(Noise::AllModes, v, Precision::F64, samples);
        let want = validation::equipartition_factor([15; 3]);
        let (error, error_err) = ((eq.kt_node_ratio.mean / want - 1.0).abs(), eq.kt_node_ratio.error / want);
        let (ku, kg) = (eq.velocity_kurtosis, eq.ghost_kurtosis);
        let cost = fluid_step_cost(params, repeats) / 0.01;
        eprintln!(
            "variates {series}: |kT / equipartition - 1| {error:.4} +- {error_err:.4}, excess kurtosis of u_x \
             {:.4} +- {:.4}, of an even ghost {:.4} +- {:.4}, {cost:.3e} s/tau_LJ",
            ku.mean, ku.error, kg.mean, kg.error
        );
        rows.push(Row { knob, series, setting: i as f64, error, error_err, cost, extra: [ku.mean, kg.mean] });
    }
    rows
}

/// f64 against f32 populations. Error: the node kT of the noise knob's 15^3 fluid against its
/// equipartition factor. Extras: the 16-node shear wave's viscosity against eq. 3 and the kicked
/// bead's tail over its theory, at the scene's lambda and a = 1. Cost: a thermal 96^3 box.
fn precision(knob: usize, (nu, zeta): (f64, f64), samples: usize, repeats: usize) -> Vec<Row> {
    let lambda = shear_eigenvalue(nu, 1.0, 0.01);
    let mut rows = vec![];
    for (i, (p, series)) in [(Precision::F64, "f64"), (Precision::F32, "f32")].into_iter().enumerate() {
        let (_, eq) = noise_scene(Noise::AllModes, Variates::Uniform, p, samples);
        let want = validation::equipartition_factor([15; 3]);
        let (error, error_err) = ((eq.kt_node_ratio.mean / want - 1.0).abs(), eq.kt_node_ratio.error / want);
        let wave = FluidParams::new([16, 1, 1], CollisionParams::new(lambda)).with_precision(p);
        let wave = validation::shear_wave_of::<D3Q19>(wave, 2.0).unwrap_or_else(|e| common::fail(e));
        let viscosity = wave.nu_measured / wave.nu_theory - 1.0;
        let [tail, _] = kicked_tail_ratios(1.0, 0.01, lambda, 16, zeta, p);
        let cost = fluid_step_cost(thermal(96, lambda).with_precision(p), repeats) / 0.01;
        eprintln!(
            "precision {series}: |kT / equipartition - 1| {error:.4} +- {error_err:.4}, viscosity / eq. 3 - 1              {viscosity:+.3e}, kicked tail / theory {tail:.5}, {cost:.3e} s/tau_LJ (96^3)"
        );
        rows.push(Row { knob, series, setting: i as f64, error, error_err, cost, extra: [viscosity, tail] });
    }
    rows
}

fn skin(knob: usize, skin_list: &[f64], chains: usize, repeats: usize) -> Vec<Row> {
    let fail = |e: lbmd::Error| -> ! { common::fail(e) };
    let (melt, force_field) = KremerGrest::melt(chains, 20, 0.85).unwrap_or_else(|e| fail(e));
    let steps = 200u64;
    let run = |skin: f64| -> (Vec<f64>, f64) {
        let build = |p: Particles, ff: ForceField<LennardJones, Fene>| {
            SystemBuilder::<D3Q19>::new()
                .beads(p, ff.with_skin(skin))
                .units(lbmd::units::Units::new(1.0, 0.005, 1.0).unwrap_or_else(|e| fail(e)))
                .build()
                .unwrap_or_else(|e| fail(e))
        };
        let mut system = build(melt.clone(), force_field.clone());
        let mut energy = Vec::with_capacity(steps as usize);
        system.run_with(steps, 1, |s| energy.push(s.potential_energy())).unwrap_or_else(|e| fail(e));
        let cost = median_time(repeats, || {
            let mut s = build(system.particles().expect("beads").clone(), force_field.clone());
            s.run(steps).unwrap_or_else(|e| fail(e));
        }) / (steps as f64 * 0.005);
        (energy, cost)
    };
    let (reference, _) = run(0.0);
    skin_list
        .iter()
        .map(|&s| {
            let (energy, cost) = run(s);
            let error = energy.iter().zip(&reference).map(|(e, r)| ((e - r) / r).abs()).fold(0.0, f64::max);
            eprintln!("skin {s}: max relative pair-energy difference {error:.2e}, {cost:.3e} s/tau_LJ");
            Row { knob, series: "melt", setting: s, error, error_err: 0.0, cost, extra: [f64::NAN; 2] }
        })
        .collect()
}

/// Errors below this are drawn at it (an exact scheme's 1e-16 would squash the log axis).
const ERROR_FLOOR: f64 = 1e-5;

/// Marks the rows of each knob that no other row of the same knob beats in both error and cost.
fn pareto(rows: &[Row]) -> Vec<bool> {
    rows.iter()
        .map(|r| {
            !rows.iter().any(|o| {
                o.knob == r.knob && o.error <= r.error && o.cost <= r.cost && (o.error < r.error || o.cost < r.cost)
            })
        })
        .collect()
}

/// One curve per series of the knobs `pick` accepts, and the Pareto points among them.
fn knob_curves(rows: &[Row], front: &[bool], series: &[(usize, &str)], pick: impl Fn(usize) -> bool) -> Vec<Curve> {
    let mut curves: Vec<Curve> = series
        .iter()
        .filter(|(k, _)| pick(*k))
        .map(|&(k, s)| {
            let points = rows
                .iter()
                .filter(|r| (r.knob, r.series) == (k, s))
                .map(|r| (r.cost, r.error.max(ERROR_FLOOR)))
                .collect();
            let name = format!("{} {s}", KNOBS[k]);
            // A series of one setting is a point, not a line.
            if rows.iter().filter(|r| (r.knob, r.series) == (k, s)).count() == 1 {
                Curve::markers(name, points)
            } else {
                Curve::line(name, points)
            }
        })
        .collect();
    let on_front = rows
        .iter()
        .zip(front)
        .filter(|(r, p)| **p && pick(r.knob))
        .map(|(r, _)| (r.cost, r.error.max(ERROR_FLOOR)))
        .collect();
    curves.push(Curve::markers("Pareto front", on_front));
    curves
}

/// What accuracy costs in time, knob by knob (error against cost, Pareto front; LJ units).
#[derive(clap::Parser, Debug)]
pub struct Flags {
    /// The knob measured: resolution | tau | substeps | md-step | coupling | noise | variates | precision | skin | all
    #[arg(long, value_name = "KNOB", default_value = "all")]
    knob: String,
    /// Lattice spacings of the resolution knob
    #[arg(long, value_name = "SIGMA", value_delimiter = ',', default_value = "2,1,0.5,0.25", value_parser = positive)]
    a_list: Vec<f64>,
    /// LB time steps of the tau knob
    #[arg(long, value_name = "TAU_LJ", value_delimiter = ',', default_value = "0.0025,0.005,0.01,0.02,0.03,0.04", value_parser = positive)]
    tau_list: Vec<f64>,
    /// MD sub-steps per LB step of the substeps knob (dt 0.01)
    #[arg(long, value_name = "COUNT", value_delimiter = ',', default_value = "1,2,3,4", value_parser = at_least::<u32, 1>)]
    k_list: Vec<u32>,
    /// MD time steps of the md-step knob at tau 0.04
    #[arg(long, value_name = "TAU_LJ", value_delimiter = ',', default_value = "0.02,0.01,0.005,0.0025", value_parser = positive)]
    dt_list: Vec<f64>,
    /// Verlet skins of the skin knob
    #[arg(long, value_name = "SIGMA", value_delimiter = ',', default_value = "0.1,0.2,0.3,0.4,0.6,0.8", value_parser = non_negative)]
    skin_list: Vec<f64>,
    /// Bare friction of the coupling knobs and the kicked bead
    #[arg(long, value_name = "M/TAU_LJ", default_value_t = 20.8, value_parser = positive)]
    zeta: f64,
    /// Box edge of the resolution and tau knobs
    #[arg(long, value_name = "SIGMA", default_value_t = 16.0, value_parser = positive)]
    r#box: f64,
    /// Solvent kinematic viscosity
    #[arg(long, value_name = "SIGMA^2/TAU_LJ", default_value_t = 2.4, value_parser = positive)]
    nu: f64,
    /// Samples of the noise knob's spectrum (every 5 LB steps)
    #[arg(long, value_name = "COUNT", default_value_t = 4000, value_parser = at_least::<usize, 40>)]
    samples: usize,
    /// Chains of 20 beads in the skin knob's melt
    #[arg(long, value_name = "COUNT", default_value_t = 50, value_parser = at_least::<usize, 1>)]
    melt_chains: usize,
    /// Timed repeats (median)
    #[arg(long, value_name = "COUNT", default_value_t = 3, value_parser = at_least::<usize, 1>)]
    repeats: usize,
    /// Error the summary's recommendation must reach
    #[arg(long, value_name = "FRACTION", default_value_t = 0.01, value_parser = positive)]
    target: f64,
    #[command(flatten)]
    run: Run,
}

/// The program (`cargo run --release --bin accuracy_cost -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("accuracy_cost", |f| f.run.output());
    let knob = f.knob.clone();
    let (a_list, tau_list, dt_list, skin_list) =
        (f.a_list.clone(), f.tau_list.clone(), f.dt_list.clone(), f.skin_list.clone());
    let k_list: Vec<f64> = f.k_list.iter().map(|&k| k as f64).collect();
    let (zeta, box_sigma, nu, samples, chains, repeats, target) =
        (f.zeta, f.r#box, f.nu, f.samples, f.melt_chains, f.repeats, f.target);
    let chosen: Vec<usize> = if knob == "all" {
        (0..KNOBS.len()).collect()
    } else {
        match KNOBS.iter().position(|k| *k == knob) {
            Some(i) => vec![i],
            None => common::fail(format!("--knob {knob}: valid are {} or all", KNOBS.join(", "))),
        }
    };
    let mut rows = vec![];
    for &i in &chosen {
        rows.extend(match KNOBS[i] {
            "resolution" => resolution(i, &a_list, (box_sigma, nu, zeta, repeats)),
            "tau" => tau_knob(i, &tau_list, (box_sigma, nu, repeats)),
            "substeps" => substeps(i, &k_list, zeta, repeats),
            "md-step" => md_step(i, &dt_list, zeta),
            "coupling" => coupling(i, zeta, repeats),
            "noise" => noise(i, samples, repeats),
            "variates" => variates(i, samples, repeats),
            "precision" => precision(i, (nu, zeta), samples, repeats),
            _ => skin(i, &skin_list, chains, repeats),
        });
    }
    let front = pareto(&rows);
    let mut series: Vec<(usize, &str)> = rows.iter().map(|r| (r.knob, r.series)).collect();
    series.dedup();
    let series_index = |r: &Row| series.iter().position(|s| *s == (r.knob, r.series)).expect("listed") as f64;
    let names: Vec<String> = series.iter().enumerate().map(|(i, (k, s))| format!("{i} = {} {s}", KNOBS[*k])).collect();
    write_csv(
        &out.join("accuracy_cost.csv"),
        &format!(
            "knob,series,setting,error,error_err,cost,pareto,extra1,extra2 (knob: {}; series: {}; cost in wall s per \
             tau_LJ; extra1, extra2: the kicked tail over its theory with and without sound for resolution; stability \
             margin 2 + lambda for tau; mean bond length and NVE energy drift per \
             bead per tau_LJ (kT) for md-step; excess kurtosis of u_x for noise; that of u_x and of an even ghost \
             mode for variates; the shear wave's viscosity over eq. 3 minus 1 and the kicked tail over its theory \
             for precision)",
            KNOBS.iter().enumerate().map(|(i, k)| format!("{i} = {k}")).collect::<Vec<_>>().join(", "),
            names.join(", ")
        ),
        rows.iter().zip(&front).map(|(r, &p)| {
            vec![
                r.knob as f64,
                series_index(r),
                r.setting,
                r.error,
                r.error_err,
                r.cost,
                p as u8 as f64,
                r.extra[0],
                r.extra[1],
            ]
        }),
    );
    for &i in &chosen {
        let curves = knob_curves(&rows, &front, &series, |k| k == i);
        let file = format!("accuracy_cost_{}.png", KNOBS[i]);
        plot(
            &out.join(file),
            &format!("{}: error against cost", KNOBS[i]),
            "wall s per tau_LJ",
            "error",
            &curves,
            Scale::LogLog,
        );
    }
    let all = knob_curves(&rows, &front, &series, |_| true);
    plot(
        &out.join("accuracy_cost.png"),
        "Error against cost, knob by knob",
        "wall s per tau_LJ",
        "error",
        &all,
        Scale::LogLog,
    );
    for &i in &chosen {
        let best = rows
            .iter()
            .filter(|r| r.knob == i && r.error - 2.0 * r.error_err <= target)
            .min_by(|a, b| a.cost.total_cmp(&b.cost));
        summary.report(&format!("{}_cheapest_setting", KNOBS[i]), best.map_or(f64::NAN, |r| r.setting));
        summary.report(&format!("{}_cheapest_error", KNOBS[i]), best.map_or(f64::NAN, |r| r.error));
        summary.report(&format!("{}_cheapest_cost", KNOBS[i]), best.map_or(f64::NAN, |r| r.cost));
    }
    summary.write(&out);
}
