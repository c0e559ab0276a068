//! The crate's benchmarks, one binary with a group per layer. Throughput is in lattice
//! updates per second (criterion's "elements"): divide by 1e6 for MLUPS.
//!
//! `cargo bench --bench lbmd -- lattice`, `-- particles`, `-- coupled`, `-- scenes`
//! (docs/performance.md has the numbers).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use lbmd::coupling::{FdtFriction, PlainFriction, Spreading};
use lbmd::lattice::{CollisionParams, D3Q18, D3Q19, Fluid, FluidParams, Lattice, Noise, Precision, Variates, Wall};
use lbmd::mapping::cell_positions;
use lbmd::particles::{
    Fene, ForceField, KremerGrest, LennardJones, PairPotential, Particles, SimBox, Topology, integrator,
};
use lbmd::shapes::Shape;
use lbmd::system::{System, SystemBuilder};
use nalgebra::Vector3;
use std::time::Duration;

fn fluid<L: Lattice>(n: usize, kt: f64, noise: Noise) -> Fluid<L> {
    fluid_with::<L>(n, kt, noise, Variates::Uniform, Precision::F64)
}

fn fluid_with<L: Lattice>(n: usize, kt: f64, noise: Noise, variates: Variates, precision: Precision) -> Fluid<L> {
    let p = FluidParams::new([n, n, n], CollisionParams::new(-1.75))
        .with_temperature(kt, noise)
        .with_variates(variates)
        .with_precision(precision)
        .with_seed(1);
    let mut f = Fluid::<L>::new(p).expect("valid parameters");
    if kt > 0.0 {
        f.thermalize(2);
    }
    f
}

/// The full periodic step (AA pattern, boundaries included) per lattice, noise model, storage
/// precision, size and thread count.
fn lattice_step<L: Lattice>(c: &mut Criterion) {
    let mut g = c.benchmark_group(format!("lattice/{}", L::NAME));
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    for n in [64, 128] {
        g.throughput(Throughput::Elements((n * n * n) as u64));
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
            let (uniform, f64) = (Variates::Uniform, Precision::F64);
            for (name, kt, noise, variates, precision) in [
                ("none", 0.0, Noise::None, uniform, f64),
                ("none-f32", 0.0, Noise::None, uniform, Precision::F32),
                ("stress", 1e-5, Noise::Stress, uniform, f64),
                ("all-modes", 1e-5, Noise::AllModes, uniform, f64),
                ("all-modes-f32", 1e-5, Noise::AllModes, uniform, Precision::F32),
                ("all-modes-gaussian", 1e-5, Noise::AllModes, Variates::Gaussian, f64),
            ] {
                let mut f = fluid_with::<L>(n, kt, noise, variates, precision);
                let id = BenchmarkId::new(format!("{name}/{threads}t"), n);
                g.bench_function(id, |b| b.iter(|| pool.install(|| f.step().expect("stable"))));
            }
        }
    }
    g.finish();
}

