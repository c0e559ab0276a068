//! The linear collision of AD98 eq. 1, written in its eigenbasis: every mode relaxes as
//! `m_k* = m_k^eq + gamma_k (m_k - m_k^eq)` with `gamma_k = 1 + lambda_k`.
//!
//! Eigenvalue groups: shear `lambda` (all five traceless stress modes, so the viscosity is
//! isotropic; eq. 3), bulk, odd and even ghosts. Each is stable for `-2 < lambda < 0`;
//! `lambda = -1` resets a mode to equilibrium, `lambda < -1` over-relaxes.

use super::Lattice;
use super::forcing::add_stress_source;
use super::storage::Real;
use super::{SLOTS, VARIATES};
use crate::error::{Result, check_open};

/// The collision eigenvalues (AD98's `lambda` and its bulk and ghost siblings).
///
/// ```
/// use lbmd::lattice::{CollisionParams, D3Q18};
/// let c = CollisionParams::new(-1.75).with_bulk(-1.0);
/// assert!((c.shear_viscosity() - 1.0 / 42.0).abs() < 1e-15);
/// assert!((c.bulk_viscosity::<D3Q18>() - 1.0 / 36.0).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CollisionParams {
    /// Shear eigenvalue `lambda` of eq. 3, `-2 < lambda < 0`.
    pub shear: f64,
    /// Bulk eigenvalue, `-2 < lambda_b < 0`.
    pub bulk: f64,
    /// Eigenvalue of the odd (third-moment) ghosts; -1 (Ladd, AD98) projects them out.
    pub odd_ghost: f64,
    /// Eigenvalue of the even (fourth-moment) ghosts; -1 projects them out.
    pub even_ghost: f64,
}

impl CollisionParams {
    /// Shear eigenvalue `shear`; bulk and ghosts at -1. Ghosts at -1 are also the cheapest:
    /// with f64 populations and no noise on them (`Noise::None` or `Noise::Stress`) the kernel
    /// leaves them out of the collision, a third fewer floating-point operations per node
    /// (docs/performance.md, "The second speed pass").
    pub fn new(shear: f64) -> Self {
        CollisionParams { shear, bulk: -1.0, odd_ghost: -1.0, even_ghost: -1.0 }
    }

    /// From the kinematic shear and bulk viscosities in lattice units (`a^2 / tau`).
    pub fn from_viscosities<L: Lattice>(nu: f64, nu_bulk: f64) -> Result<Self> {
        let c = CollisionParams::new(shear_eigenvalue(nu)).with_bulk(bulk_eigenvalue::<L>(nu_bulk));
        c.validate()?;
        Ok(c)
    }

    /// The same with bulk eigenvalue `bulk`.
    #[must_use = "builder methods return the changed value"]
    pub fn with_bulk(self, bulk: f64) -> Self {
        CollisionParams { bulk, ..self }
    }

    /// The same with ghost eigenvalues `odd` and `even`.
    #[must_use = "builder methods return the changed value"]
    pub fn with_ghosts(self, odd: f64, even: f64) -> Self {
        CollisionParams { odd_ghost: odd, even_ghost: even, ..self }
    }

    /// The same with the odd ghosts relaxed so that the "magic" product of the shear and odd
    /// relaxation times is `magic`: `Lambda = (1/omega_s - 1/2)(1/omega_odd - 1/2)` with
    /// `omega = -lambda` (Ginzburg, Verhaeghe & d'Humieres, Commun. Comput. Phys. 3, 427 (2008)).
    /// Half-way bounce-back puts a wall exactly half-way along its links, for Poiseuille flow,
    /// at [`POISEUILLE_EXACT`] = 3/16 (the wall-position error at other values:
    /// docs/accuracy-cost.md); the odd ghosts at -1 give `Lambda = 3 nu / 2`, exact only at
    /// `nu = 1/8`. `magic > 0`; the odd eigenvalue stays in `(-2, 0)` for any.
    ///
    /// ```
    /// use lbmd::lattice::{CollisionParams, POISEUILLE_EXACT};
    /// let c = CollisionParams::new(-1.2).with_magic(POISEUILLE_EXACT);
    /// assert!((c.magic() - 3.0 / 16.0).abs() < 1e-15);
    /// assert!((CollisionParams::new(-1.6).magic() - 1.5 * CollisionParams::new(-1.6).shear_viscosity()).abs() < 1e-15);
    /// ```
    #[must_use = "builder methods return the changed value"]
    pub fn with_magic(self, magic: f64) -> Self {
        let shear_time = -1.0 / self.shear - 0.5;
        CollisionParams { odd_ghost: -1.0 / (0.5 + magic / shear_time), ..self }
    }

    /// The magic product `Lambda = (1/omega_s - 1/2)(1/omega_odd - 1/2)` of these eigenvalues
    /// ([`CollisionParams::with_magic`]).
    pub fn magic(&self) -> f64 {
        (-1.0 / self.shear - 0.5) * (-1.0 / self.odd_ghost - 0.5)
    }

    /// Kinematic shear viscosity (eq. 3), lattice units.
    pub fn shear_viscosity(&self) -> f64 {
        shear_viscosity(self.shear)
    }

