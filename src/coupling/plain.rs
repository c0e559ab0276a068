//! [`PlainFriction`]: AD98 eqs. 9-10.

use nalgebra::Vector3;

use super::interpolation::Cell;
use super::stability::friction_limits;
use super::temperature::{self, BeadTemperature};
use super::{Coupling, CouplingContext, Crowd, Deposit, FrictionCoupling, Spreading, SubStep, Update};
use crate::error::{Error, Result, check_positive, significant};
use crate::execution::Limits;
use crate::lattice::{Fluid, FluidParams, Lattice};
use crate::particles::Particles;
use crate::units::Units;

/// `F = -zeta [V - u(R)]` (eq. 9) with `u` interpolated trilinearly, and the reaction `-F`
/// given to the fluid (eq. 10) by a [`Spreading`]: by default onto the same 8 nodes with the
/// same weights (so the exchanged power `-zeta |V - u|^2` is never positive), or by AD98's
/// population pairs (eq. 11). Breaks fluctuation-dissipation in a thermal fluid (AD98 Fig. 2);
/// use [`super::FdtFriction`] there.
///
/// ```
/// use lbmd::coupling::PlainFriction;
/// assert!(PlainFriction::new(0.1).is_ok());
/// assert!(PlainFriction::new(-1.0).is_err());
/// ```
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PlainFriction {
    friction: Friction,
}

/// What both built-in frictions are made of: the bare friction `zeta` (scene units), how the
/// reaction reaches the fluid, the time discretisation, and the drag's scratch; the FDT friction
/// adds its random force to it.
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(super) struct Friction {
    pub(super) zeta: f64,
    pub(super) spreading: Spreading,
    pub(super) update: Update,
    /// Scratch: each bead's force and cell of the current sub-step.
    #[cfg_attr(feature = "serde", serde(skip))]
    forces: Forces,
    #[cfg_attr(feature = "serde", serde(skip))]
    within: WithinStep,
}

/// A bead's unit random force, `(beads, index) -> f` ([`Friction::couple`]).
type UnitRandomForce = fn(&Particles, usize) -> Vector3<f64>;

impl Friction {
    /// Bare friction `zeta > 0`, trilinear spreading, the explicit update.
    pub(super) fn new(zeta: f64) -> Result<Self> {
        Ok(Friction {
            zeta: check_positive("friction zeta", zeta)?,
            spreading: Spreading::default(),
            update: Update::default(),
            forces: Forces::default(),
            within: WithinStep::default(),
        })
    }
    /// The same with `spreading`.
    pub(super) fn with_spreading(self, spreading: Spreading) -> Self {
        Friction { spreading, ..self }
    }
    /// The same with `update`.
    pub(super) fn with_update(self, update: Update) -> Self {
        Friction { update, ..self }
    }
    /// The same with bare friction `zeta > 0`.
    pub(super) fn with_zeta(&self, zeta: f64) -> Result<Self> {
        Ok(Friction { zeta: check_positive("friction zeta", zeta)?, ..self.clone() })
    }
    /// The bead temperature by linear response (`src/coupling/temperature.rs`), with the random
    /// force or without.
    pub(super) fn bead_temperature<L: Lattice>(
        &self,
        fluid: &FluidParams,
        (mass, substeps): (f64, u32),
        points: usize,
        random_force: bool,
    ) -> Result<BeadTemperature> {
        temperature::bead_temperature::<L>(
            fluid,
            (self.zeta, self.spreading, self.update),
            random_force,
            (mass, substeps),
            points,
        )
    }
    /// One MD sub-step: every bead's drag (eq. 9), plus `amplitude` times `noise(i)`, the unit
    /// random force of bead `i`, when there is one (eq. 17); the reaction owed to the fluid
    /// (eqs. 10, 20).
    pub(super) fn couple<L: Lattice>(
        &mut self,
        (fluid, p, deposit): (&Fluid<L>, &mut Particles, &mut Deposit),
        step: SubStep,
        random: Option<(f64, impl Fn(&Particles, usize) -> Vector3<f64> + Sync + Send)>,
    ) {
        let (zeta, update) = (self.zeta, self.update);
        let beads: &Particles = p;
        let (order, fresh, scratch) = self.within.at(fluid, p, &step);
        for_each_bead(fluid, order, fresh, scratch, &mut self.forces, |i, bead| {
            let (f, cell, divisor) = drag(zeta, update, fluid, beads, i, &step, bead);
            match &random {
                Some((amplitude, noise)) => (f + noise(beads, i) * (amplitude / divisor), cell),
                None => (f, cell),
            }
        });
        self.within.record(update, &self.forces, step.dt);
        exchange(p, deposit, &self.forces, self.spreading, &step);
    }
}

