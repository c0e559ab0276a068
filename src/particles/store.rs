//! [`Particles`]: beads as a structure of arrays.

use nalgebra::Vector3;

use super::SimBox;
use crate::error::{Error, Result, check_positive};

/// Box lengths a bead may start from the box: its image counts are `i32`.
const IMAGES: f64 = 2_147_483_648.0;

/// Bead ids to indices ([`Particles::index_of`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct IdMap<'a> {
    /// `index[id]`, one entry per id ever given ([`Particles`]).
    index: &'a [usize],
    /// Beads now.
    len: usize,
}

impl IdMap<'_> {
    /// The number of beads, if every id is its index (no bead was removed: as many ids were
    /// given as there are beads).
    #[inline(always)]
    pub(crate) fn identity(&self) -> Option<u64> {
        (self.index.len() == self.len).then_some(self.len as u64)
    }
    /// The index of the bead of id `id`, if it is there.
    #[inline(always)]
    pub(crate) fn index_of(&self, id: u64) -> Option<usize> {
        self.index.get(id as usize).copied().filter(|&i| i != usize::MAX)
    }
}

/// Beads in a periodic box: positions folded into the box with image counters (so the
/// unwrapped trajectory never jumps), velocities, forces, masses and types, one array each.
///
/// A bead has an index (its place in these arrays, which changes when an earlier bead is
/// removed) and an id (`u64`, given in the order beads are added, from 0, and never reused):
/// the id keys every random number the bead draws (its Langevin and FDT noise, AD98 eq. 17),
/// names it in the [`super::Topology`], in errors and in the XYZ output, and stays with it.
///
/// ```
/// use lbmd::particles::{Particles, SimBox};
/// use nalgebra::Vector3;
/// let mut p = Particles::new(SimBox::cubic(5.0).unwrap());
/// let i = p.add(Vector3::new(6.0, 1.0, 1.0), Vector3::zeros(), 1.0, 0).unwrap();
/// assert_eq!(p.positions()[i].x, 1.0);
/// assert_eq!(p.unwrapped(i).x, 6.0);
/// ```
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Particles {
    simbox: SimBox,
    pos: Vec<Vector3<f64>>,
    image: Vec<[i32; 3]>,
    vel: Vec<Vector3<f64>>,
    force: Vec<Vector3<f64>>,
    mass: Vec<f64>,
    kind: Vec<u32>,
    /// `id[i]`: the id of bead `i`.
    id: Vec<u64>,
    /// `index[id]`: the index of the bead of that id, `usize::MAX` once removed (as long as no
    /// bead was removed, every id is its index: `index.len() == pos.len()`).
    index: Vec<usize>,
}

/// One bead's state, id and type: a record of [`Particles`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Bead {
    pub id: u64,
    pub kind: u32,
    pub mass: f64,
    /// Folded position and its image counts.
    pub pos: Vector3<f64>,
    pub image: [i32; 3],
    pub vel: Vector3<f64>,
    pub force: Vector3<f64>,
}

/// Positions, velocities (to change), masses and ids: what a thermostat in a flow reads.
pub(crate) type ThermostatView<'a> = (&'a [Vector3<f64>], &'a mut [Vector3<f64>], &'a [f64], &'a [u64]);

impl Particles {
    /// No beads in `simbox`.
    pub fn new(simbox: SimBox) -> Self {
        Particles {
            simbox,
            pos: vec![],
            image: vec![],
            vel: vec![],
            force: vec![],
            mass: vec![],
            kind: vec![],
            id: vec![],
            index: vec![],
        }
    }

    /// Adds a bead at (unwrapped) position `x` with velocity `v`, mass `m > 0` and type `kind`;
    /// returns its index. Its id is the next one (the number of beads ever added before it).
    pub fn add(&mut self, x: Vector3<f64>, v: Vector3<f64>, m: f64, kind: u32) -> Result<usize> {
        check_positive("bead mass", m)?;
        if !x.iter().chain(v.iter()).all(|c| c.is_finite()) {
            return Err(Error::invalid("bead position/velocity", format!("{x:?} / {v:?}"), "finite values"));
        }
        let l = self.simbox.length();
        if (0..3).any(|a| (x[a] / l[a]).abs() >= IMAGES) {
            return Err(Error::invalid(
                "bead position",
                format!("{x:?}"),
                format!("within 2^31 box lengths of the box (edges {l:?}: the image counts are 32-bit)"),
            ));
        }
        let (folded, image) = self.simbox.wrap(x);
        self.pos.push(folded);
        self.image.push(image);
        self.vel.push(v - self.image_velocity(image));
        self.force.push(Vector3::zeros());
        self.mass.push(m);
        self.kind.push(kind);
        self.id.push(self.index.len() as u64);
        self.index.push(self.pos.len() - 1);
        Ok(self.pos.len() - 1)
    }