    /// Kinematic bulk viscosity on lattice `L`, lattice units.
    pub fn bulk_viscosity<L: Lattice>(&self) -> f64 {
        bulk_viscosity::<L>(self.bulk)
    }

    /// Refuses any eigenvalue outside the stable range `(-2, 0)`.
    pub fn validate(&self) -> Result<()> {
        check_open("shear eigenvalue lambda", self.shear, -2.0, 0.0)?;
        check_open("bulk eigenvalue lambda_bulk", self.bulk, -2.0, 0.0)?;
        check_open("odd ghost eigenvalue", self.odd_ghost, -2.0, 0.0)?;
        check_open("even ghost eigenvalue", self.even_ghost, -2.0, 0.0)?;
        Ok(())
    }
}

/// The magic product `Lambda` at which half-way bounce-back gives Poiseuille flow exactly, the
/// wall half-way along the links ([`CollisionParams::with_magic`]).
pub const POISEUILLE_EXACT: f64 = 3.0 / 16.0;

/// AD98 eq. 3: `nu = -(2/lambda + 1)/6`, on both lattices (the fourth moment of `B_q` is 1/3
/// on both, which is what sets the viscosity; `c_s^2` does not).
pub fn shear_viscosity(lambda: f64) -> f64 {
    -(2.0 / lambda + 1.0) / 6.0
}

/// The inverse of [`shear_viscosity`]: `lambda = -2 / (6 nu + 1)`.
pub fn shear_eigenvalue(nu: f64) -> f64 {
    -2.0 / (6.0 * nu + 1.0)
}

/// Bulk viscosity `nu_b = -[(5 kappa - 3 c_s^2)/3] (1/lambda_b + 1/2)`:
/// `-(1/36)(2/lambda_b + 1)` on D3Q18, `-(1/9)(2/lambda_b + 1)` on D3Q19.
pub fn bulk_viscosity<L: Lattice>(lambda_b: f64) -> f64 {
    -bulk_factor::<L>() * (1.0 / lambda_b + 0.5)
}

/// The inverse of [`bulk_viscosity`].
pub fn bulk_eigenvalue<L: Lattice>(nu_bulk: f64) -> f64 {
    -1.0 / (nu_bulk / bulk_factor::<L>() + 0.5)
}

fn bulk_factor<L: Lattice>() -> f64 {
    (5.0 / 3.0 - 3.0 * L::CS2) / 3.0
}

/// The per-step constants of the collision: `gamma = 1 + lambda` per group and the noise
/// amplitude of every slot (zero where no noise is drawn).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Relaxation {
    pub shear: f64,
    pub bulk: f64,
    pub odd: f64,
    pub even: f64,
    /// `sqrt(kT b_k (1 - gamma_k^2) / c_s^2)`: times `sqrt(rho)` and a unit variate.
    pub amplitude: [f64; SLOTS],
}

impl Relaxation {
    /// Whether every ghost's post-collision value is zero for populations stored whole
    /// (not [`Real::CENTRED`]): both ghost eigenvalues at -1 and no noise drawn for them
    /// (`NOISE < 2`). The kernel then skips them ([`collide`]'s `GHOSTS`).
    pub fn ghosts_vanish<R: Real, const NOISE: u8>(&self) -> bool {
        !R::CENTRED && NOISE < 2 && self.odd == 0.0 && self.even == 0.0
    }
}

