//! The lattice's linear answer to a bead's impulse, the common ground of the coupled scheme's
//! linear analyses ([`super::friction_limit_lattice`], [`super::FrictionCoupling::bead_temperature_lattice`]).

use nalgebra::{Complex, Matrix3};

use super::interpolation::Cell;
use super::{Deposit, Spreading, trilinear};
use crate::domain::Grid;
use crate::error::Result;
use crate::lattice::{Fluid, FluidParams, Lattice, Noise};

/// Impulse of the probe: small, so that the response is linear (`u << c_s`).
const PROBE_IMPULSE: f64 = 1e-6;

/// `R_l`, the fluid velocity read at `r` (trilinear, along x) `l = 1..=lags` LB steps after an
/// x-impulse given there by `spreading` in the step after it was read, per unit impulse; in a
/// deterministic copy of `fluid` at rest (its box, density and collision).
pub(super) fn response<L: Lattice>(
    fluid: &FluidParams,
    spreading: Spreading,
    r: [f64; 3],
    lags: usize,
) -> Result<Vec<f64>> {
    let probe = FluidParams { kt: 0.0, noise: Noise::None, ..*fluid };
    let mut f = Fluid::<L>::new(probe)?;
    let cell = Cell::of(Grid::new(probe.size), r);
    let mut deposit = Deposit::default();
    spreading.spread(&cell, nalgebra::Vector3::new(PROBE_IMPULSE, 0.0, 0.0), &mut deposit);
    deposit.apply(&mut f);
    let read = trilinear(probe.size, r);
    (0..lags)
        .map(|_| {
            f.step()?;
            let u: f64 = read.iter().map(|&(c, w)| w * f.velocity(c)[0]).sum();
            Ok(u / PROBE_IMPULSE)
        })
        .collect()
}

/// Node offsets `{-1, 0, 1}^3` between a node that is read and the node (or the lower end of
/// the link) that received an impulse: all a bead's corners can see of its own deposit.
const OFFSETS: usize = 27;

/// The offsets `d` as the points `d + 1` of a 3^3 grid.
const STENCIL: Grid = Grid::new([3; 3]);

fn offset_index(d: [isize; 3]) -> usize {
    STENCIL.index(d.map(|k| (k + 1) as usize))
}

/// The lattice Green's function near its source: the velocity at the 27 nodes around a node,
/// `l = 1..=lags` LB steps after a unit impulse there, for the two kinds of impulse a spreading
/// hands out: a force impulse on the node along each axis ([`Deposit::add`]) and a population
/// pair on the link from the node to its upper neighbour along each axis ([`Deposit::add_pair`],
/// AD98 eq. 11). The fluid is linear around rest and translation invariant, so by superposition
/// this gives the response tensor of a bead anywhere in a cell ([`Green::tensor`]) from six probe
/// runs, whatever the position.
pub(super) struct Green {
    lags: usize,
    /// `[(source * lags + lag) * OFFSETS + offset]`: sources 0..3 a force impulse along axis
    /// `source`, 3..6 a pair on the link along axis `source - 3`.
    velocity: Vec<[f64; 3]>,
    /// The zero mode's velocity per unit impulse at every lag `l >= 1`, `1 / (rho N)` of the
    /// scene's box, isotropic and the same at every node (the trilinear read and every spreading
    /// have weights summing to one): `R_l = stored R_l + zero_mode I`.
    pub(super) zero_mode: f64,
}

impl Green {
    /// Measures it in a deterministic copy of `fluid` at rest (density and collision) on a grid
    /// of `probe` nodes (at least 3 along each axis). The zero mode is kept apart: a unit impulse
    /// raises the mean velocity of a box of `N` nodes by `1 / (rho N)` from the next step on, for
    /// ever (total momentum); the probe's share is removed from the measured velocities (so
    /// that what is stored decays and can be truncated) and `fluid`'s own box is in
    /// [`Green::zero_mode`].
    pub(super) fn measure<L: Lattice>(fluid: &FluidParams, probe: [usize; 3], lags: usize) -> Result<Self> {
        let mean_velocity = |size: [usize; 3]| 1.0 / (fluid.density * size.iter().product::<usize>() as f64);
        let (zero_mode, probe_zero_mode) = (mean_velocity(fluid.size), mean_velocity(probe));
        let size = probe;
        let probe = FluidParams { kt: 0.0, noise: Noise::None, size, ..*fluid };
        let grid = Grid::new(size);
        let node = |c: [isize; 3]| grid.wrap(c.map(|v| v as i64));
        let source = size.map(|n| (n / 2) as isize);
        let mut velocity = Vec::with_capacity(6 * lags * OFFSETS);
        for kind in 0..6 {
            let axis = kind % 3;
            let mut f = Fluid::<L>::new(probe)?;
            let mut deposit = Deposit::default();
            if kind < 3 {
                let mut impulse = [0.0; 3];
                impulse[axis] = PROBE_IMPULSE;
                deposit.add(node(source), impulse.into());
            } else {
                let mut upper = source;
                upper[axis] += 1;
                deposit.add_pair(node(source), node(upper), axis, 0.5 * PROBE_IMPULSE);
            }
            deposit.apply(&mut f);
            for _ in 0..lags {
                f.step()?;
                for o in 0..OFFSETS {
                    let d = STENCIL.coords(o).map(|k| k as isize - 1);
                    let at = std::array::from_fn(|a| source[a] + d[a]);
                    let mut v = f.velocity(node(at)).map(|v| v / PROBE_IMPULSE);
                    v[axis] -= probe_zero_mode;
                    velocity.push(v);
                }
            }
        }
        Ok(Green { lags, velocity, zero_mode })
    }

