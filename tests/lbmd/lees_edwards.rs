//! Lees-Edwards faces: a fluid sheared without walls (src/lees_edwards.rs,
//! src/lattice/sheared_faces.rs): the Couette start-up against its Fourier series on every
//! pair of axes, the steady profile and its shear stress, mass and cross momentum kept, the
//! sheared thermal fluid's temperature at every distance from the face, restarts, refusals.

use lbmd::lattice::{CollisionParams, D3Q19, Fluid, FluidParams, Lattice, Noise, Precision, Wall};
use lbmd::lees_edwards::{LeesEdwards, ShearInterpolation};
use lbmd::shapes::Shape;

use crate::both_lattices;
use crate::validation::sheared::{sheared_start_up, sheared_temperature};

/// A box whose normal axis has `n` nodes and the others 3 and 2.
fn sheared_box(le: &LeesEdwards, n: usize) -> [usize; 3] {
    let mut size = [0; 3];
    (size[le.normal], size[le.shear], size[le.third_axis()]) = (n, 3, 2);
    size
}

/// ESPResSo's Lees-Edwards test (64 nodes across, nu = 1/6, v = 0.05) on every pair of axes:
/// the start-up follows its Fourier series within ESPResSo's 1e-4 (a/tau) from step 50 on
/// (the sawtooth's jump at the face is not resolved before: 1.6e-4 at step 10), and mass (an
/// epsilon per step) and the momentum across and along the third axis are kept to round-off.
/// Then 16 nodes across run to their steady state (`5 n^2 / nu` steps): the profile is linear
/// to 1e-6 of v and the shear stress gives the input viscosity to 1e-6 in every layer.
fn couette_start_up_on_every_axis<L: Lattice>() {
    let v = 0.05;
    for (normal, shear) in [(1, 0), (2, 0), (0, 1), (2, 1), (0, 2), (1, 2)] {
        let le = LeesEdwards::steady(normal, shear, v);
        let params = FluidParams::new(sheared_box(&le, 64), CollisionParams::new(-1.0));
        let r = sheared_start_up::<L>(params, le, &[50, 200, 1000], 0).unwrap();
        for &(t, error) in &r.start_up {
            assert!(error * v < 1e-4, "{} normal {normal} shear {shear}: step {t}: {:.3e} a/tau", L::NAME, error * v);
        }
        let bound = r.steps as f64 * f64::EPSILON;
        assert!(r.mass_change.abs() < bound, "{}: mass {:.3e} (bound {bound:.1e})", L::NAME, r.mass_change);
        assert!(r.cross_momentum_change.iter().all(|p| p.abs() < bound), "{:?}", r.cross_momentum_change);
    }
    let le = LeesEdwards::steady(1, 0, v);
    let params = FluidParams::new(sheared_box(&le, 16), CollisionParams::new(-1.0));
    let settle = (5.0 * 256.0 / params.collision.shear_viscosity()) as u64;
    let r = sheared_start_up::<L>(params, le, &[50], settle).unwrap();
    assert!(r.steady_error < 1e-6, "{}: steady error {:.3e} of v", L::NAME, r.steady_error);
    let (nu, spread) = r.nu_measured;
    assert!((nu / r.nu_input - 1.0).abs() < 1e-6 && spread < 1e-6 * nu, "{}: nu {nu} ± {spread}", L::NAME);
}
both_lattices!(couette_start_up, couette_start_up_on_every_axis);

/// With no offset and no velocity jump the sheared faces change nothing: a thermal fluid in
/// either precision steps bit for bit as the periodic box.
fn zero_shear_is_the_periodic_box<L: Lattice>() {
    for precision in [Precision::F64, Precision::F32] {
        let params = FluidParams::new([5, 6, 4], CollisionParams::new(-1.2))
            .with_temperature(1e-4, Noise::AllModes)
            .with_precision(precision)
            .with_seed(5);
        for le in [LeesEdwards::steady(1, 0, 0.0), LeesEdwards::oscillatory(2, 1, 0.0, 0.1)] {
            let mut sheared = Fluid::<L>::new(params.with_lees_edwards(le)).unwrap();
            let mut periodic = Fluid::<L>::new(params).unwrap();
            periodic.run(21).unwrap();
            sheared.run(21).unwrap();
            assert_eq!(sheared.fingerprint(), periodic.fingerprint(), "{} {precision:?} {le:?}", L::NAME);
        }
    }
}
both_lattices!(zero_shear, zero_shear_is_the_periodic_box);

