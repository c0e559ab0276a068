//! Walls: half-way bounce-back against the exact flows between plates and in a pipe, the
//! force on the walls, mass and momentum bookkeeping, the thermal fluid near a wall, and the
//! refusals (docs/validation.md, "Walls").

use crate::both_lattices;
use crate::validation::walls::{couette, poiseuille_pipe, poiseuille_plates, slit, thermal_slit};
use lbmd::lattice::{
    CollisionParams, D3Q19, Fluid, FluidParams, Lattice, NodeKind, Noise, POISEUILLE_EXACT, Precision, Wall,
};
use lbmd::shapes::Shape;

/// Plane Poiseuille flow is exact with the walls half-way at the magic product 3/16, at any
/// viscosity, up to the lattice's O(u^2) term (1.5e-7 of the peak at u_max = 2e-3 and
/// lambda = -1.9, 100 times less at a tenth of the force); at other products the profile is
/// the parabola shifted by the slip `(16 Lambda - 3)/12 g/(2 rho nu)` (Ginzburg). The walls
/// share the body force exactly, and the fluid's mass stays to round-off.
fn poiseuille<L: Lattice>() {
    for lambda in [-1.0, -1.6, -1.9] {
        let magic = CollisionParams::new(lambda).with_magic(POISEUILLE_EXACT);
        let exact = poiseuille_plates::<L>(magic, 12, 1e-7, Precision::F64).unwrap();
        assert!(exact.max_error < 1e-8, "{} lambda {lambda}: error {:.2e} at Lambda = 3/16", L::NAME, exact.max_error);
        let plain = poiseuille_plates::<L>(CollisionParams::new(lambda), 12, 1e-7, Precision::F64).unwrap();
        assert!(
            (plain.slip - plain.slip_theory).abs() < 1e-5,
            "{} lambda {lambda}: slip {} vs (16 Lambda - 3)/12 = {}",
            L::NAME,
            plain.slip,
            plain.slip_theory
        );
        for r in [&exact, &plain] {
            for f in r.wall_force {
                assert!(
                    (f / r.wall_force_theory - 1.0).abs() < 1e-9,
                    "wall force {f} vs g H / 2 = {}",
                    r.wall_force_theory
                );
            }
            assert!(r.mass_change.abs() < 1e-10, "mass changed by {:.2e}", r.mass_change);
        }
    }
}
both_lattices!(poiseuille_between_plates_is_exact_at_the_magic_product, poiseuille);

/// The same in f32 storage: exact to f32's round-off of the deviations.
#[test]
fn poiseuille_in_f32_storage() {
    let c = CollisionParams::new(-1.6).with_magic(POISEUILLE_EXACT);
    let r = poiseuille_plates::<D3Q19>(c, 12, 1e-6, Precision::F32).unwrap();
    assert!(r.max_error < 1e-4, "error {:.2e}", r.max_error);
}

/// Poiseuille in a pipe along x: the wall is a staircase on the lattice, whose error is of
/// first order in `1/R`. Against Hagen-Poiseuille at the radius of the fluid's cross-section
/// (`pi R_eff^2` = its nodes), the flow rate's error at R = 10 is at most 0.65 of that at
/// R = 5, and below 10 % at R = 5.
#[test]
fn poiseuille_in_a_pipe() {
    let c = CollisionParams::new(-1.0).with_magic(POISEUILLE_EXACT);
    let error = |radius: f64| {
        let r = poiseuille_pipe::<D3Q19>(c, radius, 1e-7).unwrap();
        (r.flow_rate / r.flow_rate_area - 1.0).abs()
    };
    let (coarse, fine) = (error(5.0), error(10.0));
    assert!(coarse < 0.1, "R = 5: flow rate off by {coarse:.2e}");
    assert!(fine < 0.65 * coarse, "R = 10: flow rate off by {fine:.2e}, at R = 5 {coarse:.2e}: not first order");
}

