//! The headline scene: a Kremer-Grest chain in a thermal D3Q19 fluid with FDT friction, built
//! from a `Scene` in Lennard-Jones units. Total momentum is conserved to round-off, the bead
//! temperature is what the discrete scheme predicts (`bead_temperature`), and the chain's size
//! is that of the same chain under a Langevin thermostat without fluid (statics do not depend
//! on the solvent's dynamics), each within errors from block averages; and the README's program
//! (`examples/polymer_in_solvent.rs`) runs.

use lbmd::lattice::D3Q19;
use lbmd::observables::block_average;
use lbmd::observables::polymer::gyration_radius_sq;
use lbmd::prelude::*;

const N: usize = 10;
/// FDT friction, m / tau_LJ (AD99's 20.8 rounded).
const ZETA: f64 = 20.0;

/// `R_g^2` of the chain every tau_LJ for `samples` tau_LJ under a Langevin thermostat
/// (kT 1, friction 1 m/tau_LJ, dt 0.01 tau_LJ), after 100 tau_LJ.
fn langevin_rg2(samples: usize) -> Vec<f64> {
    let (chain, force_field) = KremerGrest::chain(N, 10.0, 4).unwrap();
    let mut s = SystemBuilder::<D3Q19>::new()
        .beads(chain, force_field)
        .units(Units::new(1.0, 0.01, 1.0).unwrap())
        .thermostat(Langevin::new(1.0, 1.0, 5).unwrap())
        .build()
        .unwrap();
    s.run(10_000).unwrap();
    let mut rg2 = vec![];
    s.run_with(100 * samples as u64, 100, |s| {
        rg2.push(gyration_radius_sq(&s.particles().unwrap().unwrapped_positions(0..N).unwrap()).unwrap())
    })
    .unwrap();
    rg2
}

#[test]
fn chain_in_a_thermal_fluid() {
    let scene = Scene { grid: [10; 3], seed: 11, ..Scene::default() };
    let (chain, force_field) = KremerGrest::chain(N, 10.0, 3).unwrap();
    let mut s = scene
        .system()
        .unwrap()
        .beads(chain, force_field)
        .coupling(FdtFriction::new(ZETA, 12).unwrap())
        .build()
        .unwrap();
    s.run(5_000).unwrap();
    let fluid_mass = s.units().mass_from_lattice(s.fluid().unwrap().total_mass());
    let p0 = s.total_momentum();
    let (mut rg2, mut kt, mut drift) = (vec![], vec![], 0.0f64);
    s.run_with(100_000, 100, |s| {
        let beads = s.particles().unwrap();
        rg2.push(gyration_radius_sq(&beads.unwrapped_positions(0..N).unwrap()).unwrap());
        kt.push(beads.temperature());
        drift = drift.max((s.total_momentum() - p0).norm());
    })
    .unwrap();
    assert!(drift < 1e-13 * fluid_mass, "total momentum drifted by {drift:e} (fluid mass {fluid_mass})");

    // Bead temperature: the linear-response prediction of the explicit scheme, in the scene's units.
    let predicted = scene.bead_temperature::<D3Q19>(&FdtFriction::new(ZETA, 0).unwrap(), 1.0, 2).unwrap().full_step;
    let kt = block_average(&kt, 20).unwrap();
    assert!((kt.mean - predicted).abs() < 4.0 * kt.error, "bead kT {} +- {}, predicted {predicted}", kt.mean, kt.error);

    let fluid_rg2 = block_average(&rg2, 20).unwrap();
    let reference = block_average(&langevin_rg2(10_000), 20).unwrap();
    let sigma = fluid_rg2.error.hypot(reference.error);
    assert!(
        (fluid_rg2.mean - reference.mean).abs() < 3.0 * sigma,
        "R_g^2 {} +- {} in the fluid, {} +- {} under Langevin",
        fluid_rg2.mean,
        fluid_rg2.error,
        reference.mean,
        reference.error
    );
    eprintln!(
        "bead kT {:.4} +- {:.4} (predicted {predicted:.4}); R_g^2 {:.3} +- {:.3} (Langevin {:.3} +- {:.3})",
        kt.mean, kt.error, fluid_rg2.mean, fluid_rg2.error, reference.mean, reference.error
    );
}

/// The README's program, shortened (1000 LB steps measured after its 10^4 of equilibration).
#[test]
fn the_readme_program_runs() {
    let (rg2, kt) = crate::polymer_in_solvent::polymer_in_solvent(1_000).unwrap();
    assert!(rg2.mean > 1.0 && rg2.mean < 20.0 && kt.mean > 0.5 && kt.mean < 2.0, "{rg2:?} {kt:?}");
}

