//! Equilibrium, mode basis, conservation, forcing convention, bad input, determinism.

use lbmd::Error;
use lbmd::lattice::{
    CollisionParams, Fluid, FluidParams, Lattice, ModeGroup, Noise, Precision, coefficients, equilibrium, polynomial,
};
use proptest::prelude::*;

use crate::both_lattices;

fn moments<L: Lattice>(n: &[f64]) -> (f64, [f64; 3], [[f64; 3]; 3]) {
    let mut rho = 0.0;
    let mut j = [0.0; 3];
    let mut pi = [[0.0; 3]; 3];
    for (i, v) in n.iter().enumerate() {
        let c = L::VELOCITIES[i].map(f64::from);
        rho += v;
        for a in 0..3 {
            j[a] += v * c[a];
            for b in 0..3 {
                pi[a][b] += v * c[a] * c[b];
            }
        }
    }
    (rho, j, pi)
}

/// Eq. 2 reproduces mass, momentum and momentum flux exactly (not only to O(u^2)).
fn equilibrium_moments<L: Lattice>() {
    proptest!(ProptestConfig::with_cases(200), |(rho in 0.1f64..3.0, u in prop::array::uniform3(-0.35f64..0.35))| {
        let n = equilibrium::<L>(rho, u);
        let (m, j, pi) = moments::<L>(n.as_ref());
        let eps = 4e-16 * 8.0;
        prop_assert!((m - rho).abs() <= eps * rho);
        for a in 0..3 {
            prop_assert!((j[a] - rho * u[a]).abs() <= eps * rho);
            for b in 0..3 {
                let want = rho * L::CS2 * f64::from(a == b) + rho * u[a] * u[b];
                prop_assert!((pi[a][b] - want).abs() <= eps * rho, "Pi[{a}][{b}] = {} want {want}", pi[a][b]);
            }
        }
    });
}
both_lattices!(equilibrium_reproduces_moments, equilibrium_moments);

/// The published coefficient table (docs/theory.md section 1) and its sums.
fn coefficient_table<L: Lattice>() {
    let sum = |f: &dyn Fn(usize) -> f64| (0..L::Q).map(f).sum::<f64>();
    let c2 = |i: usize, a: usize, b: usize| (L::VELOCITIES[i][a] * L::VELOCITIES[i][b]) as f64;
    assert!((sum(&|i| coefficients::<L>(i).a) - 1.0).abs() < 1e-15);
    // Up to 19 rounded terms of size <= 1/2: the exact sums hold to a few 1e-16.
    assert!((sum(&|i| coefficients::<L>(i).c) + 1.5).abs() < 4e-15);
    assert!((sum(&|i| coefficients::<L>(i).a * c2(i, 0, 0)) - L::CS2).abs() < 1e-15);
    assert!((sum(&|i| coefficients::<L>(i).b * c2(i, 0, 0)) - 1.0).abs() < 1e-15);
    assert!((sum(&|i| coefficients::<L>(i).d * c2(i, 0, 0)) - 1.5).abs() < 1e-15);
    // kappa = 1/3 on both lattices: sum B c_x^2 c_y^2 = kappa.
    assert!((sum(&|i| coefficients::<L>(i).b * c2(i, 0, 0) * c2(i, 1, 1)) - 1.0 / 3.0).abs() < 1e-15);
    for i in 0..L::Q {
        assert_eq!(coefficients::<L>(i).a, L::WEIGHTS[i]);
        assert_eq!(L::VELOCITIES[L::OPPOSITE[i]], L::VELOCITIES[i].map(|c| -c));
    }
}
both_lattices!(coefficient_table_sums, coefficient_table);

