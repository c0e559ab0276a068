//! A scene runs only what it contains (promise 3): no bead noise at zero temperature, no
//! coupling or MD step without beads, no pair or bond loop without potentials, no fluid step
//! without a fluid; and the builder refuses incomplete scenes.

use lbmd::coupling::{FdtFriction, PlainFriction};
use lbmd::lattice::{CollisionParams, D3Q19, Fluid, FluidParams, Noise};
use lbmd::particles::{Fene, ForceField, Langevin, LennardJones, Particles, SimBox};
use lbmd::system::SystemBuilder;
use nalgebra::Vector3;

fn fluid() -> FluidParams {
    FluidParams::new([6; 3], CollisionParams::new(-1.5)).with_density(0.85)
}

fn beads() -> Particles {
    let mut p = Particles::new(SimBox::cubic(6.0).unwrap());
    p.add(Vector3::new(1.2, 3.4, 5.6), Vector3::new(0.01, -0.02, 0.0), 1.0, 0).unwrap();
    p.add(Vector3::new(4.0, 0.5, 2.5), Vector3::new(0.0, 0.01, 0.03), 2.0, 0).unwrap();
    p
}

/// `FdtFriction` at kT = 0 (asked for by name) draws nothing: it is `PlainFriction`, bit for bit.
#[test]
fn fdt_friction_at_zero_temperature_is_plain_friction() {
    let build = |fdt: bool| {
        let b = SystemBuilder::<D3Q19, LennardJones, Fene>::new().fluid(fluid()).beads(beads(), ForceField::new(1));
        if fdt {
            b.coupling(FdtFriction::new(0.3, 9).unwrap().accept_incomplete_noise())
        } else {
            b.coupling(PlainFriction::new(0.3).unwrap())
        }
        .build()
        .unwrap()
    };
    let (mut a, mut b) = (build(true), build(false));
    a.run(50).unwrap();
    b.run(50).unwrap();
    assert_eq!(a.particles().unwrap().velocities(), b.particles().unwrap().velocities());
    assert_eq!(a.fluid().unwrap().populations(7), b.fluid().unwrap().populations(7));
}

/// A fluid-only scene steps exactly like the bare fluid (no coupling, no MD step).
#[test]
fn fluid_only_scene_is_the_fluid() {
    let params = fluid().with_temperature(1e-4, Noise::AllModes).with_seed(4);
    let mut s = SystemBuilder::<D3Q19, LennardJones, Fene>::new().fluid(params).build().unwrap();
    let mut f = Fluid::<D3Q19>::new(params).unwrap();
    s.run(20).unwrap();
    f.run(20).unwrap();
    for c in [0, 17, 215] {
        assert_eq!(s.fluid().unwrap().populations(c), f.populations(c));
    }
}

/// Free beads run neither a pair loop nor a bond loop; beads without a fluid run no fluid step
/// (and may use the Langevin thermostat instead).
#[test]
fn free_beads_run_no_force_loops_and_no_fluid() {
    let mut s = SystemBuilder::<D3Q19, LennardJones, Fene>::new()
        .beads(beads(), ForceField::new(1))
        .thermostat(Langevin::new(1e-3, 0.5, 2).unwrap())
        .substeps(2)
        .build()
        .unwrap();
    s.run(10).unwrap();
    assert!(s.fluid().is_none());
    let stats = s.force_field().unwrap().stats();
    assert_eq!((stats.pair_loops, stats.neighbor_builds, stats.bond_loops), (0, 0, 0));
    assert!(s.particles().unwrap().positions()[0] != Vector3::new(1.2, 3.4, 5.6));
}

