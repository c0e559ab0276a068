//! Walls: solid nodes and the half-way link bounce-back that makes their surface a no-slip (or
//! moving) wall, with the force on each wall by momentum exchange.
//!
//! The algorithm, its conservation and its force are on [`Wall`].

use super::storage::{Real, Store, load};
use super::{Lattice, SLOTS, layout};
use crate::domain::Domain;
use crate::error::{Error, Result};
use crate::ranks::Ranks;
use crate::shapes::Shape;
use std::ops::Range;

/// A solid region of the fluid's box and the velocity of its surface (lattice units: node
/// `(x, y, z)` at position `(x, y, z)`, velocities in `a / tau`). A node whose position is inside
/// the shape is solid; the wall's surface lies half-way along the links between its solid nodes
/// and their fluid neighbours (a flat wall between node layers `z = 0` and `z = 1` is at
/// `z = 1/2`).
///
/// A link from a fluid node `x` along `c_q` to a solid node is a boundary link. Population `q`
/// leaving `x` meets the wall half-way along the link and comes back to `x` in the next step as
/// population `opp(q)`, shifted by the moving-wall term (Ladd 1994; ESPResSo, lbmpy's `UBB`):
///
/// `f_opp(q)(x, t + 1) = f*_q(x, t) + 2 w_q rho_0 (c_opp(q) . u_w) / c_s^2`,
///
/// with `rho_0` the rest density. In the kernel's AA layout (docs/architecture.md) the step has
/// written `f*_q(x)` where the solid node would read its incoming population `q`, and the solid
/// node's outgoing `opp(q)` where `x` reads its incoming `opp(q)`: bounce-back is the *swap* of
/// these two values, in either phase, after the step. The swap returns to the fluid exactly
/// what it sent (its mass is conserved to round-off, every step, whatever the shape), and gives
/// the solid node its own outgoing population back, so the solid region is a closed lattice of
/// its own: whatever the kernel does there (it steps solid nodes like fluid ones) never reaches
/// the fluid. The moving-wall term goes into the fluid's value and out of the solid's, so the
/// two lattices together keep their mass exactly.
///
/// The fluid's momentum changes at a boundary link by `-(2 f*_q + delta_q) c_q`; the wall
/// receives that ([`super::Fluid::wall_impulse`]), so fluid + walls conserve momentum to round-off.
/// The force is summed per x row of fluid nodes (what was deposited into the row's solid nodes,
/// then its links one by one), the rows of a z plane in y order, then the planes in z order, so
/// that it does not depend on how the box is shared over ranks.
///
/// On a box shared over ranks ([`crate::ranks`]) each rank knows the kinds of its brick and of
/// its ghost layers (every rank applies every wall's shape to them). A link that crosses a face
/// or an edge of a brick has its two values on both ranks once the ghost layers are exchanged
/// (after an even step the outgoing populations are copied into the neighbour's ghost layer,
/// after an odd step what was written into a ghost layer goes back to its owner): each rank
/// swaps every link with an end it owns, and counts the wall force of the links whose fluid node
/// it owns.
///
/// ```
/// use lbmd::lattice::{CollisionParams, D3Q19, Fluid, FluidParams, Wall};
/// use lbmd::shapes::Shape;
/// let mut fluid = Fluid::<D3Q19>::new(FluidParams::new([1, 1, 10], CollisionParams::new(-1.0))).unwrap();
/// // A slit: solid layers z = 0 and z = 9, the walls at z = 0.5 and 8.5.
/// fluid.add_wall(Wall::at_rest(Shape::half_space([0.0, 0.0, 1.0], 0.5))).unwrap();
/// fluid.add_wall(Wall::moving(Shape::half_space([0.0, 0.0, -1.0], -8.5), [0.01, 0.0, 0.0])).unwrap();
/// assert_eq!(fluid.n_fluid_nodes(), 8);
/// assert!(!fluid.domain().periodic()[2]);
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Wall {
    /// Where the solid is (node coordinates).
    pub shape: Shape,
    /// The velocity of its surface, `a / tau` (a translating or sliding wall: Couette flow).
    pub velocity: [f64; 3],
}

impl Wall {
    /// A wall at rest (no slip).
    pub fn at_rest(shape: Shape) -> Self {
        Wall { shape, velocity: [0.0; 3] }
    }
    /// A wall whose surface moves with `velocity` (`a / tau`).
    pub fn moving(shape: Shape, velocity: [f64; 3]) -> Self {
        Wall { shape, velocity }
    }
}

