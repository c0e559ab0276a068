//! Bad inputs through the public API (issue "every input answered", the class that panicked or
//! aborted): each is refused with `Error::InvalidParameter` whose message names the parameter,
//! the value given and the valid range. The programs' flags have theirs in
//! `apps/tests/example_flags.rs`.

use lbmd::Error;
use lbmd::execution::Execution;
use lbmd::lattice::{CollisionParams, D3Q19, Fluid, FluidParams, Precision};
use lbmd::particles::{Fene, KremerGrest, Particles, SimBox, Topology};
use lbmd::system::SystemBuilder;
use nalgebra::Vector3;

/// What a refusal must say: its parameter, the value given and the valid range.
fn refused<T>(case: &str, result: lbmd::Result<T>, name: &str, value: &str, valid: &str) {
    let Err(err) = result else { panic!("{case}: accepted") };
    let text = err.to_string();
    assert!(matches!(err, Error::InvalidParameter { .. }), "{case}: {err:?}");
    for part in [name, value, valid] {
        assert!(text.contains(part), "{case}: {text:?} lacks {part:?}");
    }
}

#[test]
fn inputs_that_panicked_or_aborted_are_refused_by_name() {
    // A bond to a bead that does not exist (was: index out of bounds at build).
    let (chain, force_field) = KremerGrest::chain(4, 10.0, 1).unwrap();
    let mut bonds = Topology::new();
    bonds.add_bond(0, 99).unwrap();
    let built = SystemBuilder::<D3Q19>::new().beads(chain, force_field.with_bonds(bonds, Fene::kremer_grest())).build();
    refused("bond to bead 99 of 4", built, "bond", "0-99", "bonds between beads of the scene");

    // A grid whose populations cannot be allocated (was: the process aborted): refused before
    // any allocation, with the bytes it needs. 1.76e14 bytes are more than a 47-bit address
    // space holds, so no overcommit setting grants them (3000^3, 4.75e12 bytes, is refused on
    // a machine that does not overcommit).
    let p = FluidParams::new([10_000; 3], CollisionParams::new(-1.5)).with_precision(Precision::F64);
    let huge = Fluid::<D3Q19>::new(p);
    refused("10^12 nodes", huge, "grid", "176000000000000 bytes", "memory this process can allocate");

    // Thread counts the system cannot give or that only take turns (100 000 were still starting after 100 s).
    for n in [0, 100_000] {
        refused("threads", Execution::with_threads(n), "threads", &n.to_string(), "per core");
    }

    // A bead so far outside the box that its image count does not fit (was: saturated silently).
    let mut beads = Particles::new(SimBox::cubic(10.0).unwrap());
    let far = beads.add(Vector3::new(1e300, 0.0, 0.0), Vector3::zeros(), 1.0, 0);
    refused("bead at x = 1e300", far, "bead position", "1e300", "2^31 box lengths");
    assert!(beads.add(Vector3::new(-1e9, 5.0, 5.0), Vector3::zeros(), 1.0, 0).is_ok(), "1e8 box lengths out");

    // A chain of no beads (was: a chain of one).
    refused("chain of 0", KremerGrest::chain(0, 10.0, 1), "chain length", "0", ">= 1");

    // An observable over beads past the end, or over none (was: index out of bounds).
    let (chain, _) = KremerGrest::chain(3, 10.0, 1).unwrap();
    refused("beads 0..5 of 3", chain.unwrapped_positions(0..5), "bead range", "0..5", "of the 3 beads");
    refused("no beads", chain.unwrapped_positions(1..1), "bead range", "1..1", "non-empty");
}

#[test]
fn output_that_was_written_as_nonsense_is_refused_by_name() {
    use lbmd::output::{CsvWriter, Positions, VtkSeries, XyzWriter};
    let dir = std::env::temp_dir().join("lbmd-bad-inputs");
    std::fs::create_dir_all(&dir).unwrap();
    // A CSV column whose name or unit carries a comma, a quote or a line break shifted every
    // later column; a file of no columns had only an empty header.
    for column in [("rg,2", "sigma^2"), ("rg2", "sigma\n2"), ("\"rg2\"", "sigma^2")] {
        let csv = CsvWriter::create(dir.join("bad.csv"), &[("time", "tau_LJ"), column]);
        refused("CSV column", csv, "CSV column", "rg", "without commas, quotes or line breaks");
    }
    refused("no CSV columns", CsvWriter::create(dir.join("none.csv"), &[]), "CSV columns", "none", "at least one");
    // A frame at a time that is not finite went into the .pvd index and the XYZ header as NaN.
    let fluid = Fluid::<D3Q19>::new(FluidParams::new([4; 3], CollisionParams::new(-1.5))).unwrap();
    let mut vtk = VtkSeries::new(dir.join("vtk"), "fluid").unwrap();
    refused("VTK at NaN", vtk.write(&fluid, &lbmd::units::Units::default(), f64::NAN), "output time", "NaN", "finite");
    let (chain, _) = KremerGrest::chain(3, 10.0, 1).unwrap();
    let mut xyz = XyzWriter::create(dir.join("beads.xyz"), Positions::Unwrapped).unwrap();
    refused("XYZ at inf", xyz.write(&chain, f64::INFINITY), "output time", "inf", "finite");
}

