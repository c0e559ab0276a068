//! Periodic cell list: O(N) neighbour search for pair potentials with a cut-off.

use nalgebra::Vector3;

use super::SimBox;
use crate::error::{Error, Result};

/// Beads sorted into cells of edge >= the cut-off, so that every pair closer than the cut-off
/// sits in the same or in neighbouring cells. Works for any box of at least twice the cut-off
/// (the minimum image is then unique); with fewer than three cells along an axis the
/// neighbouring cells coincide and are visited once.
#[derive(Debug, Clone)]
pub struct CellList {
    n: [usize; 3],
    cutoff: f64,
    /// `start[c]..start[c+1]` indexes `order` for cell `c`.
    start: Vec<usize>,
    order: Vec<usize>,
    cell_of: Vec<usize>,
    /// The distinct neighbour cells of each cell with index >= its own (half stencil).
    upper: Vec<Vec<usize>>,
    /// All distinct neighbour cells of each cell, itself included (full stencil).
    all: Vec<Vec<usize>>,
}

impl CellList {
    /// A cell list for `simbox` and `cutoff`; refuses a box edge below `2 cutoff`.
    pub fn new(simbox: &SimBox, cutoff: f64) -> Result<Self> {
        let l = simbox.length();
        if !(cutoff > 0.0 && cutoff.is_finite()) {
            return Err(Error::invalid("pair cut-off", cutoff, "a finite number > 0"));
        }
        if let Some(&short) = l.iter().find(|&&x| x < 2.0 * cutoff) {
            return Err(Error::invalid(
                "box length",
                short,
                format!(">= 2 x the largest pair cut-off = {}", 2.0 * cutoff),
            ));
        }
        let n = l.map(|x| ((x / cutoff).floor() as usize).max(1));
        let cells = n[0] * n[1] * n[2];
        let index = |c: [usize; 3]| c[0] + n[0] * (c[1] + n[1] * c[2]);
        let mut upper = vec![vec![]; cells];
        let mut all = vec![vec![]; cells];
        for z in 0..n[2] {
            for y in 0..n[1] {
                for x in 0..n[0] {
                    let me = index([x, y, z]);
                    let mut list = vec![];
                    for d in 0..27usize {
                        let off = [d % 3, (d / 3) % 3, d / 9].map(|o| o as isize - 1);
                        let c = [x, y, z];
                        let nb: [usize; 3] =
                            std::array::from_fn(|a| (c[a] as isize + off[a]).rem_euclid(n[a] as isize) as usize);
                        let j = index(nb);
                        if !list.contains(&j) {
                            list.push(j);
                        }
                    }
                    upper[me] = list.iter().copied().filter(|&j| j >= me).collect();
                    all[me] = list;
                }
            }
        }
        Ok(CellList { n, cutoff, start: vec![0; cells + 1], order: vec![], cell_of: vec![], upper, all })
    }

    /// Cells along x, y, z.
    pub fn cells(&self) -> [usize; 3] {
        self.n
    }

    /// Sorts the (folded) positions into cells: a counting sort, no allocation once sized.
    pub fn build(&mut self, pos: &[Vector3<f64>], simbox: &SimBox) {
        let l = simbox.length();
        let n = self.n;
        self.cell_of.resize(pos.len(), 0);
        self.order.resize(pos.len(), 0);
        self.start.iter_mut().for_each(|s| *s = 0);
        for (i, x) in pos.iter().enumerate() {
            let c: [usize; 3] = std::array::from_fn(|a| ((x[a] / l[a] * n[a] as f64) as usize).min(n[a] - 1));
            let cell = c[0] + n[0] * (c[1] + n[1] * c[2]);
            self.cell_of[i] = cell;
            self.start[cell + 1] += 1;
        }
        for c in 0..self.start.len() - 1 {
            self.start[c + 1] += self.start[c];
        }
        let mut fill = self.start.clone();
        for (i, &c) in self.cell_of.iter().enumerate() {
            self.order[fill[c]] = i;
            fill[c] += 1;
        }
    }

    /// Calls `f(i, j, r_i - r_j, r^2)` once for every pair closer than the cut-off (minimum
    /// image), after [`CellList::build`] with the same positions.
    #[inline]
    pub fn for_each_pair(
        &self,
        pos: &[Vector3<f64>],
        simbox: &SimBox,
        mut f: impl FnMut(usize, usize, Vector3<f64>, f64),
    ) {
        let rc2 = self.cutoff * self.cutoff;
        for (c, nbs) in self.upper.iter().enumerate() {
            let here = &self.order[self.start[c]..self.start[c + 1]];
            for &d in nbs {
                let there = &self.order[self.start[d]..self.start[d + 1]];
                for (a, &i) in here.iter().enumerate() {
                    let others = if d == c { &here[a + 1..] } else { there };
                    for &j in others {
                        let r = simbox.minimum_image(&pos[i], &pos[j]);
                        let r2 = r.norm_squared();
                        if r2 < rc2 {
                            f(i, j, r, r2);
                        }
                    }
                }
            }
        }
    }

    /// Calls `f(j, r_i - r_j, r^2)` for every bead `j != i` closer than the cut-off (full
    /// stencil: each pair is seen from both sides, so beads can be processed in parallel).
    #[inline]
    pub fn for_each_neighbor(
        &self,
        i: usize,
        pos: &[Vector3<f64>],
        simbox: &SimBox,
        mut f: impl FnMut(usize, Vector3<f64>, f64),
    ) {
        let rc2 = self.cutoff * self.cutoff;
        for &d in &self.all[self.cell_of[i]] {
            for &j in &self.order[self.start[d]..self.start[d + 1]] {
                if j != i {
                    let r = simbox.minimum_image(&pos[i], &pos[j]);
                    let r2 = r.norm_squared();
                    if r2 < rc2 {
                        f(j, r, r2);
                    }
                }
            }
        }
    }
}