    /// Removes bead `i` and returns its id; later beads move down by one index and keep their
    /// ids (and so their noise). Its bonds go with [`super::Topology::remove_bead`]. Refused
    /// for an index past the last bead.
    pub fn remove(&mut self, i: usize) -> Result<u64> {
        self.check_range(i..i + 1)?;
        self.pos.remove(i);
        self.image.remove(i);
        self.vel.remove(i);
        self.force.remove(i);
        self.mass.remove(i);
        self.kind.remove(i);
        let id = self.id.remove(i);
        self.index[id as usize] = usize::MAX;
        for &later in &self.id[i..] {
            self.index[later as usize] -= 1;
        }
        Ok(id)
    }

    /// Bead `i` as one record (what a rank sends when the bead moves to another,
    /// [`crate::particles::decomposition`]).
    pub(crate) fn bead(&self, i: usize) -> Bead {
        Bead {
            id: self.id[i],
            kind: self.kind[i],
            mass: self.mass[i],
            pos: self.pos[i],
            image: self.image[i],
            vel: self.vel[i],
            force: self.force[i],
        }
    }

    /// Replaces the beads by `beads` (in increasing id order) out of `ids` ids given in all: a
    /// rank's share of a box's beads, each keeping its id.
    pub(crate) fn set_beads(&mut self, beads: &[Bead], ids: usize) {
        self.pos.clear();
        self.image.clear();
        self.vel.clear();
        self.force.clear();
        self.mass.clear();
        self.kind.clear();
        self.id.clear();
        self.index.clear();
        self.index.resize(ids, usize::MAX);
        for (i, b) in beads.iter().enumerate() {
            self.pos.push(b.pos);
            self.image.push(b.image);
            self.vel.push(b.vel);
            self.force.push(b.force);
            self.mass.push(b.mass);
            self.kind.push(b.kind);
            self.id.push(b.id);
            self.index[b.id as usize] = i;
        }
    }

    /// How many ids were ever given (the next bead's id).
    pub(crate) fn ids_given(&self) -> usize {
        self.index.len()
    }

    /// Sets bead `i`'s folded position and velocity (a ghost's, from its owner).
    #[inline]
    pub(crate) fn set_position_velocity(&mut self, i: usize, pos: Vector3<f64>, vel: Vector3<f64>) {
        self.pos[i] = pos;
        self.vel[i] = vel;
    }

    /// The beads' ids, by index.
    pub fn ids(&self) -> &[u64] {
        &self.id
    }
    /// The index of the bead of id `id`, if it is there.
    #[inline]
    pub fn index_of(&self, id: u64) -> Option<usize> {
        IdMap { index: &self.index, len: self.pos.len() }.index_of(id)
    }
    /// Positions to read and forces to write with the id -> index map, at once (bond loops).
    pub(crate) fn positions_forces_ids(&mut self) -> (&[Vector3<f64>], &mut [Vector3<f64>], IdMap<'_>) {
        (&self.pos, &mut self.force, IdMap { index: &self.index, len: self.pos.len() })
    }

    /// Positions and ids to read and forces to write, at once (wall potential loops).
    pub(crate) fn positions_ids_forces(&mut self) -> (&[Vector3<f64>], &[u64], &mut [Vector3<f64>]) {
        (&self.pos, &self.id, &mut self.force)
    }