/// The misleading and the silently accepted classes of the issue, each input with the kind of
/// its refusal and what the message must name: the parameter, the value given and the valid
/// range, in the user's units.
#[test]
fn misleading_and_silent_inputs_are_refused_in_the_users_terms() {
    use lbmd::coupling::{FdtFriction, Update};
    use lbmd::observables::polymer;
    use lbmd::scene::Scene;
    let lj = Scene { grid: [8; 3], ..Scene::default() };
    let fluid = |s: Scene| s.fluid::<D3Q19>();
    let coupled = |s: Scene, zeta: f64, update: Update| {
        let (chain, force_field) = KremerGrest::chain(3, s.grid[0] as f64 * s.a, 1)?;
        let coupling = FdtFriction::new(zeta, 1)?.with_update(update);
        s.system()?.beads(chain, force_field).coupling(coupling).build()
    };
    // Misleading before: said in lattice terms, or blamed on another parameter.
    refused(
        "tau = 1e-300",
        fluid(Scene { tau: 1e-300, dt: 1e-300, ..lj }),
        "kinematic viscosity nu",
        "2.4000 (scene units)",
        "tau = 1.0000e-300",
    );
    let underflow = Scene { tau: 1e-300, dt: 1e-300, a: 1e20, ..lj }; // nu tau / a^2 = 0 in f64
    refused("nu tau / a^2 = 0", fluid(underflow), "kinematic viscosity nu", "2.4000 (scene units)", "large enough");
    refused(
        "density 1e-300",
        fluid(Scene { density: 1e-300, ..lj }),
        "kT",
        "1.0000 (scene units)",
        "rho = 1.0000e-300",
    );
    refused("viscosity -1", fluid(Scene { viscosity: -1.0, ..lj }), "kinematic viscosity nu", "-1", "> 0");
    refused(
        "zeta 1e6",
        coupled(lj, 1e6, Update::Explicit),
        "friction zeta",
        "1.0000e6 (scene units)",
        "< 146.31 (scene units",
    );
    // Accepted silently before.
    refused(
        "viscosity 1e4 on 8^3",
        fluid(Scene { viscosity: 1e4, ..lj }),
        "kinematic viscosity nu",
        "10000 (scene units",
        "< 36.755 (scene units)",
    );
    refused(
        "density 1e300",
        coupled(Scene { density: 1e300, ..lj }, 20.0, Update::Explicit),
        "bead mass",
        "1.0000 (scene units)",
        ">= 1.4901e-8 times the fluid mass of one cell",
    );
    refused(
        "midpoint zeta dt / m = 1e4",
        coupled(lj, 1e6, Update::Midpoint),
        "friction zeta",
        "zeta dt / m = 10000",
        "zeta <= 25000",
    );
    // An MD step past the stiffest bond's resolution (omega = 41.6 for a KG bond: dt < 0.024);
    // the property test found a bond broken in 6 steps at omega dt = 1.63, accepted before.
    let (kg, kg_field) = KremerGrest::chain(10, 20.0, 1).unwrap();
    let coarse =
        SystemBuilder::<D3Q19>::new().beads(kg, kg_field).units(lbmd::units::Units::new(1.0, 0.03, 1.0).unwrap());
    refused("KG at dt = 0.03", coarse.build(), "MD time step dt", "0.030000 (scene units)", "< 1 / omega = 0.024012");
    let lattice = FluidParams::new([8; 3], CollisionParams::new(-0.1));
    refused(
        "lattice nu 3.2 on 8^3",
        lattice.validate::<D3Q19>(),
        "kinematic viscosity nu",
        "3.1667 a^2/tau",
        "< 0.36755 a^2/tau",
    );
    let (chain, force_field) = KremerGrest::chain(3, 10.0, 1).unwrap();
    let mut twice = Topology::linear_chain(0, 3);
    twice.add_bond(1, 0).unwrap();
    let built =
        SystemBuilder::<D3Q19>::new().beads(chain.clone(), force_field.with_bonds(twice, Fene::kremer_grest())).build();
    refused("a bond twice", built, "bond", "0-1 (bead ids), listed twice", "each bond once");
    let untyped = SystemBuilder::<D3Q19>::new().beads(chain.clone(), lbmd::particles::ForceField::new(0)).build();
    refused("type 0 of 0", untyped, "bead type", "0", "0..0");
    refused("melt at 50", KremerGrest::melt(2, 10, 50.0), "density", "50", "<= 1.6283");
    refused("R_g of none", polymer::gyration_radius_sq(&[]), "chain", "0 beads", ">= 1 bead");
    refused("1/R_h of one", polymer::inverse_hydrodynamic_radius(&[Vector3::zeros()]), "chain", "1 beads", ">= 2 bead");
    refused("lag past the end", polymer::diffusion_at_lag(&[[0.0; 3]; 3], 5, 1.0), "lag", "5", "1..3");
    refused("centre of mass past the end", chain.center_of_mass(0..5), "bead range", "0..5", "of the 3 beads");
    refused(
        "MSD of other beads",
        chain.mean_square_displacement(&[Vector3::zeros()]),
        "reference positions",
        "1 positions",
        "one per bead: 3",
    );
}