/// What a node is: fluid, or solid and part of a wall.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NodeKind {
    /// A fluid node.
    Fluid,
    /// A solid node of wall `wall` (its index in the order the walls were added).
    Solid {
        /// The wall's index.
        wall: usize,
    },
}

/// Most walls a fluid holds (a node's kind is one byte).
pub const MAX_WALLS: usize = 255;

/// One boundary link: where its two values sit before an even and before an odd step, and the
/// moving-wall term.
#[derive(Debug, Clone, Copy)]
struct Link {
    /// `at[next_even]`: (the fluid node's incoming `opp(q)`, the solid node's incoming `q`).
    at: [(usize, usize); 2],
    /// The velocity `q` of the population leaving the fluid node.
    q: u8,
    /// The wall's index.
    wall: u8,
    /// The box's x row `y + n_y z` of the fluid node where this process owns it (the link's
    /// force is counted there), `None` for a link that only reaches into this rank's nodes from
    /// a ghost layer (swapped here, counted by the fluid node's owner).
    row: Option<u32>,
    /// `2 w_q rho_0 (c_opp(q) . u_w) / c_s^2`.
    delta: f64,
}

/// The walls of a fluid: the kind of every node, the boundary links, and the momentum each wall
/// has received. The links are worked out from the kinds (not stored in a checkpoint).
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct Walls {
    walls: Vec<Wall>,
    /// Per node of this process's arrays (ghost layers included): 0 fluid, `k` solid of wall
    /// `k - 1`.
    kinds: Vec<u8>,
    #[cfg_attr(feature = "serde", serde(skip))]
    links: Vec<Link>,
    /// Fluid nodes of the whole box.
    fluid_nodes: usize,
    /// The box's y rows per plane and x rows, `n_y` and `n_y n_z`.
    ny: usize,
    rows: usize,
    /// Momentum each wall received in the last step (its force, `mu a / tau^2`).
    force: Vec<[f64; 3]>,
    /// Momentum deposited into each wall's solid nodes since the last step, per wall and x row
    /// of the box (`rows * wall + y + n_y z`).
    pending: Vec<[f64; 3]>,
    /// Momentum each wall received since it was added.
    impulse: Vec<[f64; 3]>,
    /// Scratch of [`Walls::bounce`]: per wall and velocity, the population a row's links sent
    /// into it.
    #[cfg_attr(feature = "serde", serde(skip))]
    sent: Vec<[f64; SLOTS]>,
    /// Scratch of [`Walls::bounce`]: per wall and x row, the momentum it received there.
    #[cfg_attr(feature = "serde", serde(skip))]
    by_row: Vec<f64>,
    /// Scratch of [`Walls::account`]: per owned z plane and wall, the running sum of its rows;
    /// then per z plane of the box and wall, the planes' sums (on a shared box).
    #[cfg_attr(feature = "serde", serde(skip))]
    by_plane: [Vec<f64>; 2],
}

impl Walls {
    /// No walls on the nodes of `domain`.
    pub(crate) fn new(domain: &Domain) -> Self {
        Walls {
            walls: Vec::new(),
            kinds: vec![0; domain.len()],
            links: Vec::new(),
            fluid_nodes: domain.whole().len(),
            ny: domain.size()[1],
            rows: domain.size()[1] * domain.size()[2],
            force: Vec::new(),
            pending: Vec::new(),
            impulse: Vec::new(),
            sent: Vec::new(),
            by_row: Vec::new(),
            by_plane: Default::default(),
        }
    }

    /// The box's x row of node `p`.
    #[inline]
    fn row_of(&self, p: [usize; 3]) -> usize {
        p[1] + self.ny * p[2]
    }