/// A thermal fluid under oscillatory shear, with offsets of every fraction of a spacing and
/// variations along the shear axis: mass and the momentum along the normal and the third axis
/// are kept to round-off.
fn sheared_thermal_fluid_keeps_mass_and_cross_momentum<L: Lattice>() {
    for interpolation in
        [ShearInterpolation::Linear, ShearInterpolation::VariancePreserving, ShearInterpolation::Spectral]
    {
        let le = LeesEdwards::oscillatory(2, 0, 2.7, 0.013).with_interpolation(interpolation);
        let params = FluidParams::new([7, 4, 6], CollisionParams::new(-1.6))
            .with_temperature(1e-4, Noise::AllModes)
            .with_seed(11)
            .with_lees_edwards(le);
        let mut fluid = Fluid::<L>::new(params).unwrap();
        fluid.thermalize(3);
        let (m0, p0) = (fluid.total_mass(), fluid.total_momentum());
        fluid.run(300).unwrap();
        let (m, p) = (fluid.total_mass(), fluid.total_momentum());
        assert!((m - m0).abs() < 1e-12 * m0, "{} {interpolation:?}: mass {m0} -> {m}", L::NAME);
        for a in [1, 2] {
            assert!((p[a] - p0[a]).abs() < 1e-14 * m0, "{} {interpolation:?}: momentum {p0:?} -> {p:?}", L::NAME);
        }
    }
}
both_lattices!(sheared_thermal_mass, sheared_thermal_fluid_keeps_mass_and_cross_momentum);

/// The sheared thermal fluid's temperature in the sheared frame, layer by layer (8 x 16 x 8,
/// normal y, v = 0.05, kT = 1e-4): with the default spectral sampling every layer and component
/// is at `kT` within 4 standard errors (block averages); the linear sampling of Wagner &
/// Pagonabarraga cools the velocity across the face in the two layers beside it (measured 0.83
/// kT), more than 10 standard errors below. (docs/validation.md, "Lees-Edwards": the full run.)
#[test]
fn sheared_thermal_fluid_has_its_temperature_at_every_layer() {
    let (n, kt) = (16, 1e-4);
    let params =
        FluidParams::new([8, n, 8], CollisionParams::new(-1.0)).with_temperature(kt, Noise::AllModes).with_seed(3);
    let run = |interpolation| {
        let le = LeesEdwards::steady(1, 0, 0.05).with_interpolation(interpolation);
        sheared_temperature::<D3Q19>(params, le, (300, 1500, 4, 15)).unwrap()
    };
    let spectral = run(ShearInterpolation::default());
    for (y, layer) in &spectral.layers {
        for (k, b) in layer.iter().enumerate() {
            assert!((b.mean - 1.0).abs() < 4.0 * b.error, "layer {y} component {k}: {} ± {}", b.mean, b.error);
        }
    }
    let linear = run(ShearInterpolation::Linear);
    for face in [0, n - 1] {
        let b = &linear.layers[face].1[1];
        assert!(1.0 - b.mean > 10.0 * b.error, "linear, layer {face}: {} ± {}", b.mean, b.error);
    }
}

/// A sheared fluid's checkpoint carries the offset's time: the restored run continues bit for
/// bit, and one restored into a box sheared otherwise is refused.
#[cfg(feature = "serde")]
#[test]
fn sheared_restart_continues_bit_for_bit() {
    use lbmd::system::SystemBuilder;
    let le = LeesEdwards::oscillatory(1, 2, 1.3, 0.02);
    let params = FluidParams::new([4, 8, 5], CollisionParams::new(-1.4))
        .with_temperature(1e-4, Noise::AllModes)
        .with_seed(9)
        .with_lees_edwards(le);
    let build = |p: FluidParams| SystemBuilder::<D3Q19>::new().fluid(p).build().unwrap();
    let mut straight = build(params);
    straight.run(40).unwrap();
    let mut first = build(params);
    first.run(17).unwrap();
    let file = std::env::temp_dir().join("lbmd-lees-edwards-restart.ckpt");
    first.write_checkpoint(&file).unwrap();
    let mut resumed = build(params);
    resumed.restore(&file).unwrap();
    resumed.run(23).unwrap();
    assert_eq!(resumed.fluid().unwrap().fingerprint(), straight.fluid().unwrap().fingerprint());
    let other = params.with_lees_edwards(LeesEdwards::oscillatory(1, 2, 1.3, 0.03));
    let err = build(other).restore(&file).unwrap_err();
    assert!(err.to_string().contains("0.03") || err.to_string().contains("omega"), "{err}");
    std::fs::remove_file(&file).ok();
}