/// Couette flow: the start-up follows its Fourier series within 1 % of U, the steady profile is
/// linear up to the lattice's O(U^2) term (round-off at lambda = -1; at -1.8 4e-7 U at
/// U = 0.01, a hundred times less at U = 0.001), and the force on each wall is `eta U / H`
/// per unit area within 1e-9.
fn couette_flow<L: Lattice>() {
    for lambda in [-1.0, -1.8] {
        let r = couette::<L>(CollisionParams::new(lambda), 16, 0.001).unwrap();
        assert!(r.steady_error < 1e-8, "{} lambda {lambda}: steady error {:.2e}", L::NAME, r.steady_error);
        let fast = couette::<L>(CollisionParams::new(lambda), 16, 0.01).unwrap();
        if lambda != -1.0 {
            let ratio = fast.steady_error / r.steady_error;
            assert!(
                (90.0..110.0).contains(&ratio),
                "{} lambda {lambda}: error ratio {ratio} for U x 10: not O(U^2)",
                L::NAME
            );
        }
        for &(t, err) in &r.startup {
            assert!(err < 0.01, "{} lambda {lambda}: start-up error {err:.2e} at step {t}", L::NAME);
        }
        assert!(
            (r.wall_force[0] / r.wall_force_theory - 1.0).abs() < 1e-9,
            "{:?} vs {}",
            r.wall_force,
            r.wall_force_theory
        );
        assert!(
            (r.wall_force[1] / r.wall_force_theory + 1.0).abs() < 1e-9,
            "{:?} vs {}",
            r.wall_force,
            r.wall_force_theory
        );
    }
}
both_lattices!(couette_flow_and_the_wall_force, couette_flow);

/// Fluid + walls + external force keep their momentum to round-off, and the fluid its mass,
/// with a moving wall, a body force, thermal noise and a deposit into a solid node.
#[test]
fn mass_and_momentum_balance_with_walls() {
    let params =
        FluidParams::new([4, 3, 0], CollisionParams::new(-1.4)).with_temperature(1e-5, Noise::AllModes).with_seed(11);
    let mut fluid = slit::<D3Q19>(params, 7, [0.02, -0.01, 0.0]).unwrap();
    fluid.thermalize(3);
    let g = [1e-5, 2e-6, -3e-6];
    fluid.set_uniform_force_density(g).unwrap();
    let (m0, p0) = (fluid.total_mass(), fluid.total_momentum());
    let solid = fluid.node(1, 1, 0);
    assert_eq!(fluid.node_kind(solid), NodeKind::Solid { wall: 0 });
    fluid.add_force_density(solid, [1e-3, 0.0, 0.0]);
    let steps = 300;
    fluid.run(steps).unwrap();
    let n = fluid.n_fluid_nodes() as f64;
    let p = fluid.total_momentum();
    for a in 0..3 {
        let walls = fluid.wall_impulse(0)[a] + fluid.wall_impulse(1)[a];
        let deposit = if a == 0 { 1e-3 } else { 0.0 };
        let balance = p[a] + walls - p0[a] - steps as f64 * n * g[a] - deposit;
        assert!(balance.abs() < 1e-11, "component {a}: momentum balance off by {balance:.2e}");
    }
    assert!((fluid.total_mass() - m0).abs() < 1e-11, "mass changed by {:.2e}", fluid.total_mass() - m0);
}

/// A thermal fluid between walls has `kT` in every velocity component at every distance from
/// the wall, up to the staggered momenta the step conserves (`1 - 1/N`), within four standard
/// errors (block averages) per layer and two for the pooled mean of each component.
#[test]
fn thermal_fluid_between_walls_keeps_equipartition_per_layer() {
    let params =
        FluidParams::new([6, 6, 0], CollisionParams::new(-1.2)).with_temperature(1e-4, Noise::AllModes).with_seed(26);
    let r = thermal_slit::<D3Q19>(params, 8, 200, 4000, 4, 20).unwrap();
    for a in 0..3 {
        let mut pooled = 0.0;
        for (s, layer) in &r.layers {
            let b = layer[a];
            eprintln!("s {s} a {a}: {:.4} +- {:.4}", b.mean, b.error);
            assert!(
                (b.mean - r.expected[a]).abs() < 4.0 * b.error,
                "layer at {s}, component {a}: {b:?} vs {}",
                r.expected[a]
            );
            pooled += b.mean;
        }
        pooled /= r.layers.len() as f64;
        let error = (r.layers.iter().map(|l| l.1[a].error.powi(2)).sum::<f64>()).sqrt() / r.layers.len() as f64;
        eprintln!("pooled {a}: {pooled:.5} +- {error:.5} vs {}", r.expected[a]);
        assert!(
            (pooled - r.expected[a]).abs() < 2.0 * error,
            "component {a}: pooled {pooled} +- {error} vs {}",
            r.expected[a]
        );
    }
}

