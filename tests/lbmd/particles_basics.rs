//! Beads: potentials, neighbour search, integrator, thermostat, bad input.

use lbmd::Error;
use lbmd::observables::polymer::gyration_radius_sq;
use lbmd::particles::{
    BinList, BondPotential, Fene, ForceField, Harmonic, KremerGrest, Langevin, LennardJones, PairPotential, Particles,
    SimBox, Topology, VerletList, integrator,
};
use nalgebra::Vector3;
use proptest::prelude::*;

/// `F/r` is minus the derivative of `U` by `r`, divided by `r`: central differences.
fn check_gradient(u: impl Fn(f64) -> f64, fr: f64, r: f64) -> Result<(), TestCaseError> {
    let h = 1e-6 * r;
    let du = (u(r + h) - u(r - h)) / (2.0 * h);
    let want = -du / r;
    prop_assert!((fr - want).abs() <= 1e-6 * want.abs().max(1.0), "F/r = {fr}, -dU/dr / r = {want} at r = {r}");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn pair_forces_are_minus_energy_gradients(eps in 0.1f64..3.0, sigma in 0.5f64..2.0, rc in 1.0f64..3.0, x in 0.85f64..0.999) {
        for p in [LennardJones::new(eps, sigma, rc * sigma).unwrap(), LennardJones::wca(eps, sigma).unwrap()] {
            let r = x * p.cutoff();
            prop_assume!(r > 0.8 * sigma);
            let (_, fr) = p.energy_force(r * r);
            check_gradient(|s| p.energy_force(s * s).0, fr, r)?;
        }
    }

    #[test]
    fn bond_forces_are_minus_energy_gradients(k in 1.0f64..50.0, r0 in 1.0f64..2.0, x in 0.05f64..0.98) {
        let fene = Fene::new(k, r0).unwrap();
        let r = x * r0;
        let (_, fr) = fene.energy_force(r * r).unwrap();
        check_gradient(|s| fene.energy_force(s * s).unwrap().0, fr, r)?;
        let h = Harmonic::new(k, r0).unwrap();
        let r = 2.0 * x * r0 + 0.01;
        let (_, fr) = h.energy_force(r * r).unwrap();
        check_gradient(|s| h.energy_force(s * s).unwrap().0, fr, r)?;
    }

    /// The cell list finds exactly the pairs of the brute-force loop, for random boxes,
    /// densities and cut-offs, with beads on cell and box boundaries and at -1e-16.
    #[test]
    fn cell_list_finds_the_brute_force_pairs(
        lx in 2.0f64..9.0, ly in 2.0f64..9.0, lz in 2.0f64..9.0, rc in 0.5f64..1.0,
        pts in prop::collection::vec((0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0, 0u8..6), 2..120),
    ) {
        let simbox = SimBox::new([lx, ly, lz]).unwrap();
        let mut cells = BinList::new(&simbox, rc).unwrap();
        let n = cells.bins();
        let special = |f: f64, l: f64, na: usize, k: u8| match k {
            0 => -1e-16,
            1 => l * (1.0 - 1e-16),
            2 => (l / na as f64) * ((f * na as f64).floor()), // exactly on a cell face
            3 => l,
            _ => f * l,
        };
        let mut p = Particles::new(simbox);
        for (x, y, z, k) in &pts {
            let r = Vector3::new(special(*x, lx, n[0], *k), special(*y, ly, n[1], (*k + 1) % 6), special(*z, lz, n[2], (*k + 2) % 6));
            p.add(r, Vector3::zeros(), 1.0, 0).unwrap();
        }
        cells.build(p.positions(), &simbox);
        let mut found = vec![];
        cells.for_each_pair(p.positions(), &simbox, |i, j, _, _| found.push((i.min(j), i.max(j))));
        found.sort();
        let mut brute = vec![];
        for i in 0..p.len() {
            for j in i + 1..p.len() {
                if simbox.minimum_image(&p.positions()[i], &p.positions()[j]).norm_squared() < rc * rc {
                    brute.push((i, j));
                }
            }
        }
        let mut full = vec![];
        for i in 0..p.len() {
            cells.for_each_neighbor(i, p.positions(), &simbox, |j, _, _| if i < j { full.push((i, j)) });
        }
        full.sort();
        // The half Verlet list (skin 0: the box may be as small as twice the cut-off) lists
        // each pair once, lower index first.
        let mut verlet = VerletList::new(&simbox, rc, 0.0).unwrap();
        verlet.update(p.positions(), &simbox);
        let mut half = vec![];
        verlet.for_each_pair(p.positions(), &simbox, |i, j, _, _| half.push((i, j)));
        let listed = half.len();
        half.sort();
        prop_assert_eq!(&found, &brute);
        prop_assert_eq!(&full, &brute);
        prop_assert_eq!(&half, &brute);
        prop_assert!(verlet.len() >= listed);
    }
}

