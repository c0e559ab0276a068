//! Thermal fluctuations of the fluid.
//!
//! After relaxation, mode `k` gains an independent zero-mean `xi_k` with
//! `Var xi_k = (kT / c_s^2) rho b_k (1 - gamma_k^2)` (Adhikari et al. 2005; Duenweg, Schiller &
//! Ladd 2007), `rho` the local density, `b_k` the mode's norm. On the five shear modes this is
//! exactly the random stress of AD98 eqs. 4-7 with Ladd's amplitude `A = 2 eta kT lambda^2`
//! (eq. 7); on every non-conserved mode it makes every wavelength carry `kT`.
//!
//! Each variate is a pure function of (seed, step, global cell id): see [`crate::rng`].

use super::Lattice;
use super::SLOTS;
use super::collision::{CollisionParams, Relaxation};
use super::modes::ModeGroup;

/// Which modes are thermalised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Noise {
    /// Deterministic fluid.
    #[default]
    None,
    /// AD98 eqs. 4-7: random stress on the five shear modes only. Long transverse waves get
    /// `kT`; sound and short waves stay colder (see `docs/validation.md`).
    Stress,
    /// Every non-conserved mode (stress, bulk and ghosts): every Fourier mode carries `kT`.
    AllModes,
}

/// How each thermal variate of the fluid is drawn: both have mean 0 and variance 1, which is
/// all the fluctuation-dissipation theorem asks of the noise (Duenweg & Paul 1991). Four
/// variates per Philox block either way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Variates {
    /// Uniform on (-sqrt 3, sqrt 3): one multiply per variate. A node's velocity sums many of
    /// them and is Gaussian, but a mode relaxed to zero memory (eigenvalue -1) takes the
    /// uniform's shape (excess kurtosis -1.2; docs/accuracy-cost.md).
    #[default]
    Uniform,
    /// Standard normal (Box-Muller): a logarithm, a square root, a sine and a cosine per two
    /// variates. Every mode is Gaussian; the noise step costs several times more.
    Gaussian,
}

impl Noise {
    /// What actually runs at temperature `kt`: `kT = 0` draws nothing, whatever was asked.
    pub(crate) fn effective(self, kt: f64) -> Noise {
        if kt == 0.0 { Noise::None } else { self }
    }
}

/// The collision constants of lattice `L` at temperature `kt` with noise `noise`.
pub(crate) fn relaxation<L: Lattice>(c: &CollisionParams, kt: f64, noise: Noise) -> Relaxation {
    let kind = noise.effective(kt);
    let mut amplitude = [0.0; SLOTS];
    for mode in L::MODES {
        let lambda = match mode.group {
            ModeGroup::Mass | ModeGroup::Momentum => continue,
            ModeGroup::Shear => c.shear,
            ModeGroup::Bulk if kind == Noise::AllModes => c.bulk,
            ModeGroup::OddGhost if kind == Noise::AllModes => c.odd_ghost,
            ModeGroup::EvenGhost if kind == Noise::AllModes => c.even_ghost,
            _ => continue,
        };
        if kind != Noise::None {
            let gamma = 1.0 + lambda;
            amplitude[mode.slot] = (kt / L::CS2 * mode.norm * (1.0 - gamma * gamma)).sqrt();
        }
    }
    Relaxation { shear: 1.0 + c.shear, bulk: 1.0 + c.bulk, odd: 1.0 + c.odd_ghost, even: 1.0 + c.even_ghost, amplitude }
}
