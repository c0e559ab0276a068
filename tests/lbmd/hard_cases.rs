//! Hard cases stay stable, and that is tested (reduced versions of `apps/src/programs/stability.rs`,
//! docs/stability.md): viscosities at the stability edge with beads, the temperature bound, fast
//! flow, crowded beads, beads crossing the periodic boundary, a chain wrapped around the box, and
//! a thermal coupled polymer soak. Each asserts finiteness, mass and momentum to round-off and a
//! temperature or velocity bound.

use crate::validation::equipartition_factor;
use lbmd::Error;
use lbmd::coupling::{Coupling, Deposit, FdtFriction, PlainFriction, Spreading, SubStep, friction_limit_lattice};
use lbmd::lattice::{CollisionParams, D3Q19, Fluid, FluidParams, Lattice, Noise};
use lbmd::observables::block_average;
use lbmd::particles::{Fene, ForceField, LennardJones, Particles, SimBox, Topology, self_avoiding_chain};
use lbmd::system::{System, SystemBuilder};
use nalgebra::Vector3;

use crate::both_lattices;
use crate::common::{POLYMER_KT, polymer_in_fluid};

/// Shear eigenvalue of kinematic viscosity `nu` (eq. 3 inverted).
fn lambda_of(nu: f64) -> f64 {
    -2.0 / (1.0 + 6.0 * nu)
}

/// Runs `steps` LB steps and checks, every step, that total mass and the conserved momentum stay
/// at their start to round-off (relative to the fluid mass, which bounds `sum |j|` here).
fn run_conserving<L: Lattice>(s: &mut System<L, LennardJones, Fene>, steps: u64) {
    let f = s.fluid().unwrap();
    let (m0, p0) = (f.total_mass(), s.total_momentum());
    for t in 1..=steps {
        s.step().unwrap_or_else(|e| panic!("step {t}: {e}"));
        if t % 100 == 0 || t == steps {
            let m = s.fluid().unwrap().total_mass();
            assert!(((m - m0) / m0).abs() < 1e-12, "mass drifted by {} at step {t}", (m - m0) / m0);
            let dp = (s.total_momentum() - p0).norm();
            assert!(dp < 1e-13 * m0, "momentum drifted by {dp:e} at step {t} (mass {m0})");
        }
    }
}

/// The fluid's temperature per node over `kt`, `<rho u^2> / 3 kT` (infinite for `kt = 0`).
fn kt_ratio<L: Lattice>(f: &Fluid<L>, kt: f64) -> f64 {
    lbmd::observables::kinetic_energy_per_node(f).iter().sum::<f64>() / (3.0 * kt)
}

/// Eight non-interacting beads of mass 1 spread over a fluid of `params` (4 nodes apart or more).
fn free_beads(n: usize) -> Particles {
    let mut p = Particles::new(SimBox::cubic(n as f64).unwrap());
    for r in lbmd::mapping::cell_positions(8, [0.0; 3]) {
        let x = Vector3::from(r.map(|f| f * n as f64 * 0.999));
        p.add(x, Vector3::new(1e-3, -2e-3, 5e-4), 1.0, 0).unwrap();
    }
    p
}

/// Non-interacting `beads` in `fluid`, coupled by FDT friction `zeta` at the fluid's kT (a
/// deterministic fluid asked for by name: the coupling is then plain friction).
fn fdt_scene<L: Lattice>(fluid: FluidParams, beads: Particles, zeta: f64, seed: u64) -> System<L, LennardJones, Fene> {
    let fdt = FdtFriction::new(zeta, seed).unwrap();
    SystemBuilder::new()
        .fluid(fluid)
        .beads(beads, ForceField::new(1))
        .coupling(if fluid.kt > 0.0 { fdt } else { fdt.accept_incomplete_noise() })
        .build()
        .unwrap()
}