    /// Number of beads.
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
    /// The box.
    pub fn simbox(&self) -> &SimBox {
        &self.simbox
    }
    /// Positions folded into the box.
    pub fn positions(&self) -> &[Vector3<f64>] {
        &self.pos
    }
    /// Image counters: unwrapped = folded + image * L (sheared: plus `image_normal` times the
    /// whole offset along the shear axis).
    pub fn images(&self) -> &[[i32; 3]] {
        &self.image
    }
    /// The unwrapped position of bead `i`.
    pub fn unwrapped(&self, i: usize) -> Vector3<f64> {
        let l = self.simbox.length();
        let mut x = self.pos[i]
            + Vector3::new(
                self.image[i][0] as f64 * l[0],
                self.image[i][1] as f64 * l[1],
                self.image[i][2] as f64 * l[2],
            );
        // In a sheared box each image along the normal is displaced by the offset.
        if let (Some((n, s, ..)), Some(offset)) = (self.simbox.shear_state(), self.simbox.whole_offset()) {
            x[s] += self.image[i][n] as f64 * offset;
        }
        x
    }
    /// The unwrapped positions of beads `range` (a chain in bond order, for
    /// [`crate::observables::polymer`]); refused for a range that is empty or runs past the
    /// last bead.
    pub fn unwrapped_positions(&self, range: std::ops::Range<usize>) -> Result<Vec<Vector3<f64>>> {
        Ok(self.check_range(range)?.map(|i| self.unwrapped(i)).collect())
    }
    /// `range`, refused when empty or past the last bead.
    fn check_range(&self, range: std::ops::Range<usize>) -> Result<std::ops::Range<usize>> {
        if range.is_empty() || range.end > self.len() {
            return Err(Error::invalid(
                "bead range",
                format!("{range:?}"),
                format!("a non-empty range of the {} beads (indices 0..{})", self.len(), self.len()),
            ));
        }
        Ok(range)
    }
    /// Velocities.
    pub fn velocities(&self) -> &[Vector3<f64>] {
        &self.vel
    }
    /// Velocities, to set.
    pub fn velocities_mut(&mut self) -> &mut [Vector3<f64>] {
        &mut self.vel
    }
    /// Forces of the last force evaluation.
    pub fn forces(&self) -> &[Vector3<f64>] {
        &self.force
    }
    /// Forces, for force fields and couplings to add to.
    pub fn forces_mut(&mut self) -> &mut [Vector3<f64>] {
        &mut self.force
    }
    /// Positions and types to read with the forces to write, at once (for force loops).
    pub fn positions_kinds_forces(&mut self) -> (&[Vector3<f64>], &[u32], &mut [Vector3<f64>]) {
        (&self.pos, &self.kind, &mut self.force)
    }
    /// Velocities to change with the masses and ids to read, at once (for thermostats).
    pub fn velocities_masses_ids(&mut self) -> (&mut [Vector3<f64>], &[f64], &[u64]) {
        (&mut self.vel, &self.mass, &self.id)
    }
    /// Positions to read with the velocities to change and the masses and ids (for a
    /// thermostat in a background flow).
    pub(crate) fn positions_velocities_masses_ids(&mut self) -> ThermostatView<'_> {
        (&self.pos, &mut self.vel, &self.mass, &self.id)
    }
    /// `V += F h / m` for every bead (a kick of length `h`).
    pub fn kick(&mut self, h: f64) {
        for ((v, f), m) in self.vel.iter_mut().zip(&self.force).zip(&self.mass) {
            *v += f * (h / m);
        }
    }
    /// Masses.
    pub fn masses(&self) -> &[f64] {
        &self.mass
    }
    /// Types.
    pub fn kinds(&self) -> &[u32] {
        &self.kind
    }

    /// Moves every bead by `v dt` (the drift of velocity Verlet), refolding into the box.
    pub fn drift(&mut self, dt: f64) {
        let l = self.simbox.length();
        for i in 0..self.pos.len() {
            let x = self.pos[i] + self.vel[i] * dt;
            // Most beads stay inside the box in a step: `wrap` would return them unchanged.
            if (0..3).all(|a| x[a] >= 0.0 && x[a] < l[a]) {
                self.pos[i] = x;
                continue;
            }
            let (folded, shift) = self.simbox.wrap(x);
            self.pos[i] = folded;
            for a in 0..3 {
                self.image[i][a] += shift[a];
            }
            // Through a sheared face: into the frame of the box (the image moved).
            let jump = self.image_velocity(shift);
            self.vel[i] -= jump;
        }
    }

    /// Shears their box by Lees-Edwards images `le` at time 0 ([`SimBox::with_lees_edwards`]:
    /// the folded positions stay, and with a zero offset so do the unwrapped ones).
    pub fn shear_box(&mut self, le: crate::lees_edwards::LeesEdwards) -> Result<()> {
        self.simbox = self.simbox.with_lees_edwards(le)?;
        Ok(())
    }

    /// Moves a sheared box's images to time `t` ([`SimBox::set_time`]; the integrator does it
    /// before each drift).
    pub fn set_time(&mut self, t: f64) {
        self.simbox.set_time(t);
    }

    /// The velocity of the image `image` edges away relative to the box: `n_normal velocity`
    /// along the shear axis of a sheared box, zero otherwise.
    fn image_velocity(&self, image: [i32; 3]) -> Vector3<f64> {
        let mut v = Vector3::zeros();
        if let Some((n, s, _, velocity)) = self.simbox.shear_state() {
            v[s] = image[n] as f64 * velocity;
        }
        v
    }

    /// Kinetic energy `sum m v^2 / 2`.
    pub fn kinetic_energy(&self) -> f64 {
        self.vel.iter().zip(&self.mass).map(|(v, m)| 0.5 * m * v.norm_squared()).sum()
    }

    /// Kinetic temperature `2 E_kin / (3 N)` of the stored (full-step) velocities, all 3N
    /// components counted. For beads coupled by the midpoint update use
    /// [`Particles::half_step_temperature`].
    pub fn temperature(&self) -> f64 {
        2.0 * self.kinetic_energy() / (3.0 * self.len() as f64)
    }

    /// The half-step velocity `V + F dt / 2m` of bead `i` after a velocity-Verlet step of `dt`
    /// (forces current): the velocity of the next drift, and the one a friction coupling acts
    /// on. Under the time-centred coupling ([`crate::coupling::Update::Midpoint`]) it is the
    /// velocity that is Maxwell-distributed at the fluid's `kT`; the stored full-step velocity
    /// is the mean of two such half steps and colder by about `1 / (1 + zeta dt / 2m)` (the
    /// on-site against the half-step velocity of Groenbech-Jensen-Farago Langevin integrators).
    pub fn half_step_velocity(&self, i: usize, dt: f64) -> Vector3<f64> {
        self.vel[i] + self.force[i] * (0.5 * dt / self.mass[i])
    }

    /// Kinetic temperature `sum m |V + F dt / 2m|^2 / (3 N)` of the half-step velocities
    /// ([`Particles::half_step_velocity`]): the bead temperature of a scene coupled by
    /// [`crate::coupling::Update::Midpoint`]; [`Particles::temperature`] there reads low.
    pub fn half_step_temperature(&self, dt: f64) -> f64 {
        let twice_kinetic: f64 =
            (0..self.len()).map(|i| self.mass[i] * self.half_step_velocity(i, dt).norm_squared()).sum();
        twice_kinetic / (3.0 * self.len() as f64)
    }

    /// A fingerprint of the beads' state: a 64-bit hash (FNV-1a) of every position, velocity
    /// and force, bit for bit, in bead order. Two runs with the same fingerprint (and the same
    /// [`crate::lattice::Fluid::fingerprint`]) are in the same state.
    pub fn fingerprint(&self) -> u64 {
        let mut h = crate::rng::Fnv::default();
        for v in self.pos.iter().chain(&self.vel).chain(&self.force) {
            v.iter().for_each(|x| h.add(x.to_bits()));
        }
        h.0
    }

    /// Total momentum `sum m v`.
    pub fn total_momentum(&self) -> Vector3<f64> {
        self.vel.iter().zip(&self.mass).map(|(v, m)| v * *m).sum()
    }

    /// Centre of mass of beads `range` (unwrapped, mass-weighted): it moves continuously across
    /// the periodic boundary. Refused for an empty range or one past the last bead.
    pub fn center_of_mass(&self, range: std::ops::Range<usize>) -> Result<Vector3<f64>> {
        let range = self.check_range(range)?;
        let mass: f64 = self.mass[range.clone()].iter().sum();
        Ok(range.map(|i| self.unwrapped(i) * self.mass[i]).sum::<Vector3<f64>>() / mass)
    }

    /// End-to-end vector `r_last - r_first` of beads `first..=last` (unwrapped). Refused for
    /// `last < first` or past the last bead.
    pub fn end_to_end(&self, first: usize, last: usize) -> Result<Vector3<f64>> {
        self.check_range(first..last.saturating_add(1))?;
        Ok(self.unwrapped(last) - self.unwrapped(first))
    }

    /// Mean square displacement of all beads from `reference` (unwrapped positions taken
    /// earlier with [`Particles::unwrapped`]): unaffected by periodic folding. Refused unless
    /// `reference` has one position per bead (and there are beads).
    pub fn mean_square_displacement(&self, reference: &[Vector3<f64>]) -> Result<f64> {
        if reference.len() != self.len() || self.is_empty() {
            return Err(Error::invalid(
                "reference positions",
                format!("{} positions", reference.len()),
                format!("one per bead: {} (at least one)", self.len()),
            ));
        }
        let sum: f64 = (0..self.len()).map(|i| (self.unwrapped(i) - reference[i]).norm_squared()).sum();
        Ok(sum / self.len() as f64)
    }
}
