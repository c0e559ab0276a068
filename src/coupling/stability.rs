//! The stability limit of the explicit friction update, derived for the coupled linear system
//! of one bead and the lattice, at every position in the cell.
//!
//! Let `W_t = V_t - u_t` be the bead's velocity relative to the fluid it reads at LB step `t`.
//! The `k` MD sub-steps with the fluid held fixed give `V_{t+1} = V_t - x W_t` with
//! `x = 1 - (1 - zeta dt / m)^k`, and hand the fluid the impulse `m x W_t`. The fluid answers
//! linearly: the velocity read at the bead `l` steps after a unit impulse along `b` has the
//! components `R_l[(a, b)]` (`R_0 = 0`: the impulse is applied in the step after it is read). In
//! z-transform, with `R(z) = sum_l R_l z^-l` (a 3x3 matrix), the characteristic equation is
//!
//! `det[(z - 1)(I + m x R(z)) + x I] = 0.`
//!
//! A frozen fluid (`R = 0`) gives `z = 1 - x`: stable iff `0 < zeta dt / m < 2`. The fluid's
//! answer adds the bead's own deposit coming back, weighted by `m / rho a^3`: the limit depends
//! on the bead mass and the fluid mass it exchanges momentum with, not on `zeta dt / m` alone,
//! and on where in the cell the bead sits. On a node the whole deposit lands on the node it
//! reads; between nodes the tensor is not isotropic (on an edge centre the response along the
//! edge differs from the one across it), and which place is tightest depends on the eigenvalues
//! (on a node at `lambda = -1.75`, on an edge centre at `lambda = -1`).
//!
//! With `w = 1/z`, `det M(w) = det[(1 - w)(I + m x R(w)) + x w I]` is a polynomial in `w` with
//! `det M(0) = 1`; the scene is unstable iff it has a zero in the closed unit disc (a root
//! `|z| >= 1`), which the argument principle counts from the winding of `det M` along the unit
//! circle. [`friction_limit_lattice`] measures the lattice's Green's function near a node once
//! ([`super::response::Green`], six runs of a deterministic probe fluid), builds `R_l` at each
//! point of a grid over the cell's symmetry-reduced part `0 <= x <= y <= z <= 1/2` (the cubic
//! symmetry of lattice and stencils maps every point of the cell there) and refines around the
//! tightest one, finds the smallest `x` with a root on or outside the unit circle, and converts
//! it to `zeta`.

use std::cell::OnceCell;

use nalgebra::{Complex, Matrix3};

use super::Spreading;
use super::response::Green;
use crate::error::{Error, Result, check_positive};
use crate::execution::{LimitKey, Limits};
use crate::lattice::{FluidParams, Lattice};

/// Nodes of the probe fluid along each axis: odd, so that no undamped staggered mode (physics of
/// even boxes, `docs/validation.md`) sits on the unit circle.
const PROBE_SIZE: usize = 9;
/// Steps of the impulse response kept (the zero mode, which never decays, is treated exactly):
/// the instability is at high frequency, but near `lambda = -2` the probe's slow shear modes
/// still shift it by 3 % between 128 and 256 lags.
const LAGS: usize = 256;
/// Points on the upper half of the unit circle where `det M` is sampled, four per period of the
/// fastest term `w^LAGS` (refined adaptively wherever its phase turns fast).
const ANGLES: usize = 1024;
/// Largest change of `det M` between two samples, relative to the smaller of the two, before
/// the interval is split: then the chord between them stays clear of zero and the phase turns by
/// less than 60 degrees (a phase criterion alone misses a triple zero, as on a node, whose
/// phase can turn by nearly 2 pi between two samples).
const MAX_CHORD: f64 = 0.5;
/// Deepest split of one sampling interval.
const MAX_SPLITS: u32 = 40;
/// The exchange `x` scanned from here upwards by [`SCAN_FACTOR`] for the first instability.
const X_SCAN_START: f64 = 1e-4;
const SCAN_FACTOR: f64 = 1.2;
/// No scene is stable beyond this exchange (the frozen-fluid limit is 2).
const X_MAX: f64 = 4.0;
/// Bisection steps of the critical exchange (relative precision ~1e-9).
const BISECTIONS: usize = 30;
/// Grid over the symmetry-reduced cell `[0, 1/2]`: `GRID + 1` points per axis.
const GRID: usize = 4;
/// Refinement rounds around each of the [`STARTS`] tightest grid points, halving the step each
/// round.
const REFINE: usize = 4;
const STARTS: usize = 4;

/// The stability limit of the explicit friction update and where in the cell it is reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionLimit {
    /// The largest stable bare friction (lattice units, mass per LB step): a scene at or above
    /// it grows exponentially wherever the bead sits at [`FrictionLimit::position`].
    pub zeta: f64,
    /// Where it is reached: the bead's fractional position in its cell, in the symmetry-reduced
    /// part `0 <= x <= y <= z <= 1/2` (every mirror image and permutation is as tight).
    pub position: [f64; 3],
}

