//! The fluid's Lees-Edwards faces ([`crate::lees_edwards`]): after each step, the populations
//! that leave through a sheared face are replaced by those of the sliding image (Wagner &
//! Pagonabarraga 2002), in either phase of the AA pattern ([`super::layout`]).
//!
//! A population crossing the top face (normal component `+1`) from source node `x` arrives at
//! the bottom layer from the image below, whose node at `x` is the box's point `x + offset`,
//! moving at `-velocity`. So each crossing population of the top layer first gets the Galilean
//! change of its node's equilibrium, `n_eq(rho, u - v) - n_eq(rho, u)` with the node's
//! post-collision `rho` and `u` (the image's row), and the row is then sampled along the shear
//! axis at `x + offset` ([`crate::lees_edwards::ShearInterpolation`]). The bottom layer's
//! crossing populations move by `+v` and are sampled at `x - offset`.
//!
//! Bookkeeping: the weights sum to one over a periodic row, so each row's mass and momentum
//! are kept to round-off by the sampling. The Galilean term sums to zero over the crossing
//! populations of a node (mass exact to round-off, tested) and carries momentum only along the
//! shear axis: `-+ v` times the node's equilibrium share of crossing mass, which is the momentum
//! the sliding image gives the fluid.
//!
//! Only the source nodes' own storage locations are touched (node-disjoint, module docs of
//! [`super::stream_collide`]), so a pass over some planes can run while others step.

use std::ops::Range;

use super::equilibrium::{EquilibriumCoefficients, coefficients};
use super::layout::written_all;
use super::storage::Store;
use super::{Lattice, SLOTS};
use crate::domain::Domain;
use crate::lees_edwards::LeesEdwards;

/// The populations that cross a face (5 of D3Q19 and D3Q18).
const CROSSING: usize = 5;

/// The sheared faces of a fluid, with the scratch row they resample in.
#[derive(Debug, Clone)]
pub(crate) struct ShearedFaces {
    le: LeesEdwards,
    /// The crossing populations of the top (`[0]`, normal component +1) and bottom (`[1]`) faces.
    crossing: [[usize; CROSSING]; 2],
    /// Every row's sampled crossing values (`CROSSING` runs of the row's nodes per row).
    values: Vec<f64>,
    /// Where they are stored.
    at: Vec<usize>,
    /// The rows of one face in this rank's planes: array coordinates of their first node.
    rows: Vec<[usize; 3]>,
    /// The sampling weights of this step ([`crate::lees_edwards::ShearInterpolation`]).
    weights: Vec<f64>,
    /// The equilibria of the crossing populations, per face.
    equilibrium: [[Equilibrium; CROSSING]; 2],
}

impl ShearedFaces {
    pub(crate) fn new<L: Lattice>(le: LeesEdwards) -> Self {
        let of = |sign: i32| {
            let qs: Vec<usize> = (0..L::Q).filter(|&q| L::VELOCITIES[q][le.normal] == sign).collect();
            <[usize; CROSSING]>::try_from(qs).expect("5 populations cross a face of D3Q18 and D3Q19")
        };
        let crossing = [of(1), of(-1)];
        ShearedFaces {
            le,
            crossing,
            values: Vec::new(),
            at: Vec::new(),
            rows: Vec::new(),
            weights: Vec::new(),
            equilibrium: crossing.map(|qs| qs.map(Equilibrium::of::<L>)),
        }
    }

