//! Trilinear weights of the 8 lattice nodes around a point (AD98 section 2.3: "linear
//! interpolation of the u values from the nearest neighbor grid points").

use nalgebra::Vector3;

use crate::domain::Grid;
use crate::lattice::{Fluid, Lattice};

/// The lattice cell (the cube of 8 nodes) that holds a point: its lower and upper corner
/// coordinates along each axis (periodic) and the point's fractional position in it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Cell {
    grid: Grid,
    lo: [usize; 3],
    hi: [usize; 3],
    /// Position inside the cell along each axis, in `[0, 1]`.
    pub(crate) frac: [f64; 3],
    /// The corners' weights where some are solid ([`Cell::near_walls`]); the trilinear ones
    /// otherwise.
    walled: Option<[f64; 8]>,
    /// Where the cell's upper side along a sheared face's normal lies in the sliding image
    /// ([`Cell::across_sheared_face`]).
    sheared: Option<ShearedSide>,
}

/// The upper side of a cell across a sheared face: the image above is the box's lower layer
/// displaced by the offset along the shear axis and moving with the images' velocity, so that
/// side's corners sit at other nodes along the shear axis, at another fraction.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ShearedSide {
    normal: usize,
    shear: usize,
    lo: usize,
    hi: usize,
    frac: f64,
    /// The images' velocity along the shear axis (lattice units).
    velocity: f64,
}

impl Cell {
    /// The cell of `r` (folded into `[0, size)`; a coordinate that rounds onto the upper edge is
    /// treated as 0).
    #[inline]
    pub(crate) fn of(grid: Grid, r: [f64; 3]) -> Self {
        let mut lo = [0usize; 3];
        let mut frac = [0.0f64; 3];
        for a in 0..3 {
            let f = r[a].floor();
            lo[a] = grid.wrap_axis(a, f as isize);
            frac[a] = (r[a] - f).clamp(0.0, 1.0);
        }
        let hi = std::array::from_fn(|a| grid.step_axis(a, lo[a], 1));
        Cell { grid, lo, hi, frac, walled: None, sheared: None }
    }

    /// The same cell where its upper side along the normal of a sheared box lies across the
    /// sheared face (`shear`: normal axis, shear axis, offset and velocity of the image above,
    /// lattice units; `r` the point): that side's 4 corners are the nodes of the box's lower
    /// layer around `r_shear - offset` along the shear axis, weighted by the point's distance
    /// to them (trilinear interpolation on the sheared lattice), and move with the image.
    #[inline]
    pub(crate) fn across_sheared_face(mut self, r: [f64; 3], shear: Option<(usize, usize, f64, f64)>) -> Self {
        let Some((normal, axis, offset, velocity)) = shear else { return self };
        if self.lo[normal] + 1 != self.grid.size()[normal] {
            return self;
        }
        let at = r[axis] - offset;
        let f = at.floor();
        let lo = self.grid.wrap_axis(axis, f as isize);
        let hi = self.grid.step_axis(axis, lo, 1);
        self.sheared = Some(ShearedSide { normal, shear: axis, lo, hi, frac: (at - f).clamp(0.0, 1.0), velocity });
        self
    }

    /// Whether its upper side lies across a sheared face.
    #[inline]
    pub(crate) fn is_sheared(&self) -> bool {
        self.sheared.is_some()
    }

    /// The velocity corner `k` moves with beyond the fluid's own: the images' along the shear
    /// axis for an upper corner across a sheared face, zero otherwise.
    #[inline]
    pub(crate) fn corner_drift(&self, k: usize) -> [f64; 3] {
        let mut d = [0.0; 3];
        if let Some(side) = self.sheared.filter(|side| (k >> side.normal) & 1 == 1) {
            d[side.shear] = side.velocity;
        }
        d
    }

    /// The weights of a cell some of whose corners are solid (bit `k` of `solid`: corner `k`),
    /// so that the velocity is read where the wall really is, half-way along the links: a solid
    /// corner's value is the ghost `2 u_w - u_adj` mirrored through the wall from its fluid
    /// neighbours along the cell's edges (their mean; `u_w` alone for a corner with none). As
    /// weights: a fluid corner `m` keeps `w_m - sum_k w_k / n_k` over its solid neighbours `k`
    /// (`n_k` fluid neighbours each), and a solid corner, which the fluid reads as its wall's
    /// velocity ([`Fluid::cell_nodes`]), weighs `2 w_k` (`w_k` with no fluid neighbour). They
    /// sum to one; spreading with them gives the solid corners' share to their walls. A flat
    /// wall half-way between a cell's fluid plane and its solid plane gives, at distance
    /// `d <= 1/2` from the wall, `u = (1 - 2d) u_w + 2d u_f`: linear from the wall's velocity at
    /// the wall to the fluid nodes' (interpolated in the plane) half a spacing away.
    pub(crate) fn near_walls(&mut self, solid: u8) {
        let w: [f64; 8] = std::array::from_fn(|k| self.corner_weight(k));
        let mut out = w;
        for k in (0..8).filter(|k| solid >> k & 1 == 1) {
            let fluid = |a: usize| solid >> (k ^ (1 << a)) & 1 == 0;
            let n = (0..3).filter(|&a| fluid(a)).count();
            if n > 0 {
                out[k] = 2.0 * w[k];
                for a in (0..3).filter(|&a| fluid(a)) {
                    out[k ^ (1 << a)] -= w[k] / n as f64;
                }
            }
        }
        self.walled = Some(out);
    }

