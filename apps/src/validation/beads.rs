//! Beads in the fluid: the kicked bead's long-time tail (theory), and the bead temperature and
//! velocity autocorrelation function in a thermal fluid (measured, with block-average errors).

use std::f64::consts::PI;

use nalgebra::Vector3;

use lbmd::coupling::{BeadTemperature, FdtFriction, FrictionCoupling, PlainFriction, Spreading, Update};
use lbmd::error::{Error, Result};
use lbmd::lattice::{FluidParams, Lattice, Noise};
use lbmd::mapping::cell_positions;
use lbmd::observables::polymer::diffusion_at_lag;
use lbmd::observables::{BlockAverage, block_average};
use lbmd::particles::{Fene, ForceField, LennardJones, Particles, SimBox};
use lbmd::system::SystemBuilder;

impl ThermalBeads {
    /// The linear-response prediction of the bead temperature for this scene (all-mode noise,
    /// any number of MD sub-steps), on `(2 grid)^3` positions per cell.
    pub fn predicted<L: Lattice>(&self, grid: usize) -> Result<BeadTemperature> {
        let (f, m) = (&self.fluid, self.mass);
        match self.friction {
            Friction::Plain => PlainFriction::new(self.zeta)?
                .with_spreading(self.spreading)
                .with_update(self.update)
                .bead_temperature_lattice::<L>(f, m, self.substeps, grid),
            Friction::Fdt => FdtFriction::new(self.zeta, 0)?
                .with_spreading(self.spreading)
                .with_update(self.update)
                .bead_temperature_lattice::<L>(f, m, self.substeps, grid),
        }
    }
}

/// The long-time tail of a kicked point bead in an infinite fluid (docs/theory.md 7.4):
/// `V(t)/V0 = (2m / 3 rho) (4 pi nu t)^(-3/2)`: the transverse two thirds of the injected momentum
/// diffuse with `nu` and the bead follows the fluid (Alder & Wainwright's tail for a point bead).
pub fn kicked_tail(mass: f64, rho: f64, nu: f64, t: f64) -> f64 {
    2.0 * mass / (3.0 * rho) * (4.0 * PI * nu * t).powf(-1.5)
}

/// The same in a periodic box of `size` nodes: `m/(m + rho V) + (m / rho V) sum_{k != 0} (1 - k_x^2/k^2)
/// exp(-nu k^2 t)`, the shear modes only (the sound modes add echoes, left out; docs/theory.md 7.4).
pub fn kicked_tail_periodic(size: [usize; 3], mass: f64, rho: f64, nu: f64, t: f64) -> f64 {
    mode_sum(size, mass, rho, |k, k2| (1.0 - k[0] * k[0] / k2) * (-nu * k2 * t).exp())
}

/// [`kicked_tail_periodic`] with the sound modes (docs/theory.md 7.4): the longitudinal share
/// `k_x^2 / k^2` of each mode oscillates as `exp(-g t) [cos(w t) - (g / w) sin(w t)]`, with the
/// damping `g = (4 nu / 3 + nu_b) k^2 / 2` and `w^2 = c_s^2 k^2 - g^2` (cosh and sinh where
/// `w^2 < 0`), starting at rest density (linearised Navier-Stokes, lattice units).
pub fn kicked_tail_periodic_with_sound(
    size: [usize; 3],
    (mass, rho): (f64, f64),
    (nu, nu_bulk, cs2): (f64, f64, f64),
    t: f64,
) -> f64 {
    mode_sum(size, mass, rho, |k, k2| {
        let shear = (1.0 - k[0] * k[0] / k2) * (-nu * k2 * t).exp();
        let g = 0.5 * (4.0 * nu / 3.0 + nu_bulk) * k2;
        let w2 = cs2 * k2 - g * g;
        let w = w2.abs().sqrt();
        let sound = match w2 {
            _ if w2 > 0.0 => (w * t).cos() - g / w * (w * t).sin(),
            _ if w2 < 0.0 => (w * t).cosh() - g / w * (w * t).sinh(),
            _ => 1.0 - g * t,
        };
        shear + k[0] * k[0] / k2 * (-g * t).exp() * sound
    })
}

