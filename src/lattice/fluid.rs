//! [`Fluid`]: a periodic box of lattice-Boltzmann nodes and its time step.

use super::SLOTS;
use std::marker::PhantomData;

use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;

use super::Lattice;
use super::collision::{CollisionParams, Relaxation, shear_eigenvalue};
use super::equilibrium::equilibrium;
use super::flow_limit::{check_flow, flow_limit_in};
use super::halo::Halo;
use super::layout;
use super::noise::{Noise, Variates, relaxation};
use super::sheared_faces::ShearedFaces;
use super::storage::{Precision, Real, Store, load};
use super::stream_collide::{self, Block, FORCE_BLOCK, PlaneSummary, StepInput};
use super::walls::{NodeKind, Wall, Walls};
use crate::domain::{Domain, join_bricks};
use crate::error::{Error, Result, check_non_negative, check_positive, significant};
use crate::execution::Execution;
use crate::lees_edwards::LeesEdwards;
use crate::ranks::Ranks;
use crate::rng::Fnv;
use crate::units::Units;

/// `sum_i n_i c_i` of one node's populations.
fn momentum<L: Lattice>(p: &L::Populations) -> [f64; 3] {
    let mut j = [0.0; 3];
    for (i, v) in p.as_ref().iter().enumerate() {
        for a in 0..3 {
            j[a] += v * L::VELOCITIES[i][a] as f64;
        }
    }
    j
}

/// Largest relative thermal spread of a population, `sqrt(kT / (c_s^2 rho w_min))`: beyond it
/// populations are negative most of the time and the fluid is no longer a fluid.
pub const MAX_THERMAL_SPREAD: f64 = 0.5;

/// Everything that defines a fluid, in lattice units (`a = tau = mu = 1`).
///
/// ```
/// use lbmd::lattice::{CollisionParams, D3Q19, Fluid, FluidParams, Noise};
/// let p = FluidParams::new([8, 8, 8], CollisionParams::new(-1.0))
///     .with_density(1.0)
///     .with_temperature(1e-4, Noise::AllModes)
///     .with_seed(7);
/// let mut fluid = Fluid::<D3Q19>::new(p).unwrap();
/// fluid.run(10).unwrap();
/// assert!((fluid.total_mass() - 512.0).abs() < 1e-10);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FluidParams {
    /// Nodes along x, y, z (each >= 1; any size, odd ones too).
    pub size: [usize; 3],
    /// Mean density `rho` (mass per node), > 0.
    pub density: f64,
    /// Temperature `k_B T` (energy), >= 0. Zero means no noise, whatever `noise` says.
    pub kt: f64,
    /// Collision eigenvalues.
    pub collision: CollisionParams,
    /// Which modes are thermalised.
    pub noise: Noise,
    /// How the noise's variates are drawn (uniform unless asked; docs/accuracy-cost.md).
    #[cfg_attr(feature = "serde", serde(default))]
    pub variates: Variates,
    /// How the populations are stored (f64 unless asked; docs/accuracy-cost.md).
    #[cfg_attr(feature = "serde", serde(default))]
    pub precision: Precision,
    /// Seed of the noise (and of [`Fluid::thermalize`] when asked for).
    pub seed: u64,
    /// Lees-Edwards faces that shear the box without walls (none: a periodic box at rest).
    #[cfg_attr(feature = "serde", serde(default))]
    pub lees_edwards: Option<LeesEdwards>,
}

impl FluidParams {
    /// A deterministic fluid of density 1.
    pub fn new(size: [usize; 3], collision: CollisionParams) -> Self {
        FluidParams {
            size,
            density: 1.0,
            kt: 0.0,
            collision,
            noise: Noise::None,
            variates: Variates::Uniform,
            precision: Precision::F64,
            seed: 0,
            lees_edwards: None,
        }
    }

    /// From physical parameters: kinematic viscosity `nu`, density `rho` and `kT` in the
    /// user's units, converted with `units`; the shear eigenvalue follows from eq. 3 and must
    /// be in its stable range. The noise model is [`Noise::AllModes`] (change it with
    /// [`FluidParams::with_temperature`]).
    pub fn from_physical(units: &Units, size: [usize; 3], nu: f64, rho: f64, kt: f64) -> Result<Self> {
        let nu_lat = check_positive("kinematic viscosity nu", units.viscosity_to_lattice(nu))?;
        let collision = CollisionParams::new(shear_eigenvalue(nu_lat));
        collision.validate()?;
        Ok(FluidParams::new(size, collision)
            .with_density(units.density_to_lattice(rho))
            .with_temperature(units.energy_to_lattice(kt), Noise::AllModes))
    }

    /// The same with density `rho`.
    #[must_use = "builder methods return the changed value"]
    pub fn with_density(self, rho: f64) -> Self {
        FluidParams { density: rho, ..self }
    }

    /// The same with temperature `kt` and noise model `noise`.
    #[must_use = "builder methods return the changed value"]
    pub fn with_temperature(self, kt: f64, noise: Noise) -> Self {
        FluidParams { kt, noise, ..self }
    }

    /// The same with the noise's variates drawn as `variates`.
    #[must_use = "builder methods return the changed value"]
    pub fn with_variates(self, variates: Variates) -> Self {
        FluidParams { variates, ..self }
    }

    /// The same with the populations stored in `precision` ([`Precision::F32`] halves the
    /// step's memory traffic).
    #[must_use = "builder methods return the changed value"]
    pub fn with_precision(self, precision: Precision) -> Self {
        FluidParams { precision, ..self }
    }

    /// The same with seed `seed`.
    #[must_use = "builder methods return the changed value"]
    pub fn with_seed(self, seed: u64) -> Self {
        FluidParams { seed, ..self }
    }

    /// The same sheared by Lees-Edwards faces ([`crate::lees_edwards`]; lattice units: the
    /// offset in `a`, its time in LB steps). The fluid then refuses walls, a velocity jump
    /// whose half (the flow speed at the faces) passes the collision's stable flow speed, and,
    /// on a box shared over ranks, a shear axis along z (the axis the ranks cut).
    ///
    /// ```
    /// use lbmd::lattice::{CollisionParams, D3Q19, Fluid, FluidParams};
    /// use lbmd::lees_edwards::LeesEdwards;
    /// let p = FluidParams::new([4, 16, 2], CollisionParams::new(-1.0))
    ///     .with_lees_edwards(LeesEdwards::steady(1, 0, 0.02));
    /// let mut fluid = Fluid::<D3Q19>::new(p).unwrap();
    /// fluid.run(2000).unwrap();
    /// // The steady linear profile, shear rate 0.02 / 16, around the box's centre.
    /// let u = |y| fluid.velocity(fluid.node(0, y, 0))[0];
    /// assert!((u(15) - u(0) - 0.02 * 15.0 / 16.0).abs() < 1e-4);
    /// ```
    #[must_use = "builder methods return the changed value"]
    pub fn with_lees_edwards(self, lees_edwards: LeesEdwards) -> Self {
        FluidParams { lees_edwards: Some(lees_edwards), ..self }
    }

    /// Refuses anything outside its valid range: see each field, and
    /// [`max_viscosity`].
    pub fn validate<L: Lattice>(&self) -> Result<()> {
        Domain::new(self.size)?;
        check_positive("density rho", self.density)?;
        check_non_negative("temperature kT", self.kt)?;
        self.collision.validate()?;
        if let Some(le) = &self.lees_edwards {
            le.validate()?;
        }
        let nu = self.collision.shear_viscosity();
        let nu_max = max_viscosity(self.size);
        if nu >= nu_max {
            let longest = self.size.iter().copied().max().unwrap_or(1);
            return Err(Error::invalid(
                "kinematic viscosity nu",
                format!("{} a^2/tau (shear eigenvalue {})", significant(nu), significant(self.collision.shear)),
                format!(
                    "< {} a^2/tau on a grid whose longest axis has {longest} nodes (above it the stress relaxes \
                     slower than the box's longest shear wave decays: the wave oscillates instead, the fluid is \
                     not Newtonian): a longer grid, or a smaller viscosity",
                    significant(nu_max)
                ),
            ));
        }
        let w_min = L::WEIGHTS.iter().copied().fold(f64::INFINITY, f64::min);
        let kt_max = MAX_THERMAL_SPREAD * MAX_THERMAL_SPREAD * L::CS2 * self.density * w_min;
        if self.kt > kt_max {
            return Err(Error::invalid(
                "temperature kT",
                self.kt,
                format!(
                    "kT <= {kt_max:.3e} on {} at rho = {} (thermal spread of a population <= {MAX_THERMAL_SPREAD})",
                    L::NAME,
                    self.density
                ),
            ));
        }
        Ok(())
    }
}

/// The largest kinematic viscosity (lattice units) for which the longest shear wave of a grid
/// of `size` nodes, `k = 2 pi / N` on its longest axis of `N >= 2` nodes, still decays rather
/// than oscillates: `nu < N / (4 pi sqrt 3)`. The lattice's non-equilibrium stress relaxes in
/// `tau_s = nu / c_s^2` (a Maxwell fluid of shear modulus `rho c_s^2`), and a wave of `k` is
/// overdamped (Newtonian) only while `2 c_s k tau_s < 1` (docs/stability.md, measured with the
/// shear_wave program). Infinite for a grid with no axis longer than one node.
pub fn max_viscosity(size: [usize; 3]) -> f64 {
    match size.iter().copied().max() {
        Some(n) if n >= 2 => n as f64 / (4.0 * std::f64::consts::PI * 3f64.sqrt()),
        _ => f64::INFINITY,
    }
}

/// Steps between two checks of a forced fluid's mean flow against its stable flow speed.
const FLOW_CHECK_EVERY: u64 = 256;