/// The Verlet list gives the same forces as a list rebuilt every step (skin 0) along a
/// Langevin trajectory, and it is rebuilt only now and then.
#[test]
fn verlet_list_matches_rebuilding_every_step() {
    let (mut p, _) = KremerGrest::melt(10, 50, 0.85).unwrap();
    let mut skin = KremerGrest::force_field(Topology::new());
    let mut zero = KremerGrest::force_field(Topology::new()).with_skin(0.0);
    let t = Langevin::new(1.0, 1.0, 2).unwrap();
    skin.compute(&mut p, 0).unwrap();
    for s in 0..300 {
        integrator::step(&mut p, &mut skin, 0.005, Some(&t), s).unwrap();
        let mut q = p.clone();
        let (e0, e1) = (skin.compute(&mut p, s).unwrap(), zero.compute(&mut q, s).unwrap());
        assert!((e0 - e1).abs() <= 1e-12 * e0.abs().max(1.0), "step {s}: {e0} vs {e1}");
        for (a, b) in p.forces().iter().zip(q.forces()) {
            assert!((a - b).norm() <= 1e-12 * a.norm().max(1.0));
        }
    }
    assert!(skin.stats().neighbor_builds < 100, "{:?}", skin.stats());
    assert_eq!(zero.stats().neighbor_builds, zero.stats().pair_loops);
}

/// Forces and energy of a melt are bit-identical with 1 and 2 threads.
#[cfg(feature = "parallel")]
#[test]
fn forces_do_not_depend_on_thread_count() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let (mut p, mut ff) = KremerGrest::melt(40, 25, 0.85).unwrap();
            let e = ff.compute(&mut p, 0).unwrap();
            (
                e.to_bits(),
                p.forces().iter().flat_map(|f| f.iter().map(|c| c.to_bits()).collect::<Vec<_>>()).collect::<Vec<_>>(),
            )
        })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn folded_positions_stay_inside_the_box() {
    let b = SimBox::new([3.0, 4.0, 5.0]).unwrap();
    for x in [-1e-16, -3.0, 3.0, 3.0 - 1e-16, 1e6, -7.5] {
        let (y, n) = b.wrap(Vector3::new(x, x, x));
        for a in 0..3 {
            let l = b.length()[a];
            assert!((0.0..l).contains(&y[a]), "{x} -> {}", y[a]);
            assert!((y[a] + n[a] as f64 * l - x).abs() <= 1e-15 * x.abs().max(l), "{x}: {} + {} L", y[a], n[a]);
        }
    }
}

/// NVE run of `steps` steps at `dt` from the state in `p`: the total energy every step.
fn nve_energies(p: &mut Particles, ff: &mut ForceField<LennardJones, Fene>, dt: f64, steps: u64) -> Vec<f64> {
    ff.compute(p, 0).unwrap();
    (0..steps).map(|s| integrator::step(p, ff, dt, None, s).unwrap() + p.kinetic_energy()).collect()
}

