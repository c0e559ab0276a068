//! A scene in physical units (`lbmd::scene`): conversions, the same physics in any units, and
//! every refusal of a scene whose parts disagree, each with its message.

use lbmd::Error;
use lbmd::coupling::{FdtFriction, PlainFriction};
use lbmd::lattice::{CollisionParams, D3Q18, D3Q19, Fluid, FluidParams, Noise};
use lbmd::particles::{Fene, ForceField, KremerGrest, Langevin, LennardJones, Particles, Topology};
use lbmd::scene::Scene;
use lbmd::system::{System, SystemBuilder};
use nalgebra::Vector3;

/// The name and message of a refusal (a parameter out of range or two parts that disagree).
fn refusal<T>(r: lbmd::Result<T>) -> (String, String) {
    match r {
        Err(Error::InvalidParameter { name, value, valid }) => (name.to_string(), format!("{value}: {valid}")),
        Err(Error::SceneMismatch { what, this, that, fix }) => (what.to_string(), format!("{this} | {that} | {fix}")),
        Err(e) => panic!("another error: {e}"),
        Ok(_) => panic!("accepted"),
    }
}

/// AD98 section 3.3: nu = 2.4 sigma^2/tau_LJ gives lambda = -1.7483 at tau = 1e-2 tau_LJ and
/// -1.9716 at 1e-3; kT converts with tau^2 / (mu a^2), mu = rho a^3; tau / dt must be whole.
#[test]
fn scene_converts_as_section_3_3() {
    let base = Scene { grid: [8; 3], kt: 0.1, ..Scene::default() };
    let f = base.fluid::<D3Q18>().unwrap();
    assert!((f.collision.shear + 1.7483).abs() < 5e-5, "{}", f.collision.shear);
    assert!((f.density - 1.0).abs() < 1e-15 && (f.kt - 1e-5 / 0.85).abs() < 1e-18);
    assert_eq!((base.substeps().unwrap(), f.noise), (1, Noise::AllModes));
    let fine = Scene { tau: 1e-3, dt: 2.5e-4, ..base };
    assert!((fine.fluid::<D3Q18>().unwrap().collision.shear + 1.9716).abs() < 5e-5);
    assert_eq!(fine.substeps().unwrap(), 4);
    assert_eq!(Scene { kt: 0.0, ..base }.fluid::<D3Q19>().unwrap().noise, Noise::None);
    // zeta = 1 m/tau_0 is zeta tau / mu = 0.01 / 0.85 in lattice units (mu = rho a^3).
    assert!((base.units().unwrap().friction_to_lattice(1.0) - 0.01 / 0.85).abs() < 1e-15);
    let (name, why) = refusal(Scene { dt: 0.003, ..base }.substeps());
    assert_eq!(name, "tau / dt");
    assert!(why.contains("3.3333: a whole number"), "{why}");
    assert_eq!(refusal(Scene { viscosity: -1.0, ..base }.fluid::<D3Q19>()).0, "kinematic viscosity nu");
    assert_eq!(refusal(Scene { density: 0.0, ..base }.units()).0, "solvent density");
    // Too hot for the lattice: the refusal is in the scene's terms, with what to change.
    let (name, why) = refusal(Scene { a: 0.5, kt: 1.0, ..base }.fluid::<D3Q19>());
    assert_eq!(name, "kT");
    assert!(
        why.contains("1.0000 (scene units)") && why.contains("a smaller kT or tau, a larger density or a"),
        "{why}"
    );
    assert!(why.contains("tau = 0.010000") && why.contains("rho = 0.85000") && why.contains("a = 0.50000"), "{why}");
}

/// A Kremer-Grest chain of `n` beads in `scene`, scaled from Lennard-Jones units by `length`,
/// `mass` and `time` (a quantity `L^l M^m T^t` has the value `length^l mass^m time^t` times its
/// LJ value), coupled by FDT friction 20 m / tau_LJ.
fn scaled_chain(scene: Scene, n: usize, (length, mass, time): (f64, f64, f64)) -> System<D3Q19> {
    let energy = mass * length * length / (time * time);
    let scene = Scene {
        a: scene.a * length,
        tau: scene.tau * time,
        dt: scene.dt * time,
        density: scene.density * mass / length.powi(3),
        viscosity: scene.viscosity * length * length / time,
        kt: scene.kt * energy,
        ..scene
    };
    let l = scene.grid[0] as f64 * scene.a;
    let (lj, _) = KremerGrest::chain(n, l / length, 3).unwrap();
    let mut beads = Particles::new(scene.simbox().unwrap());
    for r in lj.positions() {
        beads.add(r * length, Vector3::zeros(), mass, 0).unwrap();
    }
    let ff = ForceField::new(1)
        .with_pair(0, 0, LennardJones::wca(energy, length).unwrap())
        .with_bonds(Topology::linear_chain(0, n), Fene::new(30.0 * energy / (length * length), 1.5 * length).unwrap());
    scene.system().unwrap().beads(beads, ff).coupling(FdtFriction::new(20.0 * mass / time, 5).unwrap()).build().unwrap()
}

