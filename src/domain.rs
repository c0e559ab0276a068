//! Space: which points of a lattice exist, how they are numbered, and who their neighbours are.
//!
//! - [`Grid`]: a box of integer points numbered x fastest, `i = x + nx (y + ny z)`, with the
//!   periodic wrap of a coordinate and the neighbour of a point. It is the one place that
//!   formula and that wrap are written: the fluid's nodes, the coupling's cells and probes, the
//!   neighbour search's bins and the VTK writer all number their points through it.
//! - [`Domain`]: the fluid's nodes: the box, the periodicity of each axis, the part of the box
//!   this process owns with the [`Grid`] of its arrays, and the global id of each node (the key
//!   of its noise, eq. 7). Walls make an axis non-periodic here; a rank of several
//!   ([`crate::ranks`]) owns a slab of z planes between two ghost planes, its nodes keeping their
//!   global ids.

use std::ops::Range;

use crate::error::{Error, Result};

/// Largest box: a node's global id keys its noise counter, which has 40 bits for it.
pub const MAX_NODES: usize = 1 << 40;

/// A box of `nx x ny x nz` integer points (each >= 1), numbered `x + nx (y + ny z)`, periodic
/// along every axis.
///
/// ```
/// use lbmd::domain::Grid;
/// let g = Grid::new([4, 3, 2]);
/// assert_eq!(g.index([1, 2, 1]), 1 + 4 * (2 + 3 * 1));
/// assert_eq!(g.coords(g.index([3, 0, 1])), [3, 0, 1]);
/// assert_eq!(g.wrap([-1, 3, 5]), g.index([3, 0, 1]));
/// assert_eq!(g.neighbour(g.index([0, 0, 0]), [-1, -1, 1]), g.index([3, 2, 1]));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Grid {
    size: [usize; 3],
    /// `[1, nx, nx ny]`.
    stride: [usize; 3],
}

impl Grid {
    /// The grid of `size` points (each >= 1; [`Domain::new`] checks it for the fluid).
    pub const fn new(size: [usize; 3]) -> Self {
        Grid { size, stride: [1, size[0], size[0] * size[1]] }
    }
    /// Points along x, y, z.
    #[inline(always)]
    pub fn size(&self) -> [usize; 3] {
        self.size
    }
    /// Number of points.
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.stride[2] * self.size[2]
    }
    /// Whether it has no point (a size of 0 along an axis).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Index steps along x, y, z: `[1, nx, nx ny]`.
    #[inline(always)]
    pub fn stride(&self) -> [usize; 3] {
        self.stride
    }
    /// Index of the point at coordinates `p` (each inside the grid: no check). Wrapping
    /// arithmetic, which cannot wrap for a point inside a grid that fits in memory: the same
    /// code as `+` and `*` in a release build, without the overflow checks that keep the
    /// kernel's row setup out of line in the test build.
    #[inline(always)]
    pub fn index(&self, p: [usize; 3]) -> usize {
        p[0].wrapping_add(self.stride[1].wrapping_mul(p[1])).wrapping_add(self.stride[2].wrapping_mul(p[2]))
    }
    /// Coordinates of point `i`.
    #[inline]
    pub fn coords(&self, i: usize) -> [usize; 3] {
        let [nx, ny, _] = self.size;
        [i % nx, (i / nx) % ny, i / self.stride[2]]
    }
    /// Coordinate `v` along `axis` folded periodically into `0..n` (any integer; one compare
    /// when it is inside already).
    #[inline(always)]
    pub fn wrap_axis(&self, axis: usize, v: isize) -> usize {
        let n = self.size[axis] as isize;
        if (0..n).contains(&v) { v as usize } else { fold(v, n) }
    }
    /// Coordinate `x + d` along `axis`, folded periodically, for a stencil step: `x` inside
    /// the grid and `|d|` at most its size along `axis` (one compare and one add: the kernel's
    /// wrap). [`Grid::wrap_axis`] folds any integer.
    #[inline(always)]
    pub fn step_axis(&self, axis: usize, x: usize, d: isize) -> usize {
        let n = self.size[axis] as isize;
        debug_assert!(x < self.size[axis] && d.abs() <= n, "step {d} from {x} on an axis of {n}");
        // Wrapping arithmetic, which cannot wrap under the assertion (as in `index`).
        let v = (x as isize).wrapping_add(d);
        (if v < 0 {
            v.wrapping_add(n)
        } else if v >= n {
            v.wrapping_sub(n)
        } else {
            v
        }) as usize
    }
    /// Index of the point at integer coordinates `r`, folded periodically (any integers:
    /// `[-1, 0, 0]` is the point `(nx - 1, 0, 0)`).
    #[inline]
    pub fn wrap(&self, r: [i64; 3]) -> usize {
        self.index(std::array::from_fn(|a| self.wrap_axis(a, r[a] as isize)))
    }
    /// Index of the point `d` away from point `i`, folded periodically (a stencil step:
    /// `|d_a|` at most the size along each axis).
    #[inline]
    pub fn neighbour(&self, i: usize, d: [i32; 3]) -> usize {
        let p = self.coords(i);
        self.index(std::array::from_fn(|a| self.step_axis(a, p[a], d[a] as isize)))
    }
    /// The index difference of a step `d` that stays inside the grid, `d . stride`.
    #[inline(always)]
    pub fn offset(&self, d: [i32; 3]) -> isize {
        d[0] as isize + d[1] as isize * self.stride[1] as isize + d[2] as isize * self.stride[2] as isize
    }
}