/// A coupling needs a fluid and beads, and the beads' box must be the fluid's grid.
#[test]
fn builder_refuses_incomplete_scenes() {
    let c = || PlainFriction::new(0.1).unwrap();
    let no_beads = SystemBuilder::<D3Q19, LennardJones, Fene>::new().fluid(fluid()).coupling(c()).build();
    assert!(no_beads.is_err());
    let no_fluid =
        SystemBuilder::<D3Q19, LennardJones, Fene>::new().beads(beads(), ForceField::new(1)).coupling(c()).build();
    assert!(no_fluid.is_err());
    let mut other = Particles::new(SimBox::cubic(7.0).unwrap());
    other.add(Vector3::new(1.0, 1.0, 1.0), Vector3::zeros(), 1.0, 0).unwrap();
    let wrong_box =
        SystemBuilder::<D3Q19, LennardJones, Fene>::new().fluid(fluid()).beads(other, ForceField::new(1)).build();
    assert!(wrong_box.is_err());
    assert!(SystemBuilder::<D3Q19, LennardJones, Fene>::new().substeps(0).build().is_err());
}

/// No random number is drawn where a scene has no noise: the fluid at kT = 0 (whatever its noise
/// model), beads under a Langevin thermostat at kT = 0, beads coupled by plain friction to a
/// deterministic fluid. Counted, not timed: `rng::blocks_drawn_on_this_thread` counts the Philox
/// blocks in builds with debug assertions; scenes this small step on the calling thread. The
/// same scenes at kT > 0 draw the expected number, so the count works.
#[cfg(debug_assertions)]
#[test]
fn scenes_without_noise_draw_no_random_number() {
    use lbmd::rng::blocks_drawn_on_this_thread as drawn;
    let steps = 10;
    let count = |run: &mut dyn FnMut()| {
        let before = drawn();
        run();
        drawn() - before
    };
    for (kt, noise, blocks) in
        [(0.0, Noise::AllModes, 0), (0.0, Noise::Stress, 0), (1e-5, Noise::Stress, 2), (1e-5, Noise::AllModes, 4)]
    {
        let mut f = Fluid::<D3Q19>::new(fluid().with_temperature(kt, noise)).unwrap();
        let n = count(&mut || f.run(steps).unwrap());
        assert_eq!(n, steps * 216 * blocks, "kT {kt}, {noise:?}: {n} Philox blocks");
    }
    for (kt, blocks) in [(0.0, 0), (1.0, 2)] {
        let mut s = SystemBuilder::<D3Q19>::new()
            .beads(beads(), ForceField::<LennardJones, Fene>::new(1))
            .thermostat(Langevin::new(kt, 1.0, 3).unwrap())
            .build()
            .unwrap();
        let n = count(&mut || s.run(steps).unwrap());
        // Two half steps per MD step, two beads, two blocks per Gaussian triple.
        assert_eq!(n, steps * 2 * 2 * blocks, "Langevin at kT {kt}: {n} Philox blocks");
    }
    let mut coupled = SystemBuilder::<D3Q19>::new()
        .fluid(fluid())
        .beads(beads(), ForceField::<LennardJones, Fene>::new(1))
        .coupling(PlainFriction::new(0.1).unwrap())
        .build()
        .unwrap();
    assert_eq!(count(&mut || coupled.run(steps).unwrap()), 0, "plain friction on a deterministic fluid");
    // The FDT friction draws its random force only in a thermal fluid (at kT = 0, accepted by
    // name, it is plain friction and draws nothing).
    for (kt, blocks) in [(0.0, 0), (1e-5, 216 * 4 + 2 * 2)] {
        let mut fdt = SystemBuilder::<D3Q19>::new()
            .fluid(fluid().with_temperature(kt, Noise::AllModes))
            .beads(beads(), ForceField::<LennardJones, Fene>::new(1))
            .coupling(FdtFriction::new(0.1, 4).unwrap().accept_incomplete_noise())
            .build()
            .unwrap();
        let n = count(&mut || fdt.run(steps).unwrap());
        assert_eq!(n, steps * blocks, "FDT friction at kT {kt}: {n} Philox blocks");
    }
}
