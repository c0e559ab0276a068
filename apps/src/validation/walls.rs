//! Flows between walls, against their exact solutions (docs/validation.md, "Walls"): plane
//! Poiseuille (with the wall's slip against the magic product `Lambda`), Poiseuille in a pipe,
//! Couette (steady and its start-up Fourier series) with the force on the walls, and the
//! thermal fluid's equipartition layer by layer.
//!
//! A slit of width `H` is a `nx x ny x (H + 2)` box with the solid layers `z = 0` and
//! `z = H + 1`: its walls lie half-way, at `z = 1/2` and `z = H + 1/2`.

use std::f64::consts::PI;

use lbmd::error::{Error, Result};
use lbmd::lattice::{CollisionParams, Fluid, FluidParams, Lattice, Noise, Precision, Wall};
use lbmd::observables::{BlockAverage, block_average};
use lbmd::shapes::Shape;

/// The two walls of a slit across z, solid below `lower` and above `upper`.
pub fn slit_walls(lower: f64, upper: f64) -> [Shape; 2] {
    [Shape::half_space([0.0, 0.0, 1.0], lower), Shape::half_space([0.0, 0.0, -1.0], -upper)]
}

/// The fluid of a slit of width `width` (nodes) along z, `nx x ny` across, with its lower wall
/// at rest and its upper wall moving at `top` (lattice units).
pub fn slit<L: Lattice>(params: FluidParams, width: usize, top: [f64; 3]) -> Result<Fluid<L>> {
    let mut fluid = Fluid::<L>::new(FluidParams { size: [params.size[0], params.size[1], width + 2], ..params })?;
    let [bottom, upper] = slit_walls(0.5, width as f64 + 0.5);
    fluid.add_wall(Wall::at_rest(bottom))?;
    fluid.add_wall(Wall::moving(upper, top))?;
    Ok(fluid)
}

/// Steps for a slit's slowest shear mode, `exp(-pi^2 nu t / H^2)`, to fall by `1e-12`, and
/// the ghosts' transient with it.
fn settle_steps(width: f64, nu: f64) -> u64 {
    (12.0 * 10f64.ln() * width * width / (PI * PI * nu)).ceil() as u64 + 200
}

/// Result of [`poiseuille_plates`].
#[derive(Debug, Clone, PartialEq)]
pub struct Poiseuille {
    /// `(z - 1/2, u_x, parabola)` at every fluid node, the parabola with the walls half-way.
    pub profile: Vec<(f64, f64, f64)>,
    /// Largest deviation from the parabola over its peak, `max |u - u_p| / u_max`.
    pub max_error: f64,
    /// The profile's mean offset from the parabola in units of `g / (2 rho nu)`: the slip of
    /// the half-way wall, which theory gives as `(16 Lambda - 3) / 12`.
    pub slip: f64,
    /// `(16 Lambda - 3) / 12` of the collision.
    pub slip_theory: f64,
    /// The force along x on the lower and on the upper wall (per unit area).
    pub wall_force: [f64; 2],
    /// `g H / 2` each: the body force on the fluid, shared by the two walls.
    pub wall_force_theory: f64,
    /// Change of the fluid's mass over the run.
    pub mass_change: f64,
}

/// Plane Poiseuille flow: a body force density `g` along x between walls at rest `width`
/// nodes apart, run to its steady state, against `u = g/(2 rho nu) (z - 1/2)(H + 1/2 - z)`.
pub fn poiseuille_plates<L: Lattice>(
    collision: CollisionParams,
    width: usize,
    g: f64,
    precision: Precision,
) -> Result<Poiseuille> {
    let params = FluidParams::new([1, 1, 0], collision).with_precision(precision);
    let mut fluid = slit::<L>(params, width, [0.0; 3])?;
    fluid.set_uniform_force_density([g, 0.0, 0.0])?;
    let mass = fluid.total_mass();
    let (h, nu) = (width as f64, collision.shear_viscosity());
    fluid.run(settle_steps(h, nu))?;
    let scale = g / (2.0 * nu);
    let profile: Vec<(f64, f64, f64)> = (1..=width)
        .map(|z| {
            let s = z as f64 - 0.5;
            (s, fluid.velocity(fluid.node(0, 0, z))[0], scale * s * (h - s))
        })
        .collect();
    let u_max = scale * h * h / 4.0;
    let max_error = profile.iter().map(|(_, u, p)| (u - p).abs()).fold(0.0, f64::max) / u_max;
    let slip = profile.iter().map(|(_, u, p)| u - p).sum::<f64>() / (h * scale);
    Ok(Poiseuille {
        max_error,
        slip,
        slip_theory: (16.0 * collision.magic() - 3.0) / 12.0,
        wall_force: [fluid.wall_force(0)[0], fluid.wall_force(1)[0]],
        wall_force_theory: g * h / 2.0,
        mass_change: fluid.total_mass() - mass,
        profile,
    })
}

