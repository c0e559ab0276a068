//! Interaction potentials (Kremer & Grest 1990; AD98 section 2.2): a pair potential of the
//! distance and a bond potential of the bond length, each giving the energy and the force.

use crate::error::{Error, Result, check_positive};

/// A pair potential `U(r)` with a cut-off. Implement it for your own potential.
pub trait PairPotential: Send + Sync {
    /// Beyond this distance the potential and its force are zero.
    fn cutoff(&self) -> f64;
    /// `(U(r), F(r)/r)` at squared distance `r2 < cutoff^2`, where `F = -dU/dr`: the force on
    /// bead `i` is `(F/r) (r_i - r_j)`.
    fn energy_force(&self, r2: f64) -> (f64, f64);
}

/// A bond potential `U(r)` of the bond length. Implement it for your own bond.
pub trait BondPotential: Send + Sync {
    /// `(U(r), F(r)/r)` at squared length `r2`, or `None` where the bond is broken (a FENE bond
    /// at or past its maximal extension).
    fn energy_force(&self, r2: f64) -> Option<(f64, f64)>;
}

/// Truncated and shifted Lennard-Jones, `4 eps [(s/r)^12 - (s/r)^6] - U(r_c)` for `r < r_c`.
/// WCA ([`LennardJones::wca`]) is its purely repulsive case, cut at the minimum `2^(1/6) s`.
///
/// ```
/// use lbmd::particles::{LennardJones, PairPotential};
/// let wca = LennardJones::wca(1.0, 1.0).unwrap();
/// let rc = 2f64.powf(1.0 / 6.0);
/// let (u, f) = wca.energy_force(rc * rc * (1.0 - 1e-12));
/// assert!(u.abs() < 1e-10 && f.abs() < 1e-9);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LennardJones {
    epsilon: f64,
    sigma: f64,
    cutoff: f64,
    shift: f64,
}

impl LennardJones {
    /// Depth `epsilon > 0`, diameter `sigma > 0`, cut-off `cutoff > 0`; shifted to zero at
    /// the cut-off.
    pub fn new(epsilon: f64, sigma: f64, cutoff: f64) -> Result<Self> {
        check_positive("Lennard-Jones epsilon", epsilon)?;
        check_positive("Lennard-Jones sigma", sigma)?;
        check_positive("Lennard-Jones cut-off", cutoff)?;
        let s6 = (sigma / cutoff).powi(6);
        Ok(LennardJones { epsilon, sigma, cutoff, shift: 4.0 * epsilon * (s6 * s6 - s6) })
    }

    /// The WCA potential: cut at `2^(1/6) sigma`, shifted up by `epsilon`.
    pub fn wca(epsilon: f64, sigma: f64) -> Result<Self> {
        LennardJones::new(epsilon, sigma, 2f64.powf(1.0 / 6.0) * sigma)
    }
}

impl PairPotential for LennardJones {
    fn cutoff(&self) -> f64 {
        self.cutoff
    }
    #[inline]
    fn energy_force(&self, r2: f64) -> (f64, f64) {
        // One division per pair: the pair loop waits on it.
        let inv = 1.0 / r2;
        let s2 = self.sigma * self.sigma * inv;
        let s6 = s2 * s2 * s2;
        let u = 4.0 * self.epsilon * (s6 * s6 - s6) - self.shift;
        (u, 24.0 * self.epsilon * (2.0 * s6 * s6 - s6) * inv)
    }
}

/// FENE, `U = -(k R0^2 / 2) ln[1 - (r/R0)^2]` for `r < R0`; broken beyond.
///
/// ```
/// use lbmd::particles::{BondPotential, Fene};
/// let f = Fene::kremer_grest();
/// assert!(f.energy_force(1.0).is_some());
/// assert!(f.energy_force(1.5 * 1.5).is_none());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Fene {
    k: f64,
    r0: f64,
}

impl Fene {
    /// Spring constant `k > 0` (energy / length^2) and maximal extension `r0 > 0`.
    pub fn new(k: f64, r0: f64) -> Result<Self> {
        Ok(Fene { k: check_positive("FENE k", k)?, r0: check_positive("FENE R0", r0)? })
    }
    /// Kremer & Grest's `k = 30 eps / sigma^2`, `R0 = 1.5 sigma` (with `eps = sigma = 1`).
    pub fn kremer_grest() -> Self {
        Fene { k: 30.0, r0: 1.5 }
    }
    /// The maximal extension `R0`.
    pub fn max_length(&self) -> f64 {
        self.r0
    }
}

impl BondPotential for Fene {
    #[inline]
    fn energy_force(&self, r2: f64) -> Option<(f64, f64)> {
        let x = 1.0 - r2 / (self.r0 * self.r0);
        (x > 0.0).then(|| (-0.5 * self.k * self.r0 * self.r0 * x.ln(), -self.k / x))
    }
}

/// Harmonic bond `U = (k/2)(r - r0)^2`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Harmonic {
    k: f64,
    r0: f64,
}

impl Harmonic {
    /// Spring constant `k > 0` and rest length `r0 >= 0`.
    pub fn new(k: f64, r0: f64) -> Result<Self> {
        check_positive("harmonic k", k)?;
        if !(r0 >= 0.0 && r0.is_finite()) {
            return Err(Error::invalid("harmonic r0", r0, "a finite number >= 0"));
        }
        Ok(Harmonic { k, r0 })
    }
}

impl BondPotential for Harmonic {
    #[inline]
    fn energy_force(&self, r2: f64) -> Option<(f64, f64)> {
        let r = r2.sqrt();
        let u = 0.5 * self.k * (r - self.r0).powi(2);
        // F/r = -k (r - r0) / r; finite at r = 0 only for r0 = 0.
        let f = if self.r0 == 0.0 { -self.k } else { -self.k * (r - self.r0) / r };
        Some((u, f))
    }
}