    /// These walls over other arrays: the node kinds `kinds` (the whole box's on rank 0 for a
    /// checkpoint, a rank's brick on a restore), the pending deposits of the box's rows of the
    /// brick `owned` (none elsewhere), and no links yet ([`Walls::relink`]).
    pub(crate) fn with_kinds(&self, kinds: Vec<u8>, owned: &[Range<usize>; 3]) -> Self {
        let mut pending = self.pending.clone();
        let (ny, rows) = (self.ny, self.rows);
        let mine = |i: usize| owned[1].contains(&(i % rows % ny)) && owned[2].contains(&(i % rows / ny));
        pending.iter_mut().enumerate().filter(|(i, _)| !mine(*i)).for_each(|(_, p)| *p = [0.0; 3]);
        Walls {
            walls: self.walls.clone(),
            kinds,
            links: Vec::new(),
            fluid_nodes: self.fluid_nodes,
            ny,
            rows,
            force: self.force.clone(),
            pending,
            impulse: self.impulse.clone(),
            sent: Vec::new(),
            by_row: Vec::new(),
            by_plane: Default::default(),
        }
    }

    /// The node kinds, one byte per node of this process's arrays (0 fluid, `k` wall `k - 1`).
    pub(crate) fn kinds(&self) -> &[u8] {
        &self.kinds
    }

    /// Merges every row's pending deposits over the ranks of a shared box (a collective call):
    /// what rank 0 writes into a checkpoint.
    pub(crate) fn merge_pending(&mut self, ranks: &Ranks) {
        let mut flat: Vec<f64> = self.pending.iter().flatten().copied().collect();
        ranks.merge(&mut flat);
        self.pending.iter_mut().flatten().zip(flat).for_each(|(p, v)| *p = v);
    }

    /// Whether there is any wall.
    #[inline]
    pub(crate) fn any(&self) -> bool {
        !self.walls.is_empty()
    }

    /// The walls, in the order added.
    pub(crate) fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// Number of fluid nodes.
    pub(crate) fn fluid_nodes(&self) -> usize {
        self.fluid_nodes
    }

    /// Number of boundary links whose fluid node this process owns.
    pub(crate) fn n_links(&self) -> usize {
        self.links.iter().filter(|l| l.row.is_some()).count()
    }

    /// The kind of node `node`.
    #[inline]
    pub(crate) fn kind(&self, node: usize) -> NodeKind {
        match self.kinds[node] {
            0 => NodeKind::Fluid,
            k => NodeKind::Solid { wall: k as usize - 1 },
        }
    }

    /// The velocity of the wall of solid node `node`, `None` for a fluid node.
    #[inline]
    pub(crate) fn solid_velocity(&self, node: usize) -> Option<[f64; 3]> {
        match self.kinds[node] {
            0 => None,
            k => Some(self.walls[k as usize - 1].velocity),
        }
    }

    /// The momentum wall `wall` received in the last step.
    pub(crate) fn force(&self, wall: usize) -> [f64; 3] {
        self.force[wall]
    }

    /// The momentum wall `wall` received since it was added.
    pub(crate) fn impulse(&self, wall: usize) -> [f64; 3] {
        self.impulse[wall]
    }

    /// Adds wall `wall` on the nodes `solid` picks among the fluid ones (a node already solid
    /// keeps its wall), and works out the boundary links again. Refuses a wall that takes no
    /// node, that leaves no fluid node, or beyond [`MAX_WALLS`]; nothing is changed then.
    /// Returns the nodes it made solid among those this process owns. On a shared box every
    /// rank gives its brick and ghost layers their kinds, and the counts that decide a refusal
    /// are the whole box's (a collective call).
    pub(crate) fn add<L: Lattice>(
        &mut self,
        domain: &Domain,
        ranks: &Ranks,
        wall: Wall,
        rest_density: f64,
        solid: impl Fn([usize; 3]) -> bool,
    ) -> Result<Vec<usize>> {
        if self.walls.len() >= MAX_WALLS {
            return Err(Error::invalid("walls", self.walls.len() + 1, format!("at most {MAX_WALLS} walls per fluid")));
        }
        let taken: Vec<usize> = (0..domain.len()).filter(|&i| self.kinds[i] == 0 && solid(domain.coords(i))).collect();
        let mine: Vec<usize> = taken.iter().copied().filter(|&i| domain.is_owned(i)).collect();
        let mut count = [mine.len() as u64];
        ranks.sum(&mut count);
        let count = count[0] as usize;
        if count == 0 {
            let [nx, ny, nz] = domain.size();
            return Err(Error::invalid(
                "wall shape",
                format!("{:?}", wall.shape),
                format!(
                    "a shape that contains at least one fluid node of the {nx}x{ny}x{nz} grid (node (x, y, z) at \
                     position (x, y, z) a; this one is outside the box or inside the walls already)"
                ),
            ));
        }
        if count == self.fluid_nodes {
            return Err(Error::invalid(
                "wall shape",
                format!("{:?}", wall.shape),
                "a shape that leaves at least one fluid node (this one fills all the fluid that is left)",
            ));
        }
        let k = self.walls.len() as u8 + 1;
        taken.iter().for_each(|&i| self.kinds[i] = k);
        self.fluid_nodes -= count;
        self.walls.push(wall);
        self.force.push([0.0; 3]);
        self.pending.extend(std::iter::repeat_n([0.0; 3], self.rows));
        self.impulse.push([0.0; 3]);
        self.relink::<L>(domain, rest_density);
        Ok(mine)
    }