    /// Resamples the crossing populations of the source rows in the array planes `planes`
    /// after a step of parity `even` that started at time `t` (LB steps; the collision's time,
    /// when the populations leave their image). On a rank of a shared box, only rows in owned
    /// planes; a row along z needs the whole box on this process (refused before).
    pub(crate) fn apply<L: Lattice>(
        &mut self,
        pops: &mut Store,
        domain: &Domain,
        even: bool,
        t: f64,
        rest_density: f64,
        planes: Range<usize>,
    ) {
        let (n, s, r) = (self.le.normal, self.le.shear, self.le.third_axis());
        let size = domain.size();
        let (ns, offset, velocity) = (size[s], self.le.offset(t), self.le.velocity(t));
        let grid = domain.grid();
        let plane_of = |p: [usize; 3]| domain.node(p) / grid.stride()[2];
        for (side, (layer, sign)) in [(size[n] - 1, 1.0), (0, -1.0)].into_iter().enumerate() {
            // The rows of this rank's planes, by their array coordinates at the row's first
            // node (the z plane is fixed unless the row runs along z: one process only, where
            // array and box coordinates agree).
            self.rows.clear();
            for row in 0..size[r] {
                let mut p = [0; 3];
                (p[n], p[r]) = (layer, row);
                let in_planes = match (n, r) {
                    (2, _) | (_, 2) => domain.owned()[2].contains(&p[2]) && planes.contains(&plane_of(p)),
                    _ => planes.len() == grid.size()[2],
                };
                if in_planes {
                    if s != 2 {
                        p[2] = plane_of(p);
                    }
                    self.rows.push(p);
                }
            }
            let mut jump = [0.0; 3];
            jump[s] = -sign * velocity;
            let first = self.le.interpolation.stencil(sign * offset, ns, &mut self.weights);
            let face = Face {
                grid,
                even,
                rest_density,
                shear: s,
                crossing: self.crossing[side],
                equilibrium: &self.equilibrium[side],
                jump,
                first,
                weights: &self.weights,
            };
            let len = self.rows.len() * CROSSING * ns;
            self.values.resize(len, 0.0);
            self.at.resize(len, 0);
            let (rows, pops_read) = (&self.rows, &*pops);
            let work = |scratch: &mut Vec<f64>, (k, (values, at)): (usize, (&mut [f64], &mut [usize]))| {
                face.sample_row::<L>(pops_read, rows[k], rows.get(k + 1), scratch, values, at);
            };
            let serial = |values: &mut Vec<f64>, at: &mut Vec<usize>| {
                let mut scratch = Vec::new();
                let chunks = values.chunks_mut(CROSSING * ns).zip(at.chunks_mut(CROSSING * ns));
                chunks.enumerate().for_each(|c| work(&mut scratch, c));
            };
            #[cfg(feature = "parallel")]
            if crate::parallel::worth_it(len, MIN_PARALLEL_VALUES) {
                use rayon::prelude::*;
                let chunks = self.values.par_chunks_mut(CROSSING * ns).zip(self.at.par_chunks_mut(CROSSING * ns));
                chunks.enumerate().for_each_init(Vec::new, work);
            } else {
                serial(&mut self.values, &mut self.at);
            }
            #[cfg(not(feature = "parallel"))]
            serial(&mut self.values, &mut self.at);
            let rest = face.crossing.map(|q| L::WEIGHTS[q] * rest_density);
            for (c, (values, at)) in self.values.chunks(ns).zip(self.at.chunks(ns)).enumerate() {
                let rest = rest[c % CROSSING];
                values.iter().zip(at).for_each(|(&v, &i)| pops.set(i, v, rest));
            }
        }
    }
}

/// Rows of crossing values below which the sheared faces' pass stays on the calling thread.
#[cfg(feature = "parallel")]
const MIN_PARALLEL_VALUES: usize = 2048;

/// One face's pass in one step: what every row of it needs.
struct Face<'a> {
    grid: &'a crate::domain::Grid,
    even: bool,
    rest_density: f64,
    shear: usize,
    crossing: [usize; CROSSING],
    equilibrium: &'a [Equilibrium; CROSSING],
    jump: [f64; 3],
    /// The sampling stencil's first node and weights.
    first: usize,
    weights: &'a [f64],
}

