//! Determinism: a coupled thermal scene with bonds gives bit-identical trajectories for any
//! number of threads, the same seed reproduces a run exactly, and different seeds give
//! uncorrelated noise (no seed that only shifts one sequence, the bug ESPResSo once shipped).

use lbmd::execution::Execution;
use lbmd::lattice::{CollisionParams, D3Q18, D3Q19, Fluid, FluidParams, Lattice, Noise, Precision, Simd, Variates};
use lbmd::particles::{Fene, LennardJones};
use lbmd::rng::{Stream, gaussians3, key};
use lbmd::system::System;

use crate::common::polymer_in_fluid;

/// Every bead coordinate and velocity and every population, as bits.
fn state<L: Lattice>(s: &System<L, LennardJones, Fene>) -> Vec<u64> {
    let p = s.particles().unwrap();
    let mut out: Vec<u64> =
        p.positions().iter().chain(p.velocities()).flat_map(|v| v.iter().map(|x| x.to_bits())).collect();
    let f = s.fluid().unwrap();
    for cell in 0..f.n_nodes() {
        out.extend(f.populations(cell).as_ref().iter().map(|x| x.to_bits()));
    }
    out
}

/// The polymer scene run on `execution`.
fn run_with(execution: Execution, seed: u64) -> Vec<u64> {
    // 45 chains of 16 beads (720, above the coupling's and the pair loop's parallel
    // thresholds) in 13^3 nodes (above the fluid's), two MD sub-steps per LB step.
    let mut s = polymer_in_fluid::<D3Q19>(45, 13, seed, 2);
    s.set_execution(execution);
    s.run(30).unwrap();
    state(&s)
}

fn run_on(threads: usize, seed: u64) -> Vec<u64> {
    run_with(Execution::with_threads(threads).unwrap(), seed)
}

#[test]
fn coupled_thermal_polymer_is_bit_identical_for_1_2_4_threads() {
    let one = run_on(1, 7);
    assert_eq!(one, run_on(2, 7), "2 threads differ from 1");
    assert_eq!(one, run_on(4, 7), "4 threads differ from 1");
    assert_eq!(one, run_on(1, 7), "the same seed does not reproduce the run");
    assert_ne!(one, run_on(1, 8), "another seed gives the same run");
}

/// Every SIMD variant of the LB kernel this CPU runs (`Execution::with_simd`) gives the same
/// state bit for bit: the thermal coupled polymer scene (noise, forced and unforced planes, both
/// step parities), and a thermal D3Q18 fluid with a body force on every plane, in f64 and f32.
#[test]
fn every_simd_variant_gives_the_same_state() {
    let runs: Vec<(Simd, Bits, Bits, Bits)> = Simd::ALL
        .into_iter()
        .filter(|v| v.available())
        .map(|v| {
            let on = || Execution::with_threads(2).unwrap().with_simd(v).unwrap();
            (v, run_with(on(), 7), fluid18(Precision::F64, on()), fluid18(Precision::F32, on()))
        })
        .collect();
    for (v, polymer, fluid, fluid32) in &runs[1..] {
        assert!(polymer == &runs[0].1, "{v:?} differs from {:?} (polymer in fluid)", runs[0].0);
        assert!(fluid == &runs[0].2, "{v:?} differs from {:?} (D3Q18, Gaussian variates, a body force)", runs[0].0);
        assert!(fluid32 == &runs[0].3, "{v:?} differs from {:?} (the same in f32)", runs[0].0);
    }
}

type Bits = Vec<u64>;

/// A thermal D3Q18 fluid with a body force on every plane, 11 steps on `execution`.
fn fluid18(precision: Precision, execution: Execution) -> Bits {
    let params = FluidParams::new([9, 8, 7], CollisionParams::new(-1.6))
        .with_density(0.9)
        .with_temperature(1e-4, Noise::AllModes)
        .with_variates(Variates::Gaussian)
        .with_precision(precision)
        .with_seed(3);
    let mut f = Fluid::<D3Q18>::new(params).unwrap();
    f.set_execution(execution);
    f.set_external_force_density(|_| [1e-6, 0.0, -2e-6]).unwrap();
    f.run(11).unwrap();
    (0..f.n_nodes()).flat_map(|c| f.populations(c).as_ref().iter().map(|x| x.to_bits()).collect::<Bits>()).collect()
}