    /// Works out the boundary links of the current node kinds, and the moving-wall term of each:
    /// every link with an end this process owns, in the order of their fluid nodes (so row by
    /// row), those of its own fluid nodes counted.
    pub(crate) fn relink<L: Lattice>(&mut self, domain: &Domain, rest_density: f64) {
        let grid = domain.grid();
        self.links.clear();
        for x in (0..domain.len()).filter(|&x| self.kinds[x] == 0) {
            let row = domain.is_owned(x).then(|| self.row_of(domain.coords(x)) as u32);
            for q in 1..L::Q {
                let c = L::VELOCITIES[q];
                let s = grid.neighbour(x, c);
                // From a ghost layer only a link into an owned node (the arrays' wrap joins
                // the two ghost layers of an axis, which are not neighbours in the box).
                if self.kinds[s] == 0 || (row.is_none() && !domain.is_owned(s)) {
                    continue;
                }
                let wall = self.kinds[s] - 1;
                let u = self.walls[wall as usize].velocity;
                let c_u: f64 = (0..3).map(|a| -(c[a] as f64) * u[a]).sum();
                let at = [false, true].map(|next_even| {
                    (layout::slot::<L>(grid, x, L::OPPOSITE[q], next_even), layout::slot::<L>(grid, s, q, next_even))
                });
                let delta = 2.0 * L::WEIGHTS[q] * rest_density * c_u / L::CS2;
                self.links.push(Link { at, q: q as u8, wall, row, delta });
            }
        }
    }

    /// Whether the fluid connects across the box edge along each axis (some link between two
    /// fluid nodes crosses it): an axis the walls close is not periodic for the fluid. On a
    /// shared box, the whole box's answer on every rank (a collective call).
    pub(crate) fn periodic<L: Lattice>(&self, domain: &Domain, ranks: &Ranks) -> [bool; 3] {
        let mut across = self.crossing::<L>(domain).map(u64::from);
        ranks.sum(&mut across);
        across.map(|n| n > 0)
    }

    /// Per axis, whether a link between two fluid nodes this process owns, or from one of them
    /// to a ghost layer, crosses the box edge (for the whole box: these kinds over `domain`).
    pub(crate) fn crossing<L: Lattice>(&self, domain: &Domain) -> [bool; 3] {
        let grid = domain.grid();
        let size = domain.size();
        let mut mine = [false; 3];
        for x in domain.owned_nodes().filter(|&x| self.kinds[x] == 0) {
            let p = domain.coords(x);
            for &c in &L::VELOCITIES[1..] {
                for a in 0..3 {
                    let crosses = (p[a] == 0 && c[a] < 0) || (p[a] + 1 == size[a] && c[a] > 0);
                    if crosses && self.kinds[grid.neighbour(x, c)] == 0 {
                        mine[a] = true;
                    }
                }
            }
        }
        mine
    }

    /// Counts momentum `p` given to the solid node `node` (a coupling's deposit) to its wall, in
    /// the node's x row. Returns false for a fluid node.
    #[inline]
    pub(crate) fn absorb(&mut self, domain: &Domain, node: usize, p: [f64; 3]) -> bool {
        match self.kinds[node] {
            0 => false,
            k => {
                let row = self.row_of(domain.coords(node));
                let w = &mut self.pending[self.rows * (k as usize - 1) + row];
                (0..3).for_each(|a| w[a] += p[a]);
                true
            }
        }
    }

