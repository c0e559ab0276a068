//! Lees-Edwards boundaries: a periodic box sheared without walls (Lees & Edwards, J. Phys. C 5,
//! 1921 (1972); for lattice Boltzmann, Wagner & Pagonabarraga, J. Stat. Phys. 107, 521 (2002)).
//!
//! The box's image one edge up along the **normal** axis is displaced by `offset(t)` along the
//! **shear** axis and moves with `velocity(t) = d offset / dt` along it; the image one edge down
//! by the opposite. A point leaving through the top face re-enters at the bottom shifted by
//! `-offset` and slower by `velocity`; through the bottom face, the reverse. A fluid at rest
//! inside such a box develops the linear profile `u_shear(y) = velocity (y - y_c) / L_normal`
//! around its centre, with the shear rate `velocity / L_normal` and no wall in its way.
//!
//! [`LeesEdwards`] holds the geometry and the time law ([`ShearProtocol`]); the fluid's sheared
//! faces ([`crate::lattice::FluidParams::with_lees_edwards`]) read it.

use std::f64::consts::PI;

use crate::error::{Error, Result};

/// How the offset of the image above moves in time (`t` in the time unit of its user: LB steps
/// for the fluid).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ShearProtocol {
    /// Shear switched on at `t = 0`: `offset = velocity t`. A fluid at rest then starts up into
    /// the steady linear profile (planar Couette start-up).
    Steady {
        /// The velocity jump across the sheared face (length / time), finite.
        velocity: f64,
    },
    /// Oscillatory shear: `offset = amplitude sin(omega t)`, `velocity = amplitude omega
    /// cos(omega t)`.
    Oscillatory {
        /// Largest offset (length), finite.
        amplitude: f64,
        /// Angular frequency (1 / time), finite.
        omega: f64,
    },
}

/// How the populations crossing a sheared face are sampled between the nodes of the face's
/// other side (the offset is a fraction of a lattice spacing in general). Every weight set sums
/// to one over a periodic row, so each row's mass and momentum are kept to round-off; they
/// differ in what they do to thermal fluctuations and in cost (docs/accuracy-cost.md,
/// "Lees-Edwards sampling").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ShearInterpolation {
    /// Two nodes, weights `1 - w` and `w` for a point `w` past a node (Wagner & Pagonabarraga
    /// 2002, ESPResSo): a smoother, which cools a thermal fluid at the face (the velocity across
    /// the face to 0.83 kT in the layers beside it, measured).
    Linear,
    /// Four nodes, the linear weights plus `gamma (1, -1, -1, 1)` with
    /// `gamma = (1 - sqrt(1 + 8 w (1 - w))) / 4`: the squares of the weights sum to one, so a
    /// sampled value keeps the variance of node-uncorrelated fluctuations, but neighbouring
    /// samples share nodes (1.006 kT beside the face, measured). Exact for linear fields.
    VariancePreserving,
    /// The band-limited (Fourier) shift of the whole row: each Fourier mode along the shear axis
    /// turned by its phase `e^(i k offset)` (an even row's shortest mode moved by whole nodes
    /// only). A unitary map that commutes with translations, so every equal-time correlation
    /// along the row is kept and the temperature beside the face is exact; spectrally accurate
    /// for smooth fields. `N_shear` weights per sample instead of 2 or 4.
    #[default]
    Spectral,
}

impl ShearInterpolation {
    /// The weights that sample a periodic row of `n` nodes at `i + shift` for every node `i`:
    /// the sample is `sum_k weights[k] row[(i + first + k) % n]`, with `first` returned.
    pub(crate) fn stencil(self, shift: f64, n: usize, weights: &mut Vec<f64>) -> usize {
        let at = shift.rem_euclid(n as f64);
        weights.clear();
        if self == ShearInterpolation::Spectral {
            let m = at.round();
            let f = at - m;
            let first = (m as usize) % n;
            if f == 0.0 {
                weights.resize(n, 0.0);
                weights[0] = 1.0;
                return first;
            }
            let nf = n as f64;
            let band = (n - 1) / 2;
            weights.extend((0..n).map(|d| {
                let x = f - d as f64;
                let modes: f64 = (1..=band).map(|k| (2.0 * PI * k as f64 * x / nf).cos()).sum();
                let nyquist = if n.is_multiple_of(2) { if d % 2 == 0 { 1.0 } else { -1.0 } } else { 0.0 };
                (1.0 + 2.0 * modes + nyquist) / nf
            }));
            return first;
        }
        let base = at.floor();
        let w = at - base;
        let linear = [0.0, 1.0 - w, w, 0.0];
        weights.extend_from_slice(&match self {
            ShearInterpolation::VariancePreserving => {
                let gamma = 0.25 * (1.0 - (1.0 + 8.0 * w * (1.0 - w)).sqrt());
                [gamma, linear[1] - gamma, linear[2] - gamma, gamma]
            }
            _ => linear,
        });
        (base as usize + n - 1) % n
    }
}

