//! Beads shared over ranks: each rank owns the beads of its brick of the fluid
//! ([`crate::ranks::Ranks::brick`]) and holds, besides them, ghosts: copies of the beads of
//! other ranks that its own beads' forces and its nodes' deposits need.
//!
//! - **Ownership.** A bead belongs to the rank owning the node `floor(R / a)` at the last
//!   distribution (so a bead exactly on a brick face belongs to the brick above it, and a bead is
//!   never owned twice). The beads are distributed again, migrating to their new owners, when any
//!   bead of the box has moved by more than half the skin since: exactly when one process
//!   rebuilds its neighbour list ([`super::VerletList::update`]), so the lists of every rank hold
//!   the one process's pairs for their own beads, in its order.
//! - **Ghosts.** A rank holds every bead within `max(cut-off + skin, 3a / 2 + skin / 2)` of its
//!   brick at the distribution, and the bond partners of its own beads: the pairs its own beads
//!   may meet before the next distribution, and every bead whose cell may touch its nodes before
//!   then, which was there since the start of that LB step (a bead moves less than `a / 2` in one
//!   LB step, `crate::lattice::Fluid::gather_probe`). Their positions and velocities come from
//!   their owners after every drift, their forces after every force evaluation.
//! - **Bit for bit.** Every rank holds its beads and ghosts in id order, the one process's order,
//!   so each own bead's pair and bond forces are summed in the one process's order. A rank
//!   couples its ghosts too: the coupling of a bead whose cell reaches across a brick face is
//!   worked out by every rank whose nodes it touches, from the same state and the same random
//!   numbers (keyed by bead id and step), and each rank keeps the deposits into its own nodes. So
//!   every node receives the one process's impulses in the one process's order, and the momentum
//!   a bead gives the fluid is exactly what it loses, with no message and whatever the
//!   coupling ([`crate::coupling::Coupling`], a user's included). Sums over beads (the potential
//!   energy, the wall potentials' forces) are gathered and taken in id order.

use nalgebra::Vector3;

use super::forces::WALL_KEY;
use super::store::Bead;
use super::{BondPotential, ForceField, PairPotential, Particles, Shares, SimBox, Topology, VerletList};
use crate::error::{Error, Result};
use crate::ranks::{Ranks, brick_on, owner_on};

/// Bytes of a bead on the wire: id, type, mass, position, image, velocity, force, position at the
/// last distribution.
const BEAD_BYTES: usize = 8 + 4 + 8 + 24 + 12 + 24 + 24 + 24;

/// The tag of the ghosts' messages (the fluid's halo, tagged by direction, is done by then).
const GHOST_TAG: i32 = 100;

/// Which part of the ghosts' state their owners send ([`Decomposition::refresh`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Part {
    /// Positions and velocities, after a drift.
    Motion,
    /// Forces, after a force evaluation.
    Forces,
}

/// One rank's beads and ghosts ([module documentation](self)).
#[derive(Debug, Clone)]
pub(crate) struct Decomposition {
    ranks: Ranks,
    /// The fluid's nodes and grid of ranks, and the lattice spacing (scene units).
    nodes: [usize; 3],
    grid: [usize; 3],
    spacing: f64,
    /// Each rank's brick (lattice spacings), the ghost reach around it (lattice spacings).
    bricks: Vec<[(f64, f64); 3]>,
    reach: f64,
    /// Squared half skin (scene units): without a neighbour list, how far a bead may move
    /// between two distributions.
    quarter_skin2: f64,
    /// This rank's own beads and its ghosts, in id order.
    local: Particles,
    /// `own[k]`: the index in `local` of the `k`-th own bead.
    own: Vec<usize>,
    /// `owned[i]`: whether bead `i` of `local` is this rank's.
    owned: Vec<bool>,
    /// Per rank: the indices in `local` of the own beads it holds as ghosts, in the order sent,
    /// and of the ghosts it sends this rank, in the order received.
    send: Vec<Vec<usize>>,
    recv: Vec<Vec<usize>>,
    /// The ranks this one sends ghosts to or receives them from (both sides know the sizes
    /// since the distribution), their messages' tags, and the messages (kept between steps).
    partners: Vec<usize>,
    tags: Vec<(i32, i32)>,
    out: Vec<Vec<u8>>,
    got: Vec<Vec<u8>>,
    /// The bonds (indices into the topology) with an own bead at either end, increasing.
    bonds: Vec<usize>,
    /// Own beads' positions at the last distribution.
    reference: Vec<Vector3<f64>>,
    /// The beads must be distributed again before the next force evaluation (after a failed
    /// step was undone).
    stale: bool,
    /// The beads of the box.
    total: usize,
    /// What the own beads added to the sums over beads at the last force evaluation.
    shares: Shares,
    /// Seconds spent in the ghosts' messages, the reductions that time the distributions, and
    /// the distributions.
    comm: f64,
}

