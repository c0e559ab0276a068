//! The fluid's Lees-Edwards faces ([`crate::lees_edwards`]): after each step, the populations
//! that leave through a sheared face are replaced by those of the sliding image (Wagner &
//! Pagonabarraga 2002), in either phase of the AA pattern ([`super::layout`]).
//!
//! A population crossing the top face (normal component `+1`) from source node `x` arrives at
//! the bottom layer from the image below, whose node at `x` is the box's point `x + offset`,
//! moving at `-velocity`. So the post-collision values of the crossing populations of the top
//! layer are resampled along the shear axis at `x + offset`
//! ([`crate::lees_edwards::ShearInterpolation`]), and each
//! gets the Galilean change of its equilibrium, `n_eq(rho, u - v) - n_eq(rho, u)`, with `rho`
//! and `u` of the sampled point (resampled from the source nodes' post-collision moments). The
//! bottom layer's crossing populations are resampled at `x - offset` with `+v`.
//!
//! Bookkeeping: the weights sum to one over a periodic row, so each row's mass and momentum
//! are kept to round-off by the resampling. The Galilean term sums to zero over the crossing
//! populations of a node (mass exact to round-off, tested) and carries momentum only along the
//! shear axis: `-+ v` times the node's equilibrium share of crossing mass, which is the momentum
//! the sliding image gives the fluid.
//!
//! Only the source nodes' own storage locations are touched (node-disjoint, module docs of
//! [`super::stream_collide`]), so a pass over some planes can run while others step.

use std::ops::Range;

use super::Lattice;
use super::equilibrium::coefficients;
use super::layout::written;
use super::storage::Store;
use crate::domain::Domain;
use crate::lees_edwards::LeesEdwards;

/// Values kept per source node of a row: the crossing populations (5 of D3Q19 and D3Q18), then
/// density and momentum.
const CROSSING: usize = 5;
const PER_NODE: usize = CROSSING + 4;

/// The sheared faces of a fluid, with the scratch row they resample in.
#[derive(Debug, Clone)]
pub(crate) struct ShearedFaces {
    le: LeesEdwards,
    /// The crossing populations of the top (`[0]`, normal component +1) and bottom (`[1]`) faces.
    crossing: [[usize; CROSSING]; 2],
    /// One row's source values, [`PER_NODE`] per node.
    row: Vec<f64>,
    /// The sampling weights of this step ([`ShearInterpolation`]).
    weights: Vec<f64>,
}

impl ShearedFaces {
    pub(crate) fn new<L: Lattice>(le: LeesEdwards) -> Self {
        let of = |sign: i32| {
            let qs: Vec<usize> = (0..L::Q).filter(|&q| L::VELOCITIES[q][le.normal] == sign).collect();
            <[usize; CROSSING]>::try_from(qs).expect("5 populations cross a face of D3Q18 and D3Q19")
        };
        ShearedFaces { le, crossing: [of(1), of(-1)], row: Vec::new(), weights: Vec::new() }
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
        self.row.resize(ns * PER_NODE, 0.0);
        for (side, (layer, sign)) in [(size[n] - 1, 1.0), (0, -1.0)].into_iter().enumerate() {
            let crossing = self.crossing[side];
            let first = self.le.interpolation.stencil(sign * offset, ns, &mut self.weights);
            let jump = {
                let mut v = [0.0; 3];
                v[s] = -sign * velocity;
                v
            };
            for row in 0..size[r] {
                let mut p = [0; 3];
                (p[n], p[r]) = (layer, row);
                let in_planes = match (n, r) {
                    (2, _) | (_, 2) => domain.owned()[2].contains(&p[2]) && planes.contains(&plane_of(p)),
                    _ => planes.len() == grid.size()[2],
                };
                if !in_planes {
                    continue;
                }
                // The source nodes' post-collision crossing values and moments.
                for i in 0..ns {
                    p[s] = i;
                    let node = domain.node(p);
                    let v = &mut self.row[i * PER_NODE..(i + 1) * PER_NODE];
                    v[CROSSING..].fill(0.0);
                    for q in 0..L::Q {
                        let x = pops.get(written::<L>(grid, node, q, even), L::WEIGHTS[q] * rest_density);
                        let c = L::VELOCITIES[q];
                        v[CROSSING] += x;
                        (0..3).for_each(|a| v[CROSSING + 1 + a] += c[a] as f64 * x);
                        if let Some(k) = crossing.iter().position(|&cq| cq == q) {
                            v[k] = x;
                        }
                    }
                }
                for i in 0..ns {
                    let mut sampled = [0.0; PER_NODE];
                    for (k, a) in self.weights.iter().enumerate().filter(|(_, a)| **a != 0.0) {
                        let from = (i + first + k) % ns;
                        let v = &self.row[from * PER_NODE..(from + 1) * PER_NODE];
                        sampled.iter_mut().zip(v).for_each(|(x, v)| *x += a * v);
                    }
                    let rho = sampled[CROSSING];
                    let u: [f64; 3] = std::array::from_fn(|a| sampled[CROSSING + 1 + a] / rho);
                    let moved: [f64; 3] = std::array::from_fn(|a| u[a] + jump[a]);
                    p[s] = i;
                    let node = domain.node(p);
                    for (k, &q) in crossing.iter().enumerate() {
                        let value = sampled[k] + galilean::<L>(q, rho, u, moved);
                        pops.set(written::<L>(grid, node, q, even), value, L::WEIGHTS[q] * rest_density);
                    }
                }
            }
        }
    }
}

/// `n_eq_q(rho, moved) - n_eq_q(rho, u)` (AD98 eq. 2): zero when `moved == u`, bit for bit.
#[inline]
fn galilean<L: Lattice>(q: usize, rho: f64, u: [f64; 3], moved: [f64; 3]) -> f64 {
    let k = coefficients::<L>(q);
    let c = L::VELOCITIES[q].map(f64::from);
    let eq = |u: [f64; 3]| {
        let cu = c[0] * u[0] + c[1] * u[1] + c[2] * u[2];
        let u2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
        rho * (k.b * cu + k.c * u2 + k.d * cu * cu)
    };
    eq(moved) - eq(u)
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
                let d: Vec<f64> = crossing.iter().map(|&q| galilean::<L>(q, rho, u, moved)).collect();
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