/// A sheared periodic box (module docs): which axis is normal to the sheared faces, which one
/// the images slide along, and how they slide.
///
/// ```
/// use lbmd::lees_edwards::LeesEdwards;
/// // Faces normal to y, images sliding along x at 0.05 a/tau: shear rate 0.05 / ny.
/// let le = LeesEdwards::steady(1, 0, 0.05);
/// assert_eq!(le.offset(10.0), 0.5);
/// assert_eq!(le.velocity(10.0), 0.05);
/// assert!(LeesEdwards::steady(1, 1, 0.05).validate().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LeesEdwards {
    /// The axis normal to the sheared faces (0 x, 1 y, 2 z).
    pub normal: usize,
    /// The axis the images slide along (another axis than `normal`).
    pub shear: usize,
    /// The offset's time law.
    pub protocol: ShearProtocol,
    /// How crossing populations are sampled ([`ShearInterpolation`]).
    #[cfg_attr(feature = "serde", serde(default))]
    pub interpolation: ShearInterpolation,
}

impl LeesEdwards {
    /// Steady shear from `t = 0`: the images slide at `velocity` ([`ShearProtocol::Steady`]).
    pub fn steady(normal: usize, shear: usize, velocity: f64) -> Self {
        LeesEdwards {
            normal,
            shear,
            protocol: ShearProtocol::Steady { velocity },
            interpolation: ShearInterpolation::default(),
        }
    }

    /// Oscillatory shear ([`ShearProtocol::Oscillatory`]).
    pub fn oscillatory(normal: usize, shear: usize, amplitude: f64, omega: f64) -> Self {
        LeesEdwards {
            protocol: ShearProtocol::Oscillatory { amplitude, omega },
            ..LeesEdwards::steady(normal, shear, 0.0)
        }
    }

    /// The same with crossing populations sampled by `interpolation`.
    #[must_use = "builder methods return the changed value"]
    pub fn with_interpolation(self, interpolation: ShearInterpolation) -> Self {
        LeesEdwards { interpolation, ..self }
    }

    /// The displacement of the image above along the shear axis at time `t`.
    #[inline]
    pub fn offset(&self, t: f64) -> f64 {
        match self.protocol {
            ShearProtocol::Steady { velocity } => velocity * t,
            ShearProtocol::Oscillatory { amplitude, omega } => amplitude * (omega * t).sin(),
        }
    }

    /// The velocity of the image above along the shear axis at time `t`: the jump across the
    /// sheared face.
    #[inline]
    pub fn velocity(&self, t: f64) -> f64 {
        match self.protocol {
            ShearProtocol::Steady { velocity } => velocity,
            ShearProtocol::Oscillatory { amplitude, omega } => amplitude * omega * (omega * t).cos(),
        }
    }

    /// The largest velocity jump the protocol reaches.
    pub fn max_velocity(&self) -> f64 {
        match self.protocol {
            ShearProtocol::Steady { velocity } => velocity.abs(),
            ShearProtocol::Oscillatory { amplitude, omega } => (amplitude * omega).abs(),
        }
    }

    /// The axis that is neither normal nor shear (the vorticity axis of the shear flow).
    pub fn third_axis(&self) -> usize {
        3 - self.normal - self.shear
    }

