//! The crate's benchmarks, one binary with a group per layer. Throughput is in lattice
//! updates per second (criterion's "elements"): divide by 1e6 for MLUPS.
//!
//! `cargo bench --bench lbmd -- lattice` (see docs/performance.md for the recorded numbers).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use lbmd::lattice::{CollisionParams, D3Q18, D3Q19, Fluid, FluidParams, Lattice, Noise};
use std::time::Duration;

fn fluid<L: Lattice>(n: usize, kt: f64, noise: Noise) -> Fluid<L> {
    let p = FluidParams::new([n, n, n], CollisionParams::new(-1.75)).with_temperature(kt, noise).with_seed(1);
    let mut f = Fluid::<L>::new(p).expect("valid parameters");
    if kt > 0.0 {
        f.thermalize(2);
    }
    f
}

/// The full periodic step (AA pattern, boundaries included) per lattice, noise model, size and
/// thread count.
fn lattice_step<L: Lattice>(c: &mut Criterion) {
    let mut g = c.benchmark_group(format!("lattice/{}", L::NAME));
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    for n in [64, 128] {
        g.throughput(Throughput::Elements((n * n * n) as u64));
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
            for (name, kt, noise) in
                [("none", 0.0, Noise::None), ("stress", 1e-5, Noise::Stress), ("all-modes", 1e-5, Noise::AllModes)]
            {
                let mut f = fluid::<L>(n, kt, noise);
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
    g.finish();
}

fn lattice(c: &mut Criterion) {
    lattice_step::<D3Q19>(c);
    lattice_step::<D3Q18>(c);
    lattice_pays_for_what_it_uses(c);
}

criterion_group!(benches, lattice);
criterion_main!(benches);