impl Decomposition {
    /// The beads of `ranks` sharing a fluid of `nodes` nodes on `grid` with spacing `spacing`
    /// (scene units), with a pair cut-off `cutoff` and skin `skin` (zero cut-off without pair
    /// potentials: the skin then only times the distributions). No beads yet
    /// ([`Decomposition::distribute`]).
    pub(crate) fn new(ranks: Ranks, nodes: [usize; 3], grid: [usize; 3], spacing: f64, cutoff: f64, skin: f64) -> Self {
        let bricks = (0..grid[1] * grid[2])
            .map(|r| brick_on(nodes, grid, r).map(|range| (range.start as f64, range.end as f64)))
            .collect();
        // The cell's spacing and half a spacing more, what a bead may move in one LB step
        // (`Fluid::gather_probe`): a bead a rank couples was there from the LB step's start. A
        // margin of round-off: a ghost too many costs nothing.
        let reach = (cutoff + skin).max(1.5 * spacing + 0.5 * skin) / spacing * (1.0 + 1e-9) + 1e-9;
        Decomposition {
            ranks,
            nodes,
            grid,
            spacing,
            bricks,
            reach,
            quarter_skin2: 0.25 * skin * skin,
            local: Particles::new(super::SimBox::cubic(1.0).expect("a unit box")),
            own: vec![],
            owned: vec![],
            send: vec![],
            recv: vec![],
            partners: vec![],
            tags: vec![],
            out: vec![],
            got: vec![],
            bonds: vec![],
            reference: vec![],
            stale: false,
            total: 0,
            shares: Shares::default(),
            comm: 0.0,
        }
    }

    /// The beads this rank holds: its own and its ghosts, in id order.
    pub(crate) fn local(&self) -> &Particles {
        &self.local
    }

    /// The same, to compute forces on.
    pub(crate) fn local_mut(&mut self) -> &mut Particles {
        &mut self.local
    }

    /// The ranks.
    pub(crate) fn ranks(&self) -> &Ranks {
        &self.ranks
    }

    /// The number of beads in the box (all ranks').
    pub(crate) fn total(&self) -> usize {
        self.total
    }

    /// Whether the beads wait for a distribution ([`Decomposition::mark_stale`]).
    pub(crate) fn is_stale(&self) -> bool {
        self.stale
    }

    /// Refuses an own store that no longer holds this rank's beads (beads added or removed
    /// through [`crate::system::System::particles_mut`] on ranks).
    pub(crate) fn check_own(&self, own: &Particles) -> Result<()> {
        if own.len() == self.own.len() {
            return Ok(());
        }
        Err(Error::invalid(
            "beads of a rank",
            format!("{} where {} were distributed", own.len(), self.own.len()),
            "the beads a system was built with: on ranks, add and remove beads before SystemBuilder::build",
        ))
    }

    /// [`ForceField::compute_shared`] on this rank's beads and ghosts.
    pub(crate) fn compute<P: PairPotential, B: BondPotential>(
        &mut self,
        ff: &mut ForceField<P, B>,
        step: u64,
    ) -> Result<()> {
        ff.compute_shared(&mut self.local, step, (&self.owned, &self.bonds), &mut self.shares)
    }

    /// The potential energy of the box's beads at the last force evaluation, summed in the one
    /// process's order (a collective call).
    pub(crate) fn potential_energy<P: PairPotential, B: BondPotential>(&self, ff: &ForceField<P, B>) -> f64 {
        let pair = self.gather_sorted(&self.shares.pair);
        let wall = self.gather_sorted(&self.shares.wall);
        let bond = self.gather_sorted(&self.shares.bond);
        ff.energy_of(pair.iter().map(|t| t.1[0]), wall.iter().map(|t| t.1[0]), bond.iter().map(|t| t.1[0]))
    }