/// One collision in mode space of the (pre-collision) populations `f`, in place, with the force
/// density `force` of this step and unit random variates `rnd`. Returns the density.
///
/// `NOISE`: 0 none, 1 the five shear modes (AD98 eqs. 4-7), 2 every non-conserved slot 4..=18.
/// `GHOSTS = false` is the same collision for ghosts that it projects out (`lambda = -1`, no
/// noise on them, populations stored whole): their post-collision values are zero, so they are
/// neither relaxed nor transformed back ([`Relaxation::ghosts_vanish`]).
///
/// With centred storage ([`Real::CENTRED`]) `f` holds deviations from the rest state of density
/// `rest_density`, and the collision adds to them the *change* of every mode: the mass mode and
/// (without force) the momentum change by exactly zero, so rounded weights (1/18 is no f32)
/// cannot scale the momentum a little every step, and the populations keep f32's relative
/// precision in the deviation.
#[inline(always)]
pub(crate) fn collide<L: Lattice, R: Real, const NOISE: u8, const FORCE: bool, const GHOSTS: bool>(
    f: &mut [R; SLOTS],
    force: [R; 3],
    rnd: &[R; VARIATES],
    r: &Relaxation,
    rest_density: R,
) -> R {
    let mut m = L::to_modes(f);
    let rho = if R::CENTRED { rest_density + m[0] } else { m[0] };
    let inv_rho = R::of(1.0) / rho;
    let half = R::of(0.5);
    let (ux, uy, uz) = if FORCE {
        ((m[1] + half * force[0]) * inv_rho, (m[2] + half * force[1]) * inv_rho, (m[3] + half * force[2]) * inv_rho)
    } else {
        (m[1] * inv_rho, m[2] * inv_rho, m[3] * inv_rho)
    };
    if R::CENTRED {
        // From here on `m` holds the changes: none in the conserved modes.
        m[..4].fill(R::default());
    }
    // `gamma`, or `gamma - 1 = lambda` for the changes.
    let factor = |gamma: f64| R::of(if R::CENTRED { gamma - 1.0 } else { gamma });
    // Mode `mk` relaxed towards `eq`: `eq + gamma (mk - eq)`, or the change `lambda (mk - eq)`.
    let relax = |mk: R, eq: R, g: R| if R::CENTRED { g * (mk - eq) } else { eq + g * (mk - eq) };
    // Equilibrium stress modes: Pi^eq - rho c_s^2 I = rho u u.
    let (rx, ry, rz) = (rho * ux, rho * uy, rho * uz);
    let (pxx, pyy, pzz) = (rx * ux, ry * uy, rz * uz);
    let two = R::of(2.0);
    let eq = [pxx + pyy + pzz, pxx - pyy, pxx + pyy - two * pzz, rx * uy, rx * uz, ry * uz];
    let (gb, gs) = (factor(r.bulk), factor(r.shear));
    m[4] = relax(m[4], eq[0], gb);
    for k in 5..10 {
        m[k] = relax(m[k], eq[k - 4], gs);
    }
    if FORCE {
        add_stress_source(&mut m, [ux, uy, uz], force, r.shear, r.bulk);
    }
    debug_assert!(GHOSTS || r.ghosts_vanish::<R, NOISE>(), "ghosts left out only where they vanish");
    if GHOSTS {
        let (go, ge) = (factor(r.odd), factor(r.even));
        for mk in &mut m[10..16] {
            *mk *= go;
        }
        for mk in &mut m[16..19] {
            *mk *= ge;
        }
    }
    if NOISE > 0 {
        let s = rho.sqrt();
        let first = if NOISE == 1 { 5 } else { 4 };
        let last = if NOISE == 1 { 10 } else { 19 };
        for k in first..last {
            m[k] += s * R::of(r.amplitude[k]) * rnd[k - first];
        }
    }
    if R::CENTRED {
        let mut change = [R::default(); SLOTS];
        L::from_modes::<R, GHOSTS>(&m, &mut change);
        for (fi, d) in f.iter_mut().zip(change) {
            *fi += d;
        }
    } else {
        L::from_modes::<R, GHOSTS>(&m, f);
    }
    rho
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::noise::relaxation;
    use crate::lattice::{D3Q18, D3Q19, Noise};

    /// Without ghosts (`GHOSTS = false`) the collision is the full one bit for bit, with and
    /// without a force and with the stress noise, on both lattices: the ghosts it leaves out are
    /// zero after the full collision, and every other operation is the same.
    fn ghosts_left_out_change_nothing<L: Lattice>() {
        let c = CollisionParams::new(-1.3).with_bulk(-0.8);
        for noise in [Noise::None, Noise::Stress] {
            let r = relaxation::<L>(&c, 1e-4, noise);
            assert!(r.ghosts_vanish::<f64, 0>() && r.ghosts_vanish::<f64, 1>());
            for seed in 0..50u32 {
                let v = |k: usize| ((seed as usize * 31 + k * 17) % 97) as f64 / 97.0 - 0.5;
                let mut f = [0.0; SLOTS];
                for (q, fq) in f.iter_mut().enumerate().take(L::Q) {
                    *fq = L::WEIGHTS[q] * (1.0 + 0.2 * v(q));
                }
                let rnd: [f64; VARIATES] = std::array::from_fn(|k| v(k + 40));
                let force = [1e-3 * v(1), -2e-3 * v(2), 5e-4 * v(3)];
                let (mut full, mut short) = (f, f);
                macro_rules! both {
                    ($noise:literal, $force:literal) => {{
                        let a = collide::<L, f64, $noise, $force, true>(&mut full, force, &rnd, &r, 1.0);
                        let b = collide::<L, f64, $noise, $force, false>(&mut short, force, &rnd, &r, 1.0);
                        assert_eq!(a.to_bits(), b.to_bits());
                    }};
                }
                match noise {
                    Noise::None => both!(0, false),
                    _ => both!(1, true),
                }
                assert_eq!(full.map(f64::to_bits), short.map(f64::to_bits), "seed {seed}, {noise:?}");
            }
        }
        assert!(!relaxation::<L>(&c, 1e-4, Noise::AllModes).ghosts_vanish::<f64, 2>());
        assert!(!relaxation::<L>(&c.with_magic(POISEUILLE_EXACT), 0.0, Noise::None).ghosts_vanish::<f64, 0>());
        assert!(!relaxation::<L>(&c, 0.0, Noise::None).ghosts_vanish::<f32, 0>());
    }

    #[test]
    fn ghosts_left_out_change_nothing_d3q19() {
        ghosts_left_out_change_nothing::<D3Q19>();
    }

    #[test]
    fn ghosts_left_out_change_nothing_d3q18() {
        ghosts_left_out_change_nothing::<D3Q18>();
    }
}