/// Viscosity 1e-3 and 1e-4 lattice units (lambda -1.988, -1.9988), deterministic and thermal,
/// with FDT-coupled beads: stable, conserving, and the fluid keeps its temperature (per-node
/// kinetic energy within 5 block-average errors of the finite-box equipartition value).
fn viscosity_edge<L: Lattice>() {
    for nu in [1e-3, 1e-4] {
        let c = CollisionParams::new(lambda_of(nu));
        for kt in [0.0, 1e-5] {
            let fluid =
                FluidParams::new([8; 3], c).with_density(1.0).with_temperature(kt, Noise::AllModes).with_seed(3);
            let mut s = fdt_scene::<L>(fluid, free_beads(8), 0.3, 4);
            if kt > 0.0 {
                s.fluid_mut().unwrap().thermalize(5);
            }
            let mut samples = Vec::new();
            for _ in 0..20 {
                run_conserving(&mut s, 100);
                let f = s.fluid().unwrap();
                samples.push(kt_ratio(f, kt));
            }
            let vmax = s.particles().unwrap().velocities().iter().map(|v| v.norm()).fold(0.0, f64::max);
            if kt == 0.0 {
                assert!(vmax < 3e-3, "{} nu {nu}: beads sped up to {vmax}", L::NAME);
            } else {
                let b = block_average(&samples, 10).unwrap();
                let exact = equipartition_factor([8; 3]);
                assert!(
                    (b.mean - exact).abs() < 5.0 * b.error + 1e-3,
                    "{} nu {nu}: kT ratio {b:?}, exact {exact}",
                    L::NAME
                );
            }
        }
    }
}
both_lattices!(viscosity_at_the_stability_edge_with_beads, viscosity_edge);

/// The temperature bound `kT <= 0.25 c_s^2 rho w_min` (population spread 0.5): at the bound a
/// thermal fluid with coupled beads runs stably and conserves, above it the fluid is refused.
fn temperature_bound<L: Lattice>() {
    let w_min = L::WEIGHTS.iter().copied().fold(f64::INFINITY, f64::min);
    let kt_max = 0.25 * L::CS2 * w_min;
    let fluid =
        FluidParams::new([8; 3], CollisionParams::new(-1.5)).with_temperature(kt_max, Noise::AllModes).with_seed(2);
    let mut s = fdt_scene::<L>(fluid, free_beads(8), 0.1, 2);
    s.fluid_mut().unwrap().thermalize(1);
    run_conserving(&mut s, 2000);
    let too_hot = fluid.with_temperature(1.01 * kt_max, Noise::AllModes);
    assert!(matches!(Fluid::<L>::new(too_hot), Err(Error::InvalidParameter { name: "temperature kT", .. })));
}
both_lattices!(hot_fluid_at_the_temperature_bound, temperature_bound);

/// Fast flow: a uniform flow at 0.9 of the lattice's flow limit (`lattice::flow_limit`, the
/// linear stability of uniform flow), carrying thermal noise and beads moving with it, runs
/// stably and conserves; 5 % past the limit it is refused, and set by hand 30 % past it, it
/// blows up and the step says where.
fn fast_flow<L: Lattice>() {
    let c = CollisionParams::new(-1.5);
    let limit = lbmd::lattice::flow_limit::<L>(&c).unwrap();
    let u = 0.9 * limit;
    let fluid = FluidParams::new([8; 3], c).with_temperature(1e-5, Noise::AllModes).with_seed(8);
    let mut beads = free_beads(8);
    beads.velocities_mut().iter_mut().for_each(|v| *v = Vector3::new(u, 0.0, 0.0));
    let mut s = fdt_scene::<L>(fluid, beads, 0.1, 8);
    s.fluid_mut().unwrap().set_equilibrium(|_| (1.0, [u, 0.0, 0.0])).unwrap();
    run_conserving(&mut s, 2000);
    let drift = s.particles().unwrap().velocities().iter().map(|v| (v.x - u).abs()).fold(0.0, f64::max);
    assert!(drift < 0.05 * u, "beads left the flow by {drift}");

    let mut f = Fluid::<L>::new(fluid).unwrap();
    match f.set_equilibrium(|_| (1.0, [1.05 * limit, 0.0, 0.0])) {
        Err(Error::InvalidParameter { name: "velocity |u|", valid, .. }) => {
            assert!(valid.contains("flow_limit"), "{valid}")
        }
        other => panic!("a flow past the limit was accepted: {other:?}"),
    }
    let past = lbmd::lattice::equilibrium::<L>(1.0, [1.3 * limit, 0.0, 0.0]);
    (0..f.n_nodes()).for_each(|cell| f.set_populations(cell, &past));
    match f.run(20_000) {
        Err(Error::NegativeDensity { node, .. }) => assert!(node.iter().all(|&x| x < 8)),
        Err(Error::NonFinite { part, .. }) => assert_eq!(part, "fluid node"),
        other => panic!("a flow 30 % past the limit ran: {other:?}"),
    }
}
both_lattices!(fast_uniform_flow_with_beads, fast_flow);