/// A periodic lattice-Boltzmann fluid on lattice `L` (AD98 eqs. 1-7).
///
/// One array of populations stepped in place by a fused stream-and-collide kernel (AA pattern),
/// parallel over planes. Forces go into a force-density field ([`Fluid::add_force_density`])
/// that the next step applies and then clears (back to the external field, if one is set).
///
/// # Panics
///
/// The node accessors (`populations`, `density`, `velocity`, `force_density`, ...) take a node
/// index as slices do, and panic for one past the grid, naming the grid (on a rank of a shared
/// box, also for a node of its ghost planes where they read or change the state).
#[derive(Debug, Clone)]
pub struct Fluid<L: Lattice> {
    params: FluidParams,
    /// Its nodes: numbering, wrap, neighbours.
    domain: Domain,
    /// Threads and kernel variant of its steps.
    execution: Execution,
    relax: Relaxation,
    /// The populations, addressed by [`layout`].
    pops: Store,
    /// True when the last step was an even step (populations stored swapped, see
    /// [`stream_collide`]).
    after_even: bool,
    force: [Vec<f64>; 3],
    /// Which blocks of `FORCE_BLOCK` nodes carry a pending force (the others step unforced and
    /// need no reset).
    forced_blocks: Vec<bool>,
    external_force: Option<External>,
    /// Solid nodes, boundary links and the walls' forces (none: a periodic box).
    walls: Walls,
    /// The Lees-Edwards faces, if the box is sheared.
    sheared: Option<ShearedFaces>,
    planes: Vec<PlaneSummary>,
    steps: u64,
    /// The processes sharing the box (fixed at construction: the domain is cut for them).
    ranks: Ranks,
    /// The message buffers of the ghost planes (empty on one process).
    halo: Halo,
    /// On a shared box, the nodes the beads may read in this LB step, with their density and
    /// velocity ([`Fluid::gather_probe`]).
    probe: Probe,
    /// Where a shared box's steps spent their time talking to other ranks.
    comm: CommTime,
    _lattice: PhantomData<L>,
}

/// Refuses a fluid whose memory this process cannot have, naming the bytes, before allocating
/// it (a failed allocation aborts the process): the populations and the per-step force field.
/// The check reserves that much address space and hands it back untouched.
fn check_memory<L: Lattice>(params: &FluidParams, nodes: usize) -> Result<()> {
    let per_node = L::Q * params.precision.bytes() + 3 * std::mem::size_of::<f64>();
    let bytes = nodes as u128 * per_node as u128;
    let fits = usize::try_from(bytes).is_ok_and(|b| Vec::<u8>::new().try_reserve_exact(b).is_ok());
    if fits {
        return Ok(());
    }
    Err(Error::invalid(
        "grid",
        format!("{:?} ({nodes} nodes, {bytes} bytes at {per_node} per node)", params.size),
        "a fluid whose memory this process can allocate",
    ))
}

impl<L: Lattice> Fluid<L> {
    /// A fluid at rest at the mean density, after validating `params`; refused with the bytes
    /// it needs where this process cannot allocate them.
    pub fn new(params: FluidParams) -> Result<Self> {
        Self::with_execution(params, Execution::default())
    }

    /// [`Fluid::new`] stepped with `execution`; shared over its ranks
    /// ([`Execution::with_ranks`]), each process holds the brick [`Ranks::brick`] gives it
    /// inside a ghost layer (refused with fewer rows or planes than ranks along an axis; with
    /// Lees-Edwards faces the ranks cut z planes only, `1 x 1 x P`). The node accessors
    /// then take the nodes of this rank's brick and ghost layers, [`Fluid::total_mass`] and
    /// [`Fluid::total_momentum`] are the whole box's on every rank (collective calls, as
    /// [`Fluid::step`] is), and everything is bit-identical to one process.
    pub fn with_execution(params: FluidParams, execution: Execution) -> Result<Self> {
        params.validate::<L>()?;
        let ranks = execution.ranks().clone();
        let grid = match params.lees_edwards {
            Some(_) => ranks.slab_grid(params.size)?,
            None => ranks.grid(params.size)?,
        };
        let ranks = ranks.with_grid(grid)?;
        let execution = execution.with_ranks(ranks.clone());
        let domain = Domain::brick(params.size, ranks.brick(params.size)?)?;
        let n = domain.len();
        check_memory::<L>(&params, n)?;
        let walls = Walls::new(&domain);
        let halo = Halo::new(&domain, &ranks, grid);
        if let Some(le) = &params.lees_edwards {
            if le.max_velocity() > 0.0 {
                check_flow::<L>(&params.collision, 0.5 * le.max_velocity(), execution.limits())?;
            }
            if domain.is_shared() && le.shear == 2 {
                return Err(Error::invalid(
                    "Lees-Edwards shear axis",
                    "2 (z) on a box shared over ranks",
                    "x (0) or y (1): the ranks cut the box along z (the normal may be z)",
                ));
            }
        }
        let mut fluid = Fluid {
            relax: relaxation::<L>(&params.collision, params.kt, params.noise),
            params,
            execution,
            pops: Store::new(params.precision, L::Q * n),
            after_even: false,
            force: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            forced_blocks: vec![false; n.div_ceil(FORCE_BLOCK)],
            external_force: None,
            walls,
            sheared: params.lees_edwards.map(ShearedFaces::new::<L>),
            planes: vec![PlaneSummary::default(); domain.owned()[2].len()],
            steps: 0,
            ranks,
            halo,
            probe: Probe::default(),
            comm: CommTime::default(),
            domain,
            _lattice: PhantomData,
        };
        let rho = params.density;
        fluid.set_equilibrium(|_| (rho, [0.0; 3]))?;
        Ok(fluid)
    }