/// The mode basis is orthogonal under the weights with the tabulated norms.
fn mode_basis<L: Lattice>() {
    assert_eq!(L::MODES.len(), L::Q);
    for a in L::MODES {
        for b in L::MODES {
            let g: f64 = (0..L::Q)
                .map(|i| {
                    let c = L::VELOCITIES[i];
                    L::WEIGHTS[i] * polynomial(a.slot, c, L::CS2) * polynomial(b.slot, c, L::CS2)
                })
                .sum();
            let want = if a.slot == b.slot { a.norm } else { 0.0 };
            assert!((g - want).abs() < 1e-15, "{}: <{}, {}> = {g}, want {want}", L::NAME, a.name, b.name);
        }
    }
}
both_lattices!(mode_basis_is_orthogonal, mode_basis);

/// A one-node periodic box: streaming maps every population onto itself, so a step is exactly
/// one collision.
fn single_node<L: Lattice>(collision: CollisionParams, kt: f64, noise: Noise) -> Fluid<L> {
    let p = FluidParams::new([1, 1, 1], collision).with_temperature(kt, noise).with_seed(3);
    Fluid::<L>::new(p).unwrap()
}

fn node_moments<L: Lattice>(f: &Fluid<L>) -> (f64, [f64; 3]) {
    (f.density(0), f.momentum_density(0))
}

/// One collision conserves mass and momentum per node to round-off, with any eigenvalues and
/// with either noise model.
fn collision_conserves<L: Lattice>() {
    let eig = -1.99f64..-0.01;
    proptest!(ProptestConfig::with_cases(300), |(
        pops in prop::collection::vec(0.01f64..0.2, L::Q),
        ls in prop::array::uniform4(eig),
        noise in prop::sample::select(vec![Noise::None, Noise::Stress, Noise::AllModes]),
    )| {
        let c = CollisionParams::new(ls[0]).with_bulk(ls[1]).with_ghosts(ls[2], ls[3]);
        let mut f = single_node::<L>(c, 1e-4, noise);
        let mut n = L::Populations::default();
        n.as_mut().copy_from_slice(&pops);
        f.set_populations(0, &n);
        let (rho0, j0) = node_moments(&f);
        f.step().unwrap();
        let (rho1, j1) = node_moments(&f);
        prop_assert!((rho1 - rho0).abs() <= 1e-15 * 8.0 * rho0);
        for a in 0..3 {
            prop_assert!((j1[a] - j0[a]).abs() <= 1e-15 * 8.0 * rho0, "j{a}: {} -> {}", j0[a], j1[a]);
        }
    });
}
both_lattices!(collision_conserves_mass_and_momentum, collision_conserves);

/// The collision relaxes each mode by its own eigenvalue: check against the dense basis.
fn collision_relaxes_modes<L: Lattice>() {
    let c = CollisionParams::new(-1.3).with_bulk(-0.7).with_ghosts(-1.6, -0.4);
    let mut f = single_node::<L>(c, 0.0, Noise::None);
    let pops: Vec<f64> = (0..L::Q).map(|i| 0.03 + 0.01 * ((i * 7) % 5) as f64).collect();
    let mut n = L::Populations::default();
    n.as_mut().copy_from_slice(&pops);
    f.set_populations(0, &n);
    let mode =
        |p: &[f64], slot: usize| -> f64 { (0..L::Q).map(|i| polynomial(slot, L::VELOCITIES[i], L::CS2) * p[i]).sum() };
    let (rho, j) = node_moments(&f);
    let eq = equilibrium::<L>(rho, j.map(|v| v / rho));
    f.step().unwrap();
    let after = f.populations(0);
    for m in L::MODES {
        let lambda = match m.group {
            ModeGroup::Mass | ModeGroup::Momentum => 0.0,
            ModeGroup::Bulk => c.bulk,
            ModeGroup::Shear => c.shear,
            ModeGroup::OddGhost => c.odd_ghost,
            ModeGroup::EvenGhost => c.even_ghost,
        };
        let (m0, meq) = (mode(&pops, m.slot), mode(eq.as_ref(), m.slot));
        let want = meq + (1.0 + lambda) * (m0 - meq);
        let got = mode(after.as_ref(), m.slot);
        assert!((got - want).abs() < 1e-15, "{} mode {}: {got} want {want}", L::NAME, m.name);
    }
}
both_lattices!(collision_relaxes_each_mode_by_its_eigenvalue, collision_relaxes_modes);