/// `PlainFriction` without the builder's check.
#[derive(Clone)]
struct Unchecked(PlainFriction);

impl<L: Lattice> Coupling<L> for Unchecked {
    fn couple(&mut self, f: &Fluid<L>, p: &mut Particles, d: &mut Deposit, s: SubStep) -> lbmd::Result<()> {
        self.0.couple(f, p, d, s)
    }
}

/// Eight beads at one place act as one bead of eight times the mass and the friction: the
/// builder refuses a friction past that crowd's limit (though each bead alone would be stable),
/// 3 % below it the crowd settles, 3 % above it grows.
#[test]
fn a_crowded_cell_has_the_limit_of_its_total_mass() {
    let fluid = FluidParams::new([9; 3], CollisionParams::new(-1.75)).with_density(0.85);
    let (m, n) = (0.85, 8);
    let crowd = friction_limit_lattice::<D3Q19>(&fluid, Spreading::Trilinear, n as f64 * m, 1).unwrap();
    let alone = friction_limit_lattice::<D3Q19>(&fluid, Spreading::Trilinear, m, 1).unwrap();
    let per_bead = crowd.zeta / n as f64;
    assert!(per_bead < 0.5 * alone.zeta, "crowd {per_bead} vs alone {}", alone.zeta);
    let beads = || {
        let mut p = Particles::new(SimBox::cubic(9.0).unwrap());
        let r = Vector3::from(crowd.position.map(|f| 4.0 + f));
        for _ in 0..n {
            p.add(r, Vector3::repeat(1e-6), m, 0).unwrap();
        }
        p
    };
    let scene = |c: Box<dyn Fn() -> Box<dyn Coupling<D3Q19>>>| {
        let mut b = SystemBuilder::<D3Q19, LennardJones, Fene>::new().fluid(fluid).beads(beads(), ForceField::new(1));
        b = b.coupling(BoxedCoupling(c()));
        b.build()
    };
    match scene(Box::new(move || Box::new(PlainFriction::new(1.01 * per_bead).unwrap()))) {
        Err(Error::InvalidParameter { name: "friction zeta", valid, .. }) => {
            assert!(valid.contains("8 beads") && valid.contains("share a cell"), "{valid}")
        }
        other => panic!("crowd past its limit accepted: {:?}", other.err()),
    }
    let peak = |f: f64| {
        let mut s = scene(Box::new(move || Box::new(Unchecked(PlainFriction::new(f * per_bead).unwrap())))).unwrap();
        let mut peak: f64 = 0.0;
        for _ in 0..4000 {
            if s.step().is_err() {
                return f64::INFINITY;
            }
            peak = peak.max(s.particles().unwrap().velocities()[0].norm() / (3f64.sqrt() * 1e-6));
        }
        peak
    };
    assert!(peak(0.97) <= 1.0 + 1e-9, "0.97 x crowd limit grew");
    assert!(peak(1.03) > 1e3, "1.03 x crowd limit stayed bounded");
}

/// A boxed coupling as a coupling (the builder takes `impl Coupling`).
#[derive(Clone)]
struct BoxedCoupling(Box<dyn Coupling<D3Q19>>);

impl Coupling<D3Q19> for BoxedCoupling {
    fn couple(&mut self, f: &Fluid<D3Q19>, p: &mut Particles, d: &mut Deposit, s: SubStep) -> lbmd::Result<()> {
        self.0.couple(f, p, d, s)
    }
    fn validate(&self, scene: &lbmd::coupling::CouplingContext) -> lbmd::Result<()> {
        self.0.validate(scene)
    }
}

/// Overlapping interacting beads are refused before step 1, naming both.
#[test]
fn overlapping_beads_are_refused() {
    let mut p = Particles::new(SimBox::cubic(8.0).unwrap());
    p.add(Vector3::new(2.0, 2.0, 2.0), Vector3::zeros(), 1.0, 0).unwrap();
    p.add(Vector3::new(2.0, 2.0, 2.0), Vector3::zeros(), 1.0, 0).unwrap();
    let ff = ForceField::new(1).with_pair(0, 0, LennardJones::wca(1e-4, 1.0).unwrap());
    let fluid = FluidParams::new([8; 3], CollisionParams::new(-1.5));
    match SystemBuilder::<D3Q19, LennardJones, Fene>::new().fluid(fluid).beads(p, ff).build() {
        Err(Error::Overlap { i: 0, j: 1, .. }) => {}
        other => panic!("overlap accepted: {:?}", other.err()),
    }
}

