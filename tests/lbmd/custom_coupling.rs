//! `apps/src/programs/custom_coupling/kernel.rs`, a coupling written with the public API only: its
//! trilinear kernel is the built-in friction, its Peskin kernels have the partition of unity and
//! the constant `sum w^2` they are chosen for, it conserves momentum through the public seams,
//! and the generic calibration sees its position independence.

use crate::kernel::{Kernel, KernelFriction};
use lbmd::coupling::{PlainFriction, Update};
use lbmd::lattice::{CollisionParams, D3Q19, FluidParams, Noise};
use lbmd::mapping::{KickedBead, effective_friction};
use lbmd::particles::{ForceField, Particles, SimBox};
use lbmd::system::SystemBuilder;
use nalgebra::Vector3;

fn fluid() -> FluidParams {
    FluidParams::new([8; 3], CollisionParams::new(-1.75)).with_density(0.85)
}

/// Weights along an axis sum to one, and their squares to 2/3 on average (trilinear, varying
/// with the position), exactly 1/2 (Peskin 3-point) and 3/8 (4-point) everywhere.
#[test]
fn kernels_partition_unity_with_constant_square_sums() {
    for k in 0..=40 {
        let x = 3.0 + k as f64 / 40.0;
        for (kernel, squares) in [(Kernel::Peskin3, 0.5), (Kernel::Peskin4, 0.375)] {
            let (_, w) = kernel.axis(x);
            assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-14, "{kernel:?} at {x}");
            assert!((w.iter().map(|w| w * w).sum::<f64>() - squares).abs() < 1e-14, "{kernel:?} at {x}");
        }
        // Trilinear: the cell's two nodes, sum of squares (1 - f)^2 + f^2 (1 on a node, 1/2 midway).
        let (first, w) = Kernel::Linear.axis(x);
        let f = x - first as f64;
        assert!(first == 3 + k / 40 && (w[0] + w[1] - 1.0).abs() < 1e-14);
        assert!((w[0] * w[0] + w[1] * w[1] - ((1.0 - f) * (1.0 - f) + f * f)).abs() < 1e-14);
    }
}

/// The user's trilinear kernel is the built-in `PlainFriction`: the same kicked response to
/// round-off (the weights are computed in another order).
#[test]
fn the_trilinear_kernel_is_the_builtin_friction() {
    let r = [4.3, 4.6, 4.45];
    let user =
        KickedBead { fluid: fluid(), mass: 1.0, coupling: KernelFriction::new(Kernel::Linear, 0.1, None), substeps: 1 };
    let builtin = KickedBead { fluid: fluid(), mass: 1.0, coupling: PlainFriction::new(0.1).unwrap(), substeps: 1 };
    let (a, b) = (user.response::<D3Q19>(r, 300).unwrap(), builtin.response::<D3Q19>(r, 300).unwrap());
    for (n, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!((x - y).abs() < 1e-12, "lag {n}: {x} against {y}");
    }
}

/// With the random force in a thermal fluid, the Peskin coupling conserves the total momentum
/// to round-off, beads crossing the boundary included (its 4^3 stencil wraps around it).
#[test]
fn the_peskin_coupling_conserves_momentum() {
    let thermal = fluid().with_temperature(1e-4, Noise::AllModes).with_seed(2);
    let mut p = Particles::new(SimBox::cubic(8.0).unwrap());
    for (i, x) in [[0.1, 7.9, 4.0], [7.5, 0.4, 0.2], [3.3, 3.7, 6.9]].into_iter().enumerate() {
        p.add(Vector3::from(x), Vector3::new(0.01 * i as f64, -0.02, 0.01), 1.0, 0).unwrap();
    }
    let mut s = SystemBuilder::<D3Q19>::new()
        .fluid(thermal)
        .beads(p, ForceField::new(1))
        .coupling(KernelFriction::new(Kernel::Peskin4, 0.5, Some(9)))
        .build()
        .unwrap();
    let (p0, mass) = (s.total_momentum(), s.fluid().unwrap().total_mass());
    for _ in 0..200 {
        s.step().unwrap();
        let dp = (s.total_momentum() - p0).norm();
        assert!(dp < 1e-13 * mass, "momentum drifted by {dp:e}");
    }
}

/// The effective friction across a cell (node, edge centre, face centre, cell centre) varies by
/// several per cent with trilinear interpolation and by less than a fifth of that with Peskin's
/// 3-point kernel (docs/validation.md 7.7: 9.8 % against 1.0 % on 16^3).
#[test]
fn peskin_friction_hardly_depends_on_the_position() {
    let spread = |kernel: Kernel| {
        let scene =
            KickedBead { fluid: fluid(), mass: 1.0, coupling: KernelFriction::new(kernel, 0.1, None), substeps: 1 };
        let z: Vec<f64> = [[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.5, 0.5, 0.0], [0.5, 0.5, 0.5]]
            .iter()
            .map(|f| {
                let r = std::array::from_fn(|a| 4.0 + f[a]);
                effective_friction(&scene.response::<D3Q19>(r, 800).unwrap(), 1.0, scene.plateau(), Update::Explicit)
            })
            .collect();
        (z.iter().cloned().fold(0.0, f64::max) - z.iter().cloned().fold(f64::INFINITY, f64::min)) / z[0]
    };
    let (linear, peskin) = (spread(Kernel::Linear), spread(Kernel::Peskin3));
    assert!(linear > 0.05 && peskin < 0.2 * linear, "spread: trilinear {linear:.4}, Peskin 3-point {peskin:.4}");
}