/// The same physics in other units is the same trajectory: lengths x2, masses x3, times x5
/// (energies x0.48) give positions x2 and velocities x0.4 to round-off after 50 LB steps.
#[test]
fn scene_is_the_same_physics_in_any_units() {
    let scene = Scene { grid: [8; 3], ..Scene::default() };
    let (mut lj, mut other) = (scaled_chain(scene, 8, (1.0, 1.0, 1.0)), scaled_chain(scene, 8, (2.0, 3.0, 5.0)));
    lj.run(50).unwrap();
    other.run(50).unwrap();
    assert!((other.time() / lj.time() - 5.0).abs() < 1e-12 && (other.kt() / lj.kt() - 0.48).abs() < 1e-12);
    let (a, b) = (lj.particles().unwrap(), other.particles().unwrap());
    for i in 0..8 {
        let dr = (b.unwrapped(i) / 2.0 - a.unwrapped(i)).norm();
        let dv = (b.velocities()[i] / 0.4 - a.velocities()[i]).norm();
        assert!(dr < 1e-9 && dv < 1e-9 * a.velocities()[i].norm().max(1e-3), "bead {i}: {dr:e}, {dv:e}");
    }
    let t = (b.temperature() / 0.48 - a.temperature()).abs();
    assert!(t < 1e-9 * a.temperature(), "temperature in scene units: {t:e}");
    let p = (other.total_momentum() / (3.0 * 0.4) - lj.total_momentum()).norm();
    assert!(p < 1e-12, "momentum in scene units: {p:e}");
}

/// The first run: the Lennard-Jones preset in a system built in lattice units (where
/// kT = 1e-4, so epsilon = 1 is 10^4 kT and dt = tau is 100x the LJ step). Refused up front,
/// naming both sides, instead of a broken bond at step 1.
#[test]
fn a_force_field_in_other_units_is_refused() {
    let fluid =
        FluidParams::new([16; 3], CollisionParams::new(-1.5)).with_temperature(1e-4, Noise::AllModes).with_seed(1);
    let (chain, ff) = KremerGrest::chain(20, 16.0, 1).unwrap();
    let built = SystemBuilder::<D3Q19>::new().fluid(fluid).beads(chain, ff).coupling(FdtFriction::new(0.1, 2).unwrap());
    let (name, why) = refusal(built.build());
    assert_eq!(name, "force field and scene");
    assert!(why.contains("the MD step dt = 1.0000") && why.contains("in the scene's units"), "{why}");
}

/// A friction past the explicit update's stability limit is refused when the scene is built
/// (500 m/tau_LJ is 5.9 in lattice units); the midpoint update has no limit, with or without sub-steps.
#[test]
fn a_friction_past_its_limit_is_refused() {
    let scene = Scene { grid: [8; 3], ..Scene::default() };
    let (chain, ff) = KremerGrest::chain(4, 8.0, 1).unwrap();
    let build =
        |scene: Scene, fdt: FdtFriction| scene.system().unwrap().beads(chain.clone(), ff.clone()).coupling(fdt).build();
    let (name, why) = refusal(build(scene, FdtFriction::new(500.0, 1).unwrap()));
    assert_eq!(name, "friction zeta");
    assert!(why.contains("stability limit of the explicit friction update"), "{why}");
    let midpoint = || FdtFriction::new(500.0, 1).unwrap().with_update(lbmd::coupling::Update::Midpoint);
    assert!(build(scene, midpoint()).is_ok());
    // The midpoint update has no limit with sub-steps either (it reads the bead's own impulses
    // of the LB step; `coupling_midpoint` tests k = 2 and 4).
    assert!(build(Scene { dt: 0.005, ..scene }, midpoint()).is_ok());
}

/// A bead box that is not the grid times `a` is refused, naming both.
#[test]
fn a_box_that_is_not_the_grid_is_refused() {
    let scene = Scene { grid: [12; 3], a: 0.5, tau: 0.005, dt: 0.005, ..Scene::default() };
    let (chain, ff) = KremerGrest::chain(10, 12.0, 1).unwrap();
    let (name, why) = refusal(scene.system().unwrap().beads(chain, ff).build());
    assert_eq!(name, "bead box");
    assert!(why.contains("[12.0, 12.0, 12.0] (scene units)") && why.contains("a = 0.50000: [6.0, 6.0, 6.0]"), "{why}");
}

/// FDT friction needs a fluid in its Gibbs state: a deterministic and a stress-only fluid are
/// refused unless asked for by name.
#[test]
fn fdt_friction_needs_an_all_mode_thermal_fluid() {
    let (chain, ff) = KremerGrest::chain(10, 8.0, 1).unwrap();
    for (kt, noise, what) in [(0.0, Noise::AllModes, "deterministic"), (1.0, Noise::Stress, "Stress noise")] {
        let scene = Scene { grid: [8; 3], kt, noise, ..Scene::default() };
        let build = |fdt: FdtFriction| scene.system().unwrap().beads(chain.clone(), ff.clone()).coupling(fdt).build();
        let (name, why) = refusal(build(FdtFriction::new(20.0, 1).unwrap()));
        assert_eq!(name, "FDT coupling and fluid noise");
        assert!(why.contains(what) && why.contains("accept_incomplete_noise"), "{why}");
        assert!(build(FdtFriction::new(20.0, 1).unwrap().accept_incomplete_noise()).is_ok());
    }
}