    /// Copies the state of `other` (a fluid of the same parameters) into this one without
    /// allocating: populations, pending force, step counters.
    pub(crate) fn copy_state_from(&mut self, other: &Self) {
        self.pops.copy_from(&other.pops);
        self.after_even = other.after_even;
        for a in 0..3 {
            self.force[a].copy_from_slice(&other.force[a]);
        }
        self.forced_blocks.copy_from_slice(&other.forced_blocks);
        self.walls.clone_from(&other.walls);
        self.steps = other.steps;
    }
    /// What a checkpoint keeps of the fluid: populations and their phase, the force densities
    /// carried into the next step, the step counter (the noise's key), by reference.
    #[cfg(feature = "serde")]
    pub(crate) fn state(&self) -> FluidState<'_> {
        use std::borrow::Cow;
        FluidState {
            pops: self.pops.state(),
            after_even: self.after_even,
            force: self.force.each_ref().map(|f| Cow::Borrowed(f.as_slice())),
            forced_blocks: Cow::Borrowed(&self.forced_blocks),
            external_force: self.external_force.as_ref().map(|e| match e {
                External::Uniform(g) => ExternalState::Uniform(*g),
                External::Field(field) => ExternalState::Field(field.each_ref().map(|f| Cow::Borrowed(f.as_slice()))),
            }),
            walls: Cow::Borrowed(&self.walls),
            steps: self.steps,
        }
    }

    /// [`Fluid::state`] of the whole box on rank 0 (`None` on the others) when the box is
    /// shared: each rank's owned nodes gathered and put in their places by their global ids
    /// (a collective call). Every slot a rank owns holds what one process holds there, in either
    /// phase of the AA pattern, so the result is the one process's state bit for bit.
    #[cfg(feature = "serde")]
    pub(crate) fn whole_state(&self) -> Option<FluidState<'static>> {
        use std::borrow::Cow;
        let (n, owned) = (self.n_nodes(), self.owned_nodes());
        let part = |v: &[f64]| fields_part(v, n, 1, owned.clone());
        use super::storage::StoredValues;
        let pops = match &self.pops {
            Store::F64(v) => StoredValues::F64(Cow::Owned(fields_part(v, n, L::Q, owned.clone()))),
            Store::F32(v) => StoredValues::F32(Cow::Owned(fields_part(v, n, L::Q, owned.clone()))),
        };
        let size = self.size();
        let everything = size.map(|n| 0..n);
        let mut walls = self.walls.with_kinds(Vec::new(), &everything);
        walls.merge_pending(&self.ranks);
        let slab = Slab {
            kinds: owned.clone().map(|c| self.walls.kinds()[c]).collect(),
            pops,
            force: self.force.each_ref().map(|f| part(f)),
            flags: owned.clone().map(|c| self.forced_blocks[c / FORCE_BLOCK]).collect(),
            field: match &self.external_force {
                Some(External::Field(ext)) => Some(ext.each_ref().map(|f| part(f))),
                _ => None,
            },
        };
        let bytes = postcard::to_stdvec(&slab).expect("plain data encodes");
        let slabs: Vec<Slab> = self
            .ranks
            .gather(&bytes)?
            .iter()
            .map(|b| postcard::from_bytes(b).expect("a rank's own encoding"))
            .collect();
        let bricks: Vec<_> =
            (0..slabs.len()).map(|r| self.ranks.brick_of(r, size).expect("the grid this fluid was built on")).collect();
        let joined = |f: &dyn Fn(&Slab) -> &[f64]| join_bricks(size, &bricks, slabs.iter().map(f), 1);
        let pops = match &self.pops {
            Store::F64(_) => StoredValues::F64(Cow::Owned(join_bricks(
                size,
                &bricks,
                slabs.iter().map(|s| if let StoredValues::F64(v) = &s.pops { &v[..] } else { &[][..] }),
                L::Q,
            ))),
            Store::F32(_) => StoredValues::F32(Cow::Owned(join_bricks(
                size,
                &bricks,
                slabs.iter().map(|s| if let StoredValues::F32(v) = &s.pops { &v[..] } else { &[][..] }),
                L::Q,
            ))),
        };
        let whole = self.domain.whole().len();
        let flags: Vec<bool> = join_bricks(size, &bricks, slabs.iter().map(|s| &s.flags[..]), 1);
        let forced_blocks = (0..whole.div_ceil(FORCE_BLOCK))
            .map(|b| flags[b * FORCE_BLOCK..whole.min((b + 1) * FORCE_BLOCK)].contains(&true))
            .collect();
        let kinds = join_bricks(size, &bricks, slabs.iter().map(|s| &s.kinds[..]), 1);
        Some(FluidState {
            pops,
            after_even: self.after_even,
            force: [0, 1, 2].map(|a| Cow::Owned(joined(&|s: &Slab| &s.force[a]))),
            forced_blocks: Cow::Owned(forced_blocks),
            external_force: self.external_force.as_ref().map(|e| match e {
                External::Uniform(g) => ExternalState::Uniform(*g),
                External::Field(_) => ExternalState::Field(
                    [0, 1, 2].map(|a| Cow::Owned(joined(&|s: &Slab| s.field.as_ref().map_or(&[][..], |f| &f[a])))),
                ),
            }),
            walls: Cow::Owned(walls.with_kinds(kinds, &everything)),
            steps: self.steps,
        })
    }

    /// Restores the whole box's [`Fluid::state`] into this rank's brick and ghost layers,
    /// whatever the rank count that wrote it.
    #[cfg(feature = "serde")]
    fn set_shared_state(&mut self, state: FluidState<'_>) -> Result<()> {
        let whole = self.domain.whole().len();
        let (n, nx) = (self.n_nodes(), self.size()[0]);
        let fits = state.pops.len() == L::Q * whole
            && state.force.iter().all(|f| f.len() == whole)
            && state.walls.kinds().len() == whole;
        if !fits {
            return Err(Error::invalid(
                "fluid state",
                state.pops.len() / L::Q,
                format!("{whole} nodes of {} values", L::Q),
            ));
        }
        let rows = n / nx;
        // Array row k (whole x rows) holds a row of the box: its nodes in both numberings.
        let rows = |k: usize| {
            (k < rows).then(|| {
                let at = self.domain.whole().index(self.domain.coords(k * nx));
                (k * nx..(k + 1) * nx, at..at + nx)
            })
        };
        let copy = |to: &mut [f64], from: &[f64]| copy_rows(to, from, (n, whole), 1, rows);
        match (&mut self.pops, &state.pops) {
            (Store::F64(v), super::storage::StoredValues::F64(w)) => copy_rows(v, w, (n, whole), L::Q, rows),
            (Store::F32(v), super::storage::StoredValues::F32(w)) => copy_rows(v, w, (n, whole), L::Q, rows),
            _ => {
                return Err(Error::invalid(
                    "fluid state",
                    "populations of another precision",
                    self.params.precision.name(),
                ));
            }
        }
        for a in 0..3 {
            copy(&mut self.force[a], &state.force[a]);
        }
        self.forced_blocks.fill(false);
        for node in 0..n {
            let id = self.domain.global_id(node) as usize;
            self.forced_blocks[node / FORCE_BLOCK] |= state.forced_blocks[id / FORCE_BLOCK];
        }
        self.external_force = state.external_force.map(|e| match e {
            ExternalState::Uniform(g) => External::Uniform(g),
            ExternalState::Field(field) => External::Field(field.map(|f| {
                let mut mine = vec![0.0; n];
                copy(&mut mine, &f);
                mine
            })),
        });
        let mut kinds = vec![0; n];
        copy_rows(&mut kinds, state.walls.kinds(), (n, whole), 1, rows);
        // The periodic axes from the whole box's kinds (no message: a restore that fails on one
        // rank must not leave the others waiting).
        let periodic = state.walls.crossing::<L>(&Domain::new(self.size())?);
        self.domain.set_periodic(periodic);
        self.walls = state.walls.with_kinds(kinds, self.domain.owned());
        self.walls.relink::<L>(&self.domain, self.params.density);
        self.after_even = state.after_even;
        self.steps = state.steps;
        Ok(())
    }

    /// Restores [`Fluid::state`] into a fluid of the same parameters (on a shared box: the whole
    /// box's state, [`Fluid::whole_state`]).
    #[cfg(feature = "serde")]
    pub(crate) fn set_state(&mut self, state: FluidState<'_>) -> Result<()> {
        if self.domain.is_shared() {
            return self.set_shared_state(state);
        }
        let n = self.n_nodes();
        let sizes_fit = state.pops.len() == self.pops.len()
            && state.force.iter().all(|f| f.len() == n)
            && state.forced_blocks.len() == self.forced_blocks.len()
            && state.walls.kinds().len() == n
            && state.external_force.as_ref().is_none_or(|e| match e {
                ExternalState::Uniform(_) => true,
                ExternalState::Field(field) => field.iter().all(|f| f.len() == n),
            });
        if !sizes_fit {
            return Err(Error::invalid(
                "fluid state",
                state.pops.len() / L::Q,
                format!("{n} nodes of {} values", L::Q),
            ));
        }
        self.pops = state.pops.into_store(self.params.precision).ok_or_else(|| {
            Error::invalid("fluid state", "populations of another precision", self.params.precision.name())
        })?;
        self.after_even = state.after_even;
        self.force = state.force.map(|f| f.into_owned());
        self.forced_blocks = state.forced_blocks.into_owned();
        self.external_force = state.external_force.map(|e| match e {
            ExternalState::Uniform(g) => External::Uniform(g),
            ExternalState::Field(field) => External::Field(field.map(|f| f.into_owned())),
        });
        self.walls = state.walls.into_owned();
        self.walls.relink::<L>(&self.domain, self.params.density);
        let periodic = self.walls.crossing::<L>(&self.domain);
        self.domain.set_periodic(periodic);
        self.steps = state.steps;
        Ok(())
    }

    /// The parameters it was built with.
    pub fn params(&self) -> &FluidParams {
        &self.params
    }
    /// Its nodes: their numbering, periodic wrap and neighbours.
    pub fn domain(&self) -> &Domain {
        &self.domain
    }
    /// The ranks sharing it, on the grid it was cut into.
    pub(crate) fn ranks(&self) -> &Ranks {
        &self.ranks
    }
    /// The threads and kernel variant it steps with.
    pub fn execution(&self) -> &Execution {
        &self.execution
    }
    /// Steps with `execution`'s threads and kernel variant from now on (bit-identical results,
    /// other speed). Its ranks are those the fluid was built for, whatever `execution` says.
    pub fn set_execution(&mut self, execution: Execution) {
        self.execution = execution.with_ranks(self.ranks.clone());
    }
    /// Nodes along x, y, z.
    pub fn size(&self) -> [usize; 3] {
        self.params.size
    }
    /// Number of nodes in this process's arrays: the box's on one process, its brick's and
    /// ghost layers' on a rank of several ([`Fluid::domain`]).
    pub fn n_nodes(&self) -> usize {
        self.domain.len()
    }
    /// Bytes this process sends per step to the ranks next to its brick (0 on one process):
    /// the populations that cross its faces and edges, 5 per node of a face and 1 per node of
    /// an edge (D3Q19).
    pub fn halo_bytes(&self) -> usize {
        match &self.pops {
            Store::F64(_) => self.halo.bytes::<L, f64>(&self.domain),
            Store::F32(_) => self.halo.bytes::<L, f32>(&self.domain),
        }
    }
    /// Where this rank's steps have spent their time talking to the others so far (all zero on
    /// one process).
    pub fn comm_time(&self) -> CommTime {
        self.comm
    }
    /// The nodes this process owns and steps, in index order (all of them on one process):
    /// plane by plane, the owned rows of each.
    pub fn owned_nodes(&self) -> impl Iterator<Item = usize> + Clone + '_ {
        self.domain.owned_nodes()
    }
    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Index of node `(x, y, z)` ([`Domain::node`]).
    ///
    /// # Panics
    /// If a coordinate is outside the box (like an index out of bounds: `node(8, 0, 0)` in an
    /// 8^3 box would otherwise alias node `(0, 1, 0)`). For periodic stencils use
    /// [`Fluid::node_wrapped`].
    pub fn node(&self, x: usize, y: usize, z: usize) -> usize {
        self.domain.node([x, y, z])
    }
    /// Index of the node at integer coordinates `r`, folded periodically into the box
    /// (any integers: `[-1, 0, 0]` is the node `(nx - 1, 0, 0)`): the addressing of a coupling
    /// stencil that reaches across the box edge.
    #[inline]
    pub fn node_wrapped(&self, r: [i64; 3]) -> usize {
        if !self.domain.is_shared() {
            return self.domain.grid().wrap(r);
        }
        let whole = self.domain.whole();
        self.domain.node(whole.coords(whole.wrap(r)))
    }
    /// Coordinates of node `node`.
    pub fn coords(&self, node: usize) -> [usize; 3] {
        self.check_node(node);
        self.domain.coords(node)
    }

    /// [`Fluid::check_node`], and on a shared box a panic for a node of a ghost layer: its
    /// populations there are partial copies for the stream, its state is its owner's.
    #[inline]
    fn check_owned(&self, node: usize) {
        self.check_node(node);
        if self.domain.is_shared() && !self.domain.is_owned(node) {
            let [x, y, z] = self.domain.coords(node);
            let [_, ys, zs] = self.domain.owned();
            panic!(
                "node {node} ({x}, {y}, {z}) is in a ghost layer of this rank, which owns the rows {ys:?} of the planes \
                 {zs:?}: its state is its owner's"
            );
        }
    }

    /// Panics, like slice indexing, for a node index past the grid, naming the grid: the node
    /// accessors take an index, as `&[T]` does (an observable over a range returns a `Result`).
    #[inline]
    fn check_node(&self, node: usize) {
        let n = self.domain.len();
        if node >= n {
            let [nx, ny, nz] = self.size();
            panic!("node {node} is outside the {nx}x{ny}x{nz} grid of {n} nodes");
        }
    }

    /// The rest value `w_q rho_0` of population `q` (what f32 storage subtracts).
    fn rest(&self, q: usize) -> f64 {
        L::WEIGHTS[q] * self.params.density
    }

    /// Adds a wall: the fluid nodes inside `wall.shape` (node `(x, y, z)` at position
    /// `(x, y, z)`) become solid, their fluid removed, and every link from a fluid node into
    /// them bounces back half-way ([`Wall`]: AA-pattern link bounce-back with the
    /// moving-wall term). A node inside walls already keeps its first wall. Returns the
    /// wall's index (for [`Fluid::wall_force`]).
    ///
    /// Refuses a shape that takes no fluid node (outside the box, or inside the walls
    /// already), one that leaves no fluid, a wall faster than the collision's stable flow
    /// speed ([`super::flow_limit`]), non-finite numbers, and more than
    /// [`super::MAX_WALLS`] walls; nothing is changed then. An axis across whose edge no
    /// fluid node links to another becomes non-periodic in [`Fluid::domain`]. On a shared box,
    /// a collective call: every rank adds the same wall.
    pub fn add_wall(&mut self, wall: Wall) -> Result<usize> {
        if !wall.shape.is_valid() {
            return Err(Error::invalid("wall shape", format!("{:?}", wall.shape), "finite numbers"));
        }
        let shape = wall.shape.clone();
        self.add_wall_nodes(wall, |p| shape.contains(p.map(|x| x as f64)))
    }

    /// [`Fluid::add_wall`] on the nodes `solid([x, y, z])` picks (the wall's shape is kept for
    /// the record, not used): a geometry given per node, read from an image for example.
    /// On a shared box every rank adds the wall with the same arguments (a collective call).
    pub fn add_wall_nodes(&mut self, wall: Wall, solid: impl Fn([usize; 3]) -> bool) -> Result<usize> {
        if self.sheared.is_some() {
            return Err(Error::invalid(
                "wall",
                format!("{:?} in a box sheared by Lees-Edwards faces", wall.shape),
                "no walls with Lees-Edwards faces (the sheared faces replace the walls of a Couette cell)",
            ));
        }
        let u = wall.velocity;
        let speed = u.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !speed.is_finite() {
            return Err(Error::invalid("wall velocity", format!("{u:?}"), "finite (a / tau)"));
        }
        if speed > 0.0 {
            check_flow::<L>(&self.params.collision, speed, self.execution.limits())?;
        }
        let taken = self.walls.add::<L>(&self.domain, &self.ranks, wall, self.params.density, solid)?;
        let rest = equilibrium::<L>(self.params.density, u);
        taken.iter().for_each(|&node| self.set_populations(node, &rest));
        let periodic = self.walls.periodic::<L>(&self.domain, &self.ranks);
        self.domain.set_periodic(periodic);
        Ok(self.walls.walls().len() - 1)
    }

    /// Bit `k` set where corner `k` of `cell` is a solid node (0 without walls): what the
    /// coupling's wall-aware weights need.
    #[inline]
    pub(crate) fn solid_corners(&self, cell: &crate::coupling::interpolation::Cell) -> u8 {
        if !self.walls.any() {
            return 0;
        }
        let solid = |k: usize| match self.domain.is_shared() {
            // The cell's corners are global ids there: its own, or gathered with their kinds.
            true => match self.domain.owned_node(cell.corner_node(k)) {
                Some(node) => self.walls.solid_velocity(node).is_some(),
                None => self.probe.is_solid(cell.corner_node(k)),
            },
            false => self.walls.solid_velocity(cell.corner_node(k)).is_some(),
        };
        (0..8).filter(|&k| solid(k)).fold(0, |m, k| m | 1 << k)
    }

    /// The walls, in the order added.
    pub fn walls(&self) -> &[Wall] {
        self.walls.walls()
    }

    /// Whether node `node` is fluid or solid (and whose).
    pub fn node_kind(&self, node: usize) -> NodeKind {
        self.check_node(node);
        self.walls.kind(node)
    }

    /// Number of fluid nodes of the whole box (all of them without walls; on every rank of a
    /// shared box, the box's, not the rank's arrays').
    pub fn n_fluid_nodes(&self) -> usize {
        self.walls.fluid_nodes()
    }

    /// Number of boundary links (fluid node to solid node), the work of a bounce-back pass: on
    /// a rank of a shared box, those of its own fluid nodes.
    pub fn n_boundary_links(&self) -> usize {
        self.walls.n_links()
    }

    /// The force on wall `wall` in the last step (the momentum it received from the fluid by
    /// momentum exchange at its links, plus what couplings deposited into its solid nodes;
    /// `mu a / tau^2`, lattice units).
    ///
    /// # Panics
    /// For a wall index that was not returned by [`Fluid::add_wall`].
    pub fn wall_force(&self, wall: usize) -> [f64; 3] {
        self.walls.force(wall)
    }

    /// The momentum wall `wall` received since it was added (`mu a / tau`): with the fluid's,
    /// the beads' and the external forces' it closes the momentum balance to round-off.
    ///
    /// # Panics
    /// As [`Fluid::wall_force`].
    pub fn wall_impulse(&self, wall: usize) -> [f64; 3] {
        self.walls.impulse(wall)
    }

    /// The populations of node `node` at the start of the next step (streamed, pre-collision).
    pub fn populations(&self, node: usize) -> L::Populations {
        self.check_owned(node);
        let mut p = L::Populations::default();
        let at = layout::slots::<L>(self.domain.grid(), node, !self.after_even);
        for (q, v) in p.as_mut().iter_mut().enumerate() {
            *v = self.pops.get(at[q], self.rest(q));
        }
        p
    }

    /// Overwrites the populations of node `node` (no check: a state is what the user makes it).
    pub fn set_populations(&mut self, node: usize, n: &L::Populations) {
        self.check_owned(node);
        let at = layout::slots::<L>(self.domain.grid(), node, !self.after_even);
        for (q, &v) in n.as_ref().iter().enumerate() {
            self.pops.set(at[q], v, self.rest(q));
        }
    }

    /// Adds `dn` to population `q` of node `node` (pre-collision state of the next step). The
    /// momentum exchange of AD98 eq. 11 works this way: a pair of such changes at neighbouring
    /// nodes moves momentum without moving mass. At a solid node its momentum `dn c_q` goes to
    /// the node's wall instead (the pair's other half still changes the fluid's mass: near a
    /// wall, spread by force density).
    pub fn add_to_population(&mut self, node: usize, q: usize, dn: f64) {
        self.check_owned(node);
        if self.walls.absorb(&self.domain, node, L::VELOCITIES[q].map(|c| c as f64 * dn)) {
            return;
        }
        let i = layout::slot::<L>(self.domain.grid(), node, q, !self.after_even);
        self.pops.set(i, self.pops.get(i, self.rest(q)) + dn, self.rest(q));
    }

    /// Sets every node to the equilibrium of eq. 2 at `(rho, u) = state([x, y, z])`.
    /// Refuses a non-positive or non-finite density, `|u| >= c_s`, and a top speed beyond which
    /// a uniform flow is linearly unstable with this collision ([`super::flow_limit`]; Mach 0.73
    /// on D3Q19 at `lambda = -1.5`, 0.10 at -1.99); nothing is changed then. On a shared box
    /// every rank checks its own nodes, and all refuse together (a collective call).
    pub fn set_equilibrium(&mut self, state: impl Fn([usize; 3]) -> (f64, [f64; 3])) -> Result<()> {
        let check = || -> Result<()> {
            let mut top: f64 = 0.0;
            for node in self.fluid_node_indices() {
                let (rho, u) = state(self.coords(node));
                check_positive("density rho", rho)?;
                let u2 = u.iter().map(|v| v * v).sum::<f64>();
                if u2.is_nan() || u2 >= L::CS2 {
                    let valid = format!("|u| < c_s = {:.4}", L::CS2.sqrt());
                    return Err(Error::invalid("velocity |u|", u2.sqrt(), valid));
                }
                top = top.max(u2.sqrt());
            }
            if top > 0.0 {
                check_flow::<L>(&self.params.collision, top, self.execution.limits())?;
            }
            Ok(())
        };
        self.agree(check())?;
        let owned: Vec<usize> = self.owned_nodes().collect();
        for node in owned {
            let (rho, u) = match self.walls.solid_velocity(node) {
                Some(u) => (self.params.density, u),
                None => state(self.coords(node)),
            };
            self.set_populations(node, &equilibrium::<L>(rho, u));
        }
        Ok(())
    }

    /// Draws a thermal state at the fluid's `kT`: every mode of every node is Gaussian with the
    /// stationary variance `(kT / c_s^2) rho b_k` of all-mode noise, then the mean density, the
    /// total momentum and (along even axes) the staggered momentum are set to `rho`, zero and
    /// zero. With walls only the mean density of the fluid nodes is set (walls do not conserve
    /// momentum), and solid nodes are at rest with their wall. Uses `seed` (a xoshiro256++
    /// stream).
    ///
    /// On ranks of a shared box every rank draws the whole box's stream and keeps its own nodes;
    /// the projections are sums taken as one process takes them ([`Fluid::total_mass`]): the
    /// same state as one process (a collective call).
    pub fn thermalize(&mut self, seed: u64) {
        let rho = self.params.density;
        let mu = self.params.kt / L::CS2;
        let whole = crate::domain::Grid::new(self.size());
        let draw = |rng: &mut Xoshiro256PlusPlus| {
            let mut m = [0.0f64; SLOTS];
            for mode in L::MODES {
                let g: f64 = StandardNormal.sample(rng);
                m[mode.slot] = (mu * rho * mode.norm).sqrt() * g;
            }
            m
        };
        // Remove what the step conserves, over the fluid nodes: the mean mass (slot 0), the mean
        // momentum (slots 1..=3) unless walls take it up, and, along an axis a that is even and
        // periodic or closed by walls, the staggered momentum sum_r (-1)^(r_a) j_a(r): the step
        // only flips its sign (docs/validation.md), so it never thermalises and starts at zero.
        // Each projection is taken after the earlier ones on its slot, in this order.
        let periodic = self.domain.periodic();
        let mut projections: Vec<Projection> = vec![Projection::new(0, None)];
        for a in 0..3 {
            if !self.walls.any() {
                projections.push(Projection::new(a + 1, None));
            }
            if !periodic[a] || self.params.size[a].is_multiple_of(2) {
                projections.push(Projection::new(a + 1, Some(a)));
            }
        }
        let second = |k: usize| projections[..k].iter().any(|p| p.slot == projections[k].slot);
        let later: Vec<bool> = (0..projections.len()).map(second).collect();
        // The whole box's stream, of which this process keeps its own nodes' modes.
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        // Per node of this process's arrays (the ghost layers' entries unused).
        let mut kept = vec![[0.0f64; SLOTS]; self.n_nodes()];
        for g in 0..whole.len() {
            let m = draw(&mut rng);
            if let Some(node) = self.domain.owned_node(g) {
                kept[node] = m;
            }
        }
        // The first projection of each slot, then the second over the first's result: each a
        // sum over the fluid nodes plane by plane (the same on any rank count).
        for round in [false, true] {
            let chosen: Vec<usize> = (0..projections.len()).filter(|&k| later[k] == round).collect();
            if chosen.is_empty() {
                continue;
            }
            let sums = self.sums_by_plane(2 * chosen.len(), |node, acc| {
                let c = self.coords(node);
                let mut m = kept[node];
                if round {
                    projections.iter().zip(&later).filter(|(_, l)| !**l).for_each(|(p, _)| p.apply(&c, &mut m));
                }
                for (i, &k) in chosen.iter().enumerate() {
                    let (w, slot) = (projections[k].weight(&c), projections[k].slot);
                    acc[2 * i] += w * w;
                    acc[2 * i + 1] += w * m[slot];
                }
            });
            for (i, &k) in chosen.iter().enumerate() {
                projections[k].along = sums[2 * i + 1] / sums[2 * i];
            }
        }
        let owned: Vec<usize> = self.owned_nodes().collect();
        for node in owned {
            let m = &mut kept[node];
            if let Some(u) = self.walls.solid_velocity(node) {
                self.set_populations(node, &equilibrium::<L>(rho, u));
                continue;
            }
            let c = self.domain.coords(node);
            projections.iter().for_each(|p| p.apply(&c, m));
            let mut p = equilibrium::<L>(rho, [0.0; 3]);
            for (i, v) in p.as_mut().iter_mut().enumerate() {
                let c = L::VELOCITIES[i];
                let e: f64 = L::MODES
                    .iter()
                    .map(|mode| super::modes::polynomial(mode.slot, c, L::CS2) * m[mode.slot] / mode.norm)
                    .sum();
                *v += L::WEIGHTS[i] * e;
            }
            self.set_populations(node, &p);
        }
    }

    /// Density of node `node` (mass per node); the rest density at a solid node, which holds
    /// no fluid.
    pub fn density(&self, node: usize) -> f64 {
        self.check_owned(node);
        match self.walls.solid_velocity(node) {
            Some(_) => self.params.density,
            None => self.populations(node).as_ref().iter().sum(),
        }
    }

    /// Raw momentum density `j = sum_i n_i c_i` of node `node` (without the half force; at a
    /// solid node that of its walls' closed lattice, which holds no fluid).
    pub fn momentum_density(&self, node: usize) -> [f64; 3] {
        momentum::<L>(&self.populations(node))
    }

    /// The observed velocity `u = (j + f/2) / rho` of node `node`, with `f` the force density
    /// the next step applies (see [`crate::lattice::forcing`]). Gathers the populations once.
    pub fn velocity(&self, node: usize) -> [f64; 3] {
        self.density_velocity(node).1
    }

    /// The density and the observed velocity of node `node` from one gather of its populations;
    /// at a solid node the rest density and its wall's velocity.
    pub fn density_velocity(&self, node: usize) -> (f64, [f64; 3]) {
        self.check_owned(node);
        if let Some(u) = self.walls.solid_velocity(node) {
            return (self.params.density, u);
        }
        let p = self.populations(node);
        let rho: f64 = p.as_ref().iter().sum();
        let j = momentum::<L>(&p);
        (rho, std::array::from_fn(|a| (j[a] + 0.5 * self.force[a][node]) / rho))
    }

    /// [`Fluid::density_velocity`] of the 8 nodes of the lattice cell whose lower corner is node
    /// `lo` (coordinates in the grid), corner `k` at `lo + (k & 1, k >> 1 & 1, k >> 2 & 1)`
    /// folded periodically: what a trilinear coupling reads per bead. Bit for bit the values of
    /// `density_velocity`, from one pass that computes each population's storage index from the
    /// 4 coordinates `lo - 1 ..= lo + 2` per axis instead of from a node index.
    pub(crate) fn cell_nodes(&self, lo: [usize; 3]) -> [(f64, [f64; 3]); 8] {
        let mut lo = lo;
        if self.domain.is_shared() {
            let whole = self.domain.whole();
            let (owned, size) = (self.domain.owned(), whole.size());
            let inside = |a: usize| owned[a].len() == size[a] || (lo[a] >= owned[a].start && lo[a] + 1 < owned[a].end);
            if (0..3).all(inside) {
                // The whole cell is this rank's: the one pass below, in the brick's coordinates.
                let node = self.domain.owned_node(whole.index(lo)).expect("an owned corner");
                lo = self.domain.grid().coords(node);
            } else {
                return self.cell_nodes_across(lo);
            }
        }
        // Precision and phase decided once per call, not per population.
        match (&self.pops, self.after_even) {
            (Store::F64(v), false) => self.cell_nodes_in::<f64, false>(v, lo),
            (Store::F64(v), true) => self.cell_nodes_in::<f64, true>(v, lo),
            (Store::F32(v), false) => self.cell_nodes_in::<f32, false>(v, lo),
            (Store::F32(v), true) => self.cell_nodes_in::<f32, true>(v, lo),
        }
    }

    /// [`Fluid::cell_nodes`] of a cell of a shared box that reaches past this rank's nodes:
    /// each corner its own or gathered ([`Fluid::gather_probe`]).
    #[inline(never)]
    fn cell_nodes_across(&self, lo: [usize; 3]) -> [(f64, [f64; 3]); 8] {
        {
            let whole = self.domain.whole();
            std::array::from_fn(|k| {
                let at: [i64; 3] = std::array::from_fn(|a| (lo[a] + ((k >> a) & 1)) as i64);
                let id = whole.wrap(at);
                match self.domain.owned_node(id) {
                    Some(node) => self.density_velocity(node),
                    None => self.probe.get(id),
                }
            })
        }
    }

    /// [`Fluid::cell_nodes`] of a cell across a sheared face (its upper side in the sliding
    /// image: those corners' velocities with the image's), from each corner's
    /// [`Fluid::density_velocity`] (bit for bit what `cell_nodes` gives a plain cell; one process).
    pub(crate) fn sheared_cell_nodes(&self, cell: &crate::coupling::interpolation::Cell) -> [(f64, [f64; 3]); 8] {
        std::array::from_fn(|k| {
            let (rho, u) = self.density_velocity(cell.corner_node(k));
            let drift = cell.corner_drift(k);
            (rho, std::array::from_fn(|a| u[a] + drift[a]))
        })
    }

    /// The image above's `(normal axis, shear axis, offset, velocity)` at this LB step (lattice
    /// units), if the box is sheared: what a bead's cell across the face reads.
    pub(crate) fn shear_state(&self) -> Option<(usize, usize, f64, f64)> {
        self.sheared.as_ref().map(|_| {
            let le = self.params.lees_edwards.expect("sheared faces come from the parameters");
            let t = self.steps as f64;
            (le.normal, le.shear, le.offset(t).rem_euclid(self.size()[le.shear] as f64), le.velocity(t))
        })
    }

    /// Asks the cache for the populations [`Fluid::cell_nodes`] reads for the cell whose lower
    /// corner is node `corner`: a hint, issued a few beads ahead so that their scattered loads
    /// overlap (the periodic wrap is ignored: at a box edge a few lines are fetched in vain).
    pub(crate) fn prefetch_cell(&self, corner: usize) {
        if self.domain.is_shared() {
            return;
        }
        match &self.pops {
            Store::F64(v) => self.prefetch_cell_in(v, corner),
            Store::F32(v) => self.prefetch_cell_in(v, corner),
        }
    }

    #[inline]
    fn prefetch_cell_in<T>(&self, pops: &[T], corner: usize) {
        let grid = self.domain.grid();
        let [_, sy, sz] = grid.stride();
        for q in 0..L::Q {
            let (plane, d) = layout::read::<L>(q, !self.after_even);
            let at = (plane * grid.len() + corner).wrapping_add_signed(grid.offset(d));
            for row in [0, sy, sz, sy + sz] {
                stream_collide::prefetch(pops.as_ptr(), at.wrapping_add(row));
            }
        }
    }

    #[inline]
    fn cell_nodes_in<T: Real, const AFTER_EVEN: bool>(&self, pops: &[T], lo: [usize; 3]) -> [(f64, [f64; 3]); 8] {
        let grid = self.domain.grid();
        let n = grid.len();
        let stride = grid.stride();
        // `offset[a][d]`: the index offset of coordinate `lo_a + d - 1` along axis `a`.
        let mut offset = [[0usize; 4]; 3];
        for a in 0..3 {
            for d in 0..4 {
                offset[a][d] = grid.wrap_axis(a, (lo[a] + d) as isize - 1) * stride[a];
            }
        }
        let pick = |k: usize, a: usize| (k >> a) & 1;
        let nodes: [usize; 8] = std::array::from_fn(|k| (0..3).map(|a| offset[a][1 + pick(k, a)]).sum());
        let mut out = [(0.0, [0.0; 3]); 8];
        // The lower and the upper plane of the cell, 4 corners each side by side: 4 independent
        // sums (their 16 accumulators fit the registers even of baseline x86-64), each over
        // q = 0, 1, ... as in `density_velocity`, so the result is the same bit for bit.
        for z in 0..2 {
            let corner = |k: usize| 4 * z + k;
            let (mut rho, mut j) = ([0.0; 4], [[0.0; 4]; 3]);
            for q in 0..L::Q {
                let c = L::VELOCITIES[q];
                let rest = self.rest(q);
                let (plane, d) = layout::read::<L>(q, !AFTER_EVEN);
                for k in 0..4 {
                    let from = |a: usize| offset[a][(1 + pick(corner(k), a) as i32 + d[a]) as usize];
                    // At no offset (every population before an even step) the corner itself.
                    let at = if d == [0; 3] { nodes[corner(k)] } else { from(0) + from(1) + from(2) };
                    let v = load(pops[plane * n + at], rest);
                    rho[k] = if q == 0 { v } else { rho[k] + v };
                    (0..3).for_each(|a| j[a][k] += v * c[a] as f64);
                }
            }
            for k in 0..4 {
                let node = nodes[corner(k)];
                out[corner(k)] = (rho[k], std::array::from_fn(|a| (j[a][k] + 0.5 * self.force[a][node]) / rho[k]));
            }
        }
        if self.walls.any() {
            for (k, &node) in nodes.iter().enumerate() {
                if let Some(u) = self.walls.solid_velocity(node) {
                    out[k] = (self.params.density, u);
                }
            }
        }
        out
    }

    /// On a shared box, gathers the density and velocity (and with walls whether it is solid)
    /// of the nodes of other ranks that this rank's beads at `positions` (lattice units: its own
    /// and its ghosts) may read in this LB step ([`Fluid::cell_nodes`], which reads its own
    /// nodes directly): for each bead, the nodes of every cell within half a spacing of it along
    /// each axis (3 x 3 x 3), which it does not leave unless it moves half a spacing in one LB
    /// step, at Mach 0.87, faster than any flow the lattice keeps stable. Each rank asks the
    /// owners of the nodes it lacks, and each value is its owner's, bit for bit (a collective
    /// call).
    pub(crate) fn gather_probe(&mut self, positions: impl Iterator<Item = [f64; 3]>) {
        let whole = self.domain.whole();
        let mut ids = std::mem::take(&mut self.probe.ids);
        ids.clear();
        let owned = self.domain.owned().clone();
        let size = whole.size();
        for r in positions {
            let lo: [i64; 3] = r.map(|x| (x - PROBE_REACH).floor() as i64);
            // A bead whose 27 nodes are all this rank's asks for nothing.
            let inside = |a: usize| {
                owned[a].len() == size[a] || (lo[a] >= owned[a].start as i64 && lo[a] + 2 < owned[a].end as i64)
            };
            if (0..3).all(inside) {
                continue;
            }
            for d in 0..27 {
                let at: [i64; 3] = std::array::from_fn(|a| lo[a] + (d / [1, 3, 9][a] % 3) as i64);
                let id = whole.wrap(at);
                if self.domain.owned_node(id).is_none() {
                    ids.push(id);
                }
            }
        }
        ids.sort_unstable();
        ids.dedup();
        let stride = if self.walls.any() { 5 } else { 4 };
        let value = |fluid: &Self, node: usize| {
            let (rho, u) = fluid.density_velocity(node);
            let solid = if fluid.walls.solid_velocity(node).is_some() { 1.0 } else { 0.0 };
            [rho, u[0], u[1], u[2], solid]
        };
        let mut values = std::mem::take(&mut self.probe.values);
        values.clear();
        values.resize(stride * ids.len(), 0.0);
        // Asked of each owner: (place in `ids`, id) per rank.
        let grid = self.ranks.layout();
        let mut asked: Vec<Vec<usize>> = vec![vec![]; self.ranks.count()];
        let mut ask: Vec<Vec<u8>> = vec![vec![]; self.ranks.count()];
        for (k, &id) in ids.iter().enumerate() {
            let owner = crate::ranks::owner_on(size, grid, whole.coords(id));
            asked[owner].push(k);
            ask[owner].extend_from_slice(&(id as u64).to_le_bytes());
        }
        let clock = std::time::Instant::now();
        let wanted = self.ranks.all_to_all(&ask);
        let answers: Vec<Vec<u8>> = wanted
            .iter()
            .map(|bytes| {
                let mut out = Vec::with_capacity(bytes.len() / 8 * stride * 8);
                for id in bytes.chunks_exact(8).map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")) as usize) {
                    let node = self.domain.owned_node(id).expect("asked of the node's owner");
                    value(self, node)[..stride].iter().for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
                }
                out
            })
            .collect();
        let answered = self.ranks.all_to_all(&answers);
        self.comm.collectives += clock.elapsed().as_secs_f64();
        for (places, bytes) in asked.iter().zip(&answered) {
            let mut got = bytes.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")));
            for &k in places {
                values[stride * k..stride * (k + 1)]
                    .iter_mut()
                    .for_each(|v| *v = got.next().expect("an answer per node"));
            }
        }
        self.probe = Probe { ids, values, stride };
    }

    /// Adds `f` to the force density of the node with global id `id` if this process owns
    /// it ([`Fluid::add_force_density`]): a coupling's deposit, which every rank of a shared box
    /// computes for every bead it holds whose cell touches its nodes (its own and its ghosts).
    pub(crate) fn deposit_force(&mut self, id: usize, f: [f64; 3]) {
        if let Some(node) = self.domain.owned_node(id) {
            self.add_force_density(node, f);
        }
    }

    /// [`Fluid::add_to_population`] at the node with global id `id` if this process owns it.
    pub(crate) fn deposit_population(&mut self, id: usize, q: usize, dn: f64) {
        if let Some(node) = self.domain.owned_node(id) {
            self.add_to_population(node, q, dn);
        }
    }

    /// Momentum flux `Pi = sum_i n_i c_i c_i` of node `node` as `[xx, yy, zz, xy, xz, yz]`
    /// (pre-collision; the equilibrium part is `rho c_s^2 I + rho u u`).
    pub fn stress(&self, node: usize) -> [f64; 6] {
        let p = self.populations(node);
        let mut s = [0.0; 6];
        for (i, v) in p.as_ref().iter().enumerate() {
            let c = L::VELOCITIES[i].map(f64::from);
            let pairs = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
            for (k, (a, b)) in pairs.into_iter().enumerate() {
                s[k] += v * c[a] * c[b];
            }
        }
        s
    }

    /// Total mass of the fluid nodes, `sum rho`: summed node by node in index order within each
    /// z plane, and the planes in z order (the whole box's on every rank of a shared one).
    pub fn total_mass(&self) -> f64 {
        self.sum_by_plane(|c| [self.density(c)])[0]
    }

    /// The owned fluid nodes, in index order.
    fn fluid_node_indices(&self) -> impl Iterator<Item = usize> + '_ {
        self.owned_nodes().filter(|&c| self.walls.kind(c) == NodeKind::Fluid)
    }

    /// Total raw momentum of the fluid nodes, `sum j` (without the pending half force), summed
    /// as [`Fluid::total_mass`] is.
    pub fn total_momentum(&self) -> [f64; 3] {
        self.sum_by_plane(|c| self.momentum_density(c))
    }

    /// A fingerprint of the state: a 64-bit hash (FNV-1a) of every node's populations, bit for
    /// bit, node by node within each z plane and the planes in z order, and of the step count.
    /// Two runs with the same fingerprint are in the same state, however their box was shared
    /// (on a shared box, a collective call that every rank returns the same value from).
    pub fn fingerprint(&self) -> u64 {
        let hashes = self.by_plane(1, f64::from_bits(Fnv::default().0), |k, h| {
            let mut fnv = Fnv(h[0].to_bits());
            for node in self.domain.owned_in_plane(k) {
                self.populations(node).as_ref().iter().for_each(|v| fnv.add(v.to_bits()));
            }
            h[0] = f64::from_bits(fnv.0);
        });
        let mut h = Fnv::default();
        hashes.iter().for_each(|p| h.add(p.to_bits()));
        h.add(self.steps);
        h.0
    }

    /// `sum f(node)` over the fluid nodes of the box: node by node in index order within each z
    /// plane, then the planes in z order, so that the sum does not depend on how the box is
    /// shared ([`Fluid::by_plane`]).
    fn sum_by_plane<const K: usize>(&self, f: impl Fn(usize) -> [f64; K]) -> [f64; K] {
        let total = self.sums_by_plane(K, |node, acc| {
            let v = f(node);
            (0..K).for_each(|a| acc[a] += v[a]);
        });
        std::array::from_fn(|a| total[a])
    }

    /// [`Fluid::sum_by_plane`] of `k` sums, which `add(node, sums)` adds each node to.
    fn sums_by_plane(&self, k: usize, add: impl Fn(usize, &mut [f64])) -> Vec<f64> {
        let sums = self.by_plane(k, 0.0, |p, s| {
            self.domain
                .owned_in_plane(p)
                .filter(|&c| self.walls.kind(c) == NodeKind::Fluid)
                .for_each(|node| add(node, s))
        });
        let mut total = vec![0.0; k];
        sums.chunks_exact(k).for_each(|s| (0..k).for_each(|a| total[a] += s[a]));
        total
    }

    /// `k` running values per z plane of the box, each started at `start` and passed through
    /// `add(array plane, values)` for every plane of every rank in the box's order: on a shared
    /// box the ranks along y add their rows of a plane one after the other
    /// ([`Ranks::carry_along_y`]), and the planes' finished values meet on every rank bit for bit
    /// ([`Ranks::merge`]), so they do not depend on how the box is shared (a collective call).
    fn by_plane(&self, k: usize, start: f64, add: impl Fn(usize, &mut [f64])) -> Vec<f64> {
        let planes = self.domain.owned_planes();
        let mut running = vec![start; k * planes.len()];
        let last = self.ranks.carry_along_y(self.ranks.layout(), &mut running, |running| {
            for (p, s) in planes.clone().zip(running.chunks_exact_mut(k)) {
                add(p, s);
            }
        });
        if !self.domain.is_shared() {
            return running;
        }
        let mut values = vec![0.0f64; k * self.size()[2]];
        if last {
            let z0 = self.domain.owned()[2].start;
            values[k * z0..k * (z0 + planes.len())].copy_from_slice(&running);
        }
        self.ranks.merge(&mut values);
        values
    }

    /// Adds `f` to the force density of node `node` for the next step (momentum per node per
    /// step). The step applies it with second-order accuracy and then clears it. At a solid
    /// node it goes to the node's wall instead ([`Fluid::wall_impulse`]).
    pub fn add_force_density(&mut self, node: usize, f: [f64; 3]) {
        self.check_owned(node);
        if self.walls.absorb(&self.domain, node, f) {
            return;
        }
        for a in 0..3 {
            self.force[a][node] += f[a];
        }
        self.forced_blocks[node / FORCE_BLOCK] = true;
    }

    /// The force density the next step will apply at node `node`.
    pub fn force_density(&self, node: usize) -> [f64; 3] {
        self.check_node(node);
        std::array::from_fn(|a| self.force[a][node])
    }

    /// Sets a persistent external force density `g([x, y, z])` (for example a Kolmogorov or
    /// gravity-like body force): it is applied every step, on top of what is added per step.
    /// Refuses non-finite values.
    pub fn set_external_force_density(&mut self, g: impl Fn([usize; 3]) -> [f64; 3]) -> Result<()> {
        let n = self.n_nodes();
        let mut ext = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let checked = (0..n).try_for_each(|node| {
            let v = g(self.coords(node));
            self.check_force_density(v)?;
            (0..3).for_each(|a| ext[a][node] = v[a]);
            Ok(())
        });
        self.agree(checked)?;
        for a in 0..3 {
            self.force[a].iter_mut().zip(&ext[a]).for_each(|(f, e)| *f += e);
        }
        self.forced_blocks.fill(true);
        self.external_force = Some(External::Field(ext));
        Ok(())
    }

    /// `checked`, this rank's verdict on an input, made every rank's on a shared box (a
    /// collective call): the failing rank returns its error, the others [`Error::OtherRank`].
    pub(crate) fn agree(&self, checked: Result<()>) -> Result<()> {
        if self.domain.is_shared() {
            return self.ranks.agree(checked, self.steps);
        }
        checked
    }

    /// Refuses an external force density that is not finite, or that alone changes a node's
    /// velocity by the speed of sound or more in one step (`|g| >= rho c_s`).
    fn check_force_density(&self, g: [f64; 3]) -> Result<()> {
        let largest = self.params.density * L::CS2.sqrt();
        let size = g.iter().map(|x| x * x).sum::<f64>().sqrt();
        if size.is_nan() || size >= largest {
            return Err(Error::invalid(
                "external force density",
                format!("{g:?}"),
                format!(
                    "finite, |g| < rho c_s = {} (lattice units; one step of a larger force moves the fluid faster \
                     than sound)",
                    significant(largest)
                ),
            ));
        }
        Ok(())
    }

    /// Sets a persistent uniform external force density `g` (a pressure gradient, gravity):
    /// [`Fluid::set_external_force_density`] with the same `g` at every node, kept as one
    /// vector rather than a field. Refuses non-finite values.
    pub fn set_uniform_force_density(&mut self, g: [f64; 3]) -> Result<()> {
        self.check_force_density(g)?;
        for a in 0..3 {
            self.force[a].iter_mut().for_each(|f| *f += g[a]);
        }
        self.forced_blocks.fill(true);
        self.external_force = Some(External::Uniform(g));
        Ok(())
    }

    /// One LB step: stream, collide (with noise and the pending force) and clear the force.
    /// Fails with [`Error::NonFinite`] when the state turned NaN or infinite and with
    /// [`Error::NegativeDensity`] when a node's density reached zero or below, naming the node
    /// (both checked on the way, at no extra pass over memory; the node is looked up only when
    /// the step failed). A fluid with an external force also fails with [`Error::FlowTooFast`]
    /// once its mean flow passes the collision's stable flow speed (checked every
    /// 256 steps). The check reads the state the
    /// previous step left, which the in-place step then overwrites: after an error the fluid
    /// holds the state one step past the bad one (stepping it again is refused the same way).
    pub fn step(&mut self) -> Result<()> {
        let forced = self.forced_blocks.contains(&true);
        let input = StepInput {
            domain: &self.domain,
            relax: &self.relax,
            key: crate::rng::key(self.params.seed),
            step: self.steps,
            gaussian: self.params.variates == Variates::Gaussian,
            rest_density: self.params.density,
            force: forced.then(|| [&self.force[0][..], &self.force[1][..], &self.force[2][..]]),
            forced_blocks: &self.forced_blocks,
            simd: self.execution.simd(),
        };
        let even = !self.after_even;
        let noise = self.params.noise.effective(self.params.kt);
        let (pops, planes) = (&mut self.pops, &mut self.planes);
        assert_eq!(planes.len(), self.domain.owned_planes().len(), "a summary per owned plane");
        planes.fill(PlaneSummary::default());
        // The sheared faces' pass over some planes, once they are stepped (nothing in a box at rest).
        let (t, domain, rho) = (self.steps as f64, &self.domain, self.params.density);
        let mut sheared = self.sheared.as_mut();
        let mut shear = |pops: &mut Store, planes: std::ops::Range<usize>| {
            if let Some(faces) = sheared.as_mut() {
                faces.apply::<L>(pops, domain, even, t, rho, planes);
            }
        };
        if self.domain.is_shared() {
            let messages = (&mut self.halo, &self.ranks, &mut self.comm);
            self.execution.install(|| shared_step::<L>(pops, even, noise, &input, planes, messages, &mut shear));
        } else {
            let all = 0..self.domain.grid().size()[2];
            self.execution.install(|| {
                L::step(pops, even, noise, &input, Block { z0: 0, rows: 0..domain.grid().size()[1] }, planes);
                shear(pops, all);
            });
        }
        if self.walls.any() {
            self.walls.bounce::<L>(&mut self.pops, !even, self.params.density);
            let clock = std::time::Instant::now();
            self.walls.account(&self.domain, &self.ranks, self.ranks.layout());
            if self.domain.is_shared() {
                self.comm.collectives += clock.elapsed().as_secs_f64();
            }
        }
        self.after_even = even;
        self.steps += 1;
        if forced {
            match &self.external_force {
                Some(External::Field(ext)) => (0..3).for_each(|a| self.force[a].copy_from_slice(&ext[a])),
                Some(External::Uniform(g)) => (0..3).for_each(|a| self.force[a].fill(g[a])),
                None => {
                    // Only the blocks that carried a force are cleared.
                    let n = self.n_nodes();
                    for (b, flag) in self.forced_blocks.iter_mut().enumerate().filter(|(_, f)| **f) {
                        let nodes = b * FORCE_BLOCK..n.min((b + 1) * FORCE_BLOCK);
                        self.force.iter_mut().for_each(|f| f[nodes.clone()].fill(0.0));
                        *flag = false;
                    }
                }
            }
        }
        let clock = std::time::Instant::now();
        let checked = self.agree(self.check_step());
        if self.domain.is_shared() {
            self.comm.collectives += clock.elapsed().as_secs_f64();
        }
        checked?;
        // The mean flow is the whole box's (collective), checked once every rank's nodes passed.
        if self.external_force.is_some() && self.steps.is_multiple_of(FLOW_CHECK_EVERY) {
            return self.check_mean_flow();
        }
        Ok(())
    }

    /// The checks of [`Fluid::step`] on this process's planes.
    fn check_step(&self) -> Result<()> {
        let mass = self.planes.iter().map(|p| p.mass).sum::<f64>();
        let min_density = self.planes.iter().map(|p| p.min_density).fold(f64::INFINITY, f64::min);
        if !mass.is_finite() {
            let index = self.find_in_plane(|p| !p.mass.is_finite(), |d| if d.is_finite() { 0.0 } else { -1.0 });
            Err(Error::NonFinite { step: self.steps, field: "density", part: "fluid node", index: index as u64 })
        } else if min_density <= 0.0 {
            let node = self.find_in_plane(|p| p.min_density == min_density, |d| d);
            Err(Error::NegativeDensity {
                step: self.steps,
                node: self.coords(node),
                density: min_density,
                cause: String::new(),
            })
        } else {
            Ok(())
        }
    }

    /// Refuses a mean flow past the collision's stable flow speed ([`super::flow_limit`]): a
    /// body force accelerates a periodic box without bound, since nothing dissipates a uniform
    /// flow. One pass over the populations every [`FLOW_CHECK_EVERY`] steps of a forced fluid;
    /// the limit is worked out (once, remembered) only for a flow faster than `0.05 a/tau`.
    fn check_mean_flow(&self) -> Result<()> {
        let mass = self.total_mass();
        let speed = self.total_momentum().iter().map(|p| p * p).sum::<f64>().sqrt() / mass;
        if speed <= 0.05 {
            return Ok(());
        }
        let limit = flow_limit_in::<L>(&self.params.collision, self.execution.limits())?;
        if speed < limit {
            return Ok(());
        }
        Err(Error::FlowTooFast { step: self.steps, speed, limit, mach: speed / L::CS2.sqrt() })
    }

    /// After a failed step (rare): the node of the first plane the kernel flagged (`flagged`)
    /// that minimises `key` of the density it had when the step collided it. The kernel keeps
    /// per plane only its mass and smallest density (tracking the node in the hot loop was
    /// measurably slower: docs/architecture.md); the node is found from the post-collision populations, whose sum is the
    /// pre-collision density (the collision conserves mass).
    fn find_in_plane(&self, flagged: impl Fn(&PlaneSummary) -> bool, key: impl Fn(f64) -> f64) -> usize {
        let grid = self.domain.grid();
        let z = self.planes.iter().position(flagged).unwrap_or(0) + self.domain.owned_planes().start;
        let collided = |node: usize| -> f64 {
            (0..L::Q).map(|q| self.pops.get(layout::written::<L>(grid, node, q, self.after_even), self.rest(q))).sum()
        };
        let nodes = self.domain.owned_in_plane(z);
        let first = nodes.start;
        nodes.min_by(|&a, &b| key(collided(a)).total_cmp(&key(collided(b)))).unwrap_or(first)
    }

    /// `steps` steps; stops at the first non-finite state.
    pub fn run(&mut self, steps: u64) -> Result<()> {
        (0..steps).try_for_each(|_| self.step())
    }
}