fn mean_std(x: &[f64]) -> (f64, f64) {
    let m = x.iter().sum::<f64>() / x.len() as f64;
    (m, (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / x.len() as f64).sqrt())
}

/// NVE: velocity Verlet on a Kremer-Grest chain has bounded energy fluctuations of second
/// order in dt (halving dt divides them by 4) and no drift over 100 tau_LJ at dt = 0.01; it
/// runs backwards to its start to round-off.
#[test]
fn velocity_verlet_conserves_energy_and_is_reversible() {
    let (mut p, mut ff) = KremerGrest::chain(30, 20.0, 3).unwrap();
    let t = Langevin::new(1.0, 1.0, 4).unwrap();
    ff.compute(&mut p, 0).unwrap();
    for s in 0..2000 {
        integrator::step(&mut p, &mut ff, 0.01, Some(&t), s).unwrap();
    }
    let mut q = p.clone();
    let e = nve_energies(&mut p, &mut ff, 0.01, 10_000);
    let e_half = nve_energies(&mut q, &mut ff, 0.005, 20_000);
    let (_, std) = mean_std(&e);
    let (_, std_half) = mean_std(&e_half);
    let ratio = std / std_half;
    assert!(
        (3.0..5.5).contains(&ratio),
        "fluctuations at dt and dt/2: {std:.3e} / {std_half:.3e} = {ratio:.2} (want ~4)"
    );
    // Drift: the change of the mean between the first and last fifth is below the fluctuation.
    let fifth = e.len() / 5;
    let (m0, _) = mean_std(&e[..fifth]);
    let (m1, _) = mean_std(&e[e.len() - fifth..]);
    assert!((m1 - m0).abs() < std, "drift {:.3e} over 80 tau vs fluctuation {std:.3e}", m1 - m0);
    // Reversibility.
    let mid: Vec<_> = (0..p.len()).map(|i| p.unwrapped(i)).collect();
    p.velocities_mut().iter_mut().for_each(|v| *v = -*v);
    nve_energies(&mut p, &mut ff, 0.01, 200);
    p.velocities_mut().iter_mut().for_each(|v| *v = -*v);
    nve_energies(&mut p, &mut ff, 0.01, 200);
    let back = (0..p.len()).map(|i| (p.unwrapped(i) - mid[i]).norm()).fold(0.0, f64::max);
    assert!(back < 1e-9, "not reversible: {back}");
}

/// Langevin: the kinetic temperature of free beads equals kT within its standard error, and the
/// velocity histogram is Maxwell-Boltzmann.
#[test]
fn langevin_gives_maxwell_boltzmann() {
    let mut p = Particles::new(SimBox::cubic(10.0).unwrap());
    for i in 0..500 {
        p.add(Vector3::new(i as f64 % 10.0, 1.0, 1.0), Vector3::zeros(), 1.0 + (i % 3) as f64, 0).unwrap();
    }
    let mut ff: ForceField<LennardJones, Fene> = ForceField::new(1);
    let kt = 1.7;
    let t = Langevin::new(kt, 2.0, 9).unwrap();
    ff.compute(&mut p, 0).unwrap();
    let mut temps = vec![];
    let mut hist = [0u64; 12];
    let edges = |b: usize| -3.0 + 0.5 * b as f64; // in units of sqrt(kT/m)
    for s in 0..4000 {
        integrator::step(&mut p, &mut ff, 0.05, Some(&t), s).unwrap();
        if s >= 200 && s % 10 == 0 {
            temps.push(p.temperature());
            for (v, m) in p.velocities().iter().zip(p.masses()) {
                let x = v.x / (kt / m).sqrt();
                if (-3.0..3.0).contains(&x) {
                    hist[((x + 3.0) / 0.5) as usize] += 1;
                }
            }
        }
    }
    let b = lbmd::observables::block_average(&temps, 20).unwrap();
    assert!((b.mean - kt).abs() < 3.5 * b.error, "T = {} +- {}, want {kt}", b.mean, b.error);
    // Chi-square against the normal distribution (12 bins, samples 10 steps apart are nearly
    // independent at zeta dt / m >= 0.03 ... the test uses the bin counts' Poisson errors).
    let total = (temps.len() * p.len()) as f64;
    let cdf = |x: f64| 0.5 * (1.0 + erf(x / 2f64.sqrt()));
    let mut chi2 = 0.0;
    for (k, &h) in hist.iter().enumerate() {
        let expect = total * (cdf(edges(k + 1)) - cdf(edges(k)));
        chi2 += (h as f64 - expect).powi(2) / expect;
    }
    // Correlated samples inflate chi^2 by the correlation length (<= 4 samples here); 12 dof.
    assert!(chi2 < 4.0 * 40.0, "chi^2 = {chi2}");
}

