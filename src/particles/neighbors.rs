//! Periodic bins: O(N) neighbour search for pair potentials with a cut-off.

use nalgebra::Vector3;

use super::{MIN_PARALLEL_BEADS, SimBox};
use crate::domain::Grid;
use crate::error::{Error, Result};

/// The 27 bins around a bin, as the points `d + 1` of a 3^3 grid.
const STENCIL: Grid = Grid::new([3; 3]);

/// The minimum-image separation `a - b` of two folded positions and its square, if closer
/// than `sqrt(rc2)`.
#[inline(always)]
fn close(simbox: &SimBox, a: &Vector3<f64>, b: &Vector3<f64>, rc2: f64) -> Option<(Vector3<f64>, f64)> {
    let r = simbox.minimum_image_in_box(a, b);
    let r2 = r.norm_squared();
    (r2 < rc2).then_some((r, r2))
}

/// Beads sorted into bins of edge >= the cut-off, so that every pair closer than the cut-off
/// sits in the same or in neighbouring bins (the "cell list" of MD codes; here a cell is the
/// lattice's cube of 8 nodes, and a bin is this). Works for any box of at least twice the
/// cut-off (the minimum image is then unique); with fewer than three bins along an axis the
/// neighbouring bins coincide and are visited once.
#[derive(Debug, Clone, Default)]
pub struct BinList {
    grid: Grid,
    cutoff: f64,
    /// `start[b]..start[b+1]` indexes `order` for bin `b`.
    start: Vec<usize>,
    order: Vec<usize>,
    bin_of: Vec<usize>,
    /// Fill pointers of the counting sort (scratch).
    fill: Vec<usize>,
    /// The distinct neighbour bins of each bin with index >= its own (half stencil).
    upper: Vec<Vec<usize>>,
    /// All distinct neighbour bins of each bin, itself included (full stencil).
    all: Vec<Vec<usize>>,
}