/// A bead crossing the periodic boundary feels the same fluid as one in the middle of the box:
/// the kicked response of a bead started just below `L` equals, to round-off, that of the same
/// bead half a box away; the image counter records the crossing.
#[test]
fn crossing_the_boundary_is_seamless() {
    let run = |x0: f64| {
        let mut p = Particles::new(SimBox::cubic(8.0).unwrap());
        p.add(Vector3::new(x0, 3.3, 5.2), Vector3::new(0.02, 0.0, 0.0), 1.0, 0).unwrap();
        let fluid = FluidParams::new([8; 3], CollisionParams::new(-1.5));
        let mut s = SystemBuilder::<D3Q19, LennardJones, Fene>::new()
            .fluid(fluid)
            .beads(p, ForceField::new(1))
            .coupling(PlainFriction::new(0.2).unwrap())
            .build()
            .unwrap();
        let v: Vec<f64> = (0..200)
            .map(|_| {
                s.step().unwrap();
                s.particles().unwrap().velocities()[0].x
            })
            .collect();
        (v, s.particles().unwrap().images()[0], s.particles().unwrap().unwrapped(0).x)
    };
    let (edge, images, x_edge) = run(8.0 - 1e-9);
    let (middle, _, x_middle) = run(4.0 - 1e-9);
    assert_eq!(images, [1, 0, 0], "the crossing is counted");
    assert!((x_edge - x_middle - 4.0).abs() < 1e-9, "unwrapped positions {x_edge}, {x_middle}");
    for (t, (a, b)) in edge.iter().zip(&middle).enumerate() {
        assert!((a - b).abs() < 1e-13, "step {t}: {a} vs {b}");
    }
}