/// The largest bare friction `zeta` (lattice units, mass per LB step) for which a bead of mass
/// `mass` anywhere in a cell of `fluid`, stepped with `substeps` MD sub-steps per LB step and
/// giving its reaction by `spreading`, is linearly stable; and the tightest position.
///
/// ```
/// use lbmd::coupling::{Spreading, friction_limit_lattice};
/// use lbmd::lattice::{CollisionParams, D3Q18, FluidParams};
/// let fluid = FluidParams::new([8, 8, 8], CollisionParams::new(-1.75)).with_density(0.85);
/// // A light bead: the frozen-fluid limit zeta dt / m < 2.
/// let light = friction_limit_lattice::<D3Q18>(&fluid, Spreading::Trilinear, 0.085, 1).unwrap();
/// assert!(light.zeta > 0.15 && light.zeta < 0.2);
/// // A heavy bead: the fluid's answer sets the limit, far below 2 m / dt.
/// let heavy = friction_limit_lattice::<D3Q18>(&fluid, Spreading::Trilinear, 8.5, 1).unwrap();
/// assert!(heavy.zeta < 0.5 * 8.5);
/// ```
pub fn friction_limit_lattice<L: Lattice>(
    fluid: &FluidParams,
    spreading: Spreading,
    mass: f64,
    substeps: u32,
) -> Result<FrictionLimit> {
    Ok(friction_limits::<L>(fluid, spreading, &[mass], substeps, &Limits::default())?[0])
}

/// [`friction_limit_lattice`] for each of `masses`, measuring the lattice's response once, remembered in
/// `memo`.
pub(crate) fn friction_limits<L: Lattice>(
    fluid: &FluidParams,
    spreading: Spreading,
    masses: &[f64],
    substeps: u32,
    memo: &Limits,
) -> Result<Vec<FrictionLimit>> {
    let key = |m: f64| key::<L>(fluid, spreading, m, substeps);
    let known: Vec<Option<FrictionLimit>> = masses
        .iter()
        .map(|&m| memo.get(&key(m)).map(|v| FrictionLimit { zeta: v[0], position: [v[1], v[2], v[3]] }))
        .collect();
    if let Some(all) = known.iter().copied().collect::<Option<Vec<_>>>() {
        return Ok(all);
    }
    let probe = Probe::new::<L>(fluid, spreading, substeps)?;
    masses
        .iter()
        .zip(known)
        .map(|(&mass, known)| {
            let m = check_positive("bead mass", mass)?;
            if let Some(limit) = known {
                return Ok(limit);
            }
            let (x, position) = tightest(&probe, spreading, m);
            let limit = FrictionLimit { zeta: zeta_of_exchange(x, m, substeps), position };
            memo.put(key(m), vec![limit.zeta, position[0], position[1], position[2]]);
            Ok(limit)
        })
        .collect()
}

/// The limit for a bead held at fractional position `frac` of its cell (each in `[0, 1]`): what
/// [`friction_limit_lattice`] minimises over the cell, for scans of the position dependence.
pub fn friction_limit_at_lattice<L: Lattice>(
    fluid: &FluidParams,
    spreading: Spreading,
    mass: f64,
    substeps: u32,
    frac: [f64; 3],
) -> Result<f64> {
    let m = check_positive("bead mass", mass)?;
    for (name, f) in ["cell position x", "cell position y", "cell position z"].into_iter().zip(frac) {
        if !(0.0..=1.0).contains(&f) {
            return Err(Error::invalid(name, f, "a fraction of the cell edge in [0, 1]"));
        }
    }
    let probe = Probe::new::<L>(fluid, spreading, substeps)?;
    let x = critical_exchange(&Circle::new(&probe, spreading, frac, m), X_MAX);
    Ok(zeta_of_exchange(x, m, substeps))
}

/// The lattice's Green's function near a node and its z-transforms on the sampled half circle.
struct Probe {
    green: Green,
    transforms: Vec<[Complex<f64>; 3]>,
}

impl Probe {
    fn new<L: Lattice>(fluid: &FluidParams, spreading: Spreading, substeps: u32) -> Result<Self> {
        if substeps == 0 {
            return Err(Error::invalid("MD sub-steps per LB step", 0, ">= 1"));
        }
        fluid.validate::<L>()?;
        let green = Green::measure::<L>(fluid, [PROBE_SIZE; 3], LAGS)?;
        let angles: Vec<f64> = (0..=ANGLES).map(Circle::angle).collect();
        Ok(Probe { transforms: green.transforms(spreading, &angles), green })
    }
}