/// Rouse dynamics without fluid (the reduced version of `polymer_chain --solvent langevin`): the
/// centre of mass of a Langevin chain diffuses with `D = kT / (N zeta)` whatever its internal
/// forces (they cancel), measured from the multiple-tau correlator's MSD at lags of 10-100
/// tau_LJ, within 4 standard errors of 10 blocks of the run.
#[test]
fn langevin_chain_diffuses_with_the_rouse_coefficient() {
    use lbmd::observables::{Correlation, Correlator, polymer::center};
    let (zeta, kt) = (20.8, 1.0);
    let (chain, force_field) = KremerGrest::chain(N, 24.0, 6).unwrap();
    let mut s = SystemBuilder::<D3Q19>::new()
        .beads(chain, force_field)
        .units(Units::new(1.0, 0.01, 1.0).unwrap())
        .thermostat(Langevin::new(kt, zeta, 7).unwrap())
        .build()
        .unwrap();
    s.run(10_000).unwrap();
    // Ten blocks of 1000 tau_LJ, each with its own correlator, sampled every 0.1 tau_LJ.
    let d: Vec<f64> = (0..10)
        .map(|_| {
            let mut msd = Correlator::new(Correlation::SquareDistance, 3, 16, 2).unwrap();
            s.run_with(100_000, 10, |s| {
                let r = s.particles().unwrap().unwrapped_positions(0..N).unwrap();
                msd.push(center(&r).unwrap().as_slice()).unwrap();
            })
            .unwrap();
            let fit: Vec<f64> = msd
                .result()
                .into_iter()
                .filter(|&(lag, _)| (100..=1000).contains(&lag))
                .map(|(lag, v)| v / (6.0 * lag as f64 * 0.1))
                .collect();
            fit.iter().sum::<f64>() / fit.len() as f64
        })
        .collect();
    let d = block_average(&d, 10).unwrap();
    let rouse = kt / (N as f64 * zeta);
    assert!((d.mean - rouse).abs() < 4.0 * d.error, "D = {} +- {}, Rouse {rouse}", d.mean, d.error);
    eprintln!("D = {:.5} +- {:.5}, Rouse {rouse:.5}", d.mean, d.error);
}

/// One block of a chain run: `D_L` from the centre of mass's MSD at a lag of 10 tau_LJ, the mean
/// `<1/R_h>`, and the ratio of the short-time mobilities of the Rouse modes 2 and 4,
/// `<|X_p(t + l) - X_p(t)|^2>` at `l` = 2 tau_LJ.
struct Block {
    d: f64,
    inv_rh: f64,
    mode_ratio: f64,
}

fn chain_block(s: &mut System, samples: u64, every: u64, sample_dt: f64) -> Block {
    use lbmd::observables::polymer::{center, inverse_hydrodynamic_radius, rouse_mode};
    let (mut com, mut x2, mut x4, mut inv_rh) = (vec![], vec![], vec![], 0.0);
    s.run_with(samples * every, every, |s| {
        let r = s.particles().unwrap().unwrapped_positions(0..N).unwrap();
        com.push(center(&r).unwrap());
        x2.push(rouse_mode(&r, 2).unwrap());
        x4.push(rouse_mode(&r, 4).unwrap());
        inv_rh += inverse_hydrodynamic_radius(&r).unwrap() / samples as f64;
    })
    .unwrap();
    let msd = |x: &[Vector3<f64>], lag: usize| {
        (0..x.len() - lag).map(|t| (x[t + lag] - x[t]).norm_squared()).sum::<f64>() / (x.len() - lag) as f64
    };
    let lag = (10.0 / sample_dt).round() as usize;
    let short = (2.0 / sample_dt).round() as usize;
    Block { d: msd(&com, lag) / (6.0 * lag as f64 * sample_dt), inv_rh, mode_ratio: msd(&x2, short) / msd(&x4, short) }
}