    /// The force of each of `walls` wall potentials on the box's beads at the last force
    /// evaluation, summed in the one process's order (a collective call).
    pub(crate) fn wall_forces(&self, walls: usize) -> Vec<Vector3<f64>> {
        let mut totals = vec![Vector3::zeros(); walls];
        for (key, t) in self.gather_sorted(&self.shares.wall) {
            totals[(key >> WALL_KEY) as usize] += Vector3::new(t[1], t[2], t[3]);
        }
        totals
    }

    /// The box's neighbour list as one process holds it: `list` (this rank's) built again for
    /// every bead's position at its last build, gathered in id order (a collective call).
    pub(crate) fn gather_list(&self, list: &VerletList, simbox: &SimBox) -> Result<VerletList> {
        let mine: Vec<(u64, [f64; 3])> =
            self.own.iter().map(|&i| (self.local.ids()[i], list.reference()[i].into())).collect();
        let reference: Vec<Vector3<f64>> = self.gather_sorted(&mine).iter().map(|t| Vector3::from(t.1)).collect();
        list.rebuilt_for(&reference, simbox)
    }

    /// Asks for a distribution before the next force evaluation (the beads were put back to an
    /// earlier state).
    pub(crate) fn mark_stale(&mut self) {
        self.stale = true;
    }

    /// The rank owning a bead at `r` (scene units, folded).
    fn owner(&self, r: &Vector3<f64>) -> usize {
        let coords = std::array::from_fn(|a| ((r[a] / self.spacing).floor().max(0.0) as usize).min(self.nodes[a] - 1));
        owner_on(self.nodes, self.grid, coords)
    }

    /// Whether a bead at `r` (scene units, folded) is within the ghost reach of rank `rank`'s
    /// brick, periodically.
    fn near(&self, rank: usize, r: &Vector3<f64>) -> bool {
        (0..3).all(|a| {
            if self.grid[a] == 1 {
                return true;
            }
            let n = self.nodes[a] as f64;
            let (lo, hi) = self.bricks[rank][a];
            let c = (r[a] / self.spacing - lo).rem_euclid(n);
            c < hi - lo + self.reach || c >= n - self.reach
        })
    }

    /// Whether a distribution is due on this rank alone: without a neighbour list, an own bead
    /// of `own` has moved by more than half the skin since the last one (with a list, the list
    /// says: [`super::VerletList::is_fresh`]).
    pub(crate) fn moved(&self, own: &Particles) -> bool {
        let simbox = own.simbox();
        own.positions()
            .iter()
            .zip(&self.reference)
            .any(|(x, r)| simbox.minimum_image_in_box(x, r).norm_squared() > self.quarter_skin2)
    }

    /// Whether any rank is due (`due` on this one), or the beads were put back: a collective call.
    pub(crate) fn due_anywhere(&mut self, due: bool) -> bool {
        let clock = std::time::Instant::now();
        let due = self.ranks.first_failing(due).is_some() || self.stale;
        self.comm += clock.elapsed().as_secs_f64();
        self.stale = false;
        due
    }