/// `m/(m + rho V) + (m / rho V) sum_{k != 0} term(k, k^2)` over the box's wave vectors.
fn mode_sum(size: [usize; 3], mass: f64, rho: f64, term: impl Fn([f64; 3], f64) -> f64) -> f64 {
    let volume = (size[0] * size[1] * size[2]) as f64;
    let wave = |n: usize, l: usize| 2.0 * PI * (n as f64 - if 2 * n >= l { l as f64 } else { 0.0 }) / l as f64;
    let mut sum = 0.0;
    for nz in 0..size[2] {
        for ny in 0..size[1] {
            for nx in 0..size[0] {
                if nx + ny + nz == 0 {
                    continue;
                }
                let k = [wave(nx, size[0]), wave(ny, size[1]), wave(nz, size[2])];
                sum += term(k, k[0] * k[0] + k[1] * k[1] + k[2] * k[2]);
            }
        }
    }
    mass / (mass + rho * volume) + mass / (rho * volume) * sum
}

/// Which built-in friction an experiment couples with: with or without the random force of
/// eqs. 17 and 20.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Friction {
    /// Eqs. 9-10 only (AD98 Fig. 2: the bead temperature depends on `zeta`).
    Plain,
    /// With the random force of eqs. 17 and 20.
    Fdt,
}

/// Non-interacting beads in a thermal fluid (AD98 section 3.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThermalBeads {
    /// The fluid, with its `kT` and noise model.
    pub fluid: FluidParams,
    /// Number of beads, spread over the box on a quasi-random (Halton) set of positions.
    pub beads: usize,
    /// Bead mass.
    pub mass: f64,
    /// The coupling.
    pub friction: Friction,
    /// Bare friction.
    pub zeta: f64,
    /// How the reaction reaches the fluid.
    pub spreading: Spreading,
    /// The friction's time discretisation.
    pub update: Update,
    /// MD sub-steps per LB step.
    pub substeps: u32,
    /// LB steps before measuring (bead and fluid start at rest and thermalise).
    pub equilibration: u64,
    /// LB steps measured, one sample each.
    pub steps: usize,
    /// Largest lag of the velocity autocorrelation, LB steps (0: none).
    pub vacf_lags: usize,
    /// Blocks of the block average (each must be much longer than `m / zeta`).
    pub blocks: usize,
    /// Seed of the fluid and the bead noise.
    pub seed: u64,
}

/// What [`thermal_beads`] measures; temperatures are ratios to the fluid's `kT`.
#[derive(Debug, Clone, PartialEq)]
pub struct ThermalBeadsResult {
    /// `m <V^2> / 3 kT` of the full-step velocity (the velocity Verlet `V(t)`).
    pub kt_bead_ratio: BlockAverage,
    /// The same for the half-step velocity `V + F dt / 2m` the friction acts on.
    pub kt_half_step_ratio: BlockAverage,
    /// Equipartition with the total momentum fixed (it is: the scene starts at rest):
    /// `1 - m / M`, `M` the mass of fluid and beads together.
    pub kt_expected_ratio: f64,
    /// `<V(t) V(0)> / <V^2>` of the half-step velocity for lags `0..=vacf_lags`.
    pub vacf: Vec<BlockAverage>,
}

