//! Space: which points of a lattice exist, how they are numbered, and who their neighbours are.
//!
//! - [`Grid`]: a box of integer points numbered x fastest, `i = x + nx (y + ny z)`, with the
//!   periodic wrap of a coordinate and the neighbour of a point. It is the one place that
//!   formula and that wrap are written: the fluid's nodes, the coupling's cells and probes, the
//!   neighbour search's bins and the VTK writer all number their points through it.
//! - [`Domain`]: the fluid's nodes: the box, the periodicity of each axis, the part of the box
//!   this process owns with the [`Grid`] of its arrays, and the global id of each node (the key
//!   of its noise, eq. 7). Walls make an axis non-periodic here; a rank of several
//!   ([`crate::ranks`]) owns a brick of whole x rows inside one ghost layer along each axis it
//!   shares, its nodes keeping their global ids.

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
/// Shared over ranks ([`crate::ranks::Ranks`]), a process owns a brick, `owned()`: whole x rows,
/// and a range of y rows and of z planes. Along each axis it shares (y, z), its arrays hold the
/// brick between two ghost layers (the rows or planes just below and above it, periodically):
/// along such an axis the arrays' coordinate `0` is the box's `lo - 1`, coordinate `k` the box's
/// `lo + k - 1`. A node's index is its place in this process's arrays; its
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
    /// The arrays' points: the box, or the owned brick with its ghost layers.
    grid: Grid,
    /// The whole box.
    size: [usize; 3],
    periodic: [bool; 3],
    /// The nodes this process owns, per axis (all of them on one process).
    owned: [Range<usize>; 3],
    /// Ghost layers on each side of the owned nodes along each axis: 0 where this process owns
    /// the whole axis, 1 where it shares it.
    ghost: [usize; 3],
    /// Whether any axis is shared: `ghost` is not all zero (kept apart: the node accessors ask
    /// it on every call).
    shared: bool,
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
        Ok(Domain {
            grid: Grid::new(size),
            size,
            periodic: [true; 3],
            owned: size.map(|n| 0..n),
            ghost: [0; 3],
            shared: false,
        })
    }
    /// The box of `size` nodes of which this process owns the brick `owned` (whole x rows, at
    /// least one node along y and z), held inside a ghost layer along each axis it does not own
    /// whole; the whole box when `owned` is all of it.
    pub(crate) fn brick(size: [usize; 3], owned: [Range<usize>; 3]) -> Result<Self> {
        let mut d = Domain::new(size)?;
        for (a, r) in owned.iter().enumerate() {
            let whole_x = a > 0 || r.len() == size[0];
            if r.start >= r.end || r.end > size[a] || !whole_x {
                return Err(Error::invalid(
                    ["owned x rows", "owned y rows", "owned z planes"][a],
                    format!("{r:?}"),
                    format!("a range inside 0..{} (all of it along x)", size[a]),
                ));
            }
        }
        d.ghost = std::array::from_fn(|a| usize::from(owned[a].len() < size[a]));
        d.shared = d.ghost != [0; 3];
        d.grid = Grid::new(std::array::from_fn(|a| owned[a].len() + 2 * d.ghost[a]));
        d.owned = owned;
        Ok(d)
    }
    /// The points of this process's arrays (numbering, wrap, neighbours): the box on one
    /// process, the owned brick with its ghost layers on a rank of several.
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
    #[inline(always)]
    pub fn owned_node(&self, id: usize) -> Option<usize> {
        if !self.is_shared() {
            return Some(id);
        }
        self.owned_node_of_brick(id)
    }
    /// [`Domain::owned_node`] on a rank's brick, out of line: one process (the coupling's
    /// deposits, per bead and corner) pays one compare.
    #[inline(never)]
    fn owned_node_of_brick(&self, id: usize) -> Option<usize> {
        let p = self.whole().coords(id);
        (0..3)
            .all(|a| self.owned[a].contains(&p[a]))
            .then(|| self.grid.index(std::array::from_fn(|a| p[a] - self.owned[a].start + self.ghost[a])))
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
    /// Whether this process holds only part of the box (a brick inside ghost layers).
    #[inline(always)]
    pub fn is_shared(&self) -> bool {
        self.shared
    }
    /// Whether this process shares each axis with other ranks (holds ghost layers along it).
    pub(crate) fn shared_axes(&self) -> [bool; 3] {
        self.ghost.map(|g| g > 0)
    }
    /// The coordinates along `axis` of this process's arrays that it owns and steps.
    #[inline]
    pub(crate) fn owned_range(&self, axis: usize) -> Range<usize> {
        self.ghost[axis]..self.ghost[axis] + self.owned[axis].len()
    }
    /// The planes of this process's arrays that it owns and steps.
    pub(crate) fn owned_planes(&self) -> Range<usize> {
        self.owned_range(2)
    }
    /// The y rows of each of this process's planes that it owns and steps.
    pub(crate) fn owned_rows(&self) -> Range<usize> {
        self.owned_range(1)
    }
    /// The owned nodes of array plane `k`, in index order: one run of whole x rows.
    #[inline]
    pub(crate) fn owned_in_plane(&self, k: usize) -> Range<usize> {
        let (rows, [_, row, plane]) = (self.owned_rows(), self.grid.stride);
        k * plane + rows.start * row..k * plane + rows.end * row
    }
    /// The nodes of this process's arrays that it owns and steps, in index order (all of them
    /// on one process): plane by plane, the owned rows of each.
    pub(crate) fn owned_nodes(&self) -> impl Iterator<Item = usize> + Clone + '_ {
        self.owned_planes().flat_map(|k| self.owned_in_plane(k))
    }
    /// Whether node `i` of this process's arrays is one it owns (not a ghost).
    #[inline]
    pub(crate) fn is_owned(&self, i: usize) -> bool {
        let p = self.grid.coords(i);
        (1..3).all(|a| self.owned_range(a).contains(&p[a]))
    }
    /// The box's coordinate along `axis` of the arrays' coordinate `k`.
    #[inline]
    fn box_coord(&self, axis: usize, k: usize) -> usize {
        let n = self.size[axis];
        (self.owned[axis].start + n + k - self.ghost[axis]) % n
    }
    /// Index of node `(x, y, z)` (the box's coordinates) in this process's arrays.
    ///
    /// # Panics
    /// If a coordinate is outside the box (like an index out of bounds: `(8, 0, 0)` in an 8^3
    /// box would otherwise alias node `(0, 1, 0)`), or, on a rank, outside its brick and ghost
    /// layers. For stencils that reach across the box edge use [`Grid::wrap`].
    #[inline]
    pub fn node(&self, p: [usize; 3]) -> usize {
        let [nx, ny, nz] = self.size;
        let [x, y, z] = p;
        assert!(x < nx && y < ny && z < nz, "node ({x}, {y}, {z}) is outside the {nx}x{ny}x{nz} grid");
        if !self.is_shared() {
            return self.grid.index(p);
        }
        let k: [usize; 3] = std::array::from_fn(|a| {
            let n = self.size[a];
            (p[a] + n + self.ghost[a] - self.owned[a].start) % n
        });
        assert!(
            (0..3).all(|a| k[a] < self.grid.size[a]),
            "node ({x}, {y}, {z}) is outside this rank's nodes {:?} and their ghost layers",
            self.owned
        );
        self.grid.index(k)
    }
    /// Coordinates of node `i` in the box.
    #[inline]
    pub fn coords(&self, i: usize) -> [usize; 3] {
        let k = self.grid.coords(i);
        if !self.is_shared() {
            return k;
        }
        std::array::from_fn(|a| self.box_coord(a, k[a]))
    }
    /// The id of node `i` in the whole box (below 2^40): the key of its random numbers.
    #[inline(always)]
    pub fn global_id(&self, i: usize) -> u64 {
        if !self.is_shared() {
            return i as u64;
        }
        self.whole().index(self.coords(i)) as u64
    }
}

