//! Section 3.3: the effective friction from the kicked response (eq. 21), and
//! the inverse map to the bare friction.

use lbmd::Error;
use lbmd::coupling::{PlainFriction, Update};
use lbmd::lattice::{CollisionParams, D3Q18, FluidParams};
use lbmd::mapping::{KickedBead, bare_friction, cell_quadrature, effective_friction, effective_friction_of};

fn kicked(l: usize, zeta: f64) -> KickedBead {
    KickedBead {
        fluid: FluidParams::new([l; 3], CollisionParams::new(-1.75)).with_density(0.85),
        mass: 1.0,
        coupling: PlainFriction::new(zeta).unwrap(),
        substeps: 1,
    }
}

/// For the pure Euler relaxation `V_n = (1 - a)^n V0` the discrete Green-Kubo sum gives back
/// `zeta = m a` exactly (docs/theory.md 7.5).
#[test]
fn effective_friction_of_euler_relaxation_is_exact() {
    let (m, a): (f64, f64) = (2.0, 0.05);
    let response: Vec<f64> = (0..2000).map(|n| (1.0 - a).powi(n)).collect();
    let z = effective_friction(&response, m, 0.0, lbmd::coupling::Update::Explicit);
    assert!((z / (m * a) - 1.0).abs() < 1e-12, "{z}");
}

/// Regression (the zero-mode factor was not divided out): a bead in a periodic box relaxes
/// towards the fluid's centre of mass `M` with `zeta (1/m + 1/M)` onto the plateau `m/(m + M)`;
/// the effective friction is still `zeta`, not `zeta (1 + m/M)^2`.
#[test]
fn effective_friction_divides_out_the_zero_mode() {
    let (m, big_m, zeta): (f64, f64, f64) = (1.0, 435.2, 0.01);
    let plateau = m / (m + big_m);
    let rate = zeta * (1.0 / m + 1.0 / big_m);
    let response: Vec<f64> = (0..20000).map(|n| plateau + (1.0 - plateau) * (1.0 - rate).powi(n)).collect();
    let z = effective_friction(&response, m, plateau, lbmd::coupling::Update::Explicit);
    assert!((z / zeta - 1.0).abs() < 1e-10, "{z} (uncorrected: {})", zeta * (1.0 + m / big_m).powi(2));
}

/// The lattice's share of the mobility, `1/zeta_eff - 1/zeta = 1/(g eta a) - xi/(6 pi eta L)`, does
/// not depend on the bare friction once the zero mode is divided out (it drifted by 2 % between
/// zeta 0.01 and 0.1 before).
#[test]
fn lattice_mobility_does_not_depend_on_zeta() {
    let r = [4.3, 4.2, 4.1];
    let share = |zeta: f64| {
        let s = kicked(8, zeta);
        1.0 / effective_friction(&s.response::<D3Q18>(r, 4000).unwrap(), 1.0, s.plateau(), Update::Explicit)
            - 1.0 / zeta
    };
    let (small, large) = (share(0.01), share(0.1));
    assert!((small / large - 1.0).abs() < 1e-3, "{small} at zeta 0.01, {large} at zeta 0.1");
}

/// The cell quadrature integrates polynomials of degree 2 order - 1 per axis exactly over the
/// octant, and its weights sum to one.
#[test]
fn cell_quadrature_is_gauss_legendre_on_the_octant() {
    for order in 1..=4 {
        let rule = cell_quadrature(order, [0.0; 3]).unwrap();
        assert_eq!(rule.len(), order * order * order);
        let power = (2 * order - 1) as i32;
        let integral: f64 = rule.iter().map(|(r, w)| w * r[0].powi(power) * r[2]).sum();
        let exact = 0.5f64.powi(power) / (power + 1) as f64 * 0.25;
        assert!((integral - exact).abs() < 1e-14, "order {order}: {integral} vs {exact}");
    }
    assert!(cell_quadrature(5, [0.0; 3]).is_err() && cell_quadrature(0, [0.0; 3]).is_err());
}

/// `1/zeta_eff = 1/zeta + 1/(g eta a) - xi / (6 pi eta L)` (docs/theory of `mapping`): the
/// difference between L = 12 and 16 (cell-averaged by the same quadrature) is the Hasimoto term
/// within 5 % (the neglected O(L^-3) term).
#[test]
fn effective_friction_has_the_hasimoto_size_dependence() {
    let zeta = 0.1;
    let eta = 0.85 * CollisionParams::new(-1.75).shear_viscosity();
    let inv = |l: usize| 1.0 / effective_friction_of::<D3Q18>(&kicked(l, zeta), 2, 3000).unwrap().0;
    let measured = inv(12) - inv(16);
    let hasimoto = 2.837297 / (6.0 * std::f64::consts::PI * eta) * (1.0 / 16.0 - 1.0 / 12.0);
    assert!((measured / hasimoto - 1.0).abs() < 0.05, "measured {measured:.5}, Hasimoto {hasimoto:.5}");
}

/// The inverse map returns the bare friction whose effective friction was asked for, and refuses
/// a target above what the scene reaches below its stability limit.
#[test]
fn bare_friction_inverts_effective_friction() {
    let scene = kicked(8, 0.05);
    let fine = cell_quadrature(2, scene.middle_cell()).unwrap();
    let mobility: f64 = fine
        .iter()
        .map(|&(r, w)| {
            let s = scene.with_zeta(0.2).unwrap();
            w / effective_friction(&s.response::<D3Q18>(r, 1500).unwrap(), 1.0, s.plateau(), Update::Explicit)
        })
        .sum();
    let zeta_eff = 1.0 / mobility;
    let bare = bare_friction::<D3Q18>(zeta_eff, &scene, 2, 1500).unwrap();
    assert!((bare / 0.2 - 1.0).abs() < 1e-5, "bare {bare} for zeta_eff {zeta_eff}");
    match bare_friction::<D3Q18>(5.0, &scene, 2, 1500) {
        Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, "effective friction"),
        other => panic!("{other:?}"),
    }
}
