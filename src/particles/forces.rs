//! [`ForceField`]: pair potentials per type pair and bonds -> forces and potential energy.

use super::{Bond, BondPotential, MIN_PARALLEL_BEADS, PairPotential, Particles, SimBox, Topology, VerletList};
use crate::error::{Error, Result};
use crate::shapes::Shape;
use nalgebra::Vector3;

/// Default Verlet skin (sigma): measured fastest for a Kremer-Grest melt, docs/performance.md.
pub const DEFAULT_SKIN: f64 = 0.4;

/// How often each part of the force computation ran: a scene pays only for what it has.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ForceStats {
    /// Pair-force evaluations (zero in a scene without pair potentials: no neighbour search).
    pub pair_loops: u64,
    /// Neighbour-list builds (each one a cell-list pass; zero without pair potentials).
    pub neighbor_builds: u64,
    /// Passes of the bond loop (zero in a scene without bonds).
    pub bond_loops: u64,
}

/// Pair potentials `P` per pair of bead types and bonds with potential `B`.
///
/// ```
/// use lbmd::particles::{Fene, ForceField, LennardJones, Particles, SimBox, Topology};
/// use nalgebra::Vector3;
/// let mut p = Particles::new(SimBox::cubic(10.0).unwrap());
/// p.add(Vector3::new(1.0, 1.0, 1.0), Vector3::zeros(), 1.0, 0).unwrap();
/// p.add(Vector3::new(2.0, 1.0, 1.0), Vector3::zeros(), 1.0, 0).unwrap();
/// let mut ff = ForceField::new(1)
///     .with_pair(0, 0, LennardJones::wca(1.0, 1.0).unwrap())
///     .with_bonds(Topology::linear_chain(0, 2), Fene::kremer_grest());
/// let energy = ff.compute(&mut p, 0).unwrap();
/// assert!(energy > 0.0 && p.forces()[0].x > 0.0); // FENE beats WCA at r = 1: bead 0 pulled to +x
/// ```
#[derive(Clone)]
pub struct ForceField<P, B> {
    n_types: usize,
    pairs: Vec<Option<P>>,
    cutoff: f64,
    topology: Topology,
    bond: Option<B>,
    /// Wall potentials: a shape and the potential of a bead's distance from its surface.
    walls: Vec<(Shape, P)>,
    /// The force each wall potential exerted on the beads in the last computation.
    wall_forces: Vec<Vector3<f64>>,
    skin: f64,
    neighbors: Option<VerletList>,
    /// Per-bead pair energy (scratch of the force loop).
    energy: Vec<f64>,
    /// The force of each neighbour-list entry (scratch of the parallel force loop).
    #[cfg(feature = "parallel")]
    pair_force: Vec<Vector3<f64>>,
    stats: ForceStats,
    /// The first invalid setting, refused by [`ForceField::compute`] (so that the builder
    /// methods stay chainable; `SystemBuilder::build` computes the first forces before step 1).
    invalid: Option<Error>,
}

impl<P: PairPotential, B: BondPotential> ForceField<P, B> {
    /// No interactions between beads of `n_types` types.
    pub fn new(n_types: usize) -> Self {
        ForceField {
            n_types,
            pairs: (0..n_types * n_types).map(|_| None).collect(),
            cutoff: 0.0,
            topology: Topology::new(),
            bond: None,
            walls: vec![],
            wall_forces: vec![],
            skin: DEFAULT_SKIN,
            neighbors: None,
            energy: vec![],
            #[cfg(feature = "parallel")]
            pair_force: vec![],
            stats: ForceStats::default(),
            invalid: None,
        }
    }