impl PlainFriction {
    /// Bare friction `zeta > 0` (mass per time, in the scene's units: the beads').
    pub fn new(zeta: f64) -> Result<Self> {
        Ok(PlainFriction { friction: Friction::new(zeta)? })
    }
    /// The same, giving the reaction to the fluid by `spreading`.
    #[must_use = "builder methods return the changed value"]
    pub fn with_spreading(self, spreading: Spreading) -> Self {
        PlainFriction { friction: self.friction.with_spreading(spreading) }
    }
    /// The same, with the time discretisation `update`.
    #[must_use = "builder methods return the changed value"]
    pub fn with_update(self, update: Update) -> Self {
        PlainFriction { friction: self.friction.with_update(update) }
    }
    /// The bare friction.
    pub fn zeta(&self) -> f64 {
        self.friction.zeta
    }
}

impl FrictionCoupling for PlainFriction {
    fn zeta(&self) -> f64 {
        self.friction.zeta
    }
    fn with_zeta(&self, zeta: f64) -> Result<Self> {
        Ok(PlainFriction { friction: self.friction.with_zeta(zeta)? })
    }
    fn update(&self) -> Update {
        self.friction.update
    }
    fn largest_friction<L: Lattice>(&self, fluid: &FluidParams, mass: f64, substeps: u32) -> Result<f64> {
        self.friction.largest_friction::<L>(fluid, mass, substeps)
    }
    /// The bead temperature over the fluid's that this friction gives a bead of `mass` in a
    /// thermal `fluid` with all-mode noise (lattice units) with `substeps` MD steps per LB step,
    /// as a run sampled after each LB step sees it, predicted by linear response and averaged
    /// over the cell on `(2 points)^3` positions
    /// (`src/coupling/temperature.rs`): below one, and the more so the smaller `zeta` (AD98 Fig. 2).
    ///
    /// ```
    /// use lbmd::coupling::{FrictionCoupling, PlainFriction};
    /// use lbmd::lattice::{CollisionParams, D3Q18, FluidParams, Noise};
    /// let fluid = FluidParams::new([5; 3], CollisionParams::new(-1.75))
    ///     .with_density(0.85)
    ///     .with_temperature(1e-5, Noise::AllModes);
    /// let t = PlainFriction::new(0.1).unwrap().bead_temperature_lattice::<D3Q18>(&fluid, 1.0, 1, 1).unwrap();
    /// assert!(t.full_step < 0.9); // the plain friction cools the bead
    /// ```
    fn bead_temperature_lattice<L: Lattice>(
        &self,
        fluid: &FluidParams,
        mass: f64,
        substeps: u32,
        points: usize,
    ) -> Result<BeadTemperature> {
        self.friction.bead_temperature::<L>(fluid, (mass, substeps), points, false)
    }
}

impl Friction {
    /// The largest usable bare friction of the built-in frictions: 0.99 of the explicit
    /// update's stability limit ([`super::friction_limit_lattice`]), or 0.99 of the midpoint
    /// update's range, `zeta dt / m <= MIDPOINT_MAX` (the effective friction has saturated long
    /// before).
    pub(super) fn largest_friction<L: Lattice>(&self, fluid: &FluidParams, mass: f64, substeps: u32) -> Result<f64> {
        match self.update {
            Update::Explicit => {
                Ok(0.99 * super::friction_limit_lattice::<L>(fluid, self.spreading, mass, substeps)?.zeta)
            }
            Update::Midpoint => Ok(0.99 * MIDPOINT_MAX * mass * substeps as f64),
        }
    }
}