/// Promise 3, a scene pays only for what it uses: all-mode noise at kT = 0 costs what the
/// deterministic step costs (no number is drawn), and a force field costs only when set.
fn lattice_pays_for_what_it_uses(c: &mut Criterion) {
    let mut g = c.benchmark_group("lattice/effects");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    let n = 64;
    g.throughput(Throughput::Elements((n * n * n) as u64));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    let mut plain = fluid::<D3Q19>(n, 0.0, Noise::None);
    g.bench_function("none", |b| b.iter(|| pool.install(|| plain.step().expect("stable"))));
    let mut cold = fluid::<D3Q19>(n, 0.0, Noise::AllModes);
    g.bench_function("all-modes-at-kT=0", |b| b.iter(|| pool.install(|| cold.step().expect("stable"))));
    let mut forced = fluid::<D3Q19>(n, 0.0, Noise::None);
    forced.set_external_force_density(|[x, _, _]| [0.0, 1e-6 * x as f64, 0.0]).expect("finite");
    g.bench_function("external-force", |b| b.iter(|| pool.install(|| forced.step().expect("stable"))));
    // One bead's worth of force (the 8 nodes of a cell in 2 planes): only those planes should
    // run the forced kernel.
    let mut one_bead = fluid::<D3Q19>(n, 0.0, Noise::None);
    let cells: Vec<usize> =
        (0..8).map(|k| one_bead.node_wrapped([k & 1, (k >> 1) & 1, k >> 2].map(|x| 20 + x))).collect();
    g.bench_function("one-bead-force", |b| {
        b.iter(|| {
            cells.iter().for_each(|&c| one_bead.add_force_density(c, [1e-6, 0.0, 0.0]));
            pool.install(|| one_bead.step().expect("stable"))
        })
    });
    // Walls: bounce-back runs over the boundary links only (a slit's two wall layers, 2 x 5 x n^2
    // links on D3Q19; a sphere of radius n/6), the bulk kernel as without walls.
    let wall = |z: f64, up: f64| Wall::at_rest(Shape::half_space([0.0, 0.0, up], up * z));
    let mut slit = fluid::<D3Q19>(n, 0.0, Noise::None);
    slit.add_wall(wall(0.5, 1.0)).expect("a wall");
    slit.add_wall(wall(n as f64 - 1.5, -1.0)).expect("a wall");
    g.bench_function("walls-slit", |b| b.iter(|| pool.install(|| slit.step().expect("stable"))));
    slit.set_uniform_force_density([1e-7, 0.0, 0.0]).expect("finite");
    g.bench_function("walls-slit+body-force", |b| b.iter(|| pool.install(|| slit.step().expect("stable"))));
    let mut sphere = fluid::<D3Q19>(n, 0.0, Noise::None);
    let c = n as f64 / 2.0;
    sphere.add_wall(Wall::at_rest(Shape::sphere([c; 3], n as f64 / 6.0))).expect("a wall");
    g.bench_function("walls-sphere", |b| b.iter(|| pool.install(|| sphere.step().expect("stable"))));
    g.finish();
}

/// Bead-steps per second of an NVE Kremer-Grest melt at density 0.85 (chains of 50): the cost
/// per bead-step must stay flat in N (O(N) neighbour search).
fn particles_melt(c: &mut Criterion) {
    let mut g = c.benchmark_group("particles/melt");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    for n in [1_000usize, 10_000, 100_000] {
        g.throughput(Throughput::Elements(n as u64));
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
            let (mut p, mut ff) = KremerGrest::melt(n / 50, 50, 0.85).expect("valid melt");
            ff.compute(&mut p, 0).expect("finite forces");
            let mut step = 0;
            // The whole timing loop runs inside the pool: entering a pool costs ~80 us.
            g.bench_function(BenchmarkId::new(format!("{threads}t"), n), |b| {
                pool.install(|| {
                    b.iter(|| {
                        integrator::step(&mut p, &mut ff, 0.005, None, step).expect("stable");
                        step += 1;
                    })
                })
            });
        }
    }
    g.finish();
}

/// The cell list against the O(N^2) loop over all pairs, WCA forces of a melt, 1 thread.
fn particles_cell_list_vs_brute_force(c: &mut Criterion) {
    let mut g = c.benchmark_group("particles/pairs");
    g.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    for n in [100usize, 300, 1000, 3000] {
        g.throughput(Throughput::Elements(n as u64));
        let (mut p, _) = KremerGrest::melt(n / 50, 50, 0.85).expect("valid melt");
        let mut ff = KremerGrest::force_field(Topology::new());
        g.bench_function(BenchmarkId::new("cell-list", n), |b| {
            b.iter(|| pool.install(|| ff.compute(&mut p, 0).expect("finite")))
        });
        let wca = LennardJones::wca(1.0, 1.0).expect("valid");
        let rc2 = wca.cutoff() * wca.cutoff();
        let simbox = *p.simbox();
        g.bench_function(BenchmarkId::new("brute-force", n), |b| b.iter(|| brute_force(&mut p, &wca, rc2, &simbox)));
    }
    g.finish();
}

/// WCA forces of all pairs by the O(N^2) loop, for the comparison above.
fn brute_force(
    p: &mut lbmd::particles::Particles,
    wca: &LennardJones,
    rc2: f64,
    simbox: &lbmd::particles::SimBox,
) -> f64 {
    let (pos, _, forces) = p.positions_kinds_forces();
    let mut energy = 0.0;
    for i in 0..pos.len() {
        for j in i + 1..pos.len() {
            let r = simbox.minimum_image(&pos[i], &pos[j]);
            let r2 = r.norm_squared();
            if r2 < rc2 {
                let (u, fr) = wca.energy_force(r2);
                energy += u;
                forces[i] += r * fr;
                forces[j] -= r * fr;
            }
        }
    }
    energy
}