    /// Half-way bounce-back after a step, before a step of parity `next_even`: the swap of
    /// every boundary link's two values with the moving-wall term (module docs), and per row
    /// what each wall receives there ([`Walls::account`] sums it).
    pub(crate) fn bounce<L: Lattice>(&mut self, pops: &mut Store, next_even: bool, rest_density: f64) {
        match pops {
            Store::F64(v) => self.bounce_in::<L, f64>(v, next_even, rest_density),
            Store::F32(v) => self.bounce_in::<L, f32>(v, next_even, rest_density),
        }
    }

    /// The momentum each wall received in the step just bounced: its force is, row by row in
    /// y order within each z plane of `domain`, what was deposited into its solid nodes of the
    /// row since the last step plus what the links of the row's fluid nodes gave it, and the
    /// planes in z order (on a shared box the ranks along y carry a plane's sum from one to the
    /// next, and the planes' sums meet on every rank: a collective call; `grid` is the grid of
    /// ranks).
    pub(crate) fn account(&mut self, domain: &Domain, ranks: &Ranks, grid: [usize; 3]) {
        let (walls, rows, ny) = (self.walls.len(), self.rows, self.ny);
        let [_, ys, zs] = domain.owned();
        // Sized here (a restored checkpoint does not carry the scratch); no allocation after the
        // first step.
        let [running, planes] = &mut self.by_plane;
        running.clear();
        running.resize(3 * walls * zs.len(), 0.0);
        let by_row = &self.by_row;
        ranks.carry_along_y(grid, running, |running| {
            for (k, z) in zs.clone().enumerate() {
                for w in 0..walls {
                    let v = &mut running[3 * (walls * k + w)..][..3];
                    for y in ys.clone() {
                        let r = &by_row[3 * (rows * w + y + ny * z)..][..3];
                        (0..3).for_each(|a| v[a] += r[a]);
                    }
                }
            }
        });
        let planes: &[f64] = if domain.is_shared() {
            planes.clear();
            planes.resize(3 * walls * (rows / ny), 0.0);
            if ys.end == ny {
                planes[3 * walls * zs.start..3 * walls * zs.end].copy_from_slice(running);
            }
            ranks.merge(planes);
            planes
        } else {
            running
        };
        for w in 0..walls {
            let f = &mut self.force[w];
            *f = [0.0; 3];
            for v in planes.chunks_exact(3 * walls).map(|p| &p[3 * w..3 * w + 3]) {
                (0..3).for_each(|a| f[a] += v[a]);
            }
            (0..3).for_each(|a| self.impulse[w][a] += f[a]);
        }
    }

    fn bounce_in<L: Lattice, T: Real>(&mut self, pops: &mut [T], next_even: bool, rest_density: f64) {
        let phase = next_even as usize;
        let rows = self.rows;
        // Per wall and row, the deposits, then what the row's links give (sized here: a
        // restored checkpoint does not carry the scratch).
        self.by_row.clear();
        self.by_row.extend(self.pending.iter().flatten());
        self.pending.iter_mut().for_each(|p| *p = [0.0; 3]);
        self.sent.resize(self.walls.len(), [0.0; SLOTS]);
        // What each wall receives along each velocity from one row's links, `sum (2 f*_q +
        // delta)`, turned into a vector once per row.
        let flush = |sent: &mut [[f64; SLOTS]], by_row: &mut [f64], row: usize| {
            for (w, sent) in sent.iter_mut().enumerate() {
                let v = &mut by_row[3 * (rows * w + row)..][..3];
                for (q, s) in sent[..L::Q].iter().enumerate() {
                    let c = L::VELOCITIES[q];
                    (0..3).for_each(|a| v[a] += s * c[a] as f64);
                }
                *sent = [0.0; SLOTS];
            }
        };
        let mut current = None;
        for link in &self.links {
            let (fluid, solid) = link.at[phase];
            let q = link.q as usize;
            let (out, back) = (pops[solid], pops[fluid]);
            // Population q and opp(q) share their rest value: the stored values swap as they
            // are, in either precision.
            let delta = T::of(link.delta);
            pops[fluid] = out + delta;
            pops[solid] = back - delta;
            let Some(row) = link.row else { continue };
            if current != Some(row) {
                if let Some(done) = current {
                    flush(&mut self.sent, &mut self.by_row, done as usize);
                }
                current = Some(row);
            }
            self.sent[link.wall as usize][q] += 2.0 * load(out, L::WEIGHTS[q] * rest_density) + delta.to_f64();
        }
        if let Some(done) = current {
            flush(&mut self.sent, &mut self.by_row, done as usize);
        }
    }
}