/// Result of [`poiseuille_pipe`].
#[derive(Debug, Clone, PartialEq)]
pub struct PipeFlow {
    /// `(r, u_x, u_theory)` at every fluid node.
    pub profile: Vec<(f64, f64, f64)>,
    /// The flow rate `sum u_x` over a cross-section.
    pub flow_rate: f64,
    /// Hagen-Poiseuille's `pi R^4 g / (8 rho nu)`.
    pub flow_rate_theory: f64,
    /// The same at the radius `R_eff` of the fluid's cross-section, `pi R_eff^2` = its nodes
    /// (the staircase's own radius).
    pub flow_rate_area: f64,
    /// `max |u - u_theory| / u_max` over the fluid nodes.
    pub max_error: f64,
}

/// Poiseuille flow in a pipe of radius `radius` (nodes) along x, driven by `g`: the wall is a
/// cylinder's complement, a staircase on the lattice, so the error falls with the radius
/// instead of vanishing.
pub fn poiseuille_pipe<L: Lattice>(collision: CollisionParams, radius: f64, g: f64) -> Result<PipeFlow> {
    let n = (2.0 * radius).ceil() as usize + 3;
    let c = (n as f64 - 1.0) / 2.0;
    let mut fluid = Fluid::<L>::new(FluidParams::new([1, n, n], collision))?;
    fluid.add_wall(Wall::at_rest(Shape::cylinder([0.0, c, c], [1.0, 0.0, 0.0], radius).complement()))?;
    fluid.set_uniform_force_density([g, 0.0, 0.0])?;
    let nu = collision.shear_viscosity();
    fluid.run(settle_steps(2.0 * radius, nu))?;
    let theory = |r: f64| g / (4.0 * nu) * (radius * radius - r * r);
    let profile: Vec<(f64, f64, f64)> = (0..fluid.n_nodes())
        .filter(|&i| fluid.node_kind(i) == lbmd::lattice::NodeKind::Fluid)
        .map(|i| {
            let [_, y, z] = fluid.coords(i);
            let r = ((y as f64 - c).powi(2) + (z as f64 - c).powi(2)).sqrt();
            (r, fluid.velocity(i)[0], theory(r))
        })
        .collect();
    let max_error = profile.iter().map(|(_, u, t)| (u - t).abs()).fold(0.0, f64::max) / theory(0.0);
    let r_eff = (fluid.n_fluid_nodes() as f64 / PI).sqrt();
    Ok(PipeFlow {
        flow_rate: profile.iter().map(|p| p.1).sum(),
        flow_rate_area: PI * r_eff.powi(4) * g / (8.0 * nu),
        flow_rate_theory: PI * radius.powi(4) * g / (8.0 * nu),
        max_error,
        profile,
    })
}

/// Result of [`couette`].
#[derive(Debug, Clone, PartialEq)]
pub struct Couette {
    /// `(time, largest |u - Fourier series| / U)` at each sampled time of the start-up.
    pub startup: Vec<(u64, f64)>,
    /// `(z - 1/2, u_x / U, series / U)` at the sampled time nearest `H^2 / (10 nu)`.
    pub startup_profile: Vec<(f64, f64, f64)>,
    /// Largest `|u - U (z - 1/2) / H| / U` in the steady state.
    pub steady_error: f64,
    /// The force along x on the lower and the upper wall in the steady state (per unit area).
    pub wall_force: [f64; 2],
    /// `eta U / H`: the shear stress `rho nu U / H` on the area of one node.
    pub wall_force_theory: f64,
}