fn erf(x: f64) -> f64 {
    // Abramowitz & Stegun 7.1.26, |error| < 1.5e-7.
    let t = 1.0 / (1.0 + 0.327_591_1 * x.abs());
    let y = 1.0
        - (((((1.061_405_429 * t - 1.453_152_027) * t) + 1.421_413_741) * t - 0.284_496_736) * t + 0.254_829_592)
            * t
            * (-x * x).exp();
    y.copysign(x)
}

/// Bad input and broken bonds stop with clear errors.
#[test]
fn bad_input_is_refused() {
    let b = SimBox::cubic(5.0).unwrap();
    let mut p = Particles::new(b);
    assert!(matches!(
        p.add(Vector3::zeros(), Vector3::zeros(), 0.0, 0),
        Err(Error::InvalidParameter { name: "bead mass", .. })
    ));
    assert!(matches!(p.add(Vector3::zeros(), Vector3::zeros(), -1.0, 0), Err(Error::InvalidParameter { .. })));
    assert!(p.add(Vector3::new(f64::NAN, 0.0, 0.0), Vector3::zeros(), 1.0, 0).is_err());
    assert!(LennardJones::new(1.0, 1.0, -1.0).is_err());
    assert!(Fene::new(30.0, 0.0).is_err());
    assert!(SimBox::cubic(0.0).is_err());
    // Box smaller than twice the cut-off.
    let msg = BinList::new(&SimBox::cubic(1.5).unwrap(), 1.0).unwrap_err().to_string();
    assert!(msg.contains(">= 2 x"), "{msg}");
    // A FENE bond stretched past R0.
    p.add(Vector3::new(1.0, 1.0, 1.0), Vector3::zeros(), 1.0, 0).unwrap();
    p.add(Vector3::new(2.6, 1.0, 1.0), Vector3::zeros(), 1.0, 0).unwrap();
    let mut ff = KremerGrest::force_field(Topology::linear_chain(0, 2));
    match ff.compute(&mut p, 17) {
        Err(Error::BondBroken { step: 17, bond: 0, i: 0, j: 1, length }) => assert!((length - 1.6).abs() < 1e-12),
        other => panic!("expected BondBroken, got {other:?}"),
    }
    // Overlapping beads.
    let mut q = Particles::new(b);
    q.add(Vector3::new(1.0, 1.0, 1.0), Vector3::zeros(), 1.0, 0).unwrap();
    q.add(Vector3::new(1.0, 1.0, 1.0), Vector3::zeros(), 1.0, 0).unwrap();
    let mut ff = KremerGrest::force_field(Topology::new());
    assert!(matches!(ff.compute(&mut q, 3), Err(Error::Overlap { step: 3, i: 0, j: 1, .. })));
}