/// What a sheared box cannot do is refused up front, saying why.
#[test]
fn sheared_box_refusals() {
    let params = FluidParams::new([6, 8, 4], CollisionParams::new(-1.0));
    let refused = |le: LeesEdwards| Fluid::<D3Q19>::new(params.with_lees_edwards(le)).unwrap_err().to_string();
    assert!(refused(LeesEdwards::steady(1, 1, 0.01)).contains("other than the normal axis"));
    assert!(refused(LeesEdwards::steady(3, 0, 0.01)).contains("0 (x), 1 (y) or 2 (z)"));
    assert!(refused(LeesEdwards::steady(1, 0, f64::NAN)).contains("finite"));
    // Half the jump is the flow speed at the faces: Mach 1 there is refused.
    assert!(refused(LeesEdwards::steady(1, 0, 1.2)).contains("stable"), "{}", refused(LeesEdwards::steady(1, 0, 1.2)));
    let mut fluid = Fluid::<D3Q19>::new(params.with_lees_edwards(LeesEdwards::steady(1, 0, 0.01))).unwrap();
    let wall = fluid.add_wall(Wall::at_rest(Shape::half_space([0.0, 0.0, 1.0], 0.5))).unwrap_err();
    assert!(wall.to_string().contains("Lees-Edwards"), "{wall}");
}

mod beads {
    use lbmd::lees_edwards::LeesEdwards;
    use lbmd::nalgebra::Vector3;
    use lbmd::particles::{
        Fene, ForceField, ImposedFlow, Langevin, LennardJones, PairPotential, Particles, SimBox, integrator,
    };
    use lbmd::system::SystemBuilder;

    /// A 10^3 box with faces normal to y sliding along x at 0.5, its images at time 3 (offset 1.5).
    fn sheared_box() -> SimBox {
        let mut b = SimBox::cubic(10.0).unwrap().with_lees_edwards(LeesEdwards::steady(1, 0, 0.5)).unwrap();
        b.set_time(3.0);
        b
    }

    /// The minimum image across the sheared face is the image below shifted by the offset, in
    /// both versions; folding shifts a point that crossed the face by the offset.
    #[test]
    fn minimum_image_and_wrap_across_the_face() {
        let b = sheared_box();
        let (a, c) = (Vector3::new(2.0, 9.5, 5.0), Vector3::new(3.2, 0.3, 5.0));
        // a's image below: a - (offset, L, 0) = (0.5, -0.5, 5).
        let expected = Vector3::new(0.5 - 3.2, -0.5 - 0.3, 0.0);
        assert!((b.minimum_image(&a, &c) - expected).norm() < 1e-14);
        assert!((b.minimum_image(&c, &a) + expected).norm() < 1e-14);
        let (folded, image) = b.wrap(Vector3::new(2.0, 10.5, 5.0));
        assert!((folded - Vector3::new(0.5, 0.5, 5.0)).norm() < 1e-14 && image == [0, 1, 0], "{folded:?} {image:?}");
        let (folded, image) = b.wrap(Vector3::new(0.2, 10.5, 5.0));
        assert!((folded - Vector3::new(8.7, 0.5, 5.0)).norm() < 1e-14 && image == [-1, 1, 0], "{folded:?} {image:?}");
    }

    /// A free bead advected across the sheared faces (several times, both ways along the normal
    /// in two runs): its unwrapped position is the straight line `x0 + v t` to round-off, and
    /// its velocity in the box changes by the images' velocity at each crossing.
    #[test]
    fn a_bead_advected_across_the_face_stays_on_its_line() {
        for vy in [0.37, -0.29] {
            let b = SimBox::cubic(10.0).unwrap().with_lees_edwards(LeesEdwards::steady(1, 0, 0.5)).unwrap();
            let mut p = Particles::new(b);
            let (x0, v) = (Vector3::new(2.0, 5.0, 5.0), Vector3::new(0.1, vy, 0.05));
            p.add(x0, v, 1.0, 0).unwrap();
            let mut ff = ForceField::<LennardJones, Fene>::new(1);
            let dt = 0.05;
            for step in 0..4000 {
                integrator::step(&mut p, &mut ff, dt, None, step).unwrap();
            }
            let t = 4000.0 * dt;
            assert!((p.unwrapped(0) - (x0 + v * t)).norm() < 1e-9, "{:?} vs {:?}", p.unwrapped(0), x0 + v * t);
            let crossed = p.images()[0][1];
            assert_eq!(crossed, ((5.0 + vy * t) / 10.0).floor() as i32);
            assert!((p.velocities()[0].x - (0.1 - crossed as f64 * 0.5)).abs() < 1e-12);
        }
    }

