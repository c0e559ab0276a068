//! The ghost layers of a fluid shared over ranks ([`crate::ranks`]): what crosses each face and
//! edge of a rank's brick per step, in the AA pattern's two phases ([`super::layout`]).
//!
//! A rank's arrays hold its brick inside one ghost layer along each axis it shares (y, z). Per
//! step it exchanges with each neighbour on the grid of ranks, across a face or an edge of the
//! brick (up to 8 of them), only the populations that cross into that neighbour's nodes: along a
//! face 5 per node (of D3Q19's 19 and D3Q18's 18), along an edge 1 per node. In terms of the
//! population plane `p` of the arrays and its velocity `c_p`, the **ghost box** `G(e, p)` of the
//! neighbour in direction `e` is the set of ghost nodes `n` of that side with `n - c_p` owned,
//! and the **owned box** `O(e, p)` the set of owned nodes `m` with `m - c_p` in that side's
//! ghost layer (each a box: whole x rows, a range of rows and of planes):
//! - after an **even** step (local: each node's post-collision population `q` sits in plane
//!   `opp(q)` at the node), each rank sends `O(e, p)` to the neighbour in direction `e`, which
//!   receives it into its `G(-e, p)`: the next odd step reads it there;
//! - after an **odd** step (which wrote each post-collision population `q` to plane `q` at
//!   `x + c_q`), each rank sends what its boundary nodes wrote into `G(e, p)` back to the rank
//!   owning those nodes, which receives it into its `O(-e, p)`.
//!
//! Either way a rank steps its boundary planes and rows first, starts the messages, steps its
//! interior while they travel, and writes what arrived into nodes the interior step does not
//! touch (module docs of [`super::stream_collide`]: node-disjoint sets).

use std::ops::Range;

use super::Lattice;
use super::storage::Real;
use crate::domain::Domain;
use crate::ranks::Ranks;

/// The messages of one rank, one per neighbour across a face or an edge of its brick.
#[derive(Debug, Clone, Default)]
pub(crate) struct Halo {
    /// Per neighbour, its direction `[0, d_y, d_z]` on the grid of ranks.
    dirs: Vec<[i32; 3]>,
    /// Per neighbour, its rank.
    to: Vec<usize>,
    /// Per neighbour, the tags of what this rank sends it and of what it sends back: the
    /// direction of the message (two neighbours may be one rank).
    tags: Vec<(i32, i32)>,
    send: Vec<Vec<u8>>,
    recv: Vec<Vec<u8>>,
}

/// The tag of a message travelling in direction `e`.
fn tag(e: [i32; 3]) -> i32 {
    3 * (e[1] + 1) + e[2] + 1
}

/// The array coordinates along `axis` of the nodes of a ghost box (`ghost`) or of an owned box
/// of the side `e` (-1, 0 or 1 along the axis) for a velocity component `c` (module docs).
fn span(domain: &Domain, axis: usize, e: i32, c: i32, ghost: bool) -> Option<Range<usize>> {
    if !domain.shared_axes()[axis] {
        return Some(0..domain.grid().size()[axis]);
    }
    let r = domain.owned_range(axis);
    let range = match (e, ghost) {
        (0, _) => r.start + c.max(0) as usize..r.end - (-c).max(0) as usize,
        (1, true) if c == 1 => r.end..r.end + 1,
        (1, false) if c == -1 => r.end - 1..r.end,
        (-1, true) if c == -1 => r.start - 1..r.start,
        (-1, false) if c == 1 => r.start..r.start + 1,
        _ => return None,
    };
    (!range.is_empty()).then_some(range)
}

/// The population planes of the box of side `e` and their rows and planes (module docs), in
/// plane order: the ghost boxes, or the owned boxes.
fn boxes<L: Lattice>(
    domain: &Domain,
    e: [i32; 3],
    ghost: bool,
) -> impl Iterator<Item = (usize, Range<usize>, Range<usize>)> + '_ {
    (0..L::Q).filter_map(move |p| {
        let c = L::VELOCITIES[p];
        Some((p, span(domain, 1, e[1], c[1], ghost)?, span(domain, 2, e[2], c[2], ghost)?))
    })
}