/// A 32^3 D3Q18 fluid (the paper's lattice) with `beads` free beads spread over the box,
/// coupled by `coupling` (`None`: beads absent, so no coupling runs).
fn coupled_scene(beads: usize, coupling: Option<(&str, Spreading)>, kt: f64) -> System<D3Q18, LennardJones, Fene> {
    let n = 32;
    let fluid = FluidParams::new([n; 3], CollisionParams::new(-1.75))
        .with_density(0.85)
        .with_temperature(kt, Noise::AllModes)
        .with_seed(3);
    let mut p = Particles::new(SimBox::cubic(n as f64).expect("valid box"));
    for r in cell_positions(beads, [0.0; 3]) {
        let x = Vector3::new(r[0], r[1], r[2]) * n as f64;
        p.add(x, Vector3::zeros(), 1.0, 0).expect("inside the box");
    }
    let b = SystemBuilder::new().fluid(fluid).beads(p, ForceField::new(1));
    match coupling {
        None => b.build(),
        Some(("plain", s)) => b.coupling(PlainFriction::new(0.1).expect("valid").with_spreading(s)).build(),
        Some((_, s)) => b.coupling(FdtFriction::new(0.1, 5).expect("valid").with_spreading(s)).build(),
    }
    .expect("valid scene")
}

/// The coupled step: LB step of a 32^3 fluid plus 0..4096 beads (one MD step per LB step), so
/// that the cost of the coupling per bead can be set against the fluid's per node. Throughput
/// is in LB steps; the per-bead cost is the difference to the bead-free scene over N.
fn coupled(c: &mut Criterion) {
    let mut g = c.benchmark_group("coupled");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        for (name, coupling, kt) in [
            ("fluid-only", None, 0.0),
            ("plain", Some(("plain", Spreading::Trilinear)), 0.0),
            ("plain-pair", Some(("plain", Spreading::PairDeposit)), 0.0),
            ("fluid-only-thermal", None, 1e-5),
            ("fdt-thermal", Some(("fdt", Spreading::Trilinear)), 1e-5),
        ] {
            for beads in [64, 512, 4096] {
                if coupling.is_none() && beads > 64 {
                    continue;
                }
                let mut s = coupled_scene(if coupling.is_none() { 0 } else { beads }, coupling, kt);
                let id = BenchmarkId::new(format!("{name}/{threads}t"), if coupling.is_none() { 0 } else { beads });
                g.bench_function(id, |b| pool.install(|| b.iter(|| s.step().expect("stable"))));
            }
        }
    }
    g.finish();
}

/// The price of `SystemBuilder::keep_previous_state` (a copy of the populations and beads per
/// step, so that a failing step leaves the state before it): a thermal 64^3 D3Q19 fluid with 512
/// FDT-coupled beads, with and without it, 1 thread.
fn keep_previous_state(c: &mut Criterion) {
    let mut g = c.benchmark_group("coupled/keep-previous");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    for keep in [false, true] {
        let n = 64;
        let fluid = FluidParams::new([n; 3], CollisionParams::new(-1.5)).with_temperature(1e-5, Noise::AllModes);
        let mut p = Particles::new(SimBox::cubic(n as f64).expect("valid box"));
        for r in cell_positions(512, [0.0; 3]) {
            p.add(Vector3::new(r[0], r[1], r[2]) * n as f64, Vector3::zeros(), 1.0, 0).expect("inside the box");
        }
        let b = SystemBuilder::<D3Q19, LennardJones, Fene>::new()
            .fluid(fluid)
            .beads(p, ForceField::new(1))
            .coupling(FdtFriction::new(0.1, 5).expect("valid"));
        let mut s = if keep { b.keep_previous_state() } else { b }.build().expect("valid scene");
        g.throughput(Throughput::Elements((n * n * n) as u64));
        g.bench_function(if keep { "kept" } else { "plain" }, |b| {
            pool.install(|| b.iter(|| s.step().expect("stable")))
        });
    }
    g.finish();
}

