//! Where each population is stored between steps: the AA pattern of Bailey et al. (2009), the
//! one place its rule is written ([`read`], [`write`]); the kernel and every reader of
//! populations (the fluid's accessors, the coupling's cells) address populations through it.
//!
//! Populations are stored as `pops[plane * n_nodes + node]`, one plane of `n_nodes` values per
//! velocity. Two alternating steps keep one array and touch each value once per step:
//! - **even** step: node `x` reads population `q` from plane `q` at `x`, and writes its
//!   post-collision value into plane `opp(q)` at `x` (purely local);
//! - **odd** step: node `x` reads population `q` from plane `opp(q)` at `x - c_q` (the even
//!   step's result that streams into `x`), and writes it into plane `q` at `x + c_q`.
//!
//! After an odd step the array holds the plain streamed populations; after an even step the
//! streamed population `q` of node `x` sits in plane `opp(q)` at `x - c_q`. Node `x` reads and
//! writes the same set of locations in either step, and these sets are disjoint between nodes:
//! planes of nodes can run in parallel without races.

use super::{Lattice, SLOTS};
use crate::domain::Grid;

/// Where a step of parity `even` reads the streamed population `q` of a node: its population
/// plane, and the step from the node to where it is stored.
#[inline(always)]
pub(crate) fn read<L: Lattice>(q: usize, even: bool) -> (usize, [i32; 3]) {
    if even {
        (q, [0; 3])
    } else {
        let c = L::VELOCITIES[q];
        (L::OPPOSITE[q], [-c[0], -c[1], -c[2]])
    }
}

/// Where a step of parity `even` writes the post-collision population `q` of a node: where the
/// next step reads it as the streamed population `q` of the node `c_q` away.
#[inline(always)]
pub(crate) fn write<L: Lattice>(q: usize, even: bool) -> (usize, [i32; 3]) {
    let (plane, d) = read::<L>(q, !even);
    let c = L::VELOCITIES[q];
    (plane, [d[0] + c[0], d[1] + c[1], d[2] + c[2]])
}

/// The storage index of the streamed population `q` of `node`, which the next step (of parity
/// `even`) reads.
#[inline]
pub(crate) fn slot<L: Lattice>(grid: &Grid, node: usize, q: usize, even: bool) -> usize {
    let (plane, d) = read::<L>(q, even);
    plane * grid.len() + grid.neighbour(node, d)
}

/// [`slot`] of all `Q` populations of `node` (its coordinates computed once).
#[inline]
pub(crate) fn slots<L: Lattice>(grid: &Grid, node: usize, even: bool) -> [usize; SLOTS] {
    let p = grid.coords(node);
    let mut out = [0; SLOTS];
    for q in 0..L::Q {
        let (plane, d) = read::<L>(q, even);
        out[q] = plane * grid.len() + grid.index(std::array::from_fn(|a| grid.step_axis(a, p[a], d[a] as isize)));
    }
    out
}

/// [`written`] of all `Q` populations of the node at array coordinates `p`.
#[inline]
pub(crate) fn written_all<L: Lattice>(grid: &Grid, p: [usize; 3], even: bool) -> [usize; SLOTS] {
    let mut out = [0; SLOTS];
    for q in 0..L::Q {
        let (plane, d) = write::<L>(q, even);
        out[q] = plane * grid.len() + grid.index(std::array::from_fn(|a| grid.step_axis(a, p[a], d[a] as isize)));
    }
    out
}

/// The storage index of the post-collision population `q` of `node` that the last step (of
/// parity `even`) wrote.
#[inline]
pub(crate) fn written<L: Lattice>(grid: &Grid, node: usize, q: usize, even: bool) -> usize {
    let (plane, d) = write::<L>(q, even);
    plane * grid.len() + grid.neighbour(node, d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::{D3Q18, D3Q19};

    /// Streaming is a permutation: in either phase the map (node, q) -> storage location is a
    /// bijection, for odd and even sizes and sizes of one; the even step is local (reads and
    /// writes at the node itself), and what a step writes is what the next one reads.
    fn layout_is_consistent<L: Lattice>() {
        for size in [[1, 1, 1], [3, 1, 2], [4, 5, 3], [9, 2, 1]] {
            let grid = Grid::new(size);
            for even in [true, false] {
                let mut seen = vec![false; L::Q * grid.len()];
                for node in 0..grid.len() {
                    let all = slots::<L>(&grid, node, even);
                    for q in 0..L::Q {
                        let s = slot::<L>(&grid, node, q, even);
                        assert_eq!(s, all[q]);
                        assert!(!seen[s], "{} {size:?}: location {s} reached twice", L::NAME);
                        seen[s] = true;
                        let downstream = grid.neighbour(node, L::VELOCITIES[q]);
                        assert_eq!(written::<L>(&grid, node, q, even), slot::<L>(&grid, downstream, q, !even));
                        assert_eq!(
                            written_all::<L>(&grid, grid.coords(node), even)[q],
                            written::<L>(&grid, node, q, even)
                        );
                        if even {
                            assert_eq!(read::<L>(q, even).1, [0; 3]);
                            assert_eq!(write::<L>(q, even), (L::OPPOSITE[q], [0; 3]));
                        }
                    }
                }
                assert!(seen.iter().all(|&s| s));
            }
        }
    }

    #[test]
    fn streaming_is_a_permutation() {
        layout_is_consistent::<D3Q18>();
        layout_is_consistent::<D3Q19>();
    }
}