/// The friction force `-zeta (V - u(R))` on bead `i` by `update` (scene units), the cell it sits
/// in, and the divisor the random force shares with it (1 for the explicit update). `bead` is
/// the bead's scratch of the current LB step.
fn drag<L: Lattice>(
    zeta: f64,
    update: Update,
    fluid: &Fluid<L>,
    p: &Particles,
    i: usize,
    step: &SubStep,
    bead: &mut BeadScratch,
) -> (Vector3<f64>, Cell, f64) {
    let units = step.units;
    let r: [f64; 3] = units.position_to_lattice(p.positions()[i]).into();
    let mut cell = Cell::of(fluid.domain().whole(), r).across_sheared_face(r, fluid.shear_state());
    // The fluid does not change within an LB step: gather the 8 nodes once per cell visited (a
    // cell across a sheared face every time: its upper side moves with the bead along the face).
    let corner = cell.node([0; 3]);
    if cell.is_sheared() {
        bead.nodes = fluid.sheared_cell_nodes(&cell);
        bead.solid = 0;
        bead.corner = usize::MAX;
    } else if bead.corner != corner {
        bead.nodes = fluid.cell_nodes(cell.lo());
        bead.solid = fluid.solid_corners(&cell);
        bead.corner = corner;
    }
    if bead.solid != 0 {
        cell.near_walls(bead.solid);
    }
    let (mut u, mut s) = (Vector3::zeros(), 0.0);
    for (k, (rho, v)) in bead.nodes.iter().enumerate() {
        let w = cell.corner_weight(k);
        u += Vector3::from(*v) * w;
        // A wall's share moves no fluid: the bead's own impulse reaches it through fluid nodes.
        if bead.solid >> k & 1 == 0 {
            s += w * w / rho;
        }
    }
    // To scene units: u in a / tau, S (an inverse mass) in 1 / mu.
    let s = s / units.mass;
    // The midpoint update reads the fluid as it is after the bead's own impulses of the earlier
    // sub-steps of this LB step (given to its nodes: `-impulse s` at the bead; zero for the
    // explicit update, which does not record them).
    let u = u * (units.a / units.tau) - bead.impulse * s;
    let m = p.masses()[i];
    let v = match update {
        Update::Explicit => p.velocities()[i],
        // The conservative force of this step is already in the bead's force.
        Update::Midpoint => p.velocities()[i] + p.forces()[i] * (0.5 * step.dt / m),
    };
    let divisor = update.divisor(zeta, step.dt, m, s);
    (-(v - u) * (zeta / divisor), cell, divisor)
}

/// The coupling force on every bead, its index and the cell it sits in, in the order of
/// [`WithinStep::at`], kept between calls so that the bead loop allocates nothing after the
/// first step.
type Forces = Vec<(usize, Vector3<f64>, Cell)>;

/// The beads in visiting order: `(node at the lower corner of its cell, bead)`, sorted.
type Order = [(usize, usize)];

/// What a friction keeps about one bead within an LB step.
#[derive(Debug, Clone, Copy)]
struct BeadScratch {
    /// The node at the lower corner of the cell whose 8 nodes `nodes` holds (`usize::MAX`: none).
    corner: usize,
    /// Density and observed velocity of the cell's nodes, in the order of [`Cell::corner`] (a
    /// solid node's: the rest density and its wall's velocity).
    nodes: [(f64, [f64; 3]); 8],
    /// Bit `k` set where corner `k` is solid.
    solid: u8,
    /// The impulse the bead has given the fluid (as `-impulse`) in the earlier sub-steps of this
    /// LB step (the midpoint update only).
    impulse: Vector3<f64>,
}

impl Default for BeadScratch {
    fn default() -> Self {
        BeadScratch { corner: usize::MAX, nodes: [(0.0, [0.0; 3]); 8], solid: 0, impulse: Vector3::zeros() }
    }
}