/// A full step on a random periodic state conserves total mass and momentum (no force).
fn step_conserves_totals<L: Lattice>() {
    proptest!(ProptestConfig::with_cases(24), |(
        nx in 1usize..12, ny in 1usize..5, nz in 1usize..5, seed in 0u64..1000,
        noise in prop::sample::select(vec![Noise::None, Noise::AllModes]),
    )| {
        let p = FluidParams::new([nx, ny, nz], CollisionParams::new(-1.7).with_bulk(-0.9))
            .with_temperature(1e-4, noise).with_seed(seed);
        let mut f = Fluid::<L>::new(p).unwrap();
        f.thermalize(seed);
        let (m0, p0) = (f.total_mass(), f.total_momentum());
        f.run(3).unwrap();
        let (m1, p1) = (f.total_mass(), f.total_momentum());
        let tol = 1e-14 * m0;
        prop_assert!((m1 - m0).abs() <= tol, "mass {m0} -> {m1}");
        for a in 0..3 {
            prop_assert!((p1[a] - p0[a]).abs() <= tol, "momentum {a}: {} -> {}", p0[a], p1[a]);
        }
    });
}
both_lattices!(step_conserves_total_mass_and_momentum, step_conserves_totals);

/// Under a constant uniform force from rest, u_obs = (t + 1/2) f / rho, and the observed stress
/// `Pi + (u f + f u)/2` is the equilibrium one, `rho c_s^2 I + rho u u`, to round-off.
fn uniform_force<L: Lattice>() {
    let p = FluidParams::new([3, 2, 1], CollisionParams::new(-1.4).with_bulk(-0.6)).with_density(0.8);
    let mut fl = Fluid::<L>::new(p).unwrap();
    let g = [2e-4, -1e-4, 3e-4];
    fl.set_external_force_density(|_| g).unwrap();
    for t in 0..80 {
        let u = fl.velocity(0);
        let rho = fl.density(0);
        for a in 0..3 {
            let want = (t as f64 + 0.5) * g[a] / 0.8;
            assert!((u[a] - want).abs() < 1e-15, "t={t}: u{a} = {} want {want}", u[a]);
        }
        // The rest state is not the accelerated one: its deviation decays as gamma^t.
        if t >= 40 {
            let s = fl.stress(0);
            let idx = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
            for (k, (a, b)) in idx.into_iter().enumerate() {
                let got = s[k] + 0.5 * (u[a] * g[b] + g[a] * u[b]);
                let want = rho * L::CS2 * f64::from(a == b) + rho * u[a] * u[b];
                assert!((got - want).abs() < 1e-15, "t={t}: Pi[{a}{b}] = {got} want {want}");
            }
        }
        fl.step().unwrap();
    }
}
both_lattices!(uniform_force_half_step_convention, uniform_force);

/// A force on a few nodes makes the step take its forced collision only for their 8-cell
/// chunks: the state is the same bit for bit as that of a fluid where every node takes it (a
/// zero external field), with noise, in both precisions, on a grid whose rows (11) and planes
/// (55) are no multiple of a chunk, with forces at chunk, row and plane ends.
fn sparse_force_is_the_forced_collision<L: Lattice>() {
    for precision in [Precision::F64, Precision::F32] {
        let params = FluidParams::new([11, 5, 4], CollisionParams::new(-1.4))
            .with_temperature(1e-4, Noise::AllModes)
            .with_precision(precision)
            .with_seed(5);
        let mut sparse = Fluid::<L>::new(params).unwrap();
        sparse.thermalize(3);
        let mut full = sparse.clone();
        full.set_external_force_density(|_| [0.0; 3]).unwrap();
        for step in 0..6 {
            for (i, cell) in [0, 7, 8, 54, 55, 219].into_iter().enumerate() {
                let f = [1e-4 * (i as f64 + 1.0), -2e-4, 3e-5 * step as f64];
                sparse.add_force_density(cell, f);
                full.add_force_density(cell, f);
            }
            sparse.step().unwrap();
            full.step().unwrap();
        }
        for cell in 0..sparse.n_nodes() {
            let (a, b) = (sparse.populations(cell), full.populations(cell));
            let bits = |p: &L::Populations| p.as_ref().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b), "{} {precision}: node {cell}", L::NAME);
        }
    }
}
both_lattices!(sparse_force_is_the_forced_collision_bit_for_bit, sparse_force_is_the_forced_collision);