/// Execution is a value, not process state: two systems with different threads and kernel
/// variants, stepped at the same time on two threads of this process, each keep their own
/// settings and give the state each gives alone, bit for bit.
#[test]
fn two_systems_with_different_executions_run_side_by_side() {
    let alone = run_on(1, 7);
    let baseline = Execution::sequential().unwrap().with_simd(Simd::Baseline).unwrap();
    let best = Execution::with_threads(3).unwrap();
    let side_by_side = |execution: Execution| {
        move || {
            let mut s = polymer_in_fluid::<D3Q19>(45, 13, 7, 2);
            s.set_execution(execution.clone());
            s.run(30).unwrap();
            assert_eq!(s.execution().simd(), execution.simd());
            assert_eq!(s.fluid().unwrap().execution().threads(), execution.threads());
            state(&s)
        }
    };
    let (a, b) = std::thread::scope(|scope| {
        let a = scope.spawn(side_by_side(baseline));
        let b = scope.spawn(side_by_side(best));
        (a.join().unwrap(), b.join().unwrap())
    });
    assert!(a == alone, "the sequential baseline system differs from the scene run alone");
    assert!(b == alone, "the 3-thread system differs from the scene run alone");
}

/// Pearson correlation of two equally long samples.
fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
    cov / (va * vb).sqrt()
}

/// The coupling noise of seeds 1 and 2 (and of 1 and 2^32, the key's other word) is
/// uncorrelated at equal and at shifted counters and bead ids: |r| below 5 standard errors
/// (`1/sqrt(N)` for independent samples).
#[test]
fn different_seeds_give_uncorrelated_noise() {
    let draw = |seed: u64, id_shift: u64, step_shift: u64| -> Vec<f64> {
        (0..400u64)
            .flat_map(|id| {
                (0..50u64).flat_map(move |t| gaussians3(key(seed), Stream::Coupling, id + id_shift, t + step_shift))
            })
            .collect()
    };
    let base = draw(1, 0, 0);
    let bound = 5.0 / (base.len() as f64).sqrt();
    for other in [2, 1 << 32] {
        for (id_shift, step_shift) in [(0, 0), (0, 1), (1, 0), (0, 2), (3, 5)] {
            let r = correlation(&base, &draw(other, id_shift, step_shift));
            assert!(r.abs() < bound, "seed {other}, shift ({id_shift}, {step_shift}): r = {r} (bound {bound})");
        }
    }
    // Sanity: the same seed at the same counters is the same sequence.
    assert!((correlation(&base, &draw(1, 0, 0)) - 1.0).abs() < 1e-12);
}

/// The fluid's noise too: one thermal step from rest with seeds 1 and 2 gives population
/// deviations with no correlation.
#[test]
fn fluid_noise_of_different_seeds_is_uncorrelated() {
    let noise = |seed: u64| -> Vec<f64> {
        let p = FluidParams::new([8; 3], CollisionParams::new(-1.5))
            .with_temperature(1e-4, Noise::AllModes)
            .with_seed(seed);
        let mut f = Fluid::<D3Q19>::new(p).unwrap();
        let rest = f.populations(0);
        f.step().unwrap();
        (0..f.n_nodes())
            .flat_map(|c| f.populations(c).as_ref().iter().zip(rest.as_ref()).map(|(n, r)| n - r).collect::<Vec<_>>())
            .collect()
    };
    let (a, b) = (noise(1), noise(2));
    let r = correlation(&a, &b);
    assert!(r.abs() < 5.0 / (a.len() as f64).sqrt(), "r = {r}");
    assert_eq!(a, noise(1));
}