/// Each bead's [`BeadScratch`] for the current LB step. The fluid steps once per `k` MD
/// sub-steps, so within an LB step a bead that stays in its cell reads the same 8 nodes (gathered
/// once), and the midpoint update with `k > 1` reads the fluid's answer to the bead's own
/// impulses of the earlier sub-steps. It starts afresh at every LB step and after a step that
/// went back in time (a state restored by `keep_previous_state` or from a checkpoint), so no
/// checkpoint needs it.
///
/// **Beads in the order of their cells.** At the start of each LB step the beads are sorted by
/// the node at their cell's lower corner (ties by index), and the coupling visits them in that
/// order: neighbouring beads then read and write neighbouring memory, where bead order (a melt's
/// chains after they have mixed) jumps across the lattice at every bead. The order depends only
/// on the positions, so a result does not depend on where a run was restarted.
///
/// **Beads that change within an LB step.** On ranks ([`crate::particles::decomposition`]) a
/// rank's beads and ghosts may change at any sub-step. The scratch then follows each bead by its
/// id, and the order keeps each bead's corner at the LB step's start (a bead new to the rank is
/// placed by its cell now): every bead whose deposits reach the rank's nodes was there from the
/// start of the LB step, so the rank visits them in the one process's order.
#[derive(Debug, Clone, Default)]
struct WithinStep {
    /// The LB step and the last MD step served.
    at: Option<(u64, u64)>,
    /// `(corner node, bead)`, sorted.
    order: Vec<(usize, usize)>,
    /// The scratch of bead `order[k].1` in slot `k`.
    beads: Vec<BeadScratch>,
    /// The beads' ids by index, when last served.
    ids: Vec<u64>,
}

impl WithinStep {
    /// The beads in visiting order, whether their scratch starts afresh (the first sub-step of
    /// an LB step), and the scratch (slot by slot) for MD step `step.md_step` of the fluid's
    /// current LB step.
    fn at<L: Lattice>(
        &mut self,
        fluid: &Fluid<L>,
        p: &Particles,
        step: &SubStep,
    ) -> (&Order, bool, &mut [BeadScratch]) {
        let (lb_step, md_step) = (fluid.steps(), step.md_step);
        let current = self.at.is_some_and(|(lb, md)| lb == lb_step && md < md_step);
        let fresh = !current;
        let corner = |r| Cell::of(fluid.domain().whole(), step.units.position_to_lattice(r).into()).node([0; 3]);
        // Other beads within the LB step (a rank's, on ranks): one compare of the ids per sub-step.
        let changed = !fresh && self.ids != p.ids();
        if changed {
            self.follow(p, corner);
        }
        if fresh {
            self.beads.clear();
            self.beads.resize(p.len(), BeadScratch::default());
            if self.order.len() != p.len() {
                self.order = (0..p.len()).map(|i| (0, i)).collect();
            }
            // Last step's order with this step's cells: nearly sorted, and the sorted result is the
            // same from any start (the keys are unique).
            self.order.iter_mut().for_each(|(node, i)| *node = corner(p.positions()[*i]));
            self.order.sort_unstable();
        }
        if fresh || changed {
            self.ids.clear();
            self.ids.extend_from_slice(p.ids());
        }
        self.at = Some((lb_step, md_step));
        (&self.order, fresh, &mut self.beads)
    }

    /// The order and scratch for beads `p` that replaced those last served within the LB step
    /// (struct documentation): each bead keeps its corner and scratch by id, a new one is
    /// placed by `corner` of its position and starts afresh.
    fn follow(&mut self, p: &Particles, corner: impl Fn(Vector3<f64>) -> usize) {
        let mut kept: Vec<(u64, usize, BeadScratch)> =
            self.order.iter().zip(&self.beads).map(|(&(node, i), b)| (self.ids[i], node, *b)).collect();
        kept.sort_unstable_by_key(|k| k.0);
        let found = |id: u64| kept.binary_search_by_key(&id, |k| k.0).ok().map(|k| &kept[k]);
        self.order.clear();
        self.order.extend(
            p.ids().iter().enumerate().map(|(i, &id)| (found(id).map_or_else(|| corner(p.positions()[i]), |k| k.1), i)),
        );
        self.order.sort_unstable();
        self.beads.clear();
        self.beads
            .extend(self.order.iter().map(|&(_, i)| found(p.ids()[i]).map_or_else(BeadScratch::default, |k| k.2)));
    }
    /// Adds this sub-step's forces times `dt` to the beads' impulses (the midpoint update only).
    fn record(&mut self, update: Update, forces: &Forces, dt: f64) {
        if update == Update::Midpoint {
            self.beads.iter_mut().zip(forces).for_each(|(b, (_, f, _))| b.impulse += f * dt);
        }
    }
}

/// Fewer beads are coupled on the calling thread: a hand-off to the thread pool costs tens of
/// microseconds, the drag of one bead about one.
#[cfg(feature = "parallel")]
const MIN_PARALLEL_BEADS: usize = 128;