/// `v` folded into `0..n`, off the hot paths (a coordinate outside the grid is the exception).
#[cold]
#[inline(never)]
fn fold(v: isize, n: isize) -> usize {
    v.rem_euclid(n) as usize
}

/// The fluid's nodes: the whole box, the periodicity of each axis, the part of it this
/// process owns, and the [`Grid`] of this process's arrays (AD98's periodic box: every axis
/// periodic, one process owning all, its arrays the box itself).
///
/// Shared over ranks ([`crate::ranks::Ranks`]), a process owns a slab of whole z planes,
/// `owned()[2]`, and its arrays hold that slab between two ghost planes (the planes just below
/// and above it, periodically): the arrays' plane `0` is the box's plane `z_lo - 1`, plane `k`
/// its plane `z_lo + k - 1`. A node's index is its place in this process's arrays; its
/// [`Domain::global_id`] names it in the whole box and keys its random numbers, so that a result
/// does not depend on how the box is shared out.
///
/// ```
/// use lbmd::domain::Domain;
/// let d = Domain::new([8, 4, 2]).unwrap();
/// assert_eq!(d.len(), 64);
/// assert_eq!(d.node([7, 3, 1]), 63);
/// assert_eq!(d.global_id(63), 63);
/// assert!(Domain::new([8, 0, 2]).is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Domain {
    /// The arrays' points: the box, or the owned slab with its two ghost planes.
    grid: Grid,
    /// The whole box.
    size: [usize; 3],
    periodic: [bool; 3],
    /// The nodes this process owns, per axis (all of them on one process).
    owned: [Range<usize>; 3],
    /// Ghost planes on each side of the owned slab: 0 on one process, 1 on a slab.
    ghost: usize,
}