/// A run driven to a negative density names what drove it: the bead nearest the node, with its
/// speed against the lattice's speed of sound (was: the node only).
#[test]
fn a_negative_density_names_the_bead_that_drove_it() {
    use lbmd::coupling::FdtFriction;
    use lbmd::scene::Scene;
    let scene = Scene { grid: [8; 3], ..Scene::default() };
    let mut bead = Particles::new(scene.simbox().unwrap());
    bead.add(Vector3::repeat(1.0), Vector3::new(1e6, 0.0, 0.0), 1.0, 0).unwrap();
    let coupling = FdtFriction::new(20.0, 2).unwrap();
    let mut system =
        scene.system().unwrap().beads(bead, lbmd::particles::ForceField::new(1)).coupling(coupling).build().unwrap();
    let err = system.run(3).unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, Error::NegativeDensity { .. }), "{err:?}");
    assert!(text.contains("the nearest bead, id 0") && text.contains("times the lattice's speed of sound"), "{text}");
}

/// A uniform body force in a periodic box accelerates the fluid without bound (nothing
/// dissipates a uniform flow): the run stops once the mean flow passes the stable flow speed
/// (was: `u = 35` after three steps at `g = 10`, run on as if it were a fluid).
#[test]
fn a_body_force_that_accelerates_past_the_flow_limit_is_stopped() {
    let mut fluid = Fluid::<D3Q19>::new(FluidParams::new([4; 3], CollisionParams::new(-1.5))).unwrap();
    fluid.set_uniform_force_density([1e-3, 0.0, 0.0]).unwrap();
    let err = fluid.run(2000).unwrap_err();
    let Error::FlowTooFast { step, speed, limit, .. } = err else { panic!("{err:?}") };
    // u = g t / rho: past the limit (0.42 a/tau) at step 420, found at the next check, 512.
    assert_eq!(step, 512, "{err}");
    assert!((speed - 0.512).abs() < 1e-9 && limit > 0.4 && limit < speed, "{err}");
    assert!(err.to_string().contains("a body force accelerates a periodic box without bound"), "{err}");
}

/// A body force whose one step moves the fluid faster than sound is refused when it is set,
/// in the units it was given in (was: `u = 35 a/tau` after three steps at `g = 10`).
#[test]
fn a_body_force_past_the_speed_of_sound_per_step_is_refused() {
    let mut fluid = Fluid::<D3Q19>::new(FluidParams::new([4; 3], CollisionParams::new(-1.5))).unwrap();
    refused(
        "g = 10",
        fluid.set_uniform_force_density([10.0, 0.0, 0.0]),
        "external force density",
        "10.0",
        "rho c_s = 0.57735",
    );
    let scene = lbmd::scene::Scene { grid: [8; 3], ..lbmd::scene::Scene::default() };
    let mut system = scene.system().unwrap().build().unwrap();
    let set = system.set_body_force(Vector3::new(1e6, 0.0, 0.0));
    // rho c_s / tau = 0.85 m/sigma^3 * 57.735 sigma/tau_LJ / 0.01 tau_LJ.
    refused("f = 1e6 epsilon/sigma^4", set, "body force density", "1000000.0", "rho c_s / tau = 4907.5 (scene units)");
}