    /// Pair potential `p` between types `a` and `b` (both orders). A type outside
    /// `0..n_types` is refused by [`ForceField::compute`].
    #[must_use = "builder methods return the changed value"]
    pub fn with_pair(mut self, a: usize, b: usize, p: P) -> Self
    where
        P: Clone,
    {
        if a >= self.n_types || b >= self.n_types {
            let n = self.n_types;
            self.invalid.get_or_insert(Error::invalid(
                "bead type pair",
                format!("({a}, {b})"),
                format!("types in 0..{n}"),
            ));
            return self;
        }
        self.cutoff = self.cutoff.max(p.cutoff());
        self.pairs[a * self.n_types + b] = Some(p.clone());
        self.pairs[b * self.n_types + a] = Some(p);
        self.neighbors = None;
        self
    }

    /// The Verlet skin (default [`DEFAULT_SKIN`] = 0.4 sigma; 0 rebuilds the neighbour list every step, a plain
    /// cell list). The box must be at least `2 (cut-off + skin)`.
    #[must_use = "builder methods return the changed value"]
    pub fn with_skin(mut self, skin: f64) -> Self {
        if !(skin >= 0.0 && skin.is_finite()) {
            self.invalid.get_or_insert(Error::invalid("Verlet skin", skin, "a finite number >= 0 (sigma)"));
            return self;
        }
        self.skin = skin;
        self.neighbors = None;
        self
    }

    /// Bonds `topology`, each with potential `bond`.
    #[must_use = "builder methods return the changed value"]
    pub fn with_bonds(mut self, topology: Topology, bond: B) -> Self {
        self.topology = topology;
        self.bond = Some(bond);
        self
    }

    /// A wall for the beads: `potential` of a bead's distance `d` from the surface of `shape`
    /// (scene units, the box's frame: shapes are not repeated periodically), acting along the
    /// surface's normal, `F = -U'(d) n` (a WCA wall: `LennardJones::wca(epsilon, sigma)`, which
    /// keeps bead centres about `sigma` from the surface). Runs only for the beads within the
    /// potential's cut-off of the shape. A bead on or inside the surface stops the run with
    /// [`Error::BeadInWall`].
    #[must_use = "builder methods return the changed value"]
    pub fn with_wall(mut self, shape: Shape, potential: P) -> Self {
        if !shape.is_valid() {
            self.invalid.get_or_insert(Error::invalid("wall shape", format!("{shape:?}"), "finite numbers"));
            return self;
        }
        self.walls.push((shape, potential));
        self.wall_forces.push(Vector3::zeros());
        self
    }

    /// The force each wall potential exerted on the beads in the last computation (the walls
    /// received the opposite), in the order added.
    pub fn wall_forces(&self) -> &[Vector3<f64>] {
        &self.wall_forces
    }

    /// The bonds.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// Counters of what ran.
    pub fn stats(&self) -> ForceStats {
        self.stats
    }

    /// Largest pair cut-off (zero without pair potentials).
    pub fn cutoff(&self) -> f64 {
        self.cutoff
    }