impl BinList {
    /// A bin list for `simbox` and `cutoff`; refuses a box edge below `2 cutoff`.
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
        let grid = Grid::new(l.map(|x| ((x / cutoff).floor() as usize).max(1)));
        let bins = grid.len();
        let mut upper = vec![vec![]; bins];
        let mut all = vec![vec![]; bins];
        for me in 0..bins {
            let mut list = vec![];
            let c = grid.coords(me);
            for d in 0..27 {
                let off = STENCIL.coords(d).map(|o| o as i32 - 1);
                let j = grid.neighbour(me, off);
                // Across a sheared face the images slide: every bin of the row along the shear
                // axis may hold a neighbour (any offset, no rebuild of the stencil).
                let across = simbox
                    .shear_state()
                    .filter(|&(n, ..)| (c[n] == 0 && off[n] == -1) || (c[n] + 1 == grid.size()[n] && off[n] == 1));
                let row: Vec<usize> = match across {
                    Some((_, s, ..)) => {
                        let mut p = grid.coords(j);
                        (0..grid.size()[s])
                            .map(|k| {
                                p[s] = k;
                                grid.index(p)
                            })
                            .collect()
                    }
                    None => vec![j],
                };
                for j in row {
                    if !list.contains(&j) {
                        list.push(j);
                    }
                }
            }
            upper[me] = list.iter().copied().filter(|&j| j >= me).collect();
            all[me] = list;
        }
        Ok(BinList {
            grid,
            cutoff,
            start: vec![0; bins + 1],
            order: vec![],
            bin_of: vec![],
            fill: vec![0; bins + 1],
            upper,
            all,
        })
    }

    /// Bins along x, y, z.
    pub fn bins(&self) -> [usize; 3] {
        self.grid.size()
    }

    /// Sorts the (folded) positions into bins: a counting sort, no allocation once sized.
    pub fn build(&mut self, pos: &[Vector3<f64>], simbox: &SimBox) {
        let l = simbox.length();
        let n = self.grid.size();
        self.bin_of.resize(pos.len(), 0);
        self.order.resize(pos.len(), 0);
        self.start.iter_mut().for_each(|s| *s = 0);
        for (i, x) in pos.iter().enumerate() {
            let c: [usize; 3] = std::array::from_fn(|a| ((x[a] / l[a] * n[a] as f64) as usize).min(n[a] - 1));
            let bin = self.grid.index(c);
            self.bin_of[i] = bin;
            self.start[bin + 1] += 1;
        }
        for b in 0..self.start.len() - 1 {
            self.start[b + 1] += self.start[b];
        }
        self.fill.copy_from_slice(&self.start);
        for (i, &b) in self.bin_of.iter().enumerate() {
            self.order[self.fill[b]] = i;
            self.fill[b] += 1;
        }
    }

    /// Calls `f(i, j, r_i - r_j, r^2)` once for every pair closer than the cut-off (minimum
    /// image), after [`BinList::build`] with the same positions.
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
                        if let Some((r, r2)) = close(simbox, &pos[i], &pos[j], rc2) {
                            f(i, j, r, r2);
                        }
                    }
                }
            }
        }
    }

    /// Calls `f(j)` for every bead `j > i` closer than the cut-off: the half list's partners of
    /// `i`, found over the full stencil (so that beads can be processed in parallel), the index
    /// compared before the distance.
    #[inline]
    fn for_each_partner(&self, i: usize, pos: &[Vector3<f64>], simbox: &SimBox, mut f: impl FnMut(usize)) {
        let rc2 = self.cutoff * self.cutoff;
        for &d in &self.all[self.bin_of[i]] {
            for &j in &self.order[self.start[d]..self.start[d + 1]] {
                if j > i && close(simbox, &pos[i], &pos[j], rc2).is_some() {
                    f(j);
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
        for &d in &self.all[self.bin_of[i]] {
            for &j in &self.order[self.start[d]..self.start[d + 1]] {
                if j != i
                    && let Some((r, r2)) = close(simbox, &pos[i], &pos[j], rc2)
                {
                    f(j, r, r2);
                }
            }
        }
    }
}

/// A half Verlet neighbour list with a skin: for every bead `i`, the beads `j > i` within
/// `cutoff + skin` at the last build, found with a [`BinList`], so that each pair is listed
/// once (Newton's third law: one evaluation per pair, as LAMMPS's `newton on`). It stays valid
/// until a bead has moved by more than `skin / 2`, so most steps only walk the short lists
/// (about 6 candidates per bead in a melt at density 0.85 with skin 0.4).
///
/// Besides the lists (`pairs`, in bead order) it keeps, with the `parallel` feature, their
/// transpose: for every bead `j`, the entries that name it, in increasing order. A parallel
/// force loop can then gather each bead's force in exactly the order a serial loop over the
/// pairs scatters it (`ForceField::compute`), so the forces are bit-identical for any thread
/// count.
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct VerletList {
    /// Not in a checkpoint: it follows from the box and the cut-off, and every build refills it.
    #[cfg_attr(feature = "serde", serde(skip))]
    bins: BinList,
    cutoff: f64,
    skin: f64,
    /// `pairs[offsets[i]..offsets[i + 1]]` are the candidates `j > i` of bead `i`.
    offsets: Vec<usize>,
    pairs: Vec<u32>,
    /// `partners[partner_offsets[j]..partner_offsets[j + 1]]` are the indices into `pairs` of
    /// the entries equal to `j`, increasing. Rebuilt from `pairs` after a restore.
    #[cfg(feature = "parallel")]
    #[cfg_attr(feature = "serde", serde(skip))]
    partner_offsets: Vec<usize>,
    #[cfg(feature = "parallel")]
    #[cfg_attr(feature = "serde", serde(skip))]
    partners: Vec<u32>,
    /// Scratch of the parallel build: `scratch[i * capacity..][..count[i]]` are bead `i`'s
    /// candidates (a fixed stride, so that beads fill their lists in parallel; the stride
    /// doubles when a bead overflows it).
    #[cfg_attr(feature = "serde", serde(skip))]
    scratch: Vec<u32>,
    #[cfg_attr(feature = "serde", serde(skip))]
    count: Vec<usize>,
    /// Not in a checkpoint either (it follows from the builds, and a list built for the same
    /// positions on another rank count may have grown it otherwise).
    #[cfg_attr(feature = "serde", serde(skip, default = "first_capacity"))]
    capacity: usize,
    /// Positions at the last build.
    reference: Vec<Vector3<f64>>,
    /// A sheared box's offset at the last build (0 for a plain box).
    #[cfg_attr(feature = "serde", serde(default))]
    reference_offset: f64,
    builds: u64,
}

/// The scratch stride a list starts with.
fn first_capacity() -> usize {
    16
}

impl VerletList {
    /// A list for `cutoff` with `skin >= 0`; refuses a box edge below `2 (cutoff + skin)`.
    pub fn new(simbox: &SimBox, cutoff: f64, skin: f64) -> Result<Self> {
        if !(skin >= 0.0 && skin.is_finite()) {
            return Err(Error::invalid("Verlet skin", skin, "a finite number >= 0"));
        }
        let short = simbox.length().into_iter().fold(f64::INFINITY, f64::min);
        if short >= 2.0 * cutoff && short < 2.0 * (cutoff + skin) {
            return Err(Error::invalid(
                "Verlet skin",
                skin,
                format!(
                    "<= {:.4} in this box (edge {short} >= 2 x (cut-off + skin)); a skin of 0 works down to 2 x cut-off",
                    short / 2.0 - cutoff
                ),
            ));
        }
        Ok(VerletList {
            bins: BinList::new(simbox, cutoff + skin)?,
            cutoff,
            skin,
            offsets: vec![],
            pairs: vec![],
            #[cfg(feature = "parallel")]
            partner_offsets: vec![],
            #[cfg(feature = "parallel")]
            partners: vec![],
            scratch: vec![],
            count: vec![],
            capacity: first_capacity(),
            reference: vec![],
            reference_offset: 0.0,
            builds: 0,
        })
    }

    /// Re-creates the bins and the transpose of a list read from a checkpoint.
    #[cfg(feature = "serde")]
    pub(crate) fn restore_bins(&mut self, simbox: &SimBox) -> Result<()> {
        self.bins = BinList::new(simbox, self.cutoff + self.skin)?;
        #[cfg(feature = "parallel")]
        self.transpose();
        Ok(())
    }

    /// How many times the list was rebuilt.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// Rebuilds the list if a bead moved by more than half the skin since the last build (or
    /// the number of beads changed; in a sheared box, less the skin the offset's change used
    /// up). Returns whether it rebuilt.
    pub fn update(&mut self, pos: &[Vector3<f64>], simbox: &SimBox) -> bool {
        if self.is_fresh(pos, simbox) {
            return false;
        }
        self.build(pos, simbox);
        true
    }

    /// Whether the list is still valid for `pos` ([`VerletList::update`]'s test): built before,
    /// for as many beads, none of which moved by more than half the (spare) skin since.
    pub(crate) fn is_fresh(&self, pos: &[Vector3<f64>], simbox: &SimBox) -> bool {
        // A sheared box's pairs across the face slide by the offset's change: it uses up skin,
        // three times over (once for the pair, twice in the displacements of beads that crossed
        // the face since, which are measured with today's offset).
        let offset = simbox.shear_state().map_or(0.0, |(_, s, offset, _)| {
            let l = simbox.length()[s];
            let d = (offset - self.reference_offset).rem_euclid(l);
            d.min(l - d)
        });
        let spare = (self.skin - 3.0 * offset).max(0.0);
        let limit = 0.25 * spare * spare;
        self.reference.len() == pos.len()
            && self.builds > 0
            && pos.iter().zip(&self.reference).all(|(x, r)| simbox.minimum_image_in_box(x, r).norm_squared() <= limit)
    }

    /// Builds the list for `pos` (which become the reference positions).
    pub(crate) fn build(&mut self, pos: &[Vector3<f64>], simbox: &SimBox) {
        self.bins.build(pos, simbox);
        self.count.resize(pos.len(), 0);
        loop {
            let cap = self.capacity;
            self.scratch.resize(pos.len() * cap, 0);
            let bins = &self.bins;
            let fill = |i: usize, list: &mut [u32], count: &mut usize| {
                *count = 0;
                bins.for_each_partner(i, pos, simbox, |j| {
                    if *count < cap {
                        list[*count] = j as u32;
                    }
                    *count += 1;
                });
                // Increasing j: the pair loop then walks memory forward.
                list[..(*count).min(cap)].sort_unstable();
            };
            let serial = !crate::parallel::worth_it(pos.len(), MIN_PARALLEL_BEADS);
            if serial {
                for (i, (l, c)) in self.scratch.chunks_mut(cap).zip(self.count.iter_mut()).enumerate() {
                    fill(i, l, c);
                }
            }
            #[cfg(feature = "parallel")]
            if !serial {
                use rayon::prelude::*;
                self.scratch
                    .par_chunks_mut(cap)
                    .zip(self.count.par_iter_mut())
                    .enumerate()
                    .with_min_len(MIN_PARALLEL_BEADS / 2)
                    .for_each(|(i, (l, c))| fill(i, l, c));
            }
            match self.count.iter().copied().max() {
                Some(m) if m > cap => self.capacity = m.next_power_of_two(),
                _ => break,
            }
        }
        self.offsets.clear();
        self.offsets.push(0);
        self.pairs.clear();
        for (i, &c) in self.count.iter().enumerate() {
            self.pairs.extend_from_slice(&self.scratch[i * self.capacity..][..c]);
            self.offsets.push(self.pairs.len());
        }
        #[cfg(feature = "parallel")]
        self.transpose();
        self.reference.clear();
        self.reference.extend_from_slice(pos);
        self.reference_offset = simbox.shear_state().map_or(0.0, |(_, _, offset, _)| offset);
        self.builds += 1;
        log::trace!(
            "neighbour list rebuilt ({} beads, {} pairs within cut-off + skin, build {})",
            pos.len(),
            self.pairs.len(),
            self.builds
        );
    }

    /// A list of the same cut-off, skin and build count, built for `reference` (the positions
    /// of its last build, for all beads where this list holds a rank's share).
    pub(crate) fn rebuilt_for(&self, reference: &[Vector3<f64>], simbox: &SimBox) -> Result<VerletList> {
        let mut list = VerletList::new(simbox, self.cutoff, self.skin)?;
        list.build(reference, simbox);
        list.builds = self.builds;
        Ok(list)
    }

    /// The positions at the last build.
    pub(crate) fn reference(&self) -> &[Vector3<f64>] {
        &self.reference
    }

    /// Sets how many builds the list counts ([`VerletList::builds`]): a rank's list built for its
    /// share of the beads counts the builds of the whole box's.
    pub(crate) fn set_builds(&mut self, builds: u64) {
        self.builds = builds;
    }

    /// Fills the transpose of `pairs` (a counting sort by partner, in entry order).
    #[cfg(feature = "parallel")]
    fn transpose(&mut self) {
        let n = self.offsets.len().saturating_sub(1);
        self.partner_offsets.clear();
        self.partner_offsets.resize(n + 1, 0);
        for &j in &self.pairs {
            self.partner_offsets[j as usize + 1] += 1;
        }
        for j in 0..n {
            self.partner_offsets[j + 1] += self.partner_offsets[j];
        }
        self.partners.resize(self.pairs.len(), 0);
        // `count` is free scratch here: the fill pointer of each partner.
        self.count.clear();
        self.count.extend_from_slice(&self.partner_offsets[..n]);
        for (entry, &j) in self.pairs.iter().enumerate() {
            self.partners[self.count[j as usize]] = entry as u32;
            self.count[j as usize] += 1;
        }
    }

    /// The number of listed pairs (candidates within `cutoff + skin` at the last build).
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// Whether no pair is listed.
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// The entries `offsets[i]..offsets[i + 1]` of bead `i`'s partners `j > i`.
    #[inline]
    pub(crate) fn entries(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i]..self.offsets[i + 1]
    }

    /// The partner `j` of entry `entry`.
    #[inline]
    pub(crate) fn partner(&self, entry: usize) -> usize {
        self.pairs[entry] as usize
    }

    /// The entries naming bead `j` as the partner, increasing (so in bead order of the other).
    #[cfg(feature = "parallel")]
    #[inline]
    pub(crate) fn entries_naming(&self, j: usize) -> &[u32] {
        &self.partners[self.partner_offsets[j]..self.partner_offsets[j + 1]]
    }

    /// Calls `f(i, j, r_i - r_j, r^2)` once for every pair `i < j` closer than the cut-off, in
    /// bead order, after [`VerletList::update`] with the same positions.
    #[inline]
    pub fn for_each_pair(
        &self,
        pos: &[Vector3<f64>],
        simbox: &SimBox,
        mut f: impl FnMut(usize, usize, Vector3<f64>, f64),
    ) {
        let rc2 = self.cutoff * self.cutoff;
        for i in 0..self.offsets.len().saturating_sub(1) {
            for e in self.entries(i) {
                let j = self.partner(e);
                if let Some((r, r2)) = close(simbox, &pos[i], &pos[j], rc2) {
                    f(i, j, r, r2);
                }
            }
        }
    }
}