/// The Couette start-up series `u(s, t) / U = s/H - (2/pi) sum_n (-1)^(n+1) sin(n pi s / H)
/// exp(-n^2 pi^2 nu t / H^2) / n`, `s` the distance from the wall at rest.
fn couette_series(s: f64, h: f64, nu: f64, t: f64) -> f64 {
    let x = s / h;
    let tail: f64 = (1..2000)
        .map(|n| {
            let n = n as f64;
            let sign = if n as u64 % 2 == 1 { 1.0 } else { -1.0 };
            sign * (n * PI * x).sin() * (-n * n * PI * PI * nu * t / (h * h)).exp() / n
        })
        .sum();
    x - 2.0 / PI * tail
}

/// Couette flow: the upper wall of a slit `width` nodes wide starts to slide at `speed` along
/// x at step 0; the profile is sampled against the start-up series and then run to the steady
/// linear profile, with the force on both walls.
pub fn couette<L: Lattice>(collision: CollisionParams, width: usize, speed: f64) -> Result<Couette> {
    let mut fluid = slit::<L>(FluidParams::new([1, 1, 0], collision), width, [speed, 0.0, 0.0])?;
    let (h, nu) = (width as f64, collision.shear_viscosity());
    let profile = |fluid: &Fluid<L>| -> Vec<(f64, f64)> {
        (1..=width).map(|z| (z as f64 - 0.5, fluid.velocity(fluid.node(0, 0, z))[0] / speed)).collect()
    };
    let diffusion = h * h / nu;
    let sample_at: Vec<u64> =
        [0.02, 0.05, 0.1, 0.2, 0.5].iter().map(|f| (f * diffusion).round().max(1.0) as u64).collect();
    let mut startup = Vec::new();
    let mut startup_profile = Vec::new();
    for (i, &t) in sample_at.iter().enumerate() {
        fluid.run(t - fluid.steps())?;
        let p = profile(&fluid);
        let err = p.iter().map(|&(s, u)| (u - couette_series(s, h, nu, t as f64)).abs()).fold(0.0, f64::max);
        startup.push((t, err));
        if i == 2 {
            startup_profile = p.iter().map(|&(s, u)| (s, u, couette_series(s, h, nu, t as f64))).collect();
        }
    }
    fluid.run(settle_steps(h, nu))?;
    let steady_error = profile(&fluid).iter().map(|&(s, u)| (u - s / h).abs()).fold(0.0, f64::max);
    Ok(Couette {
        startup,
        startup_profile,
        steady_error,
        wall_force: [fluid.wall_force(0)[0], fluid.wall_force(1)[0]],
        wall_force_theory: fluid.params().density * nu * speed / h,
    })
}

/// Result of [`thermal_slit`].
#[derive(Debug, Clone, PartialEq)]
pub struct ThermalSlit {
    /// Per fluid layer (distance `z - 1/2` from the lower wall): `<rho u_a^2> / kT` for
    /// a = x, y, z.
    pub layers: Vec<(f64, [BlockAverage; 3])>,
    /// `1 - 1/N` (N fluid nodes) per component where the step conserves a staggered momentum
    /// of that component (an even periodic axis, or the closed axis with an even number of
    /// layers), 1 otherwise: the equipartition the conserved modes leave.
    pub expected: [f64; 3],
    /// Mean and standard deviation of the lower wall's force per step, x, y, z.
    pub wall_force: [(f64, f64); 3],
}