    /// The parameters (types, pairs, cut-off, topology, bond, skin) as a checkpoint compares
    /// them: JSON, so that a mismatch can name the field that differs.
    #[cfg(feature = "serde")]
    pub(crate) fn parameter_json(&self) -> String
    where
        P: serde::Serialize,
        B: serde::Serialize,
    {
        #[derive(serde::Serialize)]
        struct Named<'a, P, B> {
            types: usize,
            pairs: &'a [Option<P>],
            cutoff: f64,
            topology: &'a Topology,
            bond: &'a Option<B>,
            walls: &'a [(Shape, P)],
            skin: f64,
        }
        let named = Named {
            types: self.n_types,
            pairs: &self.pairs,
            cutoff: self.cutoff,
            topology: &self.topology,
            bond: &self.bond,
            walls: &self.walls,
            skin: self.skin,
        };
        serde_json::to_string(&named).expect("plain data encodes")
    }

    /// What is carried from one force computation to the next: the neighbour list (its order
    /// fixes the order of the force sums, so a restart that rebuilt it would round differently)
    /// and the loop counters.
    #[cfg(feature = "serde")]
    pub(crate) fn carried(&self) -> (Option<&VerletList>, ForceStats) {
        (self.neighbors.as_ref(), self.stats)
    }

    /// Restores [`ForceField::carried`] for beads in `simbox`.
    #[cfg(feature = "serde")]
    pub(crate) fn set_carried(
        &mut self,
        neighbors: Option<VerletList>,
        stats: ForceStats,
        simbox: &super::SimBox,
    ) -> Result<()> {
        self.neighbors = neighbors
            .map(|mut list| {
                list.restore_bins(simbox)?;
                Ok(list)
            })
            .transpose()?;
        self.stats = stats;
        Ok(())
    }

    /// Refuses, before a run, what the force loops would not see: a bead of a type this field
    /// does not have (also when it has no pair potential), and a bond listed twice (its force
    /// would count twice).
    pub(crate) fn check(&self, particles: &Particles) -> Result<()> {
        self.check_kinds(particles)?;
        let mut pairs: Vec<(u64, u64)> = self.topology.bonds().iter().map(|b| (b.i.min(b.j), b.i.max(b.j))).collect();
        pairs.sort_unstable();
        if let Some(w) = pairs.windows(2).find(|w| w[0] == w[1]) {
            let (i, j) = w[0];
            return Err(Error::invalid("bond", format!("{i}-{j} (bead ids), listed twice"), "each bond once"));
        }
        Ok(())
    }

    /// Refuses a bead of a type this field does not have.
    fn check_kinds(&self, particles: &Particles) -> Result<()> {
        let nt = self.n_types;
        match particles.kinds().iter().find(|&&t| t as usize >= nt) {
            Some(&t) => Err(Error::invalid("bead type", t, format!("0..{nt} (the force field's types)"))),
            None => Ok(()),
        }
    }

    /// The bond that vibrates fastest at its present length, as `(i, j, omega)` (bead ids and
    /// the angular frequency `omega = sqrt(k (1/m_i + 1/m_j))` of its stiffness `k = -dF/dr`,
    /// bond and pair force together, by central differences); `None` without bonds. Velocity
    /// Verlet is linearly stable for `omega dt < 2`.
    pub(crate) fn fastest_bond(&self, particles: &Particles) -> Option<(u64, u64, f64)> {
        let bond = self.bond.as_ref()?;
        let (pos, kinds, masses) = (particles.positions(), particles.kinds(), particles.masses());
        let simbox = particles.simbox();
        let mut fastest: Option<(u64, u64, f64)> = None;
        for b in self.topology.bonds() {
            let (Some(i), Some(j)) = (particles.index_of(b.i), particles.index_of(b.j)) else { continue };
            let pair = self.pairs[kinds[i] as usize * self.n_types + kinds[j] as usize].as_ref();
            let force = |r: f64| {
                let bonded = bond.energy_force(r * r).map_or(f64::NAN, |(_, fr)| fr * r);
                let paired = pair.filter(|p| r < p.cutoff()).map_or(0.0, |p| p.energy_force(r * r).1 * r);
                bonded + paired
            };
            let r = simbox.minimum_image(&pos[i], &pos[j]).norm();
            let h = 1e-6 * r;
            let stiffness = -(force(r + h) - force(r - h)) / (2.0 * h);
            let omega = (stiffness.max(0.0) * (1.0 / masses[i] + 1.0 / masses[j])).sqrt();
            if omega.is_finite() && fastest.is_none_or(|f| omega > f.2) {
                fastest = Some((b.i, b.j, omega));
            }
        }
        fastest
    }

    /// Sets the forces on `particles` (overwriting them) and returns the potential energy.
    /// `step` only labels errors: a bond at or past its range ([`Error::BondBroken`]), a pair
    /// so close that its force is not finite ([`Error::Overlap`]), a box below twice the
    /// cut-off, a bead type without an entry, or an invalid setting of the builder methods.
    pub fn compute(&mut self, particles: &mut Particles, step: u64) -> Result<f64> {
        self.compute_in(particles, step, None)
    }

    /// [`ForceField::compute`] for one rank's share of a box's beads
    /// ([`crate::particles::decomposition`]): `particles` holds its own beads (`owned`) and its
    /// ghosts in id order, `bonds` the bonds with an own bead. Sets the forces of the own beads
    /// (those of ghosts are partial), and leaves in `shares` what they add to the sums over the
    /// box's beads: each own bead's pair energy, its wall potentials' energy and force, and the
    /// energy of each bond whose first bead it is. Errors as `compute`'s.
    pub(crate) fn compute_shared(
        &mut self,
        particles: &mut Particles,
        step: u64,
        (owned, bonds): (&[bool], &[usize]),
        shares: &mut Shares,
    ) -> Result<()> {
        self.compute_in(particles, step, Some(Share { owned, bonds, shares })).map(|_| ())
    }

    /// [`ForceField::compute`] of every bead, or of a rank's share ([`ForceField::compute_shared`]).
    fn compute_in(&mut self, particles: &mut Particles, step: u64, mut share: Option<Share<'_>>) -> Result<f64> {
        if let Some(e) = &self.invalid {
            return Err(e.clone());
        }
        particles.forces_mut().iter_mut().for_each(|f| *f = Vector3::zeros());
        if let Some(s) = share.as_mut() {
            s.shares.pair.clear();
            s.shares.wall.clear();
            s.shares.bond.clear();
        }
        let mut energy = 0.0;
        if self.pairs.iter().any(Option::is_some) {
            energy += self.pair_forces(particles, step)?;
            if let Some(s) = share.as_mut() {
                let ids = particles.ids();
                s.shares.pair.extend((0..ids.len()).filter(|&i| s.owned[i]).map(|i| (ids[i], [self.energy[i]])));
            }
        }
        if !self.walls.is_empty() {
            let terms = share.as_mut().map(|s| (s.owned, &mut s.shares.wall));
            energy += self.wall_potential_forces(particles, step, terms)?;
        }
        if let (Some(bond), false) = (&self.bond, self.topology.is_empty()) {
            self.stats.bond_loops += 1;
            let simbox = *particles.simbox();
            let (pos, forces, ids) = particles.positions_forces_ids();
            let topology = self.topology.bonds();
            let mut bond_energy = 0.0;
            match share {
                // Bonds name bead ids; before any removal they are the indices (no lookup per bond).
                None => {
                    let (all, add) = ((topology.iter().enumerate(), bond), |_: usize, u: f64| bond_energy += u);
                    match ids.identity() {
                        Some(n) => {
                            bond_forces(all, (&simbox, pos, forces), step, |id| (id < n).then_some(id as usize), add)?
                        }
                        None => bond_forces(all, (&simbox, pos, forces), step, |id| ids.index_of(id), add)?,
                    }
                }
                // Each bond's energy counted by the rank of its first bead.
                Some(s) => {
                    let first_here = |k: usize| ids.index_of(topology[k].i).is_some_and(|i| s.owned[i]);
                    let add = |k: usize, u: f64| {
                        if first_here(k) {
                            s.shares.bond.push((k as u64, [u]));
                        }
                    };
                    let mine = (s.bonds.iter().map(|&k| (k, &topology[k])), bond);
                    bond_forces(mine, (&simbox, pos, forces), step, |id| ids.index_of(id), add)?;
                }
            }
            energy += bond_energy;
        }
        Ok(energy)
    }

    /// The potential energy of a box's beads from its terms in the one process's order (pair
    /// energy per bead, wall potentials' energy per wall and bead, bond energy per bond):
    /// [`ForceField::compute`]'s sum, bit for bit.
    pub(crate) fn energy_of(
        &self,
        pair: impl Iterator<Item = f64>,
        wall: impl Iterator<Item = f64>,
        bond: impl Iterator<Item = f64>,
    ) -> f64 {
        let mut energy = 0.0;
        if self.pairs.iter().any(Option::is_some) {
            let per_bead: Vec<f64> = pair.collect();
            energy += per_bead.iter().sum::<f64>();
        }
        if !self.walls.is_empty() {
            energy += wall.fold(0.0, |e, u| e + u);
        }
        if self.bond.is_some() && !self.topology.is_empty() {
            energy += bond.fold(0.0, |e, u| e + u);
        }
        energy
    }

    /// The neighbour list, built for `pos` (the positions at the last build of a rank's share of
    /// the beads, [`crate::particles::decomposition`]) and counting `builds` builds; `count`:
    /// whether this is a build of the box's list (the force statistics count it).
    pub(crate) fn build_list_at(
        &mut self,
        simbox: &SimBox,
        pos: &[Vector3<f64>],
        builds: Option<u64>,
        count: bool,
    ) -> Result<()> {
        if !self.pairs.iter().any(Option::is_some) {
            return Ok(());
        }
        if self.neighbors.is_none() {
            self.neighbors = Some(VerletList::new(simbox, self.cutoff, self.skin)?);
        }
        let Some(list) = self.neighbors.as_mut() else { unreachable!("built above") };
        let before = list.builds();
        list.build(pos, simbox);
        list.set_builds(builds.unwrap_or(before + 1));
        self.stats.neighbor_builds += count as u64;
        Ok(())
    }

    /// Whether the neighbour list is still valid for `pos` (`None` without pair potentials or
    /// before the first build).
    pub(crate) fn list_is_fresh(&self, pos: &[Vector3<f64>], simbox: &SimBox) -> Option<bool> {
        self.neighbors.as_ref().filter(|_| self.pairs.iter().any(Option::is_some)).map(|l| l.is_fresh(pos, simbox))
    }

    /// The neighbour list, if built.
    pub(crate) fn list(&self) -> Option<&VerletList> {
        self.neighbors.as_ref()
    }

    /// The skin of the neighbour list.
    pub(crate) fn skin(&self) -> f64 {
        self.skin
    }

    /// The wall potentials' forces (added) and energy; each wall's total kept for
    /// [`ForceField::wall_forces`].
    /// On a rank's share of the beads (`share`: which are its own, and where their terms go,
    /// [`Shares::wall`]), only the own beads.
    fn wall_potential_forces(
        &mut self,
        particles: &mut Particles,
        step: u64,
        mut share: Option<(&[bool], &mut Vec<WallTerm>)>,
    ) -> Result<f64> {
        let mut energy = 0.0;
        let (pos, ids, forces) = particles.positions_ids_forces();
        let mut inside = None;
        'walls: for (w, (shape, potential)) in self.walls.iter().enumerate() {
            let cutoff = potential.cutoff();
            let mut total = Vector3::zeros();
            for (i, r) in pos.iter().enumerate() {
                if share.as_ref().is_some_and(|(owned, _)| !owned[i]) {
                    continue;
                }
                let d = shape.signed_distance([r.x, r.y, r.z]);
                if d >= cutoff {
                    continue;
                }
                if d <= 0.0 {
                    inside = Some((i, w, d));
                    break 'walls;
                }
                let (u, fr) = potential.energy_force(d * d);
                let n = Vector3::from(shape.normal([r.x, r.y, r.z], 1e-6 * d.max(1e-3)));
                let f = n * (fr * d);
                energy += u;
                forces[i] += f;
                total += f;
                if let Some((_, terms)) = share.as_mut() {
                    terms.push(((w as u64) << WALL_KEY | ids[i], [u, f.x, f.y, f.z]));
                }
            }
            self.wall_forces[w] = total;
        }
        match inside {
            Some((i, wall, distance)) => Err(Error::BeadInWall { step, id: particles.ids()[i], wall, distance }),
            None => Ok(energy),
        }
    }

    /// Pair forces over the half list, each pair evaluated once (Newton's third law). With one
    /// thread a loop over beads and their partners scatters `+F` to `i` and `-F` to `j`. With
    /// more, each bead's pairs are evaluated in parallel into a force per list entry, and each
    /// bead then gathers its force in the scatter's order: first `-F` from every bead `k < i`
    /// that lists it (increasing `k`), then `+F` of its own entries. Both add the same numbers
    /// in the same order, so the forces are bit-identical for any thread count; the energy is
    /// summed per bead and then in bead order, the same way in both.
    #[inline(never)]
    fn pair_forces(&mut self, particles: &mut Particles, step: u64) -> Result<f64> {
        self.check_kinds(particles)?;
        let simbox = *particles.simbox();
        if self.neighbors.is_none() {
            self.neighbors = Some(VerletList::new(&simbox, self.cutoff, self.skin)?);
        }
        let Some(list) = self.neighbors.as_mut() else { unreachable!("built above") };
        self.stats.neighbor_builds += list.update(particles.positions(), &simbox) as u64;
        self.stats.pair_loops += 1;
        let nt = self.n_types;
        let (pos, kinds, forces) = particles.positions_kinds_forces();
        self.energy.resize(pos.len(), 0.0);
        let (list, pairs) = (&*list, &self.pairs);
        let pair = |i: usize, e: usize| pair_force(list, pairs, nt, (pos, kinds, &simbox), i, e);
        let serial = !crate::parallel::worth_it(pos.len(), MIN_PARALLEL_BEADS);
        if serial {
            for i in 0..pos.len() {
                let mut e_i = 0.0;
                for e in list.entries(i) {
                    let (f, u) = pair(i, e);
                    e_i += u;
                    forces[i] += f;
                    forces[list.partner(e)] -= f;
                }
                self.energy[i] = e_i;
            }
        }
        #[cfg(feature = "parallel")]
        if !serial {
            use rayon::prelude::*;
            let per_entry = &mut self.pair_force;
            per_entry.resize(list.len(), Vector3::zeros());
            let out = EntryWriter(per_entry.as_mut_ptr());
            self.energy.par_iter_mut().enumerate().with_min_len(MIN_PARALLEL_BEADS / 2).for_each(|(i, e_i)| {
                *e_i = 0.0;
                for e in list.entries(i) {
                    let (f, u) = pair(i, e);
                    *e_i += u;
                    // SAFETY: entry `e` belongs to bead `i` alone (the list's ranges are disjoint)
                    // and lies within `per_entry`, which outlives the loop.
                    unsafe { out.write(e, f) };
                }
            });
            let per_entry = &self.pair_force;
            forces.par_iter_mut().enumerate().with_min_len(MIN_PARALLEL_BEADS / 2).for_each(|(i, f)| {
                for &e in list.entries_naming(i) {
                    *f -= per_entry[e as usize];
                }
                for e in list.entries(i) {
                    *f += per_entry[e];
                }
            });
        }
        let energy: f64 = self.energy.iter().sum();
        if energy.is_finite() && forces.iter().all(|f| f.iter().all(|c| c.is_finite())) {
            return Ok(energy);
        }
        // Find the offending pair for the message (rare path).
        let mut closest = (0, 0, f64::INFINITY);
        list.for_each_pair(pos, &simbox, |i, j, _, r2| {
            if r2 < closest.2 {
                closest = (i, j, r2);
            }
        });
        let ids = particles.ids();
        Err(Error::Overlap { step, i: ids[closest.0], j: ids[closest.1], distance: closest.2.sqrt() })
    }
}