/// Bad input is refused with an error that names the parameter and the valid range.
fn bad_input<L: Lattice>() {
    let ok = FluidParams::new([4, 4, 4], CollisionParams::new(-1.0));
    let name = |p: FluidParams| match Fluid::<L>::new(p) {
        Err(Error::InvalidParameter { name, valid, .. }) => {
            assert!(!valid.is_empty());
            name
        }
        other => panic!("expected InvalidParameter, got {other:?}"),
    };
    assert_eq!(name(FluidParams { size: [0, 4, 4], ..ok }), "nx");
    assert_eq!(name(FluidParams { size: [4, 4, 0], ..ok }), "nz");
    assert_eq!(name(ok.with_density(0.0)), "density rho");
    assert_eq!(name(ok.with_density(-1.0)), "density rho");
    assert_eq!(name(ok.with_density(f64::NAN)), "density rho");
    assert_eq!(name(ok.with_temperature(-1e-3, Noise::AllModes)), "temperature kT");
    assert_eq!(name(ok.with_temperature(f64::NAN, Noise::AllModes)), "temperature kT");
    assert_eq!(name(ok.with_temperature(1.0, Noise::AllModes)), "temperature kT");
    for l in [0.0, -2.0, 0.5, -2.5, f64::NAN] {
        assert_eq!(name(FluidParams { collision: CollisionParams::new(l), ..ok }), "shear eigenvalue lambda");
        let c = CollisionParams::new(-1.0).with_bulk(l);
        assert_eq!(name(FluidParams { collision: c, ..ok }), "bulk eigenvalue lambda_bulk");
        let c = CollisionParams::new(-1.0).with_ghosts(l, -1.0);
        assert_eq!(name(FluidParams { collision: c, ..ok }), "odd ghost eigenvalue");
        let c = CollisionParams::new(-1.0).with_ghosts(-1.0, l);
        assert_eq!(name(FluidParams { collision: c, ..ok }), "even ghost eigenvalue");
    }
    let msg = Fluid::<L>::new(FluidParams { collision: CollisionParams::new(-2.0), ..ok }).unwrap_err().to_string();
    assert!(msg.contains("-2") && msg.contains("< 0"), "{msg}");
    let mut f = Fluid::<L>::new(ok).unwrap();
    assert!(f.set_equilibrium(|_| (f64::NAN, [0.0; 3])).is_err());
    assert!(f.set_equilibrium(|_| (1.0, [0.0, f64::NAN, 0.0])).is_err());
    assert!(f.set_equilibrium(|_| (1.0, [0.9, 0.0, 0.0])).is_err());
    assert!(f.set_external_force_density(|_| [f64::INFINITY, 0.0, 0.0]).is_err());
}
both_lattices!(bad_input_is_refused, bad_input);