/// A wall that takes no fluid node, one that leaves no fluid, one faster than the flow limit
/// and one of non-finite numbers are refused, and nothing changes; walls close an axis.
#[test]
fn walls_refused_and_axes_closed() {
    let mut fluid = Fluid::<D3Q19>::new(FluidParams::new([4, 4, 6], CollisionParams::new(-1.5))).unwrap();
    let outside = fluid.add_wall(Wall::at_rest(Shape::sphere([20.0, 20.0, 20.0], 2.0))).unwrap_err();
    assert!(outside.to_string().contains("at least one fluid node"), "{outside}");
    let everything = fluid.add_wall(Wall::at_rest(Shape::cuboid([-1.0; 3], [9.0; 3]))).unwrap_err();
    assert!(everything.to_string().contains("leaves at least one fluid node"), "{everything}");
    let fast = fluid.add_wall(Wall::moving(Shape::half_space([0.0, 0.0, 1.0], 0.5), [0.5, 0.0, 0.0])).unwrap_err();
    assert!(fast.to_string().contains("flow"), "{fast}");
    let nan = fluid.add_wall(Wall::at_rest(Shape::sphere([f64::NAN; 3], 1.0))).unwrap_err();
    assert!(nan.to_string().contains("finite"), "{nan}");
    assert_eq!(fluid.n_fluid_nodes(), 96);
    assert!(fluid.walls().is_empty());
    assert_eq!(fluid.domain().periodic(), [true; 3]);
    fluid.add_wall(Wall::at_rest(Shape::sphere([2.0, 2.0, 3.0], 1.0))).unwrap();
    assert_eq!(fluid.domain().periodic(), [true; 3], "an obstacle leaves the box periodic");
    // One solid layer at z = 0 closes z: no fluid node links across the box edge.
    fluid.add_wall(Wall::at_rest(Shape::half_space([0.0, 0.0, 1.0], 0.5))).unwrap();
    assert_eq!(fluid.domain().periodic(), [true, true, false]);
    assert_eq!(fluid.n_fluid_nodes(), 96 - 1 - 16);
}

/// A Kremer-Grest chain in a thermal slit, in Lennard-Jones units: the walls given to the
/// builder in scene units set the magic product, the force field's WCA walls keep the beads
/// inside, and fluid + beads + walls conserve momentum to round-off (of the momentum the links
/// exchange).
#[test]
fn a_chain_in_a_slit_conserves_momentum_with_its_walls() {
    use lbmd::prelude::*;
    let scene = Scene { grid: [10, 10, 8], dt: 0.005, seed: 7, ..Scene::default() };
    let (lower, upper) = (Shape::half_space([0.0, 0.0, 1.0], 0.5), Shape::half_space([0.0, 0.0, -1.0], -6.5));
    let mut chain = Particles::new(scene.simbox().unwrap());
    for i in 0..8 {
        chain.add(Vector3::new(1.0 + 0.97 * i as f64, 5.0, 3.5), Vector3::zeros(), 1.0, 0).unwrap();
    }
    let force_field = KremerGrest::force_field(Topology::linear_chain(0, 8))
        .with_wall(lower.clone(), LennardJones::wca(1.0, 0.5).unwrap())
        .with_wall(upper.clone(), LennardJones::wca(1.0, 0.5).unwrap());
    let mut system = scene
        .system()
        .unwrap()
        .wall(Wall::at_rest(lower))
        .wall(Wall::moving(upper, [0.05, 0.0, 0.0]))
        .beads(chain, force_field)
        .coupling(FdtFriction::new(10.0, 8).unwrap())
        .build()
        .unwrap();
    let fluid = system.fluid().unwrap();
    assert!((fluid.params().collision.magic() - POISEUILLE_EXACT).abs() < 1e-12);
    assert_eq!(fluid.n_fluid_nodes(), 10 * 10 * 6);
    let p0 = system.total_momentum();
    system.run(400).unwrap();
    // Round-off is relative to the gross momentum the links exchange, which the pressure's
    // impulse on a wall measures (1.1e6 here: rho c_s^2 on 100 nodes for 400 steps); the drift
    // was 2e-15 of it in z, 1e-17 in x and y.
    let drift = (system.total_momentum() - p0).norm();
    let pressure = system.units().momentum_from_lattice(system.fluid().unwrap().wall_impulse(0)[2].abs());
    assert!(
        drift < 1e-13 * pressure,
        "momentum of fluid + beads + walls moved by {drift:.2e} (pressure impulse {pressure:.2e})"
    );
    for r in system.particles().unwrap().positions() {
        assert!(r.z > 0.5 && r.z < 6.5, "a bead left the slit: {r}");
    }
}