    /// Refuses an axis outside 0..3, the same axis twice and non-finite numbers.
    pub fn validate(&self) -> Result<()> {
        for (name, axis) in [("Lees-Edwards normal axis", self.normal), ("Lees-Edwards shear axis", self.shear)] {
            if axis > 2 {
                return Err(Error::invalid(name, axis, "0 (x), 1 (y) or 2 (z)"));
            }
        }
        if self.normal == self.shear {
            return Err(Error::invalid(
                "Lees-Edwards shear axis",
                self.shear,
                format!("an axis other than the normal axis {}", self.normal),
            ));
        }
        let numbers = match self.protocol {
            ShearProtocol::Steady { velocity } => vec![("shear velocity", velocity)],
            ShearProtocol::Oscillatory { amplitude, omega } => {
                vec![("shear amplitude", amplitude), ("shear angular frequency omega", omega)]
            }
        };
        for (name, x) in numbers {
            if !x.is_finite() {
                return Err(Error::invalid(name, x, "a finite number"));
            }
        }
        if !self.max_velocity().is_finite() {
            return Err(Error::invalid("shear velocity amplitude * omega", self.max_velocity(), "a finite number"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Samples of a row of `n` values at `i + shift`.
    fn sampled(interp: ShearInterpolation, row: &[f64], shift: f64) -> Vec<f64> {
        let (n, mut w) = (row.len(), Vec::new());
        let first = interp.stencil(shift, n, &mut w);
        (0..n).map(|i| w.iter().enumerate().map(|(k, a)| a * row[(i + first + k) % n]).sum()).collect()
    }

    const ALL: [ShearInterpolation; 3] =
        [ShearInterpolation::Linear, ShearInterpolation::VariancePreserving, ShearInterpolation::Spectral];

    /// Every weight set sums to one and samples at whole offsets exactly; the local ones
    /// reproduce a linear field, the variance-preserving one's squares sum to one, the spectral
    /// one is unitary (its circulant's columns orthonormal) and exact for band-limited rows.
    #[test]
    fn stencils_keep_mass_and_what_they_promise() {
        for n in [5, 8, 9, 16] {
            let row: Vec<f64> = (0..n).map(|i| (i * i % 7) as f64 - 0.3 * i as f64).collect();
            for k in -40..=40 {
                let shift = k as f64 * 0.137;
                for interp in ALL {
                    let mut w = Vec::new();
                    interp.stencil(shift, n, &mut w);
                    let sum: f64 = w.iter().sum();
                    assert!((sum - 1.0).abs() < 1e-14, "{interp:?} n {n} shift {shift}: {w:?}");
                    let s = sampled(interp, &row, shift);
                    let total = |v: &[f64]| v.iter().sum::<f64>();
                    assert!((total(&s) - total(&row)).abs() < 1e-12);
                }
                let mut w = Vec::new();
                let first = ShearInterpolation::VariancePreserving.stencil(shift, n, &mut w);
                let at = shift.rem_euclid(n as f64);
                let moment: f64 = w.iter().enumerate().map(|(k, a)| a * (first + k) as f64).sum();
                let expected = first as f64 + 1.0 + (at - at.floor());
                assert!((moment - expected).abs() < 1e-12, "first moment {moment} vs {expected}");
                assert!((w.iter().map(|a| a * a).sum::<f64>() - 1.0).abs() < 1e-14);
                ShearInterpolation::Spectral.stencil(shift, n, &mut w);
                for r in 0..n {
                    let dot: f64 = (0..n).map(|d| w[d] * w[(d + r) % n]).sum();
                    assert!((dot - if r == 0 { 1.0 } else { 0.0 }).abs() < 1e-13, "n {n} shift {shift} r {r}: {dot}");
                }
                let wave = |x: f64| (2.0 * PI * 2.0 * x / n as f64 + 0.4).sin();
                let row: Vec<f64> = (0..n).map(|i| wave(i as f64)).collect();
                let s = sampled(ShearInterpolation::Spectral, &row, shift);
                (0..n).for_each(|i| assert!((s[i] - wave(i as f64 + shift)).abs() < 1e-12));
            }
            for interp in ALL {
                assert_eq!(sampled(interp, &row, 3.0), (0..n).map(|i| row[(i + 3) % n]).collect::<Vec<_>>());
            }
        }
    }

    #[test]
    fn oscillatory_offset_and_velocity_agree() {
        let le = LeesEdwards::oscillatory(2, 0, 3.0, 0.01);
        let (t, h) = (40.0, 1e-4);
        let derivative = (le.offset(t + h) - le.offset(t - h)) / (2.0 * h);
        assert!((derivative - le.velocity(t)).abs() < 1e-8);
        assert!((le.max_velocity() - 0.03).abs() < 1e-15);
        assert!(LeesEdwards::oscillatory(2, 0, f64::NAN, 0.01).validate().is_err());
        assert!(LeesEdwards::steady(3, 0, 0.1).validate().is_err());
    }
}
