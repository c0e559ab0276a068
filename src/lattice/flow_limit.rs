//! How fast a flow the lattice carries: the linear (von Neumann) stability of a uniform flow.
//!
//! A uniform flow `u` is an exact steady state of the lattice equations (its equilibrium is a
//! fixed point of the collision and streaming moves it onto itself), but perturbations on top of
//! it (thermal noise, a bead's forcing) grow once `|u|` is too large, long before `|u| = c_s`,
//! and the sooner the closer the shear eigenvalue is to -2. With `C` the Jacobian of the
//! collision of one node at the equilibrium of `(rho, u)` (measured by central differences on a
//! one-node fluid, whose streaming maps the node onto itself), a plane-wave perturbation
//! `e^{i k.r}` evolves by `A(k) = S(k) C`, `S(k) = diag(e^{-i k.c_q})`; the flow is linearly
//! stable iff the spectral radius of `A(k)` is at most 1 for every `k`. [`flow_limit`] bisects
//! `|u|` for flows along an axis, a face diagonal and the space diagonal, checking `k` on a grid
//! of the Brillouin zone (half of it: `A(-k)` is the complex conjugate of `A(k)`).

use nalgebra::{Complex, DMatrix, Schur};

use super::{CollisionParams, Fluid, FluidParams, Lattice, equilibrium};
use crate::domain::Grid;
use crate::error::{Error, Result};
use crate::execution::{LimitKey, Limits};

/// Wave vectors per axis: `k_a = pi (2 i / K_POINTS - 1)`, `i = 0..=K_POINTS`, with `k_x >= 0` (the
/// shortest waves, `pi` and `2 pi / 3`, included: that is where the instability starts).
const K_POINTS: usize = 6;
/// Bisection steps on `|u| / c_s` (resolution `2^-8`).
const BISECTIONS: usize = 8;
/// Spectral radius above which a mode grows: the Jacobian's differences leave the conserved
/// modes' 1 off by about 2e-11; a growth of 1e-6 per step is an e-fold in 1e6 steps.
const GROWTH: f64 = 1e-6;
/// Iterations of one Schur decomposition before it counts as not converged.
const SCHUR_ITERATIONS: usize = 10_000;
/// Step of the central differences of the Jacobian (the collision is nearly quadratic in the
/// populations, so the error is round-off).
const EPSILON: f64 = 1e-5;

/// The largest speed `|u|` (lattice units) of a uniform flow at density 1 that is linearly
/// stable on lattice `L` with `collision`, for flows along an axis, a face diagonal and the
/// space diagonal (the smallest of the three, within 1/256 of `c_s` below the edge). Computed
/// anew on each call; a fluid remembers the limits it needed in its
/// [`crate::execution::Execution`].
///
/// ```no_run
/// // About 0.5 s per lattice and eigenvalues (tested in tests/lbmd/hard_cases.rs).
/// use lbmd::lattice::{CollisionParams, D3Q19, Lattice, flow_limit};
/// let fast = flow_limit::<D3Q19>(&CollisionParams::new(-1.0)).unwrap();
/// let near_the_edge = flow_limit::<D3Q19>(&CollisionParams::new(-1.99)).unwrap();
/// assert!(fast < D3Q19::CS2.sqrt() && near_the_edge < 0.5 * fast);
/// ```
pub fn flow_limit<L: Lattice>(collision: &CollisionParams) -> Result<f64> {
    flow_limit_in::<L>(collision, &Limits::default())
}

/// [`flow_limit`], remembered in `known`.
pub(crate) fn flow_limit_in<L: Lattice>(collision: &CollisionParams, known: &Limits) -> Result<f64> {
    collision.validate()?;
    let eigenvalues = [collision.shear, collision.bulk, collision.odd_ghost, collision.even_ghost];
    let key = LimitKey { analysis: "flow limit", lattice: L::NAME, inputs: eigenvalues.map(f64::to_bits).to_vec() };
    if let Some(v) = known.get(&key) {
        return Ok(v[0]);
    }
    let cs = L::CS2.sqrt();
    let mut limit = cs;
    for direction in [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 1.0, 1.0]] {
        let norm = f64::sqrt(direction.iter().map(|d| d * d).sum());
        let (mut lo, mut hi) = (0.0, limit / cs);
        for _ in 0..BISECTIONS {
            let mid = 0.5 * (lo + hi);
            let u = direction.map(|d| d / norm * mid * cs);
            if stable::<L>(collision, u)? { lo = mid } else { hi = mid }
        }
        limit = limit.min(lo * cs);
    }
    known.put(key, vec![limit]);
    Ok(limit)
}