/// Runs [`ThermalBeads`].
pub fn thermal_beads<L: Lattice>(scene: &ThermalBeads) -> Result<ThermalBeadsResult> {
    if scene.fluid.kt <= 0.0 {
        return Err(Error::invalid("fluid kT", scene.fluid.kt, "> 0 (a thermal fluid)"));
    }
    if scene.blocks < 2 || scene.steps < scene.blocks * (scene.vacf_lags + 2) {
        return Err(Error::invalid("steps", scene.steps, "at least blocks x (vacf lags + 2), blocks >= 2"));
    }
    let length = scene.fluid.size.map(|n| n as f64);
    let mut beads = Particles::new(SimBox::new(length)?);
    for r in cell_positions(scene.beads, [0.0; 3]) {
        // Halton points in the unit cube, stretched over the box.
        let x = Vector3::new(r[0] * length[0], r[1] * length[1], r[2] * length[2]);
        beads.add(x, Vector3::zeros(), scene.mass, 0)?;
    }
    let builder = SystemBuilder::<L, LennardJones, Fene>::new()
        .fluid(scene.fluid)
        .beads(beads, ForceField::new(1))
        .substeps(scene.substeps);
    let mut system = match scene.friction {
        Friction::Plain => {
            builder.coupling(PlainFriction::new(scene.zeta)?.with_spreading(scene.spreading).with_update(scene.update))
        }
        Friction::Fdt => {
            let fdt = FdtFriction::new(scene.zeta, scene.seed ^ 0x5eed)?
                .with_spreading(scene.spreading)
                .with_update(scene.update);
            // The paper's stress-only fluid is one of the experiments: asked for by name.
            builder.coupling(if scene.fluid.noise == Noise::AllModes { fdt } else { fdt.accept_incomplete_noise() })
        }
    }
    .build()?;
    system.run(scene.equilibration)?;
    let n = scene.beads;
    let half = 0.5 * system.dt() / scene.mass;
    let norm = scene.mass / (3.0 * n as f64 * scene.fluid.kt);
    let (mut full, mut halfstep) = (Vec::with_capacity(scene.steps), Vec::with_capacity(scene.steps));
    let mut history: Vec<Vector3<f64>> = Vec::with_capacity(if scene.vacf_lags > 0 { scene.steps * n } else { 0 });
    for _ in 0..scene.steps {
        system.step()?;
        let p = system.particles().expect("the scene has beads");
        let (mut e_full, mut e_half) = (0.0, 0.0);
        for i in 0..n {
            let v = p.velocities()[i];
            let vh = v + p.forces()[i] * half;
            e_full += v.norm_squared();
            e_half += vh.norm_squared();
            if scene.vacf_lags > 0 {
                history.push(vh);
            }
        }
        full.push(e_full * norm);
        halfstep.push(e_half * norm);
    }
    let volume: usize = scene.fluid.size.iter().product();
    let total_mass = scene.fluid.density * volume as f64 + scene.mass * n as f64;
    Ok(ThermalBeadsResult {
        kt_bead_ratio: block_average(&full, scene.blocks)?,
        kt_half_step_ratio: block_average(&halfstep, scene.blocks)?,
        kt_expected_ratio: 1.0 - scene.mass / total_mass,
        vacf: vacf(&history, n, scene.steps, scene.vacf_lags, scene.blocks)?,
    })
}

/// Normalised autocorrelation `C(l) / C(0)` of `history` (`steps` rows of `n` vectors), each
/// block's own ratio, then block-averaged (lags reach into the next block; the last block stops
/// `lags` early).
fn vacf(history: &[Vector3<f64>], n: usize, steps: usize, lags: usize, blocks: usize) -> Result<Vec<BlockAverage>> {
    if lags == 0 {
        return Ok(Vec::new());
    }
    let origins = (steps - lags) / blocks;
    let per_block: Vec<Vec<f64>> = (0..blocks)
        .map(|b| {
            let mut c = vec![0.0; lags + 1];
            for t in b * origins..(b + 1) * origins {
                for (l, cl) in c.iter_mut().enumerate() {
                    let (now, later) = (&history[t * n..(t + 1) * n], &history[(t + l) * n..(t + l + 1) * n]);
                    *cl += now.iter().zip(later).map(|(a, b)| a.dot(b)).sum::<f64>();
                }
            }
            let c0 = c[0];
            c.into_iter().map(|x| x / c0).collect()
        })
        .collect();
    (0..=lags).map(|l| block_average(&per_block.iter().map(|c| c[l]).collect::<Vec<f64>>(), blocks)).collect()
}

/// Free beads (no forces between them) in the thermal scene `scene`, coupled by FDT friction
/// `zeta` (scene units): their long-time diffusion, to compare with `kT / zeta_eff` of the
/// kicked bead in the same box (AD98 eq. 21 with the FDT; docs/validation.md 8.5). The beads sit
/// on a cubic sublattice of `per_axis^3` sites, so far apart that their hydrodynamic interaction
/// changes a bead's self-diffusion by `O((r_h / r)^4)`.
#[derive(Debug, Clone, Copy)]
pub struct BeadDiffusion {
    /// The solvent, grid and time steps (thermal, all-mode noise).
    pub scene: lbmd::scene::Scene,
    /// Bare friction (scene units) and the friction's time discretisation.
    pub zeta: f64,
    pub update: Update,
    /// Beads per axis of the sublattice.
    pub per_axis: usize,
    /// LB steps of equilibration, then of measurement.
    pub equilibration: u64,
    pub steps: u64,
    /// LB steps between samples.
    pub every: u64,
    /// The lag of the long-time `D` (samples).
    pub lag: usize,
    /// Blocks of the block errors (all beads pooled within a block).
    pub blocks: usize,
}