    /// Distributes the beads: `own` holds this rank's beads (every bead, on every rank, where
    /// `everywhere`: a new system or a restore), `reference[i]` the position of `own`'s bead `i`
    /// at the last neighbour-list build, by which the beads are owned and the ghosts chosen. On
    /// return `own` holds this rank's beads and [`Decomposition::local`] them and their ghosts;
    /// returns the reference positions of `local`'s beads. A collective call.
    pub(crate) fn distribute(
        &mut self,
        own: &mut Particles,
        reference: &[Vector3<f64>],
        everywhere: bool,
        topology: &Topology,
    ) -> Vec<Vector3<f64>> {
        let clock = std::time::Instant::now();
        let (count, me) = (self.ranks.count(), self.ranks.rank());
        // 1. Every bead to its owner.
        let mut mine: Vec<(Bead, Vector3<f64>)> = vec![];
        let mut leaving = vec![vec![]; count];
        for (i, r) in reference.iter().enumerate() {
            match self.owner(r) {
                owner if owner == me => mine.push((own.bead(i), *r)),
                owner if !everywhere => encode(&mut leaving[owner], &own.bead(i), r),
                _ => {}
            }
        }
        if !everywhere {
            for bytes in self.ranks.all_to_all(&leaving) {
                mine.extend(bytes.chunks_exact(BEAD_BYTES).map(decode));
            }
            mine.sort_unstable_by_key(|(b, _)| b.id);
        }
        // 2. Ghosts: what lies within reach of every other brick.
        let mut out = vec![vec![]; count];
        let mut sent: Vec<Vec<usize>> = vec![vec![]; count];
        for (k, (b, r)) in mine.iter().enumerate() {
            for rank in (0..count).filter(|&rank| rank != me && self.near(rank, r)) {
                encode(&mut out[rank], b, r);
                sent[rank].push(k);
            }
        }
        let mut ghosts: Vec<(Bead, Vector3<f64>, usize)> = vec![];
        receive(&mut ghosts, &self.ranks.all_to_all(&out));
        // 3. Bond partners of own beads beyond that reach, asked of every rank.
        let is_mine = |id: u64| mine.binary_search_by_key(&id, |(b, _)| b.id).is_ok();
        let mut ghost_ids: Vec<u64> = ghosts.iter().map(|g| g.0.id).collect();
        ghost_ids.sort_unstable();
        let mut missing: Vec<u64> = vec![];
        for b in topology.bonds() {
            for (a, c) in [(b.i, b.j), (b.j, b.i)] {
                if is_mine(a) && !is_mine(c) && ghost_ids.binary_search(&c).is_err() {
                    missing.push(c);
                }
            }
        }
        missing.sort_unstable();
        missing.dedup();
        if self.ranks.first_failing(!missing.is_empty()).is_some() {
            let asked: Vec<u8> = missing.iter().flat_map(|id| id.to_le_bytes()).collect();
            let mut out = vec![vec![]; count];
            for (rank, bytes) in self.ranks.all_gather(&asked).iter().enumerate() {
                for id in bytes.chunks_exact(8).map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes"))) {
                    if let Ok(k) = mine.binary_search_by_key(&id, |(b, _)| b.id)
                        && rank != me
                    {
                        encode(&mut out[rank], &mine[k].0, &mine[k].1);
                        sent[rank].push(k);
                    }
                }
            }
            receive(&mut ghosts, &self.ranks.all_to_all(&out));
        }
        // 4. Own beads and ghosts merged in id order; who sends what to whom.
        let mut order: Vec<(u64, usize)> = (0..mine.len()).map(|k| (mine[k].0.id, k)).collect();
        order.extend((0..ghosts.len()).map(|g| (ghosts[g].0.id, mine.len() + g)));
        order.sort_unstable();
        let mut place = vec![0; order.len()];
        order.iter().enumerate().for_each(|(i, &(_, k))| place[k] = i);
        let beads: Vec<Bead> =
            order.iter().map(|&(_, k)| if k < mine.len() { mine[k].0 } else { ghosts[k - mine.len()].0 }).collect();
        let local_reference: Vec<Vector3<f64>> =
            order.iter().map(|&(_, k)| if k < mine.len() { mine[k].1 } else { ghosts[k - mine.len()].1 }).collect();
        if everywhere {
            self.total = own.len();
        }
        self.local = own.clone();
        self.local.set_beads(&beads, own.ids_given());
        self.own = (0..mine.len()).map(|k| place[k]).collect();
        self.owned = vec![false; beads.len()];
        self.own.iter().for_each(|&i| self.owned[i] = true);
        self.send = sent.iter().map(|ks| ks.iter().map(|&k| place[k]).collect()).collect();
        // Ghosts arrived from each rank in the order it sent them (the reach, then the asked
        // partners), which is the order it sends them again.
        self.recv = vec![vec![]; count];
        for (g, ghost) in ghosts.iter().enumerate() {
            self.recv[ghost.2].push(place[mine.len() + g]);
        }
        self.partners = (0..count).filter(|&r| !self.send[r].is_empty() || !self.recv[r].is_empty()).collect();
        self.tags = vec![(GHOST_TAG, GHOST_TAG); self.partners.len()];
        self.out.resize(self.partners.len(), vec![]);
        self.got.resize(self.partners.len(), vec![]);
        let own_beads: Vec<Bead> = mine.iter().map(|(b, _)| *b).collect();
        own.set_beads(&own_beads, own.ids_given());
        self.reference = mine.iter().map(|(b, _)| b.pos).collect();
        self.bonds = (0..topology.bonds().len())
            .filter(|&k| {
                let b = &topology.bonds()[k];
                is_mine(b.i) || is_mine(b.j)
            })
            .collect();
        self.comm += clock.elapsed().as_secs_f64();
        local_reference
    }

    /// Seconds this rank spent exchanging beads: the ghosts' messages, the reductions that time
    /// the distributions, and the distributions themselves.
    pub(crate) fn comm_time(&self) -> f64 {
        self.comm
    }

    /// Copies this rank's beads' `part` from `own` into [`Decomposition::local`] (motion) or
    /// takes it from there (forces, just computed), sends each rank's ghosts of them, and
    /// receives this rank's ghosts' (a collective call).
    pub(crate) fn refresh(&mut self, own: &Particles, part: Part) {
        if part == Part::Motion {
            for (k, &i) in self.own.iter().enumerate() {
                self.local.set_position_velocity(i, own.positions()[k], own.velocities()[k]);
            }
        }
        let vectors = |p: &Particles, i: usize| match part {
            Part::Motion => [p.positions()[i], p.velocities()[i]],
            Part::Forces => [p.forces()[i], Vector3::zeros()],
        };
        let width = if part == Part::Motion { 2 } else { 1 };
        for (k, &r) in self.partners.iter().enumerate() {
            let bytes = &mut self.out[k];
            bytes.clear();
            for &i in &self.send[r] {
                vectors(&self.local, i)[..width]
                    .iter()
                    .flat_map(|v| v.iter())
                    .for_each(|x| bytes.extend(x.to_le_bytes()));
            }
            // A spare byte, so that no buffer is empty.
            bytes.push(0);
            self.got[k].resize(self.recv[r].len() * 24 * width + 1, 0);
        }
        let clock = std::time::Instant::now();
        self.ranks.exchange(&self.partners, &self.tags, &self.out, &mut self.got, || {});
        self.comm += clock.elapsed().as_secs_f64();
        for (list, bytes) in self.partners.iter().map(|&r| &self.recv[r]).zip(&self.got) {
            let mut x = bytes.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")));
            let mut vector = || Vector3::from_fn(|_, _| x.next().expect("a ghost's values"));
            for &i in list {
                match part {
                    Part::Motion => {
                        let (r, v) = (vector(), vector());
                        self.local.set_position_velocity(i, r, v);
                    }
                    Part::Forces => self.local.forces_mut()[i] = vector(),
                }
            }
        }
    }

    /// Copies the forces of this rank's beads from [`Decomposition::local`] into `own`.
    pub(crate) fn forces_into(&self, own: &mut Particles) {
        for (k, &i) in self.own.iter().enumerate() {
            own.forces_mut()[k] = self.local.forces()[i];
        }
    }

    /// Every rank's beads, in id order, on every rank (a collective call).
    pub(crate) fn gather(&self, own: &Particles) -> Particles {
        let mut bytes = vec![];
        for i in 0..own.len() {
            encode(&mut bytes, &own.bead(i), &Vector3::zeros());
        }
        let mut all: Vec<Bead> = vec![];
        for got in self.ranks.all_gather(&bytes) {
            all.extend(got.chunks_exact(BEAD_BYTES).map(|c| decode(c).0));
        }
        all.sort_unstable_by_key(|b| b.id);
        let mut whole = own.clone();
        whole.set_beads(&all, own.ids_given());
        whole
    }

    /// `values` (one or more `f64` per key) of every rank, sorted by their `u64` key, on every
    /// rank (a collective call): what a sum in the one process's order runs over.
    pub(crate) fn gather_sorted<const N: usize>(&self, values: &[(u64, [f64; N])]) -> Vec<(u64, [f64; N])> {
        let mut bytes = Vec::with_capacity(values.len() * 8 * (N + 1));
        for (key, v) in values {
            bytes.extend(key.to_le_bytes());
            v.iter().for_each(|x| bytes.extend(x.to_le_bytes()));
        }
        let mut all = vec![];
        for got in self.ranks.all_gather(&bytes) {
            for c in got.chunks_exact(8 * (N + 1)) {
                let word = |k: usize| u64::from_le_bytes(c[8 * k..8 * k + 8].try_into().expect("8 bytes"));
                all.push((word(0), std::array::from_fn(|k| f64::from_bits(word(k + 1)))));
            }
        }
        all.sort_unstable_by_key(|(key, _)| *key);
        all
    }
}