/// Nodes in the boxes of side `e`.
fn box_nodes<L: Lattice>(domain: &Domain, e: [i32; 3], ghost: bool) -> usize {
    let nx = domain.grid().size()[0];
    boxes::<L>(domain, e, ghost).map(|(_, ys, zs)| nx * ys.len() * zs.len()).sum()
}

impl Halo {
    /// The neighbours of this rank's brick of `domain` on the grid of ranks `grid`.
    pub(crate) fn new(domain: &Domain, ranks: &Ranks, grid: [usize; 3]) -> Self {
        let shared = domain.shared_axes();
        let mut halo = Halo::default();
        for dy in -1..=1 {
            for dz in -1..=1 {
                let e = [0, dy, dz];
                if e == [0; 3] || (dy != 0 && !shared[1]) || (dz != 0 && !shared[2]) {
                    continue;
                }
                halo.dirs.push(e);
                halo.to.push(ranks.neighbour(grid, e));
                halo.tags.push((tag(e), tag(e.map(|v| -v))));
            }
        }
        halo.send = vec![Vec::new(); halo.dirs.len()];
        halo.recv = vec![Vec::new(); halo.dirs.len()];
        halo
    }

    /// Bytes sent per step to all neighbours, in either phase (the boxes of both phases hold
    /// the same number of nodes).
    pub(crate) fn bytes<L: Lattice, T: Real>(&self, domain: &Domain) -> usize {
        self.dirs.iter().map(|&e| box_nodes::<L>(domain, e, true)).sum::<usize>() * std::mem::size_of::<T>()
    }

    /// The x rows of a box, as ranges of indices into `pops`.
    fn rows(domain: &Domain, (p, ys, zs): (usize, Range<usize>, Range<usize>)) -> impl Iterator<Item = Range<usize>> {
        let grid = *domain.grid();
        let (n, nx) = (grid.len(), grid.size()[0]);
        zs.flat_map(move |z| ys.clone().map(move |y| (z, y))).map(move |(z, y)| {
            let at = p * n + grid.index([0, y, z]);
            at..at + nx
        })
    }

    /// Copies the populations this rank sends after a step of parity `even` into the buffers.
    pub(crate) fn pack<L: Lattice, T: Real>(&mut self, pops: &[T], domain: &Domain, even: bool) {
        for (buf, &e) in self.send.iter_mut().zip(&self.dirs) {
            buf.clear();
            for b in boxes::<L>(domain, e, !even) {
                Self::rows(domain, b).for_each(|r| buf.extend_from_slice(bytes(&pops[r])));
            }
        }
        // What arrives fills the boxes it is unpacked into.
        for (recv, &e) in self.recv.iter_mut().zip(&self.dirs) {
            recv.resize(box_nodes::<L>(domain, e, even) * std::mem::size_of::<T>(), 0);
        }
    }

    /// Sends the packed buffers, runs `during` while they travel, and waits for the neighbours'.
    pub(crate) fn exchange(&mut self, ranks: &Ranks, during: impl FnOnce()) {
        ranks.exchange(&self.to, &self.tags, &self.send, &mut self.recv, during);
    }

    /// Writes what arrived after a step of parity `even` into its nodes.
    pub(crate) fn unpack<L: Lattice, T: Real>(&self, pops: &mut [T], domain: &Domain, even: bool) {
        let size = domain.grid().size()[0] * std::mem::size_of::<T>();
        for (buf, &e) in self.recv.iter().zip(&self.dirs) {
            let mut chunks = buf.chunks_exact(size);
            for b in boxes::<L>(domain, e, even) {
                for r in Self::rows(domain, b) {
                    bytes_mut(&mut pops[r]).copy_from_slice(chunks.next().expect("a row per row of the box"));
                }
            }
        }
    }
}

/// The bytes of a slice of populations, for a message.
fn bytes<T: Real>(v: &[T]) -> &[u8] {
    // SAFETY: f64 and f32 (the only `Real`s) have no padding and every byte is initialised.
    unsafe { std::slice::from_raw_parts(v.as_ptr().cast(), std::mem::size_of_val(v)) }
}