/// A Langevin thermostat on coupled beads thermostats them twice: refused unless asked for.
#[test]
fn thermostat_with_a_coupling_is_refused() {
    let scene = Scene { grid: [8; 3], ..Scene::default() };
    let (chain, ff) = KremerGrest::chain(10, 8.0, 1).unwrap();
    let builder = scene
        .system()
        .unwrap()
        .beads(chain, ff)
        .coupling(PlainFriction::new(20.0).unwrap())
        .thermostat(Langevin::new(1.0, 1.0, 3).unwrap());
    let (name, why) = refusal(builder.clone().build());
    assert_eq!(name, "thermostat");
    assert!(why.contains("allow_thermostat_with_coupling"), "{why}");
    assert!(builder.allow_thermostat_with_coupling().build().is_ok());
}

/// A cloned system steps exactly like the original (the coupling's state and noise included).
#[test]
fn a_cloned_system_continues_bit_for_bit() {
    let mut a = scaled_chain(Scene { grid: [8; 3], ..Scene::default() }, 8, (1.0, 1.0, 1.0));
    a.run(5).unwrap();
    let mut b = a.clone();
    a.run(5).unwrap();
    b.run(5).unwrap();
    assert_eq!(a.particles().unwrap().positions(), b.particles().unwrap().positions());
    assert_eq!(a.fluid().unwrap().populations(17), b.fluid().unwrap().populations(17));
    assert_eq!((a.steps(), a.md_steps()), (10, 10));
}

/// Node addressing: out of the grid is an error, not another node; stencils wrap explicitly.
#[test]
#[should_panic(expected = "node (8, 0, 0) is outside the 8x8x8 grid")]
fn node_outside_the_grid_panics() {
    let fluid = Fluid::<D3Q19>::new(FluidParams::new([8; 3], CollisionParams::new(-1.0))).unwrap();
    assert_eq!(fluid.node_wrapped([-1, 8, 17]), fluid.node(7, 0, 1));
    let _ = fluid.node(8, 0, 0);
}

/// No beads: the system has none (not a made-up box), and MD does not run.
#[test]
fn a_fluid_only_system_has_no_beads() {
    let scene = Scene { grid: [4; 3], ..Scene::default() };
    let mut s = scene.system().unwrap().build().unwrap();
    s.run(3).unwrap();
    assert!(s.particles().is_none() && s.force_field().is_none());
    assert_eq!((s.steps(), s.md_steps()), (3, 0));
}

/// The friction limit and the bead temperature of a scene take and give the scene's units
/// (issue "every input answered": they took lattice units, and the natural call was wrong
/// without complaint): the same numbers as the lattice-unit functions after conversion, and
/// the limit is the one the builder enforces.
#[test]
fn predictions_speak_the_scenes_units() {
    use lbmd::coupling::{FrictionCoupling, Spreading, friction_limit_lattice};
    let scene = Scene { grid: [8; 3], ..Scene::default() };
    let units = scene.units().unwrap();
    let fluid = scene.fluid::<D3Q19>().unwrap();
    let limit = scene.friction_limit::<D3Q19>(Spreading::Trilinear, 1.0).unwrap();
    let lattice = friction_limit_lattice::<D3Q19>(&fluid, Spreading::Trilinear, units.mass_to_lattice(1.0), 1).unwrap();
    assert!((units.friction_to_lattice(limit.zeta) / lattice.zeta - 1.0).abs() < 1e-12, "{limit:?} {lattice:?}");
    let one_bead = |zeta: f64| {
        let mut bead = Particles::new(scene.simbox().unwrap());
        bead.add(Vector3::repeat(4.3), Vector3::zeros(), 1.0, 0).unwrap();
        scene.system().unwrap().beads(bead, ForceField::new(1)).coupling(PlainFriction::new(zeta).unwrap()).build()
    };
    assert!(one_bead(0.99 * limit.zeta).is_ok());
    let err = one_bead(1.01 * limit.zeta).err().expect("past the limit").to_string();
    assert!(err.contains(&format!("< {:.2}", limit.zeta)) && err.contains("(scene units"), "{err}");

    let fdt = FdtFriction::new(20.0, 1).unwrap();
    let t = scene.bead_temperature::<D3Q19>(&fdt, 1.0, 1).unwrap();
    let in_lattice = fdt.with_zeta(units.friction_to_lattice(20.0)).unwrap();
    let want = in_lattice.bead_temperature_lattice::<D3Q19>(&fluid, units.mass_to_lattice(1.0), 1, 1).unwrap();
    assert_eq!(t, want);
    // The natural mistake: the scene's zeta and mass in a lattice-unit call give another number.
    let wrong = fdt.bead_temperature_lattice::<D3Q19>(&fluid, 1.0, 1, 1).unwrap();
    assert!((wrong.full_step - t.full_step).abs() > 0.05, "{wrong:?} {t:?}");
}