/// Appends to `ghosts` the beads every rank sent (`got[rank]`, records of [`encode`]), each with
/// its reference position and sender.
fn receive(ghosts: &mut Vec<(Bead, Vector3<f64>, usize)>, got: &[Vec<u8>]) {
    for (from, bytes) in got.iter().enumerate() {
        ghosts.extend(bytes.chunks_exact(BEAD_BYTES).map(|c| {
            let (b, r) = decode(c);
            (b, r, from)
        }));
    }
}

/// Appends bead `b` with its reference position `r` to `bytes`.
fn encode(bytes: &mut Vec<u8>, b: &Bead, r: &Vector3<f64>) {
    bytes.extend(b.id.to_le_bytes());
    bytes.extend(b.kind.to_le_bytes());
    bytes.extend(b.mass.to_le_bytes());
    b.pos.iter().for_each(|x| bytes.extend(x.to_le_bytes()));
    b.image.iter().for_each(|x| bytes.extend(x.to_le_bytes()));
    for v in [&b.vel, &b.force, r] {
        v.iter().for_each(|x| bytes.extend(x.to_le_bytes()));
    }
}

/// The bead and reference position of one record of [`encode`].
fn decode(c: &[u8]) -> (Bead, Vector3<f64>) {
    let word = |at: usize| u64::from_le_bytes(c[at..at + 8].try_into().expect("8 bytes"));
    let f = |at: usize| f64::from_bits(word(at));
    let vector = |at: usize| Vector3::new(f(at), f(at + 8), f(at + 16));
    let int = |at: usize| i32::from_le_bytes(c[at..at + 4].try_into().expect("4 bytes"));
    let bead = Bead {
        id: word(0),
        kind: u32::from_le_bytes(c[8..12].try_into().expect("4 bytes")),
        mass: f(12),
        pos: vector(20),
        image: [int(44), int(48), int(52)],
        vel: vector(56),
        force: vector(80),
    };
    (bead, vector(104))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Uniform};

    /// On uneven grids (one-row shares included), every pair of beads within cut-off + skin is
    /// held by the owner of either, and every bead whose cell, after it moved by up to half
    /// the skin and half a spacing, touches a rank's node is held by that rank: the ghosts the
    /// forces and the deposits need are there.
    #[test]
    fn ghosts_cover_pairs_and_cells() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
        let unit = Uniform::new(0.0, 1.0).unwrap();
        for (nodes, grid, spacing) in
            [([6, 10, 7], [1, 2, 3], 1.0), ([4, 5, 9], [1, 5, 1], 0.8), ([5, 6, 6], [1, 3, 2], 1.3)]
        {
            let (cutoff, skin) = (1.12, 0.4);
            let d = Decomposition::new(Ranks::single(), nodes, grid, spacing, cutoff, skin);
            let simbox = SimBox::new(nodes.map(|n| n as f64 * spacing)).unwrap();
            let l = simbox.length();
            let beads: Vec<Vector3<f64>> =
                (0..400).map(|_| Vector3::from_fn(|a, _| unit.sample(&mut rng) * l[a])).collect();
            let holds = |rank: usize, r: &Vector3<f64>| d.owner(r) == rank || d.near(rank, r);
            for a in &beads {
                for b in &beads {
                    if simbox.minimum_image_in_box(a, b).norm() < cutoff + skin {
                        assert!(holds(d.owner(a), b), "{a:?} {b:?} on grid {grid:?}");
                    }
                }
                let far = (skin / 2.0 + spacing / 2.0) / 3f64.sqrt();
                let moved = simbox.wrap(a + Vector3::from_fn(|_, _| (unit.sample(&mut rng) * 2.0 - 1.0) * far)).0;
                for k in 0..8 {
                    let corner: [usize; 3] = std::array::from_fn(|x| {
                        ((moved[x] / spacing).floor() as usize + ((k >> x) & 1)).rem_euclid(nodes[x])
                    });
                    assert!(holds(owner_on(nodes, grid, corner), a), "{a:?} -> {moved:?} on grid {grid:?}");
                }
            }
        }
    }

    /// A bead goes over the wire and back unchanged.
    #[test]
    fn a_bead_record_round_trips() {
        let bead = Bead {
            id: 1 << 40,
            kind: 3,
            mass: 2.5,
            pos: Vector3::new(0.1, -0.0, 7.0),
            image: [-2, 0, i32::MAX],
            vel: Vector3::new(1e-300, f64::MAX, -3.0),
            force: Vector3::new(4.0, 5.0, 6.0),
        };
        let mut bytes = vec![];
        encode(&mut bytes, &bead, &Vector3::new(9.0, 8.0, 7.0));
        assert_eq!(bytes.len(), BEAD_BYTES);
        assert_eq!(decode(&bytes), (bead, Vector3::new(9.0, 8.0, 7.0)));
    }
}