/// The whole box's `fields` fields from the ranks' parts: `parts[r]` holds each field's values
/// at the nodes of the brick `bricks[r]` (`Fluid::owned_nodes` order: plane by plane, row by
/// row), one field after the other; the result holds each field in the box's node order.
pub(crate) fn join_bricks<'a, T: Copy + Default + 'a>(
    size: [usize; 3],
    bricks: &[[Range<usize>; 3]],
    parts: impl IntoIterator<Item = &'a [T]>,
    fields: usize,
) -> Vec<T> {
    let whole = Grid::new(size);
    let mut out = vec![T::default(); fields * whole.len()];
    for (part, b) in parts.into_iter().zip(bricks) {
        let m = b.iter().map(|r| r.len()).product::<usize>();
        let ids = b[2].clone().flat_map(|z| b[1].clone().map(move |y| (y, z))).flat_map(|(y, z)| {
            let at = whole.index([0, y, z]);
            at..at + size[0]
        });
        for f in 0..fields {
            for (k, id) in ids.clone().enumerate() {
                out[f * whole.len() + id] = part[f * m + k];
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A brick's arrays: node, coordinates, global id and owned node agree, the ghost layers
    /// are the box's rows and planes just below and above the brick (periodically), and the
    /// owned nodes are the brick's, for slabs of z planes and for bricks split along y and z, at
    /// either box edge and inside.
    #[test]
    fn a_brick_maps_its_nodes_to_the_box() {
        let size = [3, 5, 7];
        for (ys, zs) in
            [(0..5, 0..2), (0..5, 2..5), (0..5, 5..7), (0..5, 3..4), (0..2, 0..7), (1..3, 5..7), (4..5, 2..5)]
        {
            let d = Domain::brick(size, [0..3, ys.clone(), zs.clone()]).unwrap();
            assert!(d.is_shared());
            let gy = usize::from(ys.len() < 5);
            let gz = usize::from(zs.len() < 7);
            assert_eq!(d.len(), 3 * (ys.len() + 2 * gy) * (zs.len() + 2 * gz));
            assert_eq!(d.owned_planes(), gz..zs.len() + gz);
            assert_eq!(d.owned_rows(), gy..ys.len() + gy);
            let owned: Vec<usize> = d.owned_nodes().collect();
            assert_eq!(owned.len(), 3 * ys.len() * zs.len());
            for i in 0..d.len() {
                let c = d.coords(i);
                assert_eq!(d.global_id(i), d.whole().index(c) as u64);
                assert_eq!(d.node(c), i, "{ys:?} {zs:?} node {i} at {c:?}");
                let mine = ys.contains(&c[1]) && zs.contains(&c[2]) && d.grid().coords(i)[1] >= gy;
                let mine = mine && d.owned_rows().contains(&d.grid().coords(i)[1]);
                let mine = mine && d.owned_planes().contains(&d.grid().coords(i)[2]);
                assert_eq!(d.is_owned(i), mine);
                assert_eq!(owned.binary_search(&i).is_ok(), mine);
                assert_eq!(d.owned_node(d.global_id(i) as usize), mine.then_some(i));
            }
            if gz == 1 {
                assert_eq!(d.coords(0)[2], (zs.start + 6) % 7);
                assert_eq!(d.coords(d.len() - 1)[2], zs.end % 7);
            }
            if gy == 1 {
                assert_eq!(d.coords(0)[1], (ys.start + 4) % 5);
                assert_eq!(d.coords(d.len() - 1)[1], ys.end % 5);
            }
        }
        let whole = Domain::brick(size, [0..3, 0..5, 0..7]).unwrap();
        assert!(!whole.is_shared());
        assert_eq!(whole, Domain::new(size).unwrap());
        assert!(Domain::brick(size, [0..3, 0..5, 3..3]).is_err());
        assert!(Domain::brick(size, [0..3, 0..5, 5..8]).is_err());
        assert!(Domain::brick(size, [0..2, 0..5, 0..7]).is_err());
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