/// What [`bead_diffusion`] measures and predicts (scene units).
#[derive(Debug, Clone, Copy)]
pub struct BeadDiffusionResult {
    /// `MSD(t) / 6t` at the lag, and at half of it (how far `D(t)` still climbs).
    pub d: BlockAverage,
    pub d_half_lag: BlockAverage,
    /// The kicked bead's effective friction in the same box (cell-averaged), and `kT / zeta_eff`.
    pub zeta_eff: f64,
    pub predicted: f64,
}

/// Runs [`BeadDiffusion`].
pub fn bead_diffusion(run: &BeadDiffusion) -> Result<BeadDiffusionResult> {
    use lbmd::mapping::{KickedBead, effective_friction_of};
    let scene = run.scene;
    let units = scene.units()?;
    let spacing = scene.grid.map(|n| n as f64 * scene.a / run.per_axis as f64);
    let mut beads = Particles::new(scene.simbox()?);
    for k in 0..run.per_axis.pow(3) {
        let site = [k % run.per_axis, (k / run.per_axis) % run.per_axis, k / run.per_axis.pow(2)];
        // Off the lattice's symmetry points.
        let r: [f64; 3] = std::array::from_fn(|a| (site[a] as f64 + 0.37 + 0.11 * a as f64) * spacing[a]);
        beads.add(Vector3::from(r), Vector3::zeros(), 1.0, 0)?;
    }
    let n = beads.len();
    let mut system = scene
        .system()?
        .beads(beads, ForceField::new(1))
        .coupling(FdtFriction::new(run.zeta, scene.seed + 1)?.with_update(run.update))
        .build()?;
    system.run(run.equilibration)?;
    // Each bead's trajectory.
    let mut tracks: Vec<Vec<[f64; 3]>> = vec![Vec::with_capacity((run.steps / run.every) as usize); n];
    system.run_with(run.steps, run.every, |s| {
        let p = s.particles().expect("beads");
        tracks.iter_mut().enumerate().for_each(|(i, t)| t.push(p.unwrapped(i).into()));
    })?;
    let dt = run.every as f64 * scene.tau;
    let block = tracks[0].len() / run.blocks;
    if run.lag == 0 || 2 * run.lag > block {
        return Err(Error::invalid("lag", run.lag, format!("1 to {} samples (half a block)", block / 2)));
    }
    // Per block, the mean over the beads (each has as many displacements as the others).
    let d_at = |lag: usize| {
        let per_block: Vec<f64> = (0..run.blocks)
            .map(|k| {
                let in_block = |t: &Vec<[f64; 3]>| diffusion_at_lag(&t[k * block..(k + 1) * block], lag, dt);
                Ok(tracks.iter().map(in_block).sum::<lbmd::Result<f64>>()? / n as f64)
            })
            .collect::<lbmd::Result<Vec<f64>>>()?;
        block_average(&per_block, run.blocks)
    };
    // The kicked bead of the same scene: its response has decayed to the plateau after 12 e-folds
    // of the box's slowest shear mode, `L^2 / (4 pi^2 nu)`.
    let fluid = scene.fluid::<lbmd::lattice::D3Q19>()?;
    let slowest = (scene.grid[0] as f64).powi(2) / (4.0 * PI * PI * fluid.collision.shear_viscosity());
    let kicked = KickedBead {
        fluid,
        mass: units.mass_to_lattice(1.0),
        coupling: PlainFriction::new(units.friction_to_lattice(run.zeta))?.with_update(run.update),
        substeps: 1,
    };
    let (zeta_eff, _) =
        effective_friction_of::<lbmd::lattice::D3Q19>(&kicked, 2, (12.0 * slowest).ceil().max(3000.0) as usize)?;
    let zeta_eff = units.friction_from_lattice(zeta_eff);
    Ok(BeadDiffusionResult {
        d: d_at(run.lag)?,
        d_half_lag: d_at((run.lag / 2).max(1))?,
        zeta_eff,
        predicted: scene.kt / zeta_eff,
    })
}