impl Domain {
    /// A periodic box of `size` nodes owned by this process; refuses an axis of no node and
    /// more than 2^40 nodes.
    pub fn new(size: [usize; 3]) -> Result<Self> {
        for (name, n) in ["nx", "ny", "nz"].into_iter().zip(size) {
            if n == 0 {
                return Err(Error::invalid(name, n, "at least 1 node"));
            }
        }
        let nodes = size.iter().try_fold(1usize, |a, &n| a.checked_mul(n));
        if nodes.is_none_or(|c| c > MAX_NODES) {
            return Err(Error::invalid("nx*ny*nz", format!("{size:?}"), "at most 2^40 nodes"));
        }
        Ok(Domain { grid: Grid::new(size), size, periodic: [true; 3], owned: size.map(|n| 0..n), ghost: 0 })
    }
    /// The box of `size` nodes of which this process owns the z planes `planes` (at least one),
    /// held between two ghost planes; the whole box when `planes` is all of it.
    pub(crate) fn slab(size: [usize; 3], planes: Range<usize>) -> Result<Self> {
        let mut d = Domain::new(size)?;
        if planes.start >= planes.end || planes.end > size[2] {
            return Err(Error::invalid(
                "owned z planes",
                format!("{planes:?}"),
                format!("a range inside 0..{}", size[2]),
            ));
        }
        if planes.len() < size[2] {
            d.grid = Grid::new([size[0], size[1], planes.len() + 2]);
            d.ghost = 1;
        }
        d.owned[2] = planes;
        Ok(d)
    }
    /// The points of this process's arrays (numbering, wrap, neighbours): the box on one
    /// process, the owned slab with its ghost planes on a rank of several.
    #[inline(always)]
    pub fn grid(&self) -> &Grid {
        &self.grid
    }
    /// The points of the whole box (numbered by their global ids): [`Domain::grid`] on one
    /// process.
    #[inline(always)]
    pub fn whole(&self) -> Grid {
        Grid::new(self.size)
    }
    /// The index in this process's arrays of the node with global id `id`, if it is one of
    /// the nodes this process owns.
    #[inline]
    pub fn owned_node(&self, id: usize) -> Option<usize> {
        if self.ghost == 0 {
            return Some(id);
        }
        let plane = self.grid.stride[2];
        let z = id / plane;
        self.owned[2].contains(&z).then(|| (z - self.owned[2].start + self.ghost) * plane + id % plane)
    }
    /// Nodes of the whole box along x, y, z.
    #[inline(always)]
    pub fn size(&self) -> [usize; 3] {
        self.size
    }
    /// Number of nodes in this process's arrays (the box's on one process).
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.grid.len()
    }
    /// Whether it has no node (never: [`Domain::new`] refuses it).
    pub fn is_empty(&self) -> bool {
        self.grid.is_empty()
    }
    /// Whether each axis is periodic: all are, unless walls close one (no link between two fluid
    /// nodes crosses the box edge along it: [`crate::lattice::Fluid::add_wall`]).
    pub fn periodic(&self) -> [bool; 3] {
        self.periodic
    }
    /// Marks which axes are periodic (the fluid's walls decide it).
    pub(crate) fn set_periodic(&mut self, periodic: [bool; 3]) {
        self.periodic = periodic;
    }
    /// The nodes this process owns along each axis (in the box's coordinates).
    pub fn owned(&self) -> &[Range<usize>; 3] {
        &self.owned
    }
    /// Whether this process holds only part of the box (a slab between ghost planes).
    pub fn is_shared(&self) -> bool {
        self.ghost > 0
    }
    /// The planes of this process's arrays that it owns and steps.
    pub(crate) fn owned_planes(&self) -> Range<usize> {
        self.ghost..self.ghost + self.owned[2].len()
    }
    /// The nodes of this process's arrays that it owns and steps, in index order (all of them
    /// on one process).
    pub(crate) fn owned_nodes(&self) -> Range<usize> {
        let (planes, plane) = (self.owned_planes(), self.grid.stride[2]);
        planes.start * plane..planes.end * plane
    }
    /// The box's z plane of array plane `k`.
    #[inline]
    fn box_plane(&self, k: usize) -> usize {
        (self.owned[2].start + self.size[2] + k - self.ghost) % self.size[2]
    }
    /// Index of node `(x, y, z)` (the box's coordinates) in this process's arrays.
    ///
    /// # Panics
    /// If a coordinate is outside the box (like an index out of bounds: `(8, 0, 0)` in an 8^3
    /// box would otherwise alias node `(0, 1, 0)`), or, on a rank, outside its slab and ghost
    /// planes. For stencils that reach across the box edge use [`Grid::wrap`].
    #[inline]
    pub fn node(&self, p: [usize; 3]) -> usize {
        let [nx, ny, nz] = self.size;
        let [x, y, z] = p;
        assert!(x < nx && y < ny && z < nz, "node ({x}, {y}, {z}) is outside the {nx}x{ny}x{nz} grid");
        if self.ghost == 0 {
            return self.grid.index(p);
        }
        let k = (z + nz + self.ghost - self.owned[2].start) % nz;
        assert!(
            k < self.grid.size[2],
            "node ({x}, {y}, {z}) is outside this rank's planes {:?} and their ghost planes",
            self.owned[2]
        );
        self.grid.index([x, y, k])
    }
    /// Coordinates of node `i` in the box.
    #[inline]
    pub fn coords(&self, i: usize) -> [usize; 3] {
        let [x, y, k] = self.grid.coords(i);
        [x, y, if self.ghost == 0 { k } else { self.box_plane(k) }]
    }
    /// The id of node `i` in the whole box (below 2^40): the key of its random numbers.
    #[inline(always)]
    pub fn global_id(&self, i: usize) -> u64 {
        if self.ghost == 0 {
            return i as u64;
        }
        let plane = self.grid.stride[2];
        (i % plane + self.box_plane(i / plane) * plane) as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A slab's arrays: node, coordinates, global id and owned node agree, the ghost planes
    /// are the box's planes just below and above the slab (periodically), and the owned nodes'
    /// global ids are the whole planes of the slab, for slabs at either box edge and inside.
    #[test]
    fn a_slab_maps_its_nodes_to_the_box() {
        let size = [3, 2, 7];
        let plane = 6;
        for planes in [0..2, 2..5, 5..7, 3..4] {
            let d = Domain::slab(size, planes.clone()).unwrap();
            assert!(d.is_shared());
            assert_eq!(d.len(), plane * (planes.len() + 2));
            assert_eq!(d.owned_planes(), 1..planes.len() + 1);
            for i in 0..d.len() {
                let c = d.coords(i);
                assert_eq!(d.global_id(i), d.whole().index(c) as u64);
                assert_eq!(d.node(c), i, "{planes:?} node {i} at {c:?}");
                let owned = d.owned_planes().contains(&(i / plane));
                assert_eq!(d.owned_node(d.global_id(i) as usize), owned.then_some(i));
            }
            let below = (planes.start + 6) % 7;
            assert_eq!(d.coords(0)[2], below);
            assert_eq!(d.coords(d.len() - 1)[2], planes.end % 7);
        }
        let whole = Domain::slab(size, 0..7).unwrap();
        assert!(!whole.is_shared());
        assert_eq!(whole, Domain::new(size).unwrap());
        assert!(Domain::slab(size, 3..3).is_err());
        assert!(Domain::slab(size, 5..8).is_err());
    }

    /// The wrap is `rem_euclid` for any integer, and the neighbour of a point is the wrap of its
    /// coordinates plus the step, on grids with axes of 1 and 2 points too.
    #[test]
    fn wrap_and_neighbour_are_periodic() {
        for size in [[1, 2, 3], [5, 4, 7]] {
            let g = Grid::new(size);
            for a in 0..3 {
                for v in -20..20isize {
                    assert_eq!(g.wrap_axis(a, v), v.rem_euclid(size[a] as isize) as usize);
                }
            }
            for i in 0..g.len() {
                assert_eq!(g.index(g.coords(i)), i);
                let p = g.coords(i).map(|c| c as i64);
                for d in [[-1, 0, 1], [1, 1, 1], [0, -1, 0]] {
                    assert_eq!(g.neighbour(i, d), g.wrap(std::array::from_fn(|a| p[a] + d[a] as i64)));
                }
            }
        }
    }
}
