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
use super::layout;
use super::noise::{Noise, Variates, relaxation};
use super::storage::{Precision, Real, Store, load};
use super::stream_collide::{self, FORCE_BLOCK, PlaneSummary, StepInput};
use super::walls::{NodeKind, Wall, Walls};
use crate::domain::Domain;
use crate::error::{Error, Result, check_non_negative, check_positive, significant};
use crate::execution::Execution;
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

    /// Refuses anything outside its valid range: see each field, and
    /// [`max_viscosity`].
    pub fn validate<L: Lattice>(&self) -> Result<()> {
        Domain::new(self.size)?;
        check_positive("density rho", self.density)?;
        check_non_negative("temperature kT", self.kt)?;
        self.collision.validate()?;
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
/// index as slices do, and panic for one past the grid, naming the grid.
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
    planes: Vec<PlaneSummary>,
    steps: u64,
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
        params.validate::<L>()?;
        let domain = Domain::new(params.size)?;
        let n = domain.len();
        check_memory::<L>(&params, n)?;
        let mut fluid = Fluid {
            relax: relaxation::<L>(&params.collision, params.kt, params.noise),
            params,
            domain,
            execution: Execution::default(),
            pops: Store::new(params.precision, L::Q * n),
            after_even: false,
            force: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            forced_blocks: vec![false; n.div_ceil(FORCE_BLOCK)],
            external_force: None,
            walls: Walls::new(n),
            planes: vec![PlaneSummary::default(); params.size[2]],
            steps: 0,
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

    /// Restores [`Fluid::state`] into a fluid of the same parameters.
    #[cfg(feature = "serde")]
    pub(crate) fn set_state(&mut self, state: FluidState<'_>) -> Result<()> {
        let n = self.n_nodes();
        let sizes_fit = state.pops.len() == self.pops.len()
            && state.force.iter().all(|f| f.len() == n)
            && state.forced_blocks.len() == self.forced_blocks.len()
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
    /// The threads and kernel variant it steps with.
    pub fn execution(&self) -> &Execution {
        &self.execution
    }
    /// Steps with `execution` from now on (bit-identical results, other speed).
    pub fn set_execution(&mut self, execution: Execution) {
        self.execution = execution;
    }
    /// Nodes along x, y, z.
    pub fn size(&self) -> [usize; 3] {
        self.params.size
    }
    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.domain.len()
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
        self.domain.grid().wrap(r)
    }
    /// Coordinates of node `node`.
    pub fn coords(&self, node: usize) -> [usize; 3] {
        self.check_node(node);
        self.domain.coords(node)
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
    /// fluid node links to another becomes non-periodic in [`Fluid::domain`].
    pub fn add_wall(&mut self, wall: Wall) -> Result<usize> {
        if !wall.shape.is_valid() {
            return Err(Error::invalid("wall shape", format!("{:?}", wall.shape), "finite numbers"));
        }
        let shape = wall.shape.clone();
        self.add_wall_nodes(wall, |p| shape.contains(p.map(|x| x as f64)))
    }

    /// [`Fluid::add_wall`] on the nodes `solid([x, y, z])` picks (the wall's shape is kept for
    /// the record, not used): a geometry given per node, read from an image for example.
    pub fn add_wall_nodes(&mut self, wall: Wall, solid: impl Fn([usize; 3]) -> bool) -> Result<usize> {
        let u = wall.velocity;
        let speed = u.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !speed.is_finite() {
            return Err(Error::invalid("wall velocity", format!("{u:?}"), "finite (a / tau)"));
        }
        if speed > 0.0 {
            check_flow::<L>(&self.params.collision, speed, self.execution.limits())?;
        }
        let taken = self.walls.add::<L>(&self.domain, wall, self.params.density, solid)?;
        let rest = equilibrium::<L>(self.params.density, u);
        taken.iter().for_each(|&node| self.set_populations(node, &rest));
        let periodic = self.walls.periodic::<L>(&self.domain);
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
        (0..8).filter(|&k| self.walls.solid_velocity(cell.corner_node(k)).is_some()).fold(0, |m, k| m | 1 << k)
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

    /// Number of fluid nodes (all of them without walls).
    pub fn n_fluid_nodes(&self) -> usize {
        self.walls.fluid_nodes()
    }

    /// Number of boundary links (fluid node to solid node), the work of a bounce-back pass.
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
        self.check_node(node);
        let mut p = L::Populations::default();
        let at = layout::slots::<L>(self.domain.grid(), node, !self.after_even);
        for (q, v) in p.as_mut().iter_mut().enumerate() {
            *v = self.pops.get(at[q], self.rest(q));
        }
        p
    }

    /// Overwrites the populations of node `node` (no check: a state is what the user makes it).
    pub fn set_populations(&mut self, node: usize, n: &L::Populations) {
        self.check_node(node);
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
        self.check_node(node);
        if self.walls.absorb(node, L::VELOCITIES[q].map(|c| c as f64 * dn)) {
            return;
        }
        let i = layout::slot::<L>(self.domain.grid(), node, q, !self.after_even);
        self.pops.set(i, self.pops.get(i, self.rest(q)) + dn, self.rest(q));
    }

    /// Sets every node to the equilibrium of eq. 2 at `(rho, u) = state([x, y, z])`.
    /// Refuses a non-positive or non-finite density, `|u| >= c_s`, and a top speed beyond which
    /// a uniform flow is linearly unstable with this collision ([`super::flow_limit`]; Mach 0.73
    /// on D3Q19 at `lambda = -1.5`, 0.10 at -1.99); nothing is changed then.
    pub fn set_equilibrium(&mut self, state: impl Fn([usize; 3]) -> (f64, [f64; 3])) -> Result<()> {
        let mut top: f64 = 0.0;
        for node in self.fluid_node_indices() {
            let (rho, u) = state(self.coords(node));
            check_positive("density rho", rho)?;
            let u2 = u.iter().map(|v| v * v).sum::<f64>();
            if u2.is_nan() || u2 >= L::CS2 {
                return Err(Error::invalid("velocity |u|", u2.sqrt(), format!("|u| < c_s = {:.4}", L::CS2.sqrt())));
            }
            top = top.max(u2.sqrt());
        }
        if top > 0.0 {
            check_flow::<L>(&self.params.collision, top, self.execution.limits())?;
        }
        for node in 0..self.n_nodes() {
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
    pub fn thermalize(&mut self, seed: u64) {
        let n = self.n_nodes();
        let rho = self.params.density;
        let mu = self.params.kt / L::CS2;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut modes = vec![[0.0f64; SLOTS]; n];
        for m in &mut modes {
            for mode in L::MODES {
                let g: f64 = StandardNormal.sample(&mut rng);
                m[mode.slot] = (mu * rho * mode.norm).sqrt() * g;
            }
        }
        // Remove what the step conserves, over the fluid nodes: the mean mass (slot 0), the mean
        // momentum (slots 1..=3) unless walls take it up, and, along an axis a that is even and
        // periodic or closed by walls, the staggered momentum sum_r (-1)^(r_a) j_a(r): the step
        // only flips its sign (docs/validation.md), so it never thermalises and starts at zero.
        let coords: Vec<[usize; 3]> = (0..n).map(|c| self.coords(c)).collect();
        let fluid: Vec<bool> = (0..n).map(|c| self.walls.kind(c) == NodeKind::Fluid).collect();
        let project = |modes: &mut [[f64; SLOTS]], slot: usize, weight: &dyn Fn(&[usize; 3]) -> f64| {
            let nodes = || modes.iter().zip(&coords).zip(&fluid).filter(|(_, f)| **f).map(|(mc, _)| mc);
            let norm: f64 = nodes().map(|(_, c)| weight(c).powi(2)).sum();
            let along = nodes().map(|(m, c)| weight(c) * m[slot]).sum::<f64>() / norm;
            modes.iter_mut().zip(&coords).zip(&fluid).filter(|(_, f)| **f).for_each(|((m, c), _)| {
                m[slot] -= weight(c) * along;
            });
        };
        project(&mut modes, 0, &|_| 1.0);
        let periodic = self.domain.periodic();
        for a in 0..3 {
            if !self.walls.any() {
                project(&mut modes, a + 1, &|_| 1.0);
            }
            if !periodic[a] || self.params.size[a].is_multiple_of(2) {
                project(&mut modes, a + 1, &|c| if c[a].is_multiple_of(2) { 1.0 } else { -1.0 });
            }
        }
        for (node, m) in modes.iter().enumerate() {
            if let Some(u) = self.walls.solid_velocity(node) {
                self.set_populations(node, &equilibrium::<L>(rho, u));
                continue;
            }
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
        self.check_node(node);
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
        self.check_node(node);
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
        // Precision and phase decided once per call, not per population.
        match (&self.pops, self.after_even) {
            (Store::F64(v), false) => self.cell_nodes_in::<f64, false>(v, lo),
            (Store::F64(v), true) => self.cell_nodes_in::<f64, true>(v, lo),
            (Store::F32(v), false) => self.cell_nodes_in::<f32, false>(v, lo),
            (Store::F32(v), true) => self.cell_nodes_in::<f32, true>(v, lo),
        }
    }

    /// Asks the cache for the populations [`Fluid::cell_nodes`] reads for the cell whose lower
    /// corner is node `corner`: a hint, issued a few beads ahead so that their scattered loads
    /// overlap (the periodic wrap is ignored: at a box edge a few lines are fetched in vain).
    pub(crate) fn prefetch_cell(&self, corner: usize) {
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

    /// Total mass of the fluid nodes, `sum rho`, summed node by node in index order.
    pub fn total_mass(&self) -> f64 {
        self.fluid_node_indices().map(|c| self.density(c)).sum()
    }

    /// The fluid nodes, in index order.
    fn fluid_node_indices(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.n_nodes()).filter(|&c| self.walls.kind(c) == NodeKind::Fluid)
    }

    /// Total raw momentum of the fluid nodes, `sum j` (without the pending half force), in index
    /// order.
    pub fn total_momentum(&self) -> [f64; 3] {
        let mut p = [0.0; 3];
        for node in self.fluid_node_indices() {
            let j = self.momentum_density(node);
            (0..3).for_each(|a| p[a] += j[a]);
        }
        p
    }

    /// Adds `f` to the force density of node `node` for the next step (momentum per node per
    /// step). The step applies it with second-order accuracy and then clears it. At a solid
    /// node it goes to the node's wall instead ([`Fluid::wall_impulse`]).
    pub fn add_force_density(&mut self, node: usize, f: [f64; 3]) {
        self.check_node(node);
        if self.walls.absorb(node, f) {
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
        for node in 0..n {
            let v = g(self.coords(node));
            self.check_force_density(v)?;
            (0..3).for_each(|a| ext[a][node] = v[a]);
        }
        for a in 0..3 {
            self.force[a].iter_mut().zip(&ext[a]).for_each(|(f, e)| *f += e);
        }
        self.forced_blocks.fill(true);
        self.external_force = Some(External::Field(ext));
        Ok(())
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
        self.execution.install(|| L::step(pops, even, noise, &input, planes));
        if self.walls.any() {
            self.walls.bounce::<L>(&mut self.pops, !even, self.params.density);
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
        } else if self.external_force.is_some() && self.steps.is_multiple_of(FLOW_CHECK_EVERY) {
            self.check_mean_flow()
        } else {
            Ok(())
        }
    }

    /// Refuses a mean flow past the collision's stable flow speed ([`super::flow_limit`]): a
    /// body force accelerates a periodic box without bound, since nothing dissipates a uniform
    /// flow. One pass over the populations every [`FLOW_CHECK_EVERY`] steps of a forced fluid;
    /// the limit is worked out (once, remembered) only for a flow faster than `0.05 a/tau`.
    fn check_mean_flow(&self) -> Result<()> {
        let mass = if self.walls.any() { self.total_mass() } else { self.planes.iter().map(|p| p.mass).sum::<f64>() };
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
        let plane = grid.stride()[2];
        let z = self.planes.iter().position(flagged).unwrap_or(0);
        let collided = |node: usize| -> f64 {
            (0..L::Q).map(|q| self.pops.get(layout::written::<L>(grid, node, q, self.after_even), self.rest(q))).sum()
        };
        (z * plane..(z + 1) * plane).min_by(|&a, &b| key(collided(a)).total_cmp(&key(collided(b)))).unwrap_or(z * plane)
    }

    /// `steps` steps; stops at the first non-finite state.
    pub fn run(&mut self, steps: u64) -> Result<()> {
        (0..steps).try_for_each(|_| self.step())
    }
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