    fn at(&self, kind: usize, lag: usize, offset: usize) -> [f64; 3] {
        self.velocity[(kind * self.lags + lag) * OFFSETS + offset]
    }

    /// The response tensor of a bead at fractional position `frac` of its cell as a sum over
    /// the Green's function: `R[(a, b)] = sum coef G_(kind, offset)[a]` over the returned
    /// `(b, kind, offset, coef)`, where `spreading` hands out a unit impulse along `b` and the
    /// bead reads trilinearly.
    pub(super) fn terms(&self, spreading: Spreading, frac: [f64; 3]) -> Vec<(usize, usize, usize, f64)> {
        // A cell of a 3^3 grid with its lower corner at the origin: node indices decode to the
        // corner coordinates, and only differences of coordinates matter.
        let cell = Cell::of(STENCIL, frac);
        let coords = |i: usize| STENCIL.coords(i).map(|k| k as isize);
        let reads: [([isize; 3], f64); 8] = std::array::from_fn(|k| {
            let (n, w) = cell.corner(k);
            (coords(n), w)
        });
        let offset = |read: [isize; 3], from: [isize; 3]| offset_index(std::array::from_fn(|a| read[a] - from[a]));
        let mut coef = vec![0.0; 3 * 6 * OFFSETS];
        let mut add = |b: usize, kind: usize, offset: usize, c: f64| coef[(b * 6 + kind) * OFFSETS + offset] += c;
        for b in 0..3 {
            let mut unit = [0.0; 3];
            unit[b] = 1.0;
            let mut deposit = Deposit::default();
            spreading.spread(&cell, unit.into(), &mut deposit);
            for &(read, w) in &reads {
                for &(n, impulse) in &deposit.forces {
                    for (kind, &p) in impulse.iter().enumerate().filter(|(_, p)| **p != 0.0) {
                        add(b, kind, offset(read, coords(n)), w * p);
                    }
                }
                for &(lower, _, axis, delta) in &deposit.pairs {
                    add(b, 3 + axis, offset(read, coords(lower)), w * 2.0 * delta);
                }
            }
        }
        // Terms with the same source and offset merged: 81 for trilinear spreading instead of 192.
        let index = |i: usize| (i / (6 * OFFSETS), (i / OFFSETS) % 6, i % OFFSETS);
        coef.iter()
            .enumerate()
            .filter(|(_, c)| **c != 0.0)
            .map(|(i, &c)| (index(i).0, index(i).1, index(i).2, c))
            .collect()
    }

    /// `R_l` for `l = 1..=lags` of the bead of [`Green::terms`]: `R_l[(a, b)]` is the velocity
    /// along `a` it reads `l` steps after a unit impulse along `b` handed out where it sits.
    pub(super) fn tensor(&self, terms: &[(usize, usize, usize, f64)]) -> Vec<Matrix3<f64>> {
        (0..self.lags)
            .map(|lag| {
                let mut r = Matrix3::zeros();
                for &(b, kind, offset, coef) in terms {
                    let v = self.at(kind, lag, offset);
                    (0..3).for_each(|a| r[(a, b)] += coef * v[a]);
                }
                r
            })
            .collect()
    }

    /// The z-transforms `sum_l G_l w^l` of every `(kind, offset)` at each of `angles` on the
    /// unit circle (`w = e^{i theta}`), indexed `[(angle * 6 + kind) * OFFSETS + offset]`; only
    /// the kinds `spreading` hands out are computed (the others stay zero).
    pub(super) fn transforms(&self, spreading: Spreading, angles: &[f64]) -> Vec<[Complex<f64>; 3]> {
        let kinds = match spreading {
            Spreading::Trilinear => 0..3,
            Spreading::PairDeposit => 3..6,
        };
        let mut out = vec![[Complex::new(0.0, 0.0); 3]; angles.len() * 6 * OFFSETS];
        let mut powers = vec![Complex::new(0.0, 0.0); self.lags];
        for (j, &theta) in angles.iter().enumerate() {
            let w = Complex::from_polar(1.0, theta);
            let mut p = Complex::new(1.0, 0.0);
            for q in powers.iter_mut() {
                p *= w;
                *q = p;
            }
            for kind in kinds.clone() {
                for offset in 0..OFFSETS {
                    let t = &mut out[(j * 6 + kind) * OFFSETS + offset];
                    for (lag, q) in powers.iter().enumerate() {
                        let v = self.at(kind, lag, offset);
                        (0..3).for_each(|a| t[a] += q * v[a]);
                    }
                }
            }
        }
        out
    }
}