/// Zimm, not Rouse (the reduced version of `polymer_chain` and `rouse_scaling`, docs/validation.md
/// section 8): a 10-bead chain in a 12^3 fluid, 10 blocks of 200 tau_LJ after 200.
/// - Its box-corrected `D_inf = D_L + 2.837297 kT / (6 pi eta L)` lies between 0.9 and 1 times
///   Kirkwood's `kT / (N zeta_eff) + kT <1/R_h> / (6 pi eta)`, within 3 standard errors. The
///   preaveraged Kirkwood value is an upper bound of the long-time D, a few per cent above it for
///   short chains (section 8.2 measures 2.6-6.5 %); the Rouse value `kT / (N zeta_eff)` is 3x
///   lower.
/// - Hydrodynamic interaction speeds up the long-wavelength modes more: the mobility of Rouse
///   mode 2 relative to mode 4 (the ratio of their mean-square displacements over 2 tau_LJ) is
///   larger in the fluid than under Langevin by more than 3 standard errors of 10 blocks. Under
///   Langevin the ratio tends to 1 at lags far below tau_4 (the beads' friction alone moves every
///   mode alike); at 2 tau_LJ the restoring forces slow mode 4's displacement more, in both
///   solvents. The statics are the same in both, so the excess is the Zimm speed-up,
///   `tau_p ~ (N/p)^(3 nu)` against `(N/p)^(1 + 2 nu)` (section 8.2: `tau_2 / tau_4` = 3.7 in the
///   fluid, 5.0 under Langevin, a ratio 1.36), measured where its statistics are good: slopes of
///   the `tau_p` themselves need runs 10x this long.
#[test]
fn chain_in_a_fluid_has_zimm_dynamics() {
    use lbmd::mapping::{KickedBead, effective_friction_of};
    let (zeta, kt, l, every, samples) = (20.8, 1.0, 12.0, 10, 2000);
    let scene = Scene { grid: [12; 3], seed: 21, ..Scene::default() };
    let sample_dt = every as f64 * scene.tau;
    let (chain, force_field) = KremerGrest::chain(N, l, 22).unwrap();
    let mut s = scene
        .system()
        .unwrap()
        .beads(chain, force_field)
        .coupling(FdtFriction::new(zeta, 23).unwrap())
        .build()
        .unwrap();
    s.run(20_000).unwrap();
    let blocks: Vec<Block> = (0..10).map(|_| chain_block(&mut s, samples, every, sample_dt)).collect();
    let d = block_average(&blocks.iter().map(|b| b.d).collect::<Vec<f64>>(), 10).unwrap();
    let inv_rh = blocks.iter().map(|b| b.inv_rh).sum::<f64>() / 10.0;
    let fluid_ratio = block_average(&blocks.iter().map(|b| b.mode_ratio).collect::<Vec<f64>>(), 10).unwrap();

    let units = scene.units().unwrap();
    let kicked = KickedBead {
        fluid: scene.fluid::<D3Q19>().unwrap(),
        mass: units.mass_to_lattice(1.0),
        coupling: PlainFriction::new(units.friction_to_lattice(zeta)).unwrap(),
        substeps: 1,
    };
    let zeta_eff = units.friction_from_lattice(effective_friction_of::<D3Q19>(&kicked, 2, 3000).unwrap().0);
    let eta = scene.density * scene.viscosity;
    let oseen = kt / (6.0 * std::f64::consts::PI * eta);
    let d_inf = d.mean + 2.837297 * oseen / l;
    let d_kirkwood = kt / (N as f64 * zeta_eff) + oseen * inv_rh;
    assert!(
        d_inf < d_kirkwood + 3.0 * d.error && d_inf > 0.9 * d_kirkwood - 3.0 * d.error,
        "D_inf {d_inf} +- {} against Kirkwood {d_kirkwood}",
        d.error
    );

    let (chain, force_field) = KremerGrest::chain(N, 24.0, 24).unwrap();
    let mut langevin = SystemBuilder::<D3Q19>::new()
        .beads(chain, force_field)
        .units(units)
        .thermostat(Langevin::new(kt, zeta, 25).unwrap())
        .build()
        .unwrap();
    langevin.run(20_000).unwrap();
    let blocks: Vec<Block> = (0..10).map(|_| chain_block(&mut langevin, samples, every, sample_dt)).collect();
    let rouse_ratio = block_average(&blocks.iter().map(|b| b.mode_ratio).collect::<Vec<f64>>(), 10).unwrap();
    let sigma = fluid_ratio.error.hypot(rouse_ratio.error);
    assert!(
        fluid_ratio.mean - rouse_ratio.mean > 3.0 * sigma,
        "mode 2 / mode 4 short-time mobility {} +- {} in the fluid, {} +- {} under Langevin",
        fluid_ratio.mean,
        fluid_ratio.error,
        rouse_ratio.mean,
        rouse_ratio.error
    );
    eprintln!(
        "D_inf {d_inf:.5} +- {:.5} (Kirkwood {d_kirkwood:.5}, zeta_eff {zeta_eff:.2}); mode 2 / mode 4 mobility \
         {:.3} +- {:.3} in the fluid, {:.3} +- {:.3} under Langevin",
        d.error, fluid_ratio.mean, fluid_ratio.error, rouse_ratio.mean, rouse_ratio.error
    );
}

/// The README's system after 200 LB steps has the fingerprints that `python/tests/` checks the
/// Python package against (`python/tests/readme_fingerprints.txt`): Rust and Python run it bit
/// for bit alike. A change that moves the state's last bits updates that file, once, for both.
#[test]
fn the_readme_system_has_the_fingerprints_python_checks() {
    let (chain, force_field) = KremerGrest::chain(20, 16.0, 1).unwrap();
    let mut system = Scene::default()
        .system()
        .unwrap()
        .beads(chain, force_field)
        .coupling(FdtFriction::new(20.0, 2).unwrap())
        .build()
        .unwrap();
    system.run(200).unwrap();
    let got =
        format!("{:016x} {:016x}", system.fluid().unwrap().fingerprint(), system.particles().unwrap().fingerprint());
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/python/tests/readme_fingerprints.txt");
    let want = std::fs::read_to_string(path).unwrap();
    assert_eq!(got, want.trim(), "the README system's fingerprints after 200 steps (fluid, beads)");
}
