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
        Cell { grid, lo, hi, frac }
    }

    /// The coordinates of its lower corner.
    #[inline]
    pub(crate) fn lo(&self) -> [usize; 3] {
        self.lo
    }

    /// Index of the corner `pick` (0 = lower, 1 = upper along each axis).
    #[inline]
    pub(crate) fn node(&self, pick: [usize; 3]) -> usize {
        self.grid.index(std::array::from_fn(|a| if pick[a] == 1 { self.hi[a] } else { self.lo[a] }))
    }

    /// Corner `k` of the 8 (bit `a` of `k` set: the upper side along axis `a`) and its trilinear
    /// weight `prod_a (1 - |r_a - x_a|)`.
    #[inline]
    pub(crate) fn corner(&self, k: usize) -> (usize, f64) {
        (self.node([k & 1, (k >> 1) & 1, (k >> 2) & 1]), self.corner_weight(k))
    }

    /// The trilinear weight of corner `k` (numbered as in [`Cell::corner`]).
    #[inline]
    pub(crate) fn corner_weight(&self, k: usize) -> f64 {
        (0..3).map(|a| self.weight(a, (k >> a) & 1)).product()
    }

    /// The linear weight of corner side `pick_a` along axis `a`.
    #[inline]
    pub(crate) fn weight(&self, a: usize, pick_a: usize) -> f64 {
        if pick_a == 1 { self.frac[a] } else { 1.0 - self.frac[a] }
    }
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
/// the velocity convention of the module documentation.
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
    let cell = Cell::of(*fluid.domain().grid(), r.into());
    let nodes = fluid.cell_nodes(cell.lo());
    (0..8).map(|k| Vector3::from(nodes[k].1) * cell.corner_weight(k)).sum()
}
