//! The equilibrium distribution of AD98 eq. 2,
//! `n_i^eq = rho (A_q + B_q c_i.u + C_q u^2 + D_q (c_i.u)^2)`,
//! with the coefficients per speed shell `q = |c_i|^2`. Note the seed's letters: `C` multiplies
//! `u^2`, `D` multiplies `(c.u)^2` (some codes swap them).

use super::Lattice;

/// The coefficients of eq. 2 for one speed shell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EquilibriumCoefficients {
    /// The shell: `|c|^2` of its velocities (0 rest, 1 nearest, 2 next-nearest neighbours).
    pub shell: i32,
    /// `A_q`: the rest-state weight.
    pub a: f64,
    /// `B_q`: the coefficient of `c.u`.
    pub b: f64,
    /// `C_q`: the coefficient of `u^2`.
    pub c: f64,
    /// `D_q`: the coefficient of `(c.u)^2`.
    pub d: f64,
}

impl EquilibriumCoefficients {
    /// `n_i^eq / rho` (eq. 2) of a velocity `c` of this shell at flow velocity `u`.
    #[inline]
    pub(crate) fn per_density(&self, c: [f64; 3], u: [f64; 3]) -> f64 {
        let u2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
        let cu = c[0] * u[0] + c[1] * u[1] + c[2] * u[2];
        self.a + self.b * cu + self.c * u2 + self.d * cu * cu
    }
}

/// The coefficients of velocity `i`.
pub fn coefficients<L: Lattice>(i: usize) -> EquilibriumCoefficients {
    let c = L::VELOCITIES[i];
    let shell = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    *L::COEFFICIENTS.iter().find(|k| k.shell == shell).expect("every shell has coefficients")
}

/// `n_i^eq(rho, u)` for every velocity (eq. 2). Its moments are exactly `rho`, `rho u` and
/// `rho c_s^2 I + rho u u` (tested to round-off).
///
/// ```
/// use lbmd::lattice::{D3Q19, equilibrium};
/// let n = equilibrium::<D3Q19>(1.2, [0.01, 0.0, -0.02]);
/// let mass: f64 = n.iter().sum();
/// assert!((mass - 1.2).abs() < 1e-15);
/// ```
pub fn equilibrium<L: Lattice>(rho: f64, u: [f64; 3]) -> L::Populations {
    let mut n = L::Populations::default();
    for (i, ni) in n.as_mut().iter_mut().enumerate() {
        *ni = rho * coefficients::<L>(i).per_density(L::VELOCITIES[i].map(f64::from), u);
    }
    n
}