impl Face<'_> {
    /// The sampled crossing values of the row starting at array coordinates `array` into
    /// `values`, with their storage indices into `at` (both `CROSSING` runs of the row's `ns`
    /// nodes); asks the cache for the row `next` meanwhile.
    fn sample_row<L: Lattice>(
        &self,
        pops: &Store,
        mut array: [usize; 3],
        next: Option<&[usize; 3]>,
        scratch: &mut Vec<f64>,
        values: &mut [f64],
        at_out: &mut [usize],
    ) {
        let (grid, s, ns) = (self.grid, self.shear, values.len() / CROSSING);
        // The next row's values are fetched while this one is worked on (the step has just
        // streamed the whole lattice through the cache).
        if let Some(&next) = next {
            let mut next = next;
            for i in 0..ns {
                next[s] = i;
                written_all::<L>(grid, next, self.even)[..L::Q].iter().for_each(|&at| pops.prefetch(at));
            }
        }
        // Each source node's crossing values moved by the Galilean change of its own
        // equilibrium (the sliding image's row), twice over so that the sampling's window
        // needs no wrap.
        scratch.resize(CROSSING * 2 * ns, 0.0);
        for i in 0..ns {
            array[s] = i;
            let at = written_all::<L>(grid, array, self.even);
            let (mut rho, mut j, mut n) = (0.0, [0.0; 3], [0.0; SLOTS]);
            for q in 0..L::Q {
                n[q] = pops.get(at[q], L::WEIGHTS[q] * self.rest_density);
                rho += n[q];
                (0..3).for_each(|a| j[a] += L::VELOCITIES[q][a] as f64 * n[q]);
            }
            let u = j.map(|j| j / rho);
            let moved: [f64; 3] = std::array::from_fn(|a| u[a] + self.jump[a]);
            for (k, &q) in self.crossing.iter().enumerate() {
                at_out[k * ns + i] = at[q];
                let x = n[q] + self.equilibrium[k].change(rho, u, moved);
                (scratch[k * 2 * ns + i], scratch[k * 2 * ns + ns + i]) = (x, x);
            }
        }
        // The image's row sampled at the offset: one window per weight.
        values.fill(0.0);
        for (from, to) in scratch.chunks(2 * ns).zip(values.chunks_mut(ns)) {
            for (d, &a) in self.weights.iter().enumerate().filter(|(_, a)| **a != 0.0) {
                let window = &from[(self.first + d) % ns..][..ns];
                to.iter_mut().zip(window).for_each(|(x, v)| *x += a * v);
            }
        }
    }
}

/// One crossing population's velocity and equilibrium coefficients (AD98 eq. 2), for its
/// Galilean change.
#[derive(Debug, Clone, Copy)]
struct Equilibrium {
    c: [f64; 3],
    k: EquilibriumCoefficients,
}

impl Equilibrium {
    fn of<L: Lattice>(q: usize) -> Self {
        Equilibrium { c: L::VELOCITIES[q].map(f64::from), k: coefficients::<L>(q) }
    }
    /// `n_eq(rho, moved) - n_eq(rho, u)`: zero when `moved == u`, bit for bit.
    #[inline]
    fn change(&self, rho: f64, u: [f64; 3], moved: [f64; 3]) -> f64 {
        rho * self.k.per_density(self.c, moved) - rho * self.k.per_density(self.c, u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::{D3Q18, D3Q19};

    /// The Galilean term moves no mass and no momentum across or along the third axis, for
    /// any density and velocity: only momentum along the shear axis.
    fn galilean_term_moves_only_shear_momentum<L: Lattice>() {
        for (normal, shear) in [(1, 0), (2, 0), (0, 2), (2, 1)] {
            let le = LeesEdwards::steady(normal, shear, 0.1);
            let faces = ShearedFaces::new::<L>(le);
            let (rho, u) = (1.3, [0.02, -0.03, 0.011]);
            for crossing in faces.crossing {
                let mut moved = u;
                moved[shear] += 0.07;
                let d: Vec<f64> = crossing.iter().map(|&q| Equilibrium::of::<L>(q).change(rho, u, moved)).collect();
                let mass: f64 = d.iter().sum();
                let j: [f64; 3] = std::array::from_fn(|a| {
                    crossing.iter().zip(&d).map(|(&q, d)| L::VELOCITIES[q][a] as f64 * d).sum()
                });
                assert!(mass.abs() < 1e-15, "{}: mass {mass}", L::NAME);
                assert!(j[normal].abs() < 1e-15 && j[le.third_axis()].abs() < 1e-15, "{}: {j:?}", L::NAME);
                assert!(j[shear].abs() > 1e-3);
            }
        }
    }

    #[test]
    fn galilean_term_keeps_mass() {
        galilean_term_moves_only_shear_momentum::<D3Q18>();
        galilean_term_moves_only_shear_momentum::<D3Q19>();
    }
}