/// How far (lattice spacings) a bead may move along an axis within one LB step on a shared box
/// ([`Fluid::gather_probe`]).
const PROBE_REACH: f64 = 0.5;

/// The nodes of other ranks a shared box's beads may read in one LB step
/// ([`Fluid::gather_probe`]): global ids, sorted, and `[rho, u_x, u_y, u_z]` of each, followed with walls by whether it is solid.
#[derive(Debug, Clone, Default)]
struct Probe {
    ids: Vec<usize>,
    values: Vec<f64>,
    /// Values per node: 4, or 5 with walls.
    stride: usize,
}

impl Probe {
    /// The density and velocity of node `id`.
    ///
    /// # Panics
    /// If the node was not gathered: a bead moved half a lattice spacing or more along an axis
    /// in one LB step, faster than any flow the lattice keeps stable.
    fn get(&self, id: usize) -> (f64, [f64; 3]) {
        let v = self.of(id);
        (v[0], [v[1], v[2], v[3]])
    }

    /// Whether node `id` is solid (panics as [`Probe::get`]).
    fn is_solid(&self, id: usize) -> bool {
        self.of(id).get(4).is_some_and(|&s| s != 0.0)
    }

    fn of(&self, id: usize) -> &[f64] {
        let Ok(k) = self.ids.binary_search(&id) else {
            panic!(
                "node {id} was not gathered for the beads of this LB step: a bead moved half a lattice spacing or \
                 more along an axis within one LB step (Mach 0.87, faster than any flow the lattice keeps stable)"
            );
        };
        &self.values[self.stride * k..self.stride * (k + 1)]
    }
}