/// A scene pays only for what it has: no cell list without pair potentials, no bond loop
/// without bonds.
#[test]
fn only_present_interactions_run() {
    let (mut p, _) = KremerGrest::chain(10, 12.0, 1).unwrap();
    let mut bonds_only: ForceField<LennardJones, Fene> =
        ForceField::new(1).with_bonds(Topology::linear_chain(0, 10), Fene::kremer_grest());
    bonds_only.compute(&mut p, 0).unwrap();
    assert_eq!(bonds_only.stats().pair_loops, 0);
    assert_eq!(bonds_only.stats().neighbor_builds, 0);
    assert_eq!(bonds_only.stats().bond_loops, 1);
    let mut pairs_only = KremerGrest::force_field(Topology::new());
    pairs_only.compute(&mut p, 0).unwrap();
    assert_eq!(pairs_only.stats().bond_loops, 0);
    assert_eq!(pairs_only.stats().pair_loops, 1);
    assert_eq!(pairs_only.stats().neighbor_builds, 1);
}

/// Kremer & Grest (1990): the mean bond length of their model at kT = 1 is 0.97 sigma (two
/// digits published, so the test allows the rounding, +-0.005). The ratio R_e^2 / R_g^2 of a
/// short swollen chain lies between the Gaussian 6 N/(N+1) and the rod-like 12 (N - 1)/(N + 1).
#[test]
fn kremer_grest_chain_matches_published_bond_length() {
    let n = 10;
    let (mut p, mut ff) = KremerGrest::chain(n, 20.0, 5).unwrap();
    let t = Langevin::new(1.0, 0.5, 6).unwrap();
    ff.compute(&mut p, 0).unwrap();
    let (mut bonds, mut rg2, mut re2) = (vec![], vec![], vec![]);
    for s in 0..60_000 {
        integrator::step(&mut p, &mut ff, 0.01, Some(&t), s).unwrap();
        if s >= 5_000 && s % 50 == 0 {
            bonds.push((1..n).map(|i| (p.unwrapped(i) - p.unwrapped(i - 1)).norm()).sum::<f64>() / (n - 1) as f64);
            rg2.push(gyration_radius_sq(&p.unwrapped_positions(0..n).unwrap()).unwrap());
            re2.push(p.end_to_end(0, n - 1).unwrap().norm_squared());
        }
    }
    let b = lbmd::observables::block_average(&bonds, 20).unwrap();
    assert!((b.mean - 0.97).abs() < 0.005 + 3.5 * b.error, "mean bond {} +- {}", b.mean, b.error);
    let ratio = re2.iter().sum::<f64>() / rg2.iter().sum::<f64>();
    let nf = n as f64;
    assert!(ratio > 6.0 * nf / (nf + 1.0) && ratio < 12.0 * (nf - 1.0) / (nf + 1.0), "R_e^2/R_g^2 = {ratio}");
}

/// The mean square displacement follows the unwrapped path across periodic boundaries.
#[test]
fn msd_is_unaffected_by_wrapping() {
    let mut p = Particles::new(SimBox::cubic(4.0).unwrap());
    p.add(Vector3::new(3.9, 0.5, 0.5), Vector3::new(1.0, 0.0, -1.0), 1.0, 0).unwrap();
    let start: Vec<_> = (0..1).map(|i| p.unwrapped(i)).collect();
    for _ in 0..100 {
        p.drift(0.1);
    }
    assert!(p.positions()[0].iter().all(|&c| (0.0..4.0).contains(&c)));
    assert!(
        (p.mean_square_displacement(&start).unwrap() - 200.0).abs() < 1e-9,
        "{}",
        p.mean_square_displacement(&start).unwrap()
    );
}

/// The centre of mass is mass-weighted and unwrapped: a pair straddling the boundary has its
/// centre at the boundary, not in the middle of the box.
#[test]
fn center_of_mass_is_unwrapped_and_mass_weighted() {
    let mut p = Particles::new(SimBox::cubic(10.0).unwrap());
    p.add(Vector3::new(9.5, 1.0, 1.0), Vector3::zeros(), 1.0, 0).unwrap();
    p.add(Vector3::new(10.5, 1.0, 1.0), Vector3::zeros(), 3.0, 0).unwrap();
    assert_eq!(p.positions()[1].x, 0.5);
    assert!((p.center_of_mass(0..2).unwrap() - Vector3::new(10.25, 1.0, 1.0)).norm() < 1e-12);
}