/// A fluid driven past its stability edge stops with the step number, never with garbage.
fn blow_up_is_reported<L: Lattice>() {
    // A strongly driven two-dimensional flow at a viscosity close to the edge turns turbulent
    // beyond what the lattice resolves.
    let p = FluidParams::new([8, 8, 1], CollisionParams::new(-1.99).with_bulk(-1.99));
    let mut f = Fluid::<L>::new(p).unwrap();
    let k = std::f64::consts::PI / 4.0;
    let g = |[x, y, _]: [usize; 3]| [0.01 * (k * y as f64).sin(), 0.01 * (k * x as f64).sin(), 0.0];
    f.set_external_force_density(g).unwrap();
    match f.run(10_000) {
        Err(Error::NegativeDensity { step, node, density, .. }) => {
            assert!(step > 1 && step < 10_000 && density <= 0.0, "step {step}");
            assert_eq!(f.steps(), step);
            assert!(node[0] < 8 && node[1] < 8 && node[2] == 0, "{node:?}");
        }
        other => panic!("expected NegativeDensity, got {other:?}"),
    }
    // A NaN put into the state is reported by the next step.
    let mut f = Fluid::<L>::new(p).unwrap();
    let mut n = f.populations(5);
    n.as_mut()[2] = f64::NAN;
    f.set_populations(5, &n);
    assert_eq!(f.step(), Err(Error::NonFinite { step: 1, field: "density", part: "fluid node", index: 5 }));
}
both_lattices!(non_finite_state_stops_the_run, blow_up_is_reported);

/// Same seed, same state, bit for bit, with 1 and 2 threads, in either precision.
#[cfg(feature = "parallel")]
fn thread_independence<L: Lattice>() {
    for precision in [Precision::F64, Precision::F32] {
        thread_independence_in::<L>(precision);
    }
}

#[cfg(feature = "parallel")]
fn thread_independence_in<L: Lattice>(precision: Precision) {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let p = FluidParams::new([13, 6, 5], CollisionParams::new(-1.5).with_bulk(-0.8))
                .with_temperature(1e-4, Noise::AllModes)
                .with_precision(precision)
                .with_seed(99);
            let mut f = Fluid::<L>::new(p).unwrap();
            f.set_external_force_density(|[x, _, _]| [0.0, 1e-5 * x as f64, 0.0]).unwrap();
            f.run(7).unwrap();
            (0..f.n_nodes()).flat_map(|c| f.populations(c).as_ref().to_vec()).collect::<Vec<f64>>()
        })
    };
    let (a, b) = (run(1), run(2));
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
}
#[cfg(feature = "parallel")]
both_lattices!(bit_identical_with_one_and_two_threads, thread_independence);

/// At kT = 0 the noisy models are the deterministic one, bit for bit (no number is drawn).
fn zero_temperature<L: Lattice>() {
    let run = |noise| {
        let p = FluidParams::new([9, 3, 2], CollisionParams::new(-1.2)).with_temperature(0.0, noise);
        let mut f = Fluid::<L>::new(p).unwrap();
        f.set_equilibrium(|[x, _, _]| (1.0 + 1e-3 * x as f64, [1e-3, 0.0, 0.0])).unwrap();
        f.run(5).unwrap();
        (0..f.n_nodes()).map(|c| f.density(c).to_bits()).collect::<Vec<_>>()
    };
    assert_eq!(run(Noise::None), run(Noise::AllModes));
    assert_eq!(run(Noise::None), run(Noise::Stress));
}
both_lattices!(zero_temperature_is_deterministic, zero_temperature);

/// The paper's section 3.3: nu = 2.4 a^2/tau_0 with tau = 1e-2 and 1e-3 tau_0 gives
/// lambda = -1.7483 and -1.9716 (docs/theory.md 7.7), through `Units` and `FluidParams::from_physical`.
#[test]
fn absolute_units_give_the_papers_eigenvalues() {
    use lbmd::units::Units;
    for (tau, lambda) in [(1e-2, -1.7483), (1e-3, -1.9716)] {
        let u = Units::new(1.0, tau, 1.0).unwrap();
        let p = FluidParams::from_physical(&u, [4, 4, 4], 2.4, 0.85, 1e-5 / (tau * tau)).unwrap();
        assert!((p.collision.shear - lambda).abs() < 5e-5, "tau {tau}: lambda {}", p.collision.shear);
        assert!((p.kt - 1e-5).abs() < 1e-18 && (p.density - 0.85).abs() < 1e-15);
    }
    // A viscosity whose eigenvalue would leave the stable range is refused.
    let u = Units::new(1.0, 1.0, 1.0).unwrap();
    assert!(FluidParams::from_physical(&u, [4, 4, 4], 0.0, 1.0, 0.0).is_err());
}