/// Refuses a flow with top speed `speed` that is not linearly stable along an axis, a face
/// diagonal or the space diagonal (the criterion of [`flow_limit`], checked at `speed` only, which
/// is cheaper than the limit itself; the limit is computed for the message).
pub(crate) fn check_flow<L: Lattice>(collision: &CollisionParams, speed: f64, known: &Limits) -> Result<()> {
    let cs = L::CS2.sqrt();
    let along = |d: [f64; 3]| {
        let norm = f64::sqrt(d.iter().map(|x| x * x).sum());
        d.map(|x| x / norm * speed)
    };
    for direction in [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 1.0, 1.0]] {
        if !stable::<L>(collision, along(direction))? {
            let limit = flow_limit_in::<L>(collision, known)?;
            return Err(Error::invalid(
                "velocity |u|",
                speed,
                format!(
                    "|u| < {limit:.4} (Mach {:.3}) on {} with shear eigenvalue {}: beyond it a uniform flow is linearly \
                     unstable (lattice::flow_limit); a shear eigenvalue further from -2 carries faster flows",
                    limit / cs,
                    L::NAME,
                    collision.shear
                ),
            ));
        }
    }
    Ok(())
}

/// Whether a uniform flow `u` (density 1) is linearly stable for every sampled wave vector.
fn stable<L: Lattice>(collision: &CollisionParams, u: [f64; 3]) -> Result<bool> {
    let c = jacobian::<L>(collision, u)?;
    let q = L::Q;
    let k_of = |i: usize| std::f64::consts::PI * (2.0 * i as f64 / K_POINTS as f64 - 1.0);
    // The sampled wave vectors as points of a grid, `k_z` fastest, `k_x >= 0`.
    let k_points = Grid::new([K_POINTS + 1, K_POINTS + 1, K_POINTS / 2 + 1]);
    let grows = |index: usize| {
        let [iz, iy, ix] = k_points.coords(index);
        let ix = K_POINTS / 2 + ix;
        let k = [k_of(ix), k_of(iy), k_of(iz)];
        let a = DMatrix::from_fn(q, q, |row, col| {
            let phase = -(0..3).map(|d| k[d] * L::VELOCITIES[row][d] as f64).sum::<f64>();
            Complex::from_polar(1.0, phase) * c[(row, col)]
        });
        // Bounded iterations, retried with a looser tolerance; a decomposition that converges
        // with neither counts as growth (conservative).
        let radius = [1e-14, 1e-10]
            .into_iter()
            .find_map(|eps| Schur::try_new(a.clone(), eps, SCHUR_ITERATIONS).and_then(|s| s.eigenvalues()))
            .map(|e| e.iter().map(|z| z.norm()).fold(0.0, f64::max))
            .unwrap_or(f64::INFINITY);
        radius > 1.0 + GROWTH
    };
    let points = k_points.len();
    #[cfg(feature = "parallel")]
    let any = {
        use rayon::prelude::*;
        (0..points).into_par_iter().any(grows)
    };
    #[cfg(not(feature = "parallel"))]
    let any = (0..points).any(grows);
    Ok(!any)
}

/// `d n_post / d n` of one node's collision at the equilibrium of `(1, u)`.
fn jacobian<L: Lattice>(collision: &CollisionParams, u: [f64; 3]) -> Result<DMatrix<f64>> {
    let node = FluidParams::new([1, 1, 1], *collision);
    let base = equilibrium::<L>(1.0, u);
    let collide = |n: &L::Populations| -> Result<L::Populations> {
        let mut f = Fluid::<L>::new(node)?;
        f.set_populations(0, n);
        f.step()?;
        Ok(f.populations(0))
    };
    let mut c = DMatrix::zeros(L::Q, L::Q);
    for j in 0..L::Q {
        let (mut plus, mut minus) = (base, base);
        plus.as_mut()[j] += EPSILON;
        minus.as_mut()[j] -= EPSILON;
        let (p, m) = (collide(&plus)?, collide(&minus)?);
        for i in 0..L::Q {
            c[(i, j)] = (p.as_ref()[i] - m.as_ref()[i]) / (2.0 * EPSILON);
        }
    }
    Ok(c)
}