/// Chain observables on known configurations: a straight chain of 3 beads one apart
/// (R_g^2 = 2/3, R_e^2 = 4, 1/R_h = (2/9)(1 + 1 + 1/2)), and the Rouse modes of a straight chain
/// (the p = 1 mode carries the stretch, p = 2 is zero by symmetry).
#[test]
fn chain_observables_on_a_straight_chain() {
    use lbmd::observables::polymer::{center, end_to_end_sq, inverse_hydrodynamic_radius, rouse_mode};
    let r: Vec<Vector3<f64>> = (0..3).map(|i| Vector3::new(i as f64, 0.0, 0.0)).collect();
    assert!((gyration_radius_sq(&r).unwrap() - 2.0 / 3.0).abs() < 1e-15);
    assert!((end_to_end_sq(&r).unwrap() - 4.0).abs() < 1e-15);
    assert!((inverse_hydrodynamic_radius(&r).unwrap() - 2.0 / 9.0 * 2.5).abs() < 1e-15);
    assert!((rouse_mode(&r, 0).unwrap() - center(&r).unwrap()).norm() < 1e-15);
    let x1 = rouse_mode(&r, 1).unwrap();
    assert!(
        (x1.x - (0.0 * (std::f64::consts::PI / 6.0).cos() + 2.0 * (5.0 * std::f64::consts::PI / 6.0).cos()) / 3.0)
            .abs()
            < 1e-15
    );
    assert!(rouse_mode(&r, 2).unwrap().x.abs() < 1e-15);
}

/// A bead's id stays with it: removing a bead renumbers the later ones' indices but not their
/// ids, so their Langevin noise and trajectories are the same bit for bit as in the scene with
/// the bead; the bonds name ids, and the removed bead's bond goes with `Topology::remove_bead`.
#[test]
fn removing_a_bead_keeps_the_others_ids_and_noise() {
    use lbmd::system::SystemBuilder;
    use lbmd::units::Units;
    let beads = |skip: Option<usize>| {
        let mut p = Particles::new(SimBox::cubic(10.0).unwrap());
        for k in 0..6 {
            p.add(Vector3::new(1.0 + k as f64, 2.0, 3.0), Vector3::zeros(), 1.0, 0).unwrap();
        }
        // Bead 4 and 5 bonded (a harmonic spring), the others free.
        let mut bonds = Topology::new();
        bonds.add_bond(4, 5).unwrap();
        if let Some(i) = skip {
            let id = p.remove(i).unwrap();
            bonds.remove_bead(id);
            assert_eq!(id, i as u64);
        }
        let ff = ForceField::<LennardJones, Harmonic>::new(1).with_bonds(bonds, Harmonic::new(1.0, 1.0).unwrap());
        let mut s = SystemBuilder::<lbmd::lattice::D3Q19, LennardJones, Harmonic>::new()
            .beads(p, ff)
            .units(Units::new(1.0, 0.01, 1.0).unwrap())
            .thermostat(Langevin::new(1.0, 1.0, 9).unwrap())
            .build()
            .unwrap();
        s.run(200).unwrap();
        let p = s.particles().unwrap().clone();
        p.ids().iter().zip(p.positions()).map(|(&id, x)| (id, x.map(f64::to_bits))).collect::<Vec<_>>()
    };
    let all = beads(None);
    let without_first = beads(Some(0));
    assert_eq!(without_first.iter().map(|b| b.0).collect::<Vec<_>>(), [1, 2, 3, 4, 5]);
    assert_eq!(&all[1..], &without_first[..], "a removed bead changed the others' trajectories");
    // Removing bead 4 drops the 4-5 bond: bead 5 is free then, and differs.
    let without_bonded = beads(Some(4));
    assert_eq!(without_bonded[..4], all[..4]);
    assert_ne!(without_bonded[4], all[5]);
}