/// A thermal fluid (all-mode noise at `params.kt`) in a slit of `width` layers, `params.size`
/// across (x, y): `<rho u_a^2>` per layer and component over `samples` samples `every` steps
/// apart after `warmup`, with block-average errors of `blocks` blocks.
pub fn thermal_slit<L: Lattice>(
    params: FluidParams,
    width: usize,
    warmup: u64,
    samples: usize,
    every: u64,
    blocks: usize,
) -> Result<ThermalSlit> {
    if params.kt <= 0.0 || params.noise != Noise::AllModes {
        return Err(Error::invalid("thermal slit", params.kt, "kT > 0 with all-mode noise"));
    }
    let mut fluid = slit::<L>(params, width, [0.0; 3])?;
    fluid.thermalize(params.seed ^ 0x5eed);
    fluid.run(warmup)?;
    let kt = params.kt;
    let mut series = vec![[const { Vec::new() }; 3]; width];
    let mut force = [const { Vec::new() }; 3];
    let across = (params.size[0] * params.size[1]) as f64;
    for _ in 0..samples {
        fluid.run(every)?;
        let mut sum = vec![[0.0; 3]; width];
        for node in 0..fluid.n_nodes() {
            let z = fluid.coords(node)[2];
            if (1..=width).contains(&z) {
                let (rho, u) = fluid.density_velocity(node);
                (0..3).for_each(|a| sum[z - 1][a] += rho * u[a] * u[a] / kt);
            }
        }
        for (s, layer) in series.iter_mut().zip(&sum) {
            (0..3).for_each(|a| s[a].push(layer[a] / across));
        }
        let f = fluid.wall_force(0);
        (0..3).for_each(|a| force[a].push(f[a]));
    }
    let layers = series
        .iter()
        .enumerate()
        .map(|(z, s)| {
            Ok((
                z as f64 + 0.5,
                [block_average(&s[0], blocks)?, block_average(&s[1], blocks)?, block_average(&s[2], blocks)?],
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    let n = fluid.n_fluid_nodes() as f64;
    let size = fluid.size();
    let conserved = |a: usize| if a == 2 { width.is_multiple_of(2) } else { size[a].is_multiple_of(2) };
    let stats = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (m, (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt())
    };
    Ok(ThermalSlit {
        layers,
        expected: std::array::from_fn(|a| if conserved(a) { 1.0 - 1.0 / n } else { 1.0 }),
        wall_force: std::array::from_fn(|a| stats(&force[a])),
    })
}

/// Result of [`wall_bead_temperature`].
#[derive(Debug, Clone, PartialEq)]
pub struct WallBeads {
    /// Per bin of the distance `d` from the nearer wall (its centre, scene units) that beads
    /// visited in at least two blocks: the bead temperature over the fluid's,
    /// `m <V_a^2> / kT` for a = x, y, z, of the half-step velocity `V + F dt / 2m` the friction
    /// acts on, and the samples in it.
    pub bins: Vec<(f64, [BlockAverage; 3], usize)>,
    /// The same bins' full-step temperature `m <V_a^2> / kT` (what
    /// [`lbmd::particles::Particles::temperature`] sees), unaffected by the conservative force
    /// that enters the half-step velocity inside a wall potential's range.
    pub full_step: Vec<[BlockAverage; 3]>,
    /// 1: the walls take momentum up, so no conserved momentum lowers equipartition.
    pub expected: f64,
    /// The bulk bead temperature of this friction and time step, predicted by linear response
    /// for a bead far from walls ([`lbmd::scene::Scene::bead_temperature`], half-step velocity):
    /// what the update's discretisation gives without any wall (1 for the midpoint update,
    /// up to the `1 - m/M` of a periodic box).
    pub bulk_predicted: f64,
}

/// Free beads (no pair forces, a WCA wall `--sigma-wall` from each wall) in a thermal slit,
/// coupled by an FDT friction: the bead temperature binned by the distance from the nearer
/// wall, every velocity component. `scene.grid[2]` is the slit's `H + 2` nodes, walls at `a/2`
/// and `(H + 1/2) a`; `beads` beads of mass `mass`, bare friction `zeta`, `bins` bins over
/// the half-width, `steps` LB steps sampled after `warmup`, `blocks` blocks.
#[allow(clippy::too_many_arguments)]
pub fn wall_bead_temperature(
    scene: &lbmd::scene::Scene,
    beads: usize,
    (mass, zeta, sigma_wall): (f64, f64, f64),
    update: lbmd::coupling::Update,
    bins: usize,
    (warmup, steps, blocks): (u64, usize, usize),
) -> Result<WallBeads> {
    use lbmd::coupling::FdtFriction;
    use lbmd::nalgebra::Vector3;
    use lbmd::particles::{ForceField, LennardJones, Particles};
    let a = scene.a;
    let (lower, upper) = (0.5 * a, (scene.grid[2] as f64 - 1.5) * a);
    let half = 0.5 * (upper - lower);
    let [bottom, top] = slit_walls(lower, upper);
    let mut p = Particles::new(scene.simbox()?);
    let l = scene.simbox()?.length();
    for i in 0..beads {
        // Spread over the slit's width away from the walls' range, and over the plane.
        let f = |k: u64| ((i as u64 * k) % 997) as f64 / 997.0;
        let z = lower + 1.2 * sigma_wall + (upper - lower - 2.4 * sigma_wall) * (i as f64 + 0.5) / beads as f64;
        p.add(Vector3::new(f(389) * l[0], f(631) * l[1], z), Vector3::zeros(), mass, 0)?;
    }
    let ff = ForceField::<LennardJones, lbmd::particles::Fene>::new(1)
        .with_wall(bottom.clone(), LennardJones::wca(1.0, sigma_wall)?)
        .with_wall(top.clone(), LennardJones::wca(1.0, sigma_wall)?);
    let mut system = scene
        .system()?
        .wall(Wall::at_rest(bottom))
        .wall(Wall::at_rest(top))
        .beads(p, ff)
        .coupling(FdtFriction::new(zeta, scene.seed ^ 0xbead)?.with_update(update))
        .build()?;
    system.run(warmup)?;
    let kt = scene.kt;
    let width = half / bins as f64;
    // Per bin and block: sums of m V_a^2 / kT and counts.
    let mut sums = vec![vec![([0.0; 3], 0usize); blocks]; bins];
    let mut full = vec![vec![[0.0; 3]; blocks]; bins];
    let per_block = steps.div_ceil(blocks);
    for t in 0..steps {
        system.step()?;
        let p = system.particles().expect("beads");
        let kick = 0.5 * system.dt() / mass;
        for ((r, v_full), f) in p.positions().iter().zip(p.velocities()).zip(p.forces()) {
            let v = v_full + f * kick;
            let d = (r.z - lower).min(upper - r.z);
            let bin = ((d / width) as usize).min(bins - 1);
            (0..3).for_each(|c| full[bin][t / per_block][c] += mass * v_full[c] * v_full[c] / kt);
            let cell = &mut sums[bin][t / per_block];
            (0..3).for_each(|c| cell.0[c] += mass * v[c] * v[c] / kt);
            cell.1 += 1;
        }
    }
    let visited = |b: &usize| sums[*b].iter().filter(|x| x.1 > 0).count() >= 2;
    let stats = |b: usize, value: &dyn Fn(usize) -> f64| {
        let means: Vec<f64> =
            (0..blocks).filter(|&k| sums[b][k].1 > 0).map(|k| value(k) / sums[b][k].1 as f64).collect();
        block_average(&means, means.len())
    };
    let mut kept = Vec::new();
    let mut full_step = Vec::new();
    for b in (0..bins).filter(visited) {
        let half = |c: usize| stats(b, &|k| sums[b][k].0[c]);
        let whole = |c: usize| stats(b, &|k| full[b][k][c]);
        kept.push(((b as f64 + 0.5) * width, [half(0)?, half(1)?, half(2)?], sums[b].iter().map(|x| x.1).sum()));
        full_step.push([whole(0)?, whole(1)?, whole(2)?]);
    }
    let bins = kept;
    let bulk = lbmd::scene::Scene { grid: [scene.grid[0].max(scene.grid[2]); 3], ..*scene };
    let friction = FdtFriction::new(zeta, 1)?.with_update(update);
    let bulk_predicted = bulk.bead_temperature::<lbmd::lattice::D3Q19>(&friction, mass, 2)?.half_step;
    Ok(WallBeads { bins, full_step, expected: 1.0, bulk_predicted })
}

/// A bead dragged at a constant small velocity along `direction` (0: x, parallel to the walls;
/// 2: z, towards them) at height `height` above the lower wall of a slit `width` nodes wide and
/// `size` nodes across (lattice units, deterministic fluid of `collision`, bare friction
/// `zeta`, the plain friction), or in a periodic cube of `size` nodes when `width` is `None`
/// (the bead then where it would sit in its cell at `height` in a slit: a point bead's
/// mobility depends on its place in the cell by a few per cent):
/// the mobility `V / F` from the coupling force once the flow is steady (in the cube, `V`
/// relative to the fluid's mean velocity, which the bead's force accelerates). The bead is heavy
/// (`1e6 mu`) and its velocity is reset every step, so it moves at `V` (by `V t`, a small
/// fraction of a spacing over the run).
pub fn drag_mobility<L: Lattice>(
    collision: CollisionParams,
    zeta: f64,
    (size, width): (usize, Option<usize>),
    height: f64,
    direction: usize,
) -> Result<f64> {
    use lbmd::coupling::PlainFriction;
    use lbmd::nalgebra::Vector3;
    use lbmd::particles::{Fene, ForceField, LennardJones, Particles, SimBox};
    use lbmd::system::SystemBuilder;
    let nz = width.map_or(size, |w| w + 2);
    let mut builder =
        SystemBuilder::<L, LennardJones, Fene>::new().fluid(FluidParams::new([size, size, nz], collision));
    let z = match width {
        Some(w) => {
            let [bottom, top] = slit_walls(0.5, w as f64 + 0.5);
            builder = builder.wall(Wall::at_rest(bottom)).wall(Wall::at_rest(top));
            0.5 + height
        }
        // The bulk reference at the same place in its cell as the bead at `height` in a slit.
        None => (size / 2) as f64 + (0.5 + height).fract(),
    };
    let v = 1e-5;
    let mut velocity = Vector3::zeros();
    velocity[direction] = v;
    let mut p = Particles::new(SimBox::new([size as f64, size as f64, nz as f64])?);
    p.add(Vector3::new(0.5 * size as f64 + 0.23, 0.5 * size as f64 + 0.37, z), velocity, 1e6, 0)?;
    let mut s = builder.beads(p, ForceField::new(1)).coupling(PlainFriction::new(zeta)?).build()?;
    let nu = collision.shear_viscosity();
    let extent = width.map_or(size, |w| w.min(size)) as f64;
    let steps = (8.0 * extent * extent / (PI * PI * nu)).ceil() as u64 + 200;
    for _ in 0..steps {
        s.particles_mut().expect("a bead").velocities_mut()[0] = velocity;
        s.step()?;
    }
    let force = s.particles().expect("a bead").forces()[0][direction];
    // A periodic cube has no steady state: the bead's force accelerates the whole fluid, and
    // the bead moves relative to the fluid's mean velocity (Hasimoto's frame).
    let mean = if width.is_none() {
        let fluid = s.fluid().expect("a fluid");
        fluid.total_momentum()[direction] / fluid.total_mass()
    } else {
        0.0
    };
    Ok(-(v - mean) / force)
}

/// Faxen's mobility of a sphere of radius `a` moving parallel to a plane wall at distance `h`,
/// over its bulk mobility, as a function of `x = a / h`.
pub fn faxen(x: f64) -> f64 {
    1.0 - 9.0 / 16.0 * x + x.powi(3) / 8.0 - 45.0 / 256.0 * x.powi(4) - x.powi(5) / 16.0
}

/// The series approximating Brenner's mobility of a sphere moving towards a plane wall
/// (Schaffer, Norrelykke & Howard, Langmuir 23, 3654 (2007)), `x = a / h`.
pub fn brenner(x: f64) -> f64 {
    1.0 - 9.0 / 8.0 * x + 0.5 * x.powi(3) - 0.57 * x.powi(4) + 0.2 * x.powi(5)
}

/// A one-wall series `one` for a sphere of radius `a` at `h` in a slit `width` wide, the far
/// wall superposed: `1 / (1/f(h) + 1/f(width - h) - 1)`.
pub fn two_walls(one: fn(f64) -> f64, a: f64, h: f64, width: f64) -> f64 {
    1.0 / (1.0 / one(a / h) + 1.0 / one(a / (width - h)) - 1.0)
}

/// The isolated bead's mobility and hydrodynamic radius from [`drag_mobility`] in a periodic
/// cube of `size` (the bead where it sits in its cell at `height` in a slit, dragged along
/// `direction`), with Hasimoto's correction `+ 2.837 / (6 pi eta L)`.
pub fn isolated_mobility<L: Lattice>(
    collision: CollisionParams,
    zeta: f64,
    size: usize,
    height: f64,
    direction: usize,
) -> Result<(f64, f64)> {
    let eta = collision.shear_viscosity();
    let periodic = drag_mobility::<L>(collision, zeta, (size, None), height, direction)?;
    let infinite = periodic + 2.837297 / (6.0 * PI * eta * size as f64);
    Ok((infinite, 1.0 / (6.0 * PI * eta * infinite)))
}