/// What a limit depends on, exactly: the lattice, the fluid's box, density and eigenvalues, the
/// stencil, the bead mass and the sub-steps (bit patterns, so that only equal inputs hit).
fn key<L: Lattice>(f: &FluidParams, spreading: Spreading, m: f64, substeps: u32) -> LimitKey {
    let c = &f.collision;
    let mut inputs: Vec<u64> = f.size.map(|n| n as u64).to_vec();
    inputs.extend([f.density, c.shear, c.bulk, c.odd_ghost, c.even_ghost, m].map(f64::to_bits));
    inputs.extend([spreading as u64, substeps as u64]);
    LimitKey { analysis: "friction limit", lattice: L::NAME, inputs }
}

/// `zeta` from the critical exchange `x = 1 - (1 - a)^k`, `a = zeta dt / m`, `dt = 1/k`.
fn zeta_of_exchange(x: f64, m: f64, substeps: u32) -> f64 {
    // For even k, x <= 1 whatever a; past a = 2 the sub-steps themselves diverge within one LB
    // step.
    let k = substeps as f64;
    let a = if substeps == 1 {
        x
    } else if x <= 1.0 {
        1.0 - (1.0 - x).powf(1.0 / k)
    } else if substeps % 2 == 1 {
        (1.0 + (x - 1.0).powf(1.0 / k)).min(2.0)
    } else {
        2.0
    };
    a * m * k
}

/// The smallest critical exchange over the cell and where it is: a grid over the
/// symmetry-reduced cell, then a pattern search around the tightest point with a halving step.
/// The node gets the full scan; later points are scanned only if they are unstable at the best
/// exchange so far (a point stable there is not tighter: the stable exchanges of one position
/// form the interval below its critical one, checked against the full scan in the tests).
fn tightest(probe: &Probe, spreading: Spreading, m: f64) -> (f64, [f64; 3]) {
    let critical = |frac: [f64; 3], below: f64| critical_exchange(&Circle::new(probe, spreading, frac, m), below);
    let node = critical([0.0; 3], X_MAX);
    let h = 0.5 / GRID as f64;
    let mut grid = vec![(node, [0.0; 3])];
    for k in 0..=GRID {
        for j in 0..=k {
            for i in 0..=j {
                let at = [i, j, k].map(|n| n as f64 * h);
                grid.push((critical(at, node), at));
            }
        }
    }
    grid.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut best, mut best_at) = grid[0];
    // The landscape can be flat to 0.1 % with several local minima (pair deposit): a pattern
    // search from each of the tightest grid points.
    for &(x0, start) in grid.iter().take(STARTS) {
        let (mut x, mut at) = (x0.min(best), start);
        let mut step = 0.5 * h;
        for _ in 0..REFINE {
            let mut moved = true;
            while moved {
                moved = false;
                for (axis, sign) in (0..3).flat_map(|a| [(a, 1.0), (a, -1.0)]) {
                    let mut next = at;
                    next[axis] += sign * step;
                    let next = reduced(next);
                    if next == at {
                        continue;
                    }
                    let y = critical(next, x);
                    if y < x {
                        (x, at, moved) = (y, next, true);
                    }
                }
            }
            step *= 0.5;
        }
        if x < best {
            (best, best_at) = (x, at);
        }
    }
    (best, best_at)
}

/// The image of a cell position in the symmetry-reduced part `0 <= x <= y <= z <= 1/2`.
fn reduced(frac: [f64; 3]) -> [f64; 3] {
    let mut r = frac.map(|f| {
        let f = f.clamp(0.0, 1.0);
        f.min(1.0 - f)
    });
    r.sort_by(f64::total_cmp);
    r
}

/// The smallest exchange `x > 0` at which the scene sampled by `circle` is unstable, or
/// `below` if it is stable there: bracketed by halving from `below` (scanned upwards from
/// [`X_SCAN_START`] if still unstable at `below / 2`), then bisected.
fn critical_exchange(circle: &Circle, below: f64) -> f64 {
    if !circle.unstable(below) {
        return below;
    }
    let (mut lo, mut hi) = (0.5 * below, below);
    if circle.unstable(lo) {
        (lo, hi) = (0.0, X_SCAN_START);
        while hi < below && !circle.unstable(hi) {
            lo = hi;
            hi = (hi * SCAN_FACTOR).min(below);
        }
    }
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if circle.unstable(mid) { hi = mid } else { lo = mid }
    }
    lo
}

/// `m R(w)` of one bead position sampled on the upper half of the unit circle, `w = e^{i theta}`.
struct Circle<'a> {
    probe: &'a Probe,
    terms: Vec<(usize, usize, usize, f64)>,
    m: f64,
    /// `m R(w)` at `theta = pi j / ANGLES`, `j = 0..=ANGLES`.
    samples: Vec<Matrix3<Complex<f64>>>,
    /// `m R_l`, `l = 1..=LAGS`, built when an interval has to be split.
    lags: OnceCell<Vec<Matrix3<f64>>>,
}