    /// The coordinates of its lower corner.
    #[inline]
    pub(crate) fn lo(&self) -> [usize; 3] {
        self.lo
    }

    /// Index of the corner `pick` (0 = lower, 1 = upper along each axis).
    #[inline]
    pub(crate) fn node(&self, pick: [usize; 3]) -> usize {
        let mut c: [usize; 3] = std::array::from_fn(|a| if pick[a] == 1 { self.hi[a] } else { self.lo[a] });
        if let Some(side) = self.sheared.filter(|side| pick[side.normal] == 1) {
            c[side.shear] = if pick[side.shear] == 1 { side.hi } else { side.lo };
        }
        self.grid.index(c)
    }

    /// Index of corner `k` (numbered as in [`Cell::corner`]).
    #[inline]
    pub(crate) fn corner_node(&self, k: usize) -> usize {
        self.node([k & 1, (k >> 1) & 1, (k >> 2) & 1])
    }

    /// Corner `k` of the 8 (bit `a` of `k` set: the upper side along axis `a`) and its trilinear
    /// weight `prod_a (1 - |r_a - x_a|)`.
    #[inline]
    pub(crate) fn corner(&self, k: usize) -> (usize, f64) {
        (self.corner_node(k), self.corner_weight(k))
    }

    /// The weight of corner `k` (numbered as in [`Cell::corner`]): trilinear, or its wall-aware
    /// weight after [`Cell::near_walls`].
    #[inline]
    pub(crate) fn corner_weight(&self, k: usize) -> f64 {
        match &self.walled {
            Some(w) => w[k],
            None => (0..3)
                .map(|a| match self.sheared.filter(|side| side.shear == a && (k >> side.normal) & 1 == 1) {
                    Some(side) => linear(side.frac, (k >> a) & 1),
                    None => self.weight(a, (k >> a) & 1),
                })
                .product(),
        }
    }

    /// The linear weight of corner side `pick_a` along axis `a` (of the cell's lower side along
    /// a sheared face's normal, where the sides differ).
    #[inline]
    pub(crate) fn weight(&self, a: usize, pick_a: usize) -> f64 {
        linear(self.frac[a], pick_a)
    }
}

/// The linear weight of side `pick` (0 lower, 1 upper) of a point at fraction `frac`.
#[inline(always)]
fn linear(frac: f64, pick: usize) -> f64 {
    if pick == 1 { frac } else { 1.0 - frac }
}

/// The 8 nodes around `r` (lattice units: nodes at integer coordinates of a periodic grid of
/// `size` nodes) with weights `w_n = prod_a (1 - |r_a - x_{n,a}|)`, which sum to one. `r` must be
/// folded into `[0, size)`; a coordinate that rounds onto the upper edge is treated as 0.
///
/// ```
/// use lbmd::coupling::trilinear;
/// let w = trilinear([4, 4, 4], [0.25, 3.5, 0.0]);
/// assert!((w.iter().map(|(_, w)| w).sum::<f64>() - 1.0).abs() < 1e-15);
/// assert!(w.iter().any(|&(cell, _)| cell == 3 * 4)); // the node (0, 3, 0)
/// ```
#[inline]
pub fn trilinear(size: [usize; 3], r: [f64; 3]) -> [(usize, f64); 8] {
    let cell = Cell::of(Grid::new(size), r);
    std::array::from_fn(|k| cell.corner(k))
}

/// The fluid velocity at `r` (lattice units, node coordinates; folded periodically), trilinearly
/// interpolated from the 8 nodes around it: `u(r) = sum_n w_n u_n` (AD98 eq. 9's `u(R)`), with
/// the velocity convention of the module documentation; next to a wall with the wall's velocity
/// taken half-way along the links, where the wall is (the weights of `Cell::near_walls`); across
/// a sheared face from the sliding image's nodes, with its velocity.
///
/// ```
/// use lbmd::coupling::interpolate;
/// use lbmd::lattice::{CollisionParams, D3Q19, Fluid, FluidParams};
/// let mut fluid = Fluid::<D3Q19>::new(FluidParams::new([4; 3], CollisionParams::new(-1.0))).unwrap();
/// fluid.set_equilibrium(|[x, _, _]| (1.0, [0.0, 1e-3 * x as f64, 0.0])).unwrap();
/// use lbmd::nalgebra::Vector3;
/// assert!((interpolate(&fluid, Vector3::new(1.25, 0.5, 3.0)).y - 1.25e-3).abs() < 1e-15);
/// ```
pub fn interpolate<L: Lattice>(fluid: &Fluid<L>, r: Vector3<f64>) -> Vector3<f64> {
    let mut cell = Cell::of(fluid.domain().whole(), r.into()).across_sheared_face(r.into(), fluid.shear_state());
    let solid = fluid.solid_corners(&cell);
    if solid != 0 {
        cell.near_walls(solid);
    }
    let nodes = if cell.is_sheared() { fluid.sheared_cell_nodes(&cell) } else { fluid.cell_nodes(cell.lo()) };
    (0..8).map(|k| Vector3::from(nodes[k].1) * cell.corner_weight(k)).sum()
}