/// The coupling reads the fluid where the wall is: in steady Couette flow, whose profile is
/// linear from the resting wall at z = 1/2 to the sliding one at H + 1/2, the interpolated
/// velocity is that line everywhere between the walls, in the cells that hold a solid plane
/// too (where plain trilinear weights would put the wall on the solid nodes, half a spacing
/// off).
#[test]
fn interpolation_puts_the_wall_half_way() {
    let (h, u_w) = (6usize, 0.01);
    let mut fluid = slit::<D3Q19>(FluidParams::new([3, 3, 0], CollisionParams::new(-1.0)), h, [u_w, 0.0, 0.0]).unwrap();
    fluid.run(4000).unwrap();
    for i in 0..=60 {
        let z = 0.5 + h as f64 * i as f64 / 60.0;
        let u = lbmd::coupling::interpolate(&fluid, lbmd::nalgebra::Vector3::new(1.3, 0.7, z));
        let line = u_w * (z - 0.5) / h as f64;
        assert!((u.x - line).abs() < 1e-12, "z = {z}: u = {} against {line}", u.x);
        assert!(u.y.abs() < 1e-14 && u.z.abs() < 1e-14);
    }
}

/// Fluctuation-dissipation next to a wall: free beads in a thermal slit with the midpoint FDT
/// friction have the fluid's kT in every velocity component at every distance beyond the
/// wall potential's range (0.56 sigma), as far from the walls (the bulk prediction 0.9988 of a
/// periodic box), within four standard errors (block averages, 200 tau_LJ).
#[test]
fn beads_next_to_a_wall_keep_the_fluid_temperature() {
    use crate::validation::walls::wall_bead_temperature;
    let scene = lbmd::scene::Scene { grid: [8, 8, 10], seed: 26, ..lbmd::scene::Scene::default() };
    let r = wall_bead_temperature(&scene, 64, (1.0, 20.8, 0.5), lbmd::coupling::Update::Midpoint, 8, (2000, 20000, 20))
        .unwrap();
    for (d, t, _) in r.bins.iter().filter(|b| b.0 > 0.5) {
        for (a, b) in t.iter().enumerate() {
            assert!(
                (b.mean - r.bulk_predicted).abs() < 4.0 * b.error,
                "d = {d}, component {a}: {b:?} vs {}",
                r.bulk_predicted
            );
        }
    }
}