/// How many beads ahead the populations of a bead's cell are asked for
/// ([`Fluid::prefetch_cell`]).
const PREFETCH_BEADS: usize = 4;

/// Fills `out` with `(i, force(i, scratch_k))` for every bead `i = order[k].1`, in that order,
/// in parallel with the `parallel` feature (the 8 node-velocity gathers per bead are the
/// coupling's cost; each bead's force depends only on its own state, so the result does not
/// depend on the thread count). At the first sub-step of an LB step (`gather`), when every bead
/// reads its cell's nodes, the cells of the beads a few slots ahead are prefetched.
fn for_each_bead<L: Lattice>(
    fluid: &Fluid<L>,
    order: &Order,
    gather: bool,
    scratch: &mut [BeadScratch],
    out: &mut Forces,
    force: impl Fn(usize, &mut BeadScratch) -> (Vector3<f64>, Cell) + Sync + Send,
) {
    out.clear();
    let each = |(k, (&(_, i), b)): (usize, (&(usize, usize), &mut BeadScratch))| {
        if let Some(&(ahead, _)) = order.get(k + PREFETCH_BEADS).filter(|_| gather) {
            fluid.prefetch_cell(ahead);
        }
        let (f, cell) = force(i, b);
        (i, f, cell)
    };
    #[cfg(feature = "parallel")]
    if crate::parallel::worth_it(scratch.len(), MIN_PARALLEL_BEADS) {
        use rayon::prelude::*;
        let slots = order.par_iter().zip(scratch.par_iter_mut()).enumerate().with_min_len(MIN_PARALLEL_BEADS / 2);
        out.par_extend(slots.map(each));
        return;
    }
    out.extend(order.iter().zip(scratch.iter_mut()).enumerate().map(each));
}

/// Adds each force of `forces` to its bead and owes the fluid `-f dt` around it (in lattice
/// units), by `spreading` (serial, in the order of `forces`).
fn exchange(p: &mut Particles, deposit: &mut Deposit, forces: &Forces, spreading: Spreading, step: &SubStep) {
    for &(i, f, ref cell) in forces {
        p.forces_mut()[i] += f;
        spreading.spread(cell, step.units.impulse_to_lattice(f * -step.dt), deposit);
    }
}

/// What a system's units are called in a message: lattice units when it has no others.
fn units_name(units: &Units) -> &'static str {
    if *units == Units::default() { "lattice units" } else { "scene units" }
}

/// `zeta dt / m` up to which the midpoint update keeps every bead at the fluid's temperature
/// within 2 % (more: a warning; docs/stability.md, "The midpoint update's range").
pub const MIDPOINT_EXACT: f64 = 5.0;
/// `zeta dt / m` above which the midpoint update is refused: free beads run 1.8 % hot at 250, 3.7 %
/// at 500, 12 % at 1000, 31 % at 2500.
pub const MIDPOINT_MAX: f64 = 250.0;

/// The midpoint update's range for the lightest bead of `scene`: a warning past
/// [`MIDPOINT_EXACT`] (beads that share nodes, as a chain's do, exchange their reactions of the
/// same step explicitly, with a gain that saturates at `2 S_ij / (1/m + S_ii)` and heats them),
/// refused past [`MIDPOINT_MAX`] (the bead moves against the stencil its own impulses were left
/// on, and even a free bead heats).
fn check_midpoint(zeta: f64, scene: &CouplingContext) -> Result<()> {
    let label = units_name(&scene.units);
    let dt = scene.units.tau / scene.substeps as f64;
    let lightest = scene.masses.iter().copied().fold(f64::INFINITY, f64::min);
    let x = zeta * dt / lightest;
    if x > MIDPOINT_MAX {
        return Err(Error::invalid(
            "friction zeta",
            format!("{} ({label}; zeta dt / m = {})", significant(zeta), significant(x)),
            format!(
                "zeta dt / m <= {MIDPOINT_MAX} with the midpoint update, zeta <= {} for the lightest bead \
                 (mass {}, dt = {}): beyond it even free beads run hot (3.7 % at 500, 31 % at 2500; docs/stability.md)",
                significant(MIDPOINT_MAX * lightest / dt),
                significant(lightest),
                significant(dt)
            ),
        ));
    }
    if x > MIDPOINT_EXACT {
        log::warn!(
            "midpoint friction update at zeta dt / m = {} (> {MIDPOINT_EXACT}): beads that share nodes, as a \
             chain's do, run hot (a Kremer-Grest chain +2.6 % at 5, +13 % at 50, +18 % at 100 and above); free beads stay \
             within 2 % up to 250 (docs/stability.md)",
            significant(x)
        );
    }
    Ok(())
}