/// A chain of 80 beads wrapped around a 6^3 box several times, thermal and coupled: no bond
/// breaks, momentum and mass are conserved, and the unwrapped bonds stay within the FENE range
/// while the chain spans more than the box.
#[test]
fn a_chain_wrapped_around_the_box() {
    let simbox = SimBox::cubic(6.0).unwrap();
    let r = self_avoiding_chain(80, 0.97, 1.0, &simbox, Vector3::repeat(3.0), 11).unwrap();
    let mut p = Particles::new(simbox);
    for x in r {
        p.add(x, Vector3::zeros(), 1.0, 0).unwrap();
    }
    let ff = ForceField::new(1)
        .with_pair(0, 0, LennardJones::wca(POLYMER_KT, 1.0).unwrap())
        .with_bonds(Topology::linear_chain(0, 80), Fene::new(30.0 * POLYMER_KT, 1.5).unwrap());
    let fluid =
        FluidParams::new([6; 3], CollisionParams::new(-1.5)).with_temperature(POLYMER_KT, Noise::AllModes).with_seed(6);
    let mut s = SystemBuilder::<D3Q19, LennardJones, Fene>::new()
        .fluid(fluid)
        .beads(p, ff)
        .coupling(FdtFriction::new(0.1, 6).unwrap())
        .substeps(2)
        .build()
        .unwrap();
    run_conserving(&mut s, 3000);
    let p = s.particles().unwrap();
    let longest = (1..80).map(|i| (p.unwrapped(i) - p.unwrapped(i - 1)).norm()).fold(0.0, f64::max);
    assert!(longest < 1.5, "an unwrapped bond is {longest} long");
    let span = (0..3)
        .map(|a| {
            (0..80).map(|i| p.unwrapped(i)[a]).fold(f64::NEG_INFINITY, f64::max)
                - (0..80).map(|i| p.unwrapped(i)[a]).fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max);
    assert!(span > 6.0, "the chain spans {span}, less than the box");
}

/// A thermal coupled polymer scene soaks without drift (reduced: 64 beads in 8^3 nodes, 20 000
/// LB steps; the full soak is `apps/src/programs/stability.rs`): momentum and mass to round-off, and the
/// fluid and bead temperatures of the first and second half agree within their errors.
#[test]
fn a_thermal_polymer_soaks_without_drift() {
    let mut s = polymer_in_fluid::<D3Q19>(4, 8, 21, 1);
    run_conserving(&mut s, 2000);
    let (mut fluid_kt, mut bead_kt) = (Vec::new(), Vec::new());
    for _ in 0..180 {
        run_conserving(&mut s, 100);
        let f = s.fluid().unwrap();
        fluid_kt.push(kt_ratio(f, POLYMER_KT));
        bead_kt.push(s.particles().unwrap().temperature() / POLYMER_KT);
    }
    for (name, x) in [("fluid", &fluid_kt), ("beads", &bead_kt)] {
        let (first, second) = x.split_at(x.len() / 2);
        let (a, b) = (block_average(first, 9).unwrap(), block_average(second, 9).unwrap());
        let sigma = (a.error.powi(2) + b.error.powi(2)).sqrt();
        assert!((a.mean - b.mean).abs() < 4.0 * sigma, "{name} kT crept from {a:?} to {b:?}");
    }
}

/// With `keep_previous_state`, a step that fails leaves the system exactly as it was before it
/// (every population and bead, bit for bit, and the step counters), so it can be read or saved.
#[test]
fn a_failing_step_can_leave_the_state_before_it() {
    let fluid = FluidParams::new([9; 3], CollisionParams::new(-1.75)).with_density(0.85);
    let limit = friction_limit_lattice::<D3Q19>(&fluid, Spreading::Trilinear, 0.85, 1).unwrap();
    let mut beads = Particles::new(SimBox::cubic(9.0).unwrap());
    beads.add(Vector3::from(limit.position.map(|f| 4.0 + f)), Vector3::repeat(1e-3), 0.85, 0).unwrap();
    let mut s = SystemBuilder::<D3Q19, LennardJones, Fene>::new()
        .fluid(fluid)
        .beads(beads, ForceField::new(1))
        .coupling(Unchecked(PlainFriction::new(2.0 * limit.zeta).unwrap()))
        .keep_previous_state()
        .build()
        .unwrap();
    let snapshot = |s: &System<D3Q19, LennardJones, Fene>| {
        let f = s.fluid().unwrap();
        let pops: Vec<u64> = (0..f.n_nodes())
            .flat_map(|c| f.populations(c).as_ref().iter().map(|x| x.to_bits()).collect::<Vec<_>>())
            .collect();
        let p = s.particles().unwrap();
        (pops, p.positions().to_vec(), p.velocities().to_vec(), p.forces().to_vec(), f.steps())
    };
    let mut before = snapshot(&s);
    let err = (0..20_000)
        .find_map(|_| match s.step() {
            Ok(()) => {
                before = snapshot(&s);
                None
            }
            Err(e) => Some(e),
        })
        .expect("twice the limit blows up");
    assert!(matches!(err, Error::NegativeDensity { .. } | Error::NonFinite { .. }), "{err}");
    let after = snapshot(&s);
    assert!(after == before, "the state before the failing step was not kept");
    assert!(s.fluid().unwrap().total_mass().is_finite());
}

/// A force field set up with a bead type it does not have, or a negative skin, is refused
/// before step 1, naming the setting (it used to panic).
#[test]
fn force_field_settings_are_checked() {
    let wca = LennardJones::wca(1e-4, 1.0).unwrap();
    let beads = || {
        let mut p = Particles::new(SimBox::cubic(8.0).unwrap());
        p.add(Vector3::new(2.0, 2.0, 2.0), Vector3::zeros(), 1.0, 0).unwrap();
        p
    };
    let fields: [(ForceField<LennardJones, Fene>, &str); 2] = [
        (ForceField::new(1).with_pair(0, 1, wca), "bead type pair"),
        (ForceField::new(1).with_skin(-0.1), "Verlet skin"),
    ];
    for (ff, name) in fields {
        match SystemBuilder::<D3Q19, LennardJones, Fene>::new().beads(beads(), ff).build() {
            Err(Error::InvalidParameter { name: got, .. }) => assert_eq!(got, name),
            other => panic!("{name}: {:?}", other.err()),
        }
    }
    assert!(lbmd::mapping::effective_friction(&[], 1.0, 0.0, lbmd::coupling::Update::Midpoint).is_infinite());
}