/// The control without hydrodynamics: a Langevin friction towards an imposed Poiseuille flow
/// carries free beads with the flow at their height and keeps kT in their velocity relative to
/// it (64 beads spread across the channel, no forces: the OU update is exact; mean and
/// temperature within four standard errors of 20 blocks).
#[test]
fn langevin_in_an_imposed_flow_carries_beads_at_the_local_velocity() {
    use lbmd::observables::block_average;
    use lbmd::particles::{Fene, ForceField, ImposedFlow, Langevin, LennardJones, Particles, SimBox};
    use lbmd::system::SystemBuilder;
    let flow = ImposedFlow::Poiseuille { along: 0, across: 2, lower: 0.5, upper: 8.5, peak: 0.3 };
    let mut p = Particles::new(SimBox::new([8.0, 8.0, 9.0]).unwrap());
    for i in 0..64 {
        p.add(
            lbmd::nalgebra::Vector3::new(0.1 * i as f64, 0.0, 0.5 + 8.0 * (i as f64 + 0.5) / 64.0),
            Default::default(),
            1.0,
            0,
        )
        .unwrap();
    }
    let mut s = SystemBuilder::<D3Q19, LennardJones, Fene>::new()
        .beads(p, ForceField::new(1))
        .units(lbmd::units::Units::new(1.0, 0.01, 1.0).unwrap())
        .thermostat(Langevin::new(1.0, 5.0, 3).unwrap().with_flow(flow).unwrap())
        .build()
        .unwrap();
    s.run(200).unwrap();
    let (mut drift, mut kt) = (vec![], vec![]);
    for _ in 0..4000 {
        s.run(1).unwrap();
        let p = s.particles().unwrap();
        let (mut d, mut t) = (0.0, 0.0);
        for (r, v) in p.positions().iter().zip(p.velocities()) {
            // Beads move in z too: the flow at their present height.
            let u = flow.velocity(r);
            d += (v.x - u.x) / 64.0;
            t += (v - u).norm_squared() / (3.0 * 64.0);
        }
        drift.push(d);
        kt.push(t);
    }
    let (d, t) = (block_average(&drift, 20).unwrap(), block_average(&kt, 20).unwrap());
    assert!(d.mean.abs() < 4.0 * d.error, "mean velocity off the flow by {d:?}");
    assert!((t.mean - 1.0).abs() < 4.0 * t.error, "temperature relative to the flow {t:?}");
}

/// A bead dragged parallel to a wall: its mobility over the bulk one (Hasimoto-corrected, at
/// the same place in the cell and along the same axis) follows Faxen's series with the far
/// wall superposed, within 3 % at 2 and 4 spacings from the wall in a 32 x 32 x 16 slit. The
/// budget is measured, not tuned: the Hasimoto-corrected bulk reference still moves by 0.7 %
/// from a 32^3 to a 64^3 cube (its 1/L coefficient is 1.24 where Hasimoto's is 0.90), and a
/// slit only twice as wide as it is high adds its lateral images (+1.9 % and +1.9 % here
/// against +1.4 % and +1.2 % in 48 x 48 x 32; docs/validation.md, section 9).
#[test]
fn a_bead_dragged_along_a_wall_follows_faxen() {
    use crate::validation::walls::{drag_mobility, faxen, isolated_mobility, two_walls};
    let c = CollisionParams::new(-1.0).with_magic(POISEUILLE_EXACT);
    for h in [2.0, 4.0] {
        let (bulk, a) = isolated_mobility::<D3Q19>(c, 4.0, 32, h, 0).unwrap();
        let measured = drag_mobility::<D3Q19>(c, 4.0, (32, Some(16)), h, 0).unwrap() / bulk;
        let theory = two_walls(faxen, a, h, 16.0);
        assert!(
            (measured / theory - 1.0).abs() < 0.03,
            "h = {h}: mobility {measured} against Faxen {theory} (a_h = {a})"
        );
    }
}

/// A wall too fast for the collision, given to a scene in its units, is refused in those units,
/// with the limit in them and on the lattice.
#[test]
fn a_too_fast_wall_is_refused_in_scene_units() {
    use lbmd::prelude::*;
    let scene = Scene { grid: [4, 4, 6], kt: 0.0, ..Scene::default() }; // tau = 0.01 tau_LJ
    let built =
        scene.system().unwrap().wall(Wall::moving(Shape::half_space([0.0, 0.0, 1.0], 0.5), [60.0, 0.0, 0.0])).build();
    let Err(e) = built else { panic!("a wall at 60 sigma/tau_LJ (0.6 a/tau) was accepted") };
    let text = e.to_string();
    assert!(text.contains("wall velocity") && text.contains("scene units") && text.contains("a/tau"), "{text}");
}