/// Promise 3 scene by scene (LJ units, the AD99 solvent on 24^3, one thread): each effect a
/// scene adds is paid for only when present. Fluid alone (deterministic, stress noise, all-mode
/// noise), beads alone (a 512-bead WCA melt at density 0.85, without and with the FENE bonds of
/// its chains of 32), beads coupled
/// (20 free beads, plain friction on the deterministic fluid, FDT on the thermal one) and a
/// 20-bead chain in the thermal fluid. Every scene with a fluid also with a body force; a
/// scene without a fluid has nothing to apply one to. One `System::step` per iteration; and one
/// force evaluation of the frozen melt without and with its bonds (the bond loop alone).
fn scenes_by_content(c: &mut Criterion) {
    use lbmd::scene::Scene;
    let mut g = c.benchmark_group("scenes");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(2));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    let solvent = Scene { grid: [24; 3], ..Scene::default() };
    let cold = Scene { kt: 0.0, noise: Noise::None, ..solvent };
    let wca = || ForceField::<LennardJones, Fene>::new(1).with_pair(0, 0, LennardJones::wca(1.0, 1.0).expect("valid"));
    // Beads on a simple cubic lattice of spacing 3 sigma (no overlaps).
    let free = |n: usize| {
        let mut p = Particles::new(solvent.simbox().expect("valid box"));
        for k in 0..n {
            let x = Vector3::new((k % 8) as f64, ((k / 8) % 8) as f64, (k / 64) as f64) * 3.0;
            p.add(x.add_scalar(1.5), Vector3::zeros(), 1.0, 0).expect("inside the box");
        }
        p
    };
    let beads_only = |p: Particles, ff: ForceField<LennardJones, Fene>| {
        SystemBuilder::<D3Q19>::new().beads(p, ff).units(solvent.units().expect("valid")).build().expect("valid")
    };
    let (melt, melt_ff) = KremerGrest::melt(16, 32, 0.85).expect("valid melt");
    let (chain, chain_ff) = KremerGrest::chain(20, 24.0, 1).expect("valid chain");
    let scenes: Vec<(&str, System)> = vec![
        ("fluid", cold.system().and_then(|b| b.build()).expect("valid")),
        (
            "fluid-stress-noise",
            Scene { noise: Noise::Stress, ..solvent }.system().and_then(|b| b.build()).expect("valid"),
        ),
        ("fluid-all-mode-noise", solvent.system().and_then(|b| b.build()).expect("valid")),
        ("beads", beads_only(melt.clone(), wca())),
        ("beads-with-bonds", beads_only(melt, melt_ff)),
        (
            "coupled-plain",
            cold.system()
                .and_then(|b| b.beads(free(20), wca()).coupling(PlainFriction::new(20.0)?).build())
                .expect("valid"),
        ),
        (
            "coupled-fdt",
            solvent
                .system()
                .and_then(|b| b.beads(free(20), wca()).coupling(FdtFriction::new(20.0, 2)?).build())
                .expect("valid"),
        ),
        (
            "polymer-in-thermal-fluid",
            solvent
                .system()
                .and_then(|b| b.beads(chain, chain_ff).coupling(FdtFriction::new(20.0, 2)?).build())
                .expect("valid"),
        ),
    ];
    // The bond loop alone: one force evaluation of the same frozen melt, pairs only and pairs
    // with the bonds (stepping the two confounds the loop with neighbour-list rebuilds: the
    // bonded melt heats up from its lattice start).
    let (frozen, bonded) = KremerGrest::melt(16, 32, 0.85).expect("valid melt");
    for (name, mut ff) in [("forces-pairs", wca()), ("forces-pairs-and-bonds", bonded)] {
        let mut p = frozen.clone();
        g.bench_function(name, |b| pool.install(|| b.iter(|| ff.compute(&mut p, 0).expect("finite"))));
    }
    for (name, mut s) in scenes {
        g.bench_function(name, |b| pool.install(|| b.iter(|| s.step().expect("stable"))));
        if s.fluid().is_some() {
            s.set_body_force(Vector3::new(1e-4, 0.0, 0.0)).expect("finite");
            g.bench_function(format!("{name}+body-force"), |b| pool.install(|| b.iter(|| s.step().expect("stable"))));
        }
    }
    g.finish();
}

fn particles(c: &mut Criterion) {
    particles_melt(c);
    particles_cell_list_vs_brute_force(c);
}

fn lattice(c: &mut Criterion) {
    lattice_step::<D3Q19>(c);
    lattice_step::<D3Q18>(c);
    lattice_pays_for_what_it_uses(c);
}

criterion_group!(benches, lattice, particles, coupled, keep_previous_state, scenes_by_content);
criterion_main!(benches);