/// The bond forces (added to `forces`) and their energy, the bonds' beads found by `index` from
/// their ids.
fn bond_forces<'a, B: BondPotential>(
    (bonds, bond): (impl Iterator<Item = (usize, &'a Bond)>, &B),
    (simbox, pos, forces): (&SimBox, &[Vector3<f64>], &mut [Vector3<f64>]),
    step: u64,
    index: impl Fn(u64) -> Option<usize>,
    mut energy: impl FnMut(usize, f64),
) -> Result<()> {
    for (k, b) in bonds {
        let (Some(i), Some(j)) = (index(b.i), index(b.j)) else {
            return Err(Error::invalid(
                "bond",
                format!("{}-{} (bead ids)", b.i, b.j),
                "bonds between beads of the scene (Topology::remove_bead drops a removed bead's)",
            ));
        };
        let r = simbox.minimum_image_in_box(&pos[i], &pos[j]);
        let r2 = r.norm_squared();
        let Some((u, fr)) = bond.energy_force(r2) else {
            return Err(Error::BondBroken { step, bond: k, i: b.i, j: b.j, length: r2.sqrt() });
        };
        energy(k, u);
        let f = r * fr;
        forces[i] += f;
        forces[j] -= f;
    }
    Ok(())
}

/// `(wall << WALL_KEY | id, [energy, force])`: a bead's term of a wall potential ([`Shares::wall`]).
pub(crate) type WallTerm = (u64, [f64; 4]);

/// A rank's share of the beads in a force evaluation: which are its own, the bonds with an own
/// bead, and where the own beads' terms go.
struct Share<'a> {
    owned: &'a [bool],
    bonds: &'a [usize],
    shares: &'a mut Shares,
}