impl Friction {
    /// Refuses a friction past the stability limit of the explicit update for any bead mass of
    /// `scene`, and for its most crowded cell (`k` beads of total mass `M` there: `k zeta` must stay
    /// below the limit of a bead of mass `M`).
    pub(super) fn validate<L: Lattice>(&self, scene: &CouplingContext) -> Result<()> {
        let (zeta, spreading, update) = (self.zeta, self.spreading, self.update);
        let (fluid, substeps, units) = (scene.fluid, scene.substeps, scene.units);
        if update == Update::Midpoint {
            return check_midpoint(zeta, scene);
        }
        // The limit is computed in lattice units.
        let zeta = units.friction_to_lattice(zeta);
        let mut distinct: Vec<f64> = scene.masses.iter().map(|&m| units.mass_to_lattice(m)).collect();
        distinct.sort_by(f64::total_cmp);
        distinct.dedup();
        let crowd = Crowd { mass: units.mass_to_lattice(scene.crowd.mass), ..scene.crowd };
        let crowded = crowd.beads > 1;
        if crowded {
            distinct.push(crowd.mass);
        }
        let fresh = Limits::default();
        let limits = friction_limits::<L>(fluid, spreading, &distinct, substeps, scene.limits.unwrap_or(&fresh))?;
        let alone = distinct.len() - crowded as usize;
        let checks = limits
            .iter()
            .enumerate()
            .map(|(i, l)| if i < alone { (distinct[i], 1, *l) } else { (crowd.mass, crowd.beads, *l) });
        for (m, beads, limit) in checks {
            let per_bead = limit.zeta / beads as f64;
            if zeta >= per_bead {
                let [x, y, z] = limit.position;
                let mass = significant(units.mass_from_lattice(m));
                let who = if beads == 1 {
                    format!("for a bead of mass {mass}")
                } else {
                    format!(
                        "for the {beads} beads of total mass {mass} that share a cell at the start (together one bead of friction {beads} zeta)"
                    )
                };
                let label = units_name(&units);
                return Err(Error::invalid(
                    "friction zeta",
                    format!("{} ({label})", significant(self.zeta)),
                    format!(
                        "< {} ({label}; zeta dt / m < {}) {who} with {substeps} MD sub-step(s) per LB step of \
                         {}: the stability limit of the explicit friction update, tightest at cell position \
                         ({x:.3}, {y:.3}, {z:.3}) (lattice units: {} mu/tau against {} mu/tau, mu = {}); {} \
                         {spreading:?}, rho {}, lambda {}. Update::Midpoint has no such limit (its own range is wider: zeta dt / m <= {MIDPOINT_MAX}); a smaller LB time \
                         step lowers zeta tau / mu",
                        significant(units.friction_from_lattice(per_bead)),
                        significant(limit.zeta / (substeps as f64 * m)),
                        significant(units.tau),
                        significant(zeta),
                        significant(per_bead),
                        significant(units.mass),
                        L::NAME,
                        fluid.density,
                        fluid.collision.shear
                    ),
                ));
            }
        }
        Ok(())
    }
}

impl<L: Lattice> Coupling<L> for PlainFriction {
    fn describe(&self) -> String {
        let f = &self.friction;
        format!("PlainFriction {{ zeta: {}, spreading: {:?}, update: {:?} }}", f.zeta, f.spreading, f.update)
    }

    #[cfg(feature = "serde")]
    fn parameter_bytes(&self) -> Vec<u8> {
        postcard::to_stdvec(self).expect("plain data encodes")
    }

    fn couple(&mut self, fluid: &Fluid<L>, p: &mut Particles, deposit: &mut Deposit, step: SubStep) -> Result<()> {
        self.friction.couple((fluid, p, deposit), step, None::<(f64, UnitRandomForce)>);
        Ok(())
    }

    fn validate(&self, scene: &CouplingContext) -> Result<()> {
        self.friction.validate::<L>(scene)
    }
}