/// One projection of [`Fluid::thermalize`]: the part of mode `slot` along a weight over the
/// fluid nodes (uniform, or `(-1)^(r_a)` along axis `a`), summed over the stream, then removed.
#[derive(Debug, Clone)]
struct Projection {
    slot: usize,
    staggered: Option<usize>,
    /// The part along the weight, `sum w m_slot / sum w^2`.
    along: f64,
}

impl Projection {
    fn new(slot: usize, staggered: Option<usize>) -> Self {
        Projection { slot, staggered, along: 0.0 }
    }
    fn weight(&self, c: &[usize; 3]) -> f64 {
        match self.staggered {
            Some(a) if !c[a].is_multiple_of(2) => -1.0,
            _ => 1.0,
        }
    }
    /// Removes the part from node `c`'s modes.
    fn apply(&self, c: &[usize; 3], m: &mut [f64; SLOTS]) {
        m[self.slot] -= self.weight(c) * self.along;
    }
}

/// One step of a rank's brick ([`super::halo`]): its boundary (its first and last planes, and
/// the first and last rows of the planes between, where y is shared), then its interior while
/// the ghost layers' populations travel, then what arrived into its arrays. `shear` resamples the
/// sheared faces' rows of the planes it is given ([`super::sheared_faces`]) once they are
/// stepped, the boundary planes' before their values travel (sheared boxes are cut into slabs of
/// whole planes only).
fn shared_step<L: Lattice>(
    pops: &mut Store,
    even: bool,
    noise: Noise,
    input: &StepInput,
    planes: &mut [PlaneSummary],
    (halo, ranks, comm): (&mut Halo, &Ranks, &mut CommTime),
    shear: &mut impl FnMut(&mut Store, std::ops::Range<usize>),
) {
    let domain = input.domain;
    let clock = std::time::Instant::now();
    let mut interior = 0.0;
    // The boundary first: what it produces travels while the interior steps.
    let (z0, rows) = (domain.owned_planes().start, domain.owned_rows());
    let last = planes.len() - 1;
    let all = |z0: usize| Block { z0, rows: rows.clone() };
    L::step(pops, even, noise, input, all(z0), &mut planes[..1]);
    if last > 0 {
        L::step(pops, even, noise, input, all(z0 + last), &mut planes[last..]);
    }
    // The sheared faces' rows of the boundary planes before their values travel.
    shear(pops, z0..z0 + 1);
    if last > 0 {
        shear(pops, z0 + last..z0 + last + 1);
    }
    // Where y is shared, the first and last rows of the planes between are boundary too.
    let shared_y = domain.shared_axes()[1];
    let inner = if shared_y { rows.start + 1..(rows.end - 1).max(rows.start + 1) } else { rows.clone() };
    if last > 1 && shared_y {
        let between = &mut planes[1..last];
        L::step(pops, even, noise, input, Block { z0: z0 + 1, rows: rows.start..rows.start + 1 }, between);
        if rows.len() > 1 {
            L::step(pops, even, noise, input, Block { z0: z0 + 1, rows: rows.end - 1..rows.end }, between);
        }
    }
    let boundary = clock.elapsed().as_secs_f64();
    match pops {
        Store::F64(v) => halo.pack::<L, f64>(v, domain, even),
        Store::F32(v) => halo.pack::<L, f32>(v, domain, even),
    }
    let mut interior_done = clock;
    halo.exchange(ranks, || {
        let start = std::time::Instant::now();
        if last > 1 && !inner.is_empty() {
            L::step(pops, even, noise, input, Block { z0: z0 + 1, rows: inner.clone() }, &mut planes[1..last]);
            shear(pops, z0 + 1..z0 + last);
        }
        interior = start.elapsed().as_secs_f64();
        interior_done = std::time::Instant::now();
    });
    comm.waiting += interior_done.elapsed().as_secs_f64();
    match pops {
        Store::F64(v) => halo.unpack::<L, f64>(v, domain, even),
        Store::F32(v) => halo.unpack::<L, f32>(v, domain, even),
    }
    comm.halo += clock.elapsed().as_secs_f64() - boundary - interior;
}