/// Bits of a bead id in a key of [`Shares::wall`] (the wall's index above them).
pub(crate) const WALL_KEY: u32 = 48;

/// What a rank's own beads add to the sums over a box's beads shared over ranks
/// ([`ForceField::compute_shared`]), keyed so that sorting the keys of every rank gives the one
/// process's order of each sum.
#[derive(Debug, Clone, Default)]
pub(crate) struct Shares {
    /// `(id, [pair energy])` of each own bead.
    pub pair: Vec<(u64, [f64; 1])>,
    /// Each own bead's term of each wall potential it is within reach of.
    pub wall: Vec<WallTerm>,
    /// `(bond index, [energy])` of each bond whose first bead is here.
    pub bond: Vec<(u64, [f64; 1])>,
}

/// The force on bead `i` from its list entry `e`, and the pair's energy (zero for both beyond
/// the pair's cut-off or without a potential for the two types); inlined into the pair loops.
#[inline(always)]
fn pair_force<P: PairPotential>(
    list: &VerletList,
    pairs: &[Option<P>],
    n_types: usize,
    (pos, kinds, simbox): (&[Vector3<f64>], &[u32], &super::SimBox),
    i: usize,
    e: usize,
) -> (Vector3<f64>, f64) {
    let j = list.partner(e);
    let r = simbox.minimum_image_in_box(&pos[i], &pos[j]);
    let r2 = r.norm_squared();
    match &pairs[kinds[i] as usize * n_types + kinds[j] as usize] {
        Some(p) if r2 < p.cutoff() * p.cutoff() => {
            let (u, fr) = p.energy_force(r2);
            (r * fr, u)
        }
        _ => (Vector3::zeros(), 0.0),
    }
}

/// Writes the per-entry pair forces from the parallel loop over beads; each entry is written
/// by the one bead that owns it.
#[cfg(feature = "parallel")]
#[derive(Clone, Copy)]
struct EntryWriter(*mut Vector3<f64>);

// SAFETY: the threads write disjoint entries (see `EntryWriter::write`'s callers).
#[cfg(feature = "parallel")]
unsafe impl Send for EntryWriter {}
#[cfg(feature = "parallel")]
unsafe impl Sync for EntryWriter {}

#[cfg(feature = "parallel")]
impl EntryWriter {
    /// # Safety
    /// `e` is in bounds of the buffer and no other thread writes or reads it meanwhile.
    #[inline(always)]
    unsafe fn write(self, e: usize, f: Vector3<f64>) {
        unsafe { self.0.add(e).write(f) }
    }
}