/// [`bytes`], to receive into.
fn bytes_mut<T: Real>(v: &mut [T]) -> &mut [u8] {
    // SAFETY: as in `bytes`, and every byte pattern is an f64 or an f32.
    unsafe { std::slice::from_raw_parts_mut(v.as_mut_ptr().cast(), std::mem::size_of_val(v)) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::{D3Q18, D3Q19};
    use crate::ranks::{brick_on, neighbour_on};

    /// The population planes and global ids of the boxes of side `e`, in the order a message
    /// carries them.
    fn carried<L: Lattice>(domain: &Domain, e: [i32; 3], ghost: bool) -> Vec<(usize, u64)> {
        let n = domain.len();
        boxes::<L>(domain, e, ghost)
            .flat_map(|b| Halo::rows(domain, b))
            .flat_map(|r| r.map(|i| (i / n, domain.global_id(i % n))))
            .collect()
    }

    /// The boxes are their definition (module docs): `G(e, p)` holds the ghost nodes `n` of side
    /// `e` with `n - c_p` owned, `O(e, p)` the owned nodes `m` with `m - c_p` in side `e`'s ghost
    /// layer; and what each rank sends a neighbour lands, node for node and in order, in the
    /// nodes of the same global ids that the neighbour unpacks it into, in both phases. On
    /// slabs, bricks cut along y, and bricks cut along both, with uneven and one-node shares.
    fn boxes_pair_up<L: Lattice>() {
        let size = [3, 5, 7];
        for grid in [[1, 1, 3], [1, 2, 1], [1, 5, 1], [1, 2, 2], [1, 3, 2], [1, 2, 7]] {
            let count = grid[1] * grid[2];
            let domains: Vec<Domain> =
                (0..count).map(|r| Domain::brick(size, brick_on(size, grid, r)).unwrap()).collect();
            for (r, d) in domains.iter().enumerate() {
                let g = *d.grid();
                let side = |k: [usize; 3], a: usize| -> i32 {
                    let owned = d.owned_range(a);
                    if !d.shared_axes()[a] || owned.contains(&k[a]) {
                        0
                    } else if k[a] < owned.start {
                        -1
                    } else {
                        1
                    }
                };
                // Halo::new's directions (its neighbours' ranks are those of rank 0: unused).
                for e in Halo::new(d, &Ranks::single(), grid).dirs {
                    for p in 0..L::Q {
                        let c = L::VELOCITIES[p];
                        let mut ghost = Vec::new();
                        let mut owned = Vec::new();
                        for i in 0..d.len() {
                            let k = g.coords(i);
                            let back = g.neighbour(i, c.map(|v| -v));
                            let of = |j: usize| [0, side(g.coords(j), 1), side(g.coords(j), 2)];
                            if of(i) == e && d.is_owned(back) {
                                ghost.push(i);
                            }
                            if d.is_owned(i) && of(back) == e && (1..3).all(|a| side(k, a) == 0) {
                                owned.push(i);
                            }
                        }
                        let listed = |ghost: bool| -> Vec<usize> {
                            boxes::<L>(d, e, ghost)
                                .filter(|b| b.0 == p)
                                .flat_map(|b| Halo::rows(d, b))
                                .flat_map(|r| r.map(|i| i % d.len()))
                                .collect()
                        };
                        assert_eq!(listed(true), ghost, "G({e:?}, {p}) of rank {r} on {grid:?}");
                        assert_eq!(listed(false), owned, "O({e:?}, {p}) of rank {r} on {grid:?}");
                    }
                    let to = neighbour_on(grid, r, e);
                    let back = e.map(|v| -v);
                    // Even: O(e) leaves, lands in the neighbour's G(-e); odd: G(e) leaves, lands
                    // in the neighbour's O(-e).
                    assert_eq!(carried::<L>(d, e, false), carried::<L>(&domains[to], back, true));
                    assert_eq!(carried::<L>(d, e, true), carried::<L>(&domains[to], back, false));
                }
            }
        }
    }

    #[test]
    fn boxes_pair_up_d3q19() {
        boxes_pair_up::<D3Q19>();
    }

    #[test]
    fn boxes_pair_up_d3q18() {
        boxes_pair_up::<D3Q18>();
    }
}