impl<'a> Circle<'a> {
    fn new(probe: &'a Probe, spreading: Spreading, frac: [f64; 3], m: f64) -> Self {
        let terms = probe.green.terms(spreading, frac);
        let per_angle = probe.transforms.len() / (ANGLES + 1);
        let samples = probe
            .transforms
            .chunks_exact(per_angle)
            .map(|t| {
                let mut r = Matrix3::zeros();
                for &(b, kind, offset, coef) in &terms {
                    let g = t[kind * per_angle / 6 + offset];
                    (0..3).for_each(|a| r[(a, b)] += g[a] * (m * coef));
                }
                r
            })
            .collect();
        Circle { probe, terms, m, samples, lags: OnceCell::new() }
    }

    fn angle(j: usize) -> f64 {
        std::f64::consts::PI * j as f64 / ANGLES as f64
    }

    fn m_r(&self, theta: f64) -> Matrix3<Complex<f64>> {
        let lags = self.lags.get_or_init(|| self.probe.green.tensor(&self.terms).iter().map(|r| r * self.m).collect());
        let w = Complex::from_polar(1.0, theta);
        let (mut sum, mut p) = (Matrix3::zeros(), Complex::new(1.0, 0.0));
        for r in lags {
            p *= w;
            sum += r.map(|v| p * v);
        }
        sum
    }

    /// `det[(1 - w)(I + x m R(w)) + x w I]`, with the zero mode's share of `R`,
    /// `c sum_{l >= 1} w^l = c w / (1 - w)`, added exactly: `x m c w I`.
    fn det(&self, m_r: &Matrix3<Complex<f64>>, theta: f64, x: f64) -> Complex<f64> {
        let w = Complex::from_polar(1.0, theta);
        let a = Complex::new(1.0, 0.0) - w;
        let diagonal = a + w * x * (1.0 + self.m * self.probe.green.zero_mode);
        (m_r * (a * x) + Matrix3::from_diagonal_element(diagonal)).determinant()
    }

    /// Whether `det M` has a zero in the closed unit disc at exchange `x`: its phase turns by
    /// `pi` or more along the upper half circle (the lower half mirrors it).
    fn unstable(&self, x: f64) -> bool {
        let mut turn = 0.0;
        let mut prev = (0.0, self.det(&self.samples[0], 0.0, x));
        for (j, s) in self.samples.iter().enumerate().skip(1) {
            let cur = (Self::angle(j), self.det(s, Self::angle(j), x));
            turn += self.phase_change(x, prev, cur, 0);
            prev = cur;
        }
        !turn.is_finite() || turn.abs() > std::f64::consts::FRAC_PI_2
    }

    /// The phase change of `det M` from `a` to `b` (angle, value), split where it turns fast.
    fn phase_change(&self, x: f64, a: (f64, Complex<f64>), b: (f64, Complex<f64>), splits: u32) -> f64 {
        if (b.1 - a.1).norm() <= MAX_CHORD * a.1.norm().min(b.1.norm()) || splits >= MAX_SPLITS {
            return (b.1 / a.1).arg();
        }
        let theta = 0.5 * (a.0 + b.0);
        let mid = (theta, self.det(&self.m_r(theta), theta, x));
        self.phase_change(x, a, mid, splits + 1) + self.phase_change(x, mid, b, splits + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::{CollisionParams, D3Q19};

    /// The memo's key holds every input exactly. The key it replaced folded the two ghost
    /// eigenvalues into one word, `odd ^ even.rotate_left(32)`, under which the odd ghost -1.2
    /// with the even ghost -1.5 and the odd ghost 1.2e-6 away (bit 32 flipped) with the even
    /// ghost one ulp away shared a key, and the second scene got the first one's limit.
    #[test]
    fn ghost_pairs_that_folded_to_one_key_have_their_own() {
        let with = |odd: f64, even: f64| {
            let collision = CollisionParams { odd_ghost: odd, even_ghost: even, ..CollisionParams::new(-1.5) };
            key::<D3Q19>(&FluidParams::new([8; 3], collision), Spreading::Trilinear, 1.0, 1)
        };
        let (odd, even) = (-1.2f64, -1.5f64);
        let (odd2, even2) = (f64::from_bits(odd.to_bits() ^ (1 << 32)), f64::from_bits(even.to_bits() + 1));
        let folded = |o: f64, e: f64| o.to_bits() ^ e.to_bits().rotate_left(32);
        assert_eq!(folded(odd, even), folded(odd2, even2));
        assert!((odd2 - odd).abs() < 2e-6 && (odd2 - odd).abs() > 0.0);
        assert_ne!(with(odd, even), with(odd2, even2));
    }
}