/// Where a rank's steps spent their time talking to the others, in seconds
/// ([`Fluid::comm_time`]): what the step measures on its way, not a model.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CommTime {
    /// The ghost planes' exchange outside the interior update: packing, waiting for the
    /// messages once the interior planes are done, unpacking.
    pub halo: f64,
    /// Of `halo`, the waiting: the part of the exchange the interior update did not hide.
    pub waiting: f64,
    /// The small collectives: every step's check that no rank failed, and the gather of the
    /// nodes the beads read.
    pub collectives: f64,
}

/// A persistent external force density, restored into the force field after every step.
#[derive(Debug, Clone)]
enum External {
    /// The same at every node ([`Fluid::set_uniform_force_density`]).
    Uniform([f64; 3]),
    /// A field, x, y and z components of every node.
    Field([Vec<f64>; 3]),
}

/// [`External`] in a checkpoint.
#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
enum ExternalState<'a> {
    Uniform([f64; 3]),
    Field([std::borrow::Cow<'a, [f64]>; 3]),
}

/// One rank's owned nodes of a shared box, on their way to rank 0 ([`Fluid::whole_state`]).
#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
struct Slab {
    /// Node kinds of the owned nodes.
    kinds: Vec<u8>,
    /// Population plane by plane, the owned nodes of each.
    pops: super::storage::StoredValues<'static>,
    force: [Vec<f64>; 3],
    /// Per owned node, whether its block carries a pending force.
    flags: Vec<bool>,
    field: Option<[Vec<f64>; 3]>,
}

/// The values at the nodes `part` of each of `fields` fields of `n` values, one field after
/// the other.
#[cfg(feature = "serde")]
fn fields_part<T: Copy>(v: &[T], n: usize, fields: usize, part: impl Iterator<Item = usize> + Clone) -> Vec<T> {
    (0..fields).flat_map(|f| part.clone().map(move |i| v[f * n + i])).collect()
}

/// Copies, for each of `fields` fields of `len = (mine, box)` values each, the rows `rows(k)`
/// gives (this rank's indices, the box's), `k = 0, 1, ...` until it gives none.
#[cfg(feature = "serde")]
fn copy_rows<T: Copy>(
    to: &mut [T],
    from: &[T],
    (mine, whole): (usize, usize),
    fields: usize,
    rows: impl Fn(usize) -> Option<(std::ops::Range<usize>, std::ops::Range<usize>)>,
) {
    for f in 0..fields {
        for (to_rows, from_rows) in (0..).map_while(&rows) {
            to[f * mine..][to_rows].copy_from_slice(&from[f * whole..][from_rows]);
        }
    }
}

/// The fluid's state in a checkpoint ([`Fluid::state`]): borrowed when written, owned when read.
#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
pub(crate) struct FluidState<'a> {
    pops: super::storage::StoredValues<'a>,
    after_even: bool,
    force: [std::borrow::Cow<'a, [f64]>; 3],
    forced_blocks: std::borrow::Cow<'a, [bool]>,
    external_force: Option<ExternalState<'a>>,
    walls: std::borrow::Cow<'a, Walls>,
    steps: u64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::{D3Q18, D3Q19};

    /// `cell_nodes` gives `density_velocity` of the 8 corners bit for bit: both phases of the
    /// in-place step, both precisions, with a pending force, cells across every box edge and
    /// grids of 1 and 2 nodes along an axis.
    fn cell_nodes_match<L: Lattice>() {
        for size in [[5, 4, 3], [1, 2, 3]] {
            for precision in [Precision::F64, Precision::F32] {
                let params = FluidParams::new(size, CollisionParams::new(-1.3))
                    .with_temperature(1e-4, Noise::AllModes)
                    .with_precision(precision);
                let mut fluid = Fluid::<L>::new(params).expect("valid");
                fluid.thermalize(7);
                for steps in 0..2 {
                    fluid.add_force_density(fluid.node(0, size[1] - 1, size[2] - 1), [1e-4, -2e-4, 3e-4]);
                    for node in 0..fluid.n_nodes() {
                        let lo = fluid.coords(node);
                        let corners = fluid.cell_nodes(lo);
                        for (k, got) in corners.iter().enumerate() {
                            let at = std::array::from_fn(|a| (lo[a] + ((k >> a) & 1)) as i64);
                            let want = fluid.density_velocity(fluid.node_wrapped(at));
                            assert_eq!(
                                got.0.to_bits(),
                                want.0.to_bits(),
                                "{} {size:?} {precision} step {steps}",
                                L::NAME
                            );
                            assert_eq!(got.1.map(f64::to_bits), want.1.map(f64::to_bits));
                        }
                    }
                    fluid.step().expect("stable");
                }
            }
        }
    }

    #[test]
    fn cell_nodes_are_density_velocity_of_the_corners() {
        cell_nodes_match::<D3Q18>();
        cell_nodes_match::<D3Q19>();
    }
}