    /// Beads in a sheared box with WCA pairs under a steady shear: at every step the force
    /// field's potential energy (bins across the sliding face, the Verlet list rebuilt as the
    /// offset moves) is the brute-force sum over every minimum-image pair.
    #[test]
    fn pairs_across_the_sliding_face_are_all_found() {
        let le = LeesEdwards::steady(1, 0, 0.8);
        let simbox = SimBox::new([9.0, 8.0, 7.0]).unwrap().with_lees_edwards(le).unwrap();
        let mut beads = Particles::new(simbox);
        let mut rng = 12345u64;
        let mut next = || {
            rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        while beads.len() < 200 {
            let x = Vector3::new(9.0 * next(), 8.0 * next(), 7.0 * next());
            if beads.positions().iter().all(|y| beads.simbox().minimum_image(&x, y).norm() > 0.9) {
                beads.add(x, Vector3::zeros(), 1.0, 0).unwrap();
            }
        }
        let wca = LennardJones::wca(1.0, 1.0).unwrap();
        let ff = ForceField::<LennardJones, Fene>::new(1).with_pair(0, 0, wca).with_skin(0.3);
        let flow = ImposedFlow::lees_edwards(&simbox).unwrap();
        let thermostat = Langevin::new(1.0, 1.0, 5).unwrap().with_flow(flow).unwrap();
        let mut system = SystemBuilder::<lbmd::lattice::D3Q19, _, _>::new()
            .beads(beads, ff)
            .thermostat(thermostat)
            .units(lbmd::units::Units::new(1.0, 0.005, 1.0).unwrap())
            .build()
            .unwrap();
        for step in 0..600 {
            system.run(1).unwrap();
            let p = system.particles().unwrap();
            let pos = p.positions();
            let mut brute = 0.0;
            for i in 0..pos.len() {
                for j in i + 1..pos.len() {
                    let r2 = p.simbox().minimum_image(&pos[i], &pos[j]).norm_squared();
                    if r2 < wca.cutoff() * wca.cutoff() {
                        brute += wca.energy_force(r2).0;
                    }
                }
            }
            let e = system.potential_energy();
            assert!((e - brute).abs() < 1e-9 * brute.abs().max(1.0), "step {step}: {e} vs brute force {brute}");
        }
    }

    /// Free beads in a Lees-Edwards box, thermostatted against the box's linear flow
    /// (`ImposedFlow::lees_edwards`), crossing the faces many times: their peculiar velocity's
    /// `m <du_a^2> / kT` is 1 across the flow and `1 + (rate m / zeta)^2 / 2` along it (the
    /// Langevin equation's own shear heating: the lag of a bead's velocity behind the flow it
    /// moves through), each within 4 standard errors (block averages).
    #[test]
    fn free_beads_in_a_sheared_box_keep_their_temperature() {
        let (l, v, kt, zeta) = (6.0, 3.0, 0.5, 0.5);
        let simbox = SimBox::cubic(l).unwrap().with_lees_edwards(LeesEdwards::steady(2, 1, v)).unwrap();
        let mut beads = Particles::new(simbox);
        for i in 0..64 {
            let x = Vector3::new((i % 4) as f64 * 1.5, (i / 4 % 4) as f64 * 1.5, (i / 16) as f64 * 1.5);
            beads.add(x, Vector3::zeros(), 1.0, 0).unwrap();
        }
        let flow = ImposedFlow::lees_edwards(&simbox).unwrap();
        let thermostat = Langevin::new(kt, zeta, 9).unwrap().with_flow(flow).unwrap();
        let mut system = SystemBuilder::<lbmd::lattice::D3Q19, _, _>::new()
            .beads(beads, ForceField::<LennardJones, Fene>::new(1))
            .thermostat(thermostat)
            .units(lbmd::units::Units::new(1.0, 0.02, 1.0).unwrap())
            .build()
            .unwrap();
        system.run(200).unwrap();
        let mut series = [const { Vec::new() }; 3];
        let mut crossings = 0;
        for _ in 0..4000 {
            system.run(1).unwrap();
            let p = system.particles().unwrap();
            let mut e = [0.0; 3];
            for (x, u) in p.positions().iter().zip(p.velocities()) {
                let du = u - flow.velocity(x);
                (0..3).for_each(|a| e[a] += du[a] * du[a] / (64.0 * kt));
            }
            (0..3).for_each(|a| series[a].push(e[a]));
            crossings = p.images().iter().map(|i| i[2].abs()).sum::<i32>();
        }
        assert!(crossings > 50, "{crossings} net crossings (a lower bound of the crossings)");
        let rate_tau = v / l / zeta;
        for (a, expected) in [(0, 1.0), (1, 1.0 + 0.5 * rate_tau * rate_tau), (2, 1.0)] {
            let b = lbmd::observables::block_average(&series[a], 20).unwrap();
            assert!((b.mean - expected).abs() < 4.0 * b.error, "axis {a}: {} ± {} against {expected}", b.mean, b.error);
        }
    }

    /// A bead coupled to a fluid in steady Lees-Edwards shear (the fluid on its linear profile,
    /// kT = 0), started with the local flow at every height of the layer beside the face and
    /// across it: the coupling reads the sliding image across the face (trilinear on the sheared
    /// lattice, with the image's velocity), so the bead feels no drag and keeps the linear
    /// profile's velocity, also where its cell straddles the face (a cell that read the box's
    /// lower layer as if at rest would drag it by up to v/2). The fluid takes the shear from the
    /// beads' box.
    #[test]
    fn a_coupled_bead_reads_the_sliding_image_across_the_face() {
        use lbmd::coupling::PlainFriction;
        use lbmd::lattice::{CollisionParams, FluidParams};
        let (n, v) = (16.0, 0.04);
        let le = LeesEdwards::steady(1, 0, v);
        let profile = |y: f64| v * (y - (n - 1.0) / 2.0) / n;
        for y0 in [15.0, 15.5, 15.9, 0.2] {
            let simbox = SimBox::new([8.0, n, 6.0]).unwrap().with_lees_edwards(le).unwrap();
            let mut beads = Particles::new(simbox);
            // The linear profile continued through the face: the image above moves at +v.
            let lab = if y0 < 1.0 { profile(y0 + n) - v } else { profile(y0) };
            beads.add(Vector3::new(3.3, y0, 2.2), Vector3::new(lab, 0.0, 0.0), 1.0, 0).unwrap();
            let mut system = SystemBuilder::<lbmd::lattice::D3Q19, _, _>::new()
                .fluid(FluidParams::new([8, 16, 6], CollisionParams::new(-1.0)))
                .beads(beads, ForceField::<LennardJones, Fene>::new(1))
                .coupling(PlainFriction::new(1.0).unwrap())
                .build()
                .unwrap();
            assert_eq!(system.fluid().unwrap().params().lees_edwards, Some(le));
            system.fluid_mut().unwrap().set_equilibrium(|r| (1.0, [profile(r[1] as f64), 0.0, 0.0])).unwrap();
            for _ in 0..20 {
                system.run(1).unwrap();
                let p = system.particles().unwrap();
                let (x, u) = (p.positions()[0], p.velocities()[0]);
                let expected = if x.y > n - 0.5 || x.y >= 0.5 { profile(x.y) } else { profile(x.y + n) - v };
                assert!((u.x - expected).abs() < 1e-3 * v, "y0 {y0}: at y {} u_x {} against {expected}", x.y, u.x);
            }
        }
    }

    /// Free beads coupled by the FDT friction to a thermal fluid in steady Lees-Edwards shear,
    /// started beside the face and crossing it: their peculiar velocity (against the linear
    /// profile continued through the face) has the temperature the same beads have in the box
    /// at rest, within 4 combined standard errors (block averages).
    #[test]
    fn coupled_beads_across_the_face_keep_their_temperature() {
        use lbmd::coupling::FdtFriction;
        use lbmd::lattice::{CollisionParams, FluidParams, Noise};
        let (n, kt) = (16.0, 1e-4);
        let run = |v: f64| {
            let mut simbox = SimBox::new([8.0, n, 8.0]).unwrap();
            if v != 0.0 {
                simbox = simbox.with_lees_edwards(LeesEdwards::steady(1, 0, v)).unwrap();
            }
            let profile = |y: f64| v * (y - (n - 1.0) / 2.0) / n;
            let mut beads = Particles::new(simbox);
            for i in 0..16 {
                let y = 15.0 + 0.125 * (i % 8) as f64;
                beads
                    .add(
                        Vector3::new(0.5 * i as f64, y, (i % 4) as f64 * 2.0),
                        Vector3::new(profile(y), 0.0, 0.0),
                        1.0,
                        0,
                    )
                    .unwrap();
            }
            let fluid = FluidParams::new([8, 16, 8], CollisionParams::new(-1.0))
                .with_temperature(kt, Noise::AllModes)
                .with_seed(4);
            let mut system = SystemBuilder::<lbmd::lattice::D3Q19, _, _>::new()
                .fluid(fluid)
                .beads(beads, ForceField::<LennardJones, Fene>::new(1))
                .coupling(FdtFriction::new(0.5, 6).unwrap())
                .build()
                .unwrap();
            system.fluid_mut().unwrap().set_equilibrium(|r| (1.0, [profile(r[1] as f64), 0.0, 0.0])).unwrap();
            system.fluid_mut().unwrap().thermalize(8);
            system.run(100).unwrap();
            let mut series = Vec::new();
            for _ in 0..3000 {
                system.run(2).unwrap();
                let p = system.particles().unwrap();
                let e: f64 = p
                    .positions()
                    .iter()
                    .zip(p.velocities())
                    .map(|(x, u)| {
                        let du = u - Vector3::new(profile(x.y), 0.0, 0.0);
                        du.norm_squared()
                    })
                    .sum();
                series.push(e / (3.0 * 16.0 * kt));
            }
            lbmd::observables::block_average(&series, 20).unwrap()
        };
        let (rest, sheared) = (run(0.0), run(0.04));
        let error = (rest.error.powi(2) + sheared.error.powi(2)).sqrt();
        assert!((sheared.mean - rest.mean).abs() < 4.0 * error, "sheared {sheared:?}, at rest {rest:?}");
    }

    /// Beads coupled across the sheared face, restarted from a checkpoint: the beads' box
    /// carries its images' time, the fluid its faces, and the run continues bit for bit.
    #[cfg(feature = "serde")]
    #[test]
    fn a_sheared_coupled_restart_continues_bit_for_bit() {
        use lbmd::coupling::FdtFriction;
        use lbmd::lattice::{CollisionParams, FluidParams, Noise};
        let build = || {
            let simbox = SimBox::new([6.0, 8.0, 5.0])
                .unwrap()
                .with_lees_edwards(LeesEdwards::oscillatory(1, 0, 1.5, 0.05))
                .unwrap();
            let mut beads = Particles::new(simbox);
            for i in 0..6 {
                beads
                    .add(Vector3::new(i as f64, 7.6 + 0.1 * i as f64, 2.5), Vector3::new(0.0, 0.01, 0.0), 1.0, 0)
                    .unwrap();
            }
            let fluid = FluidParams::new([6, 8, 5], CollisionParams::new(-1.2))
                .with_temperature(1e-4, Noise::AllModes)
                .with_seed(2);
            SystemBuilder::<lbmd::lattice::D3Q19, _, _>::new()
                .fluid(fluid)
                .beads(beads, ForceField::<LennardJones, Fene>::new(1))
                .coupling(FdtFriction::new(0.5, 3).unwrap())
                .substeps(2)
                .build()
                .unwrap()
        };
        let prints =
            |s: &lbmd::system::System| (s.fluid().unwrap().fingerprint(), s.particles().unwrap().fingerprint());
        let mut straight = build();
        straight.run(40).unwrap();
        let mut first = build();
        first.run(17).unwrap();
        let file = std::env::temp_dir().join("lbmd-lees-edwards-coupled.ckpt");
        first.write_checkpoint(&file).unwrap();
        let mut resumed = build();
        resumed.restore(&file).unwrap();
        resumed.run(23).unwrap();
        assert_eq!(prints(&resumed), prints(&straight));
        std::fs::remove_file(&file).ok();
    }
}
