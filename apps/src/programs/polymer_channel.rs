//! Kremer-Grest chains in a pressure-driven slit (Lennard-Jones units): cross-stream migration
//! with hydrodynamic interactions, and without them as the control (docs/validation.md,
//! "Walls"; Usta, Butler & Ladd, PRL 98, 098301 (2007)).
//!
//! `--chains` chains of `--beads` beads between walls `--width` sigma apart (the grid is
//! `--grid x --grid x (width + 2)` nodes, a = 1 sigma, walls at z = 1/2 and width + 1/2), each
//! wall repelling the beads by a WCA potential of `--sigma-wall`. A body force density `g`
//! along x drives Poiseuille flow, `u = g s (H - s) / (2 eta)`, whose shear rate at the wall is
//! `g H / (2 eta)`. The Weissenberg number is that rate times the chains' longest relaxation
//! time `tau_1`, measured in the run at rest (`g = 0`, always the first): the time in which the
//! end-to-end vector's autocorrelation falls to 1/e.
//!
//! `--solvent lb`: the thermal LB fluid with the FDT friction `--zeta`, hydrodynamics included.
//! `--solvent langevin`: no fluid; a Langevin friction `--zeta` drags every bead towards the
//! same Poiseuille profile (free-draining chains, no hydrodynamic interaction).
//!
//! Output in `--out`: `com_distribution.csv` (the chains' centre-of-mass density across the
//! slit, one column per `g`), `extension.csv` (per `g`: Wi, the chains' extent along the flow,
//! `R_g^2` along and across, the mean distance of the centre of mass from the nearer wall),
//! `com_distribution.png`, `extension.png`, `summary.json`; with `--vtk-every` the flow at the
//! largest `g` in `OUT/vtk/fluid.pvd` (lb).
//!
//! Built with `--features mpi` and started under `mpirun`, the LB runs share the fluid's z
//! planes (across the slit: at most `width + 2` ranks along z), or bricks cut along y and z
//! (`--rank-grid`), over the ranks, walls included, and
//! give the one process's numbers bit for bit (`fluid_fingerprint` in the summary); rank 0
//! writes the files.
//!
//! `cargo run --release --bin polymer_channel -- --solvent lb --force-density-list 0.02,0.05`, or
//! `cargo build --release --features mpi --bin polymer_channel` and
//! `mpirun -np 4 target/release/polymer_channel --solvent lb`

use crate::common;

use common::flags::{self, Output, SolventKind as Solvent, at_least, non_negative, parse, positive};
use common::validation::walls::slit_walls;
use common::{Curve, Scale, plot, write_csv};
use lbmd::coupling::FdtFriction;
use lbmd::execution::Execution;
use lbmd::nalgebra::Vector3;
use lbmd::output::VtkSeries;
use lbmd::particles::{ImposedFlow, KremerGrest, Langevin, LennardJones, Particles, Topology, self_avoiding_chain};
use lbmd::prelude::{Scene, System, SystemBuilder, Wall};
use lbmd::ranks::Ranks;

/// Chains in a pressure-driven slit: migration across the channel against the Weissenberg number.
#[derive(clap::Parser, Debug)]
pub struct Flags {
    /// What moves the chains
    #[arg(long, value_enum, default_value_t = Solvent::Lb)]
    solvent: Solvent,
    /// Chains (dilute: they start apart)
    #[arg(long, value_name = "COUNT", default_value_t = 4, value_parser = at_least::<usize, 1>)]
    chains: usize,
    /// Beads per chain
    #[arg(long, value_name = "COUNT", default_value_t = 10, value_parser = at_least::<usize, 2>)]
    beads: usize,
    /// Nodes across the flow and along it (x and y)
    #[arg(long, value_name = "NODES", default_value_t = 24, value_parser = at_least::<usize, 8>)]
    grid: usize,
    /// Fluid layers between the walls (the slit's width in sigma)
    #[arg(long, value_name = "NODES", default_value_t = 10, value_parser = at_least::<usize, 4>)]
    width: usize,
    /// Diameter of the walls' WCA potential
    #[arg(long, value_name = "SIGMA", default_value_t = 1.0, value_parser = positive)]
    sigma_wall: f64,
    /// Bare friction
    #[arg(long, value_name = "M/TAU_LJ", default_value_t = 20.8, value_parser = positive)]
    zeta: f64,
    /// LB time step (the MD step equals it)
    #[arg(long, value_name = "TAU_LJ", default_value_t = 0.01, value_parser = positive)]
    tau: f64,
    /// Body force densities driving the flow (a run at 0 comes first)
    #[arg(long, value_name = "EPSILON/SIGMA^4", value_delimiter = ',', default_value = "0.02,0.05", value_parser = positive)]
    force_density_list: Vec<f64>,
    /// Equilibration time of each run
    #[arg(long, value_name = "TAU_LJ", default_value_t = 50.0, value_parser = non_negative)]
    equilibration: f64,
    /// Measured time of each run
    #[arg(long, value_name = "TAU_LJ", default_value_t = 500.0, value_parser = positive)]
    tau_lj: f64,
    /// LB steps between samples
    #[arg(long, value_name = "LB_STEPS", default_value_t = 20, value_parser = at_least::<u64, 1>)]
    every: u64,
    /// Bins of the centre-of-mass distribution across the slit
    #[arg(long, value_name = "COUNT", default_value_t = 10, value_parser = at_least::<usize, 2>)]
    bins: usize,
    /// LB steps between VTK frames of the flow at the largest force (lb; 0: none)
    #[arg(long, value_name = "LB_STEPS", default_value_t = 0)]
    vtk_every: u64,
    /// Seed of the chains, the noise and the random force
    #[arg(long, value_name = "SEED", default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    rank_grid: flags::RankGrid,
    #[command(flatten)]
    output: Output,
}

/// What one run measured.
struct Measured {
    /// Centre-of-mass density per bin (normalised to a mean of 1 over the slit).
    distribution: Vec<f64>,
    /// `<max x - min x>` of a chain along the flow (unwrapped).
    extent: f64,
    /// `<R_g^2>` of the components along x and along z.
    rg2_along: f64,
    rg2_across: f64,
    /// Mean distance of a chain's centre of mass from the nearer wall.
    wall_distance: f64,
    /// Each chain's end-to-end vectors, one per sample.
    ends: Vec<Vec<Vector3<f64>>>,
}

/// The chains between the walls, at rest, and their force field.
fn chains(
    f: &Flags,
    scene: &Scene,
    lower: f64,
    upper: f64,
) -> lbmd::Result<(Particles, lbmd::particles::ForceField<LennardJones, lbmd::particles::Fene>)> {
    let simbox = scene.simbox()?;
    let mut p = Particles::new(simbox);
    let mut topology = Topology::new();
    let l = simbox.length();
    for c in 0..f.chains {
        // Start each chain in its own strip of y at mid-channel; the walk is kept if it stays
        // clear of the walls' potentials.
        let start = Vector3::new(0.25 * l[0], (c as f64 + 0.5) * l[1] / f.chains as f64, 0.5 * (lower + upper));
        let mut tries = 0;
        let walk = loop {
            let w = self_avoiding_chain(f.beads, 0.97, 0.9, &simbox, start, f.seed * 1000 + c as u64 * 31 + tries)?;
            let margin = 1.2 * f.sigma_wall;
            if w.iter().all(|r| r.z > lower + margin && r.z < upper - margin) || tries > 200 {
                break w;
            }
            tries += 1;
        };
        let first = p.len() as u64;
        for r in walk {
            p.add(r, Vector3::zeros(), 1.0, 0)?;
        }
        topology.extend(Topology::linear_chain(first, f.beads));
    }
    let wca = LennardJones::wca(1.0, f.sigma_wall)?;
    let [bottom, top] = slit_walls(lower, upper);
    let ff = KremerGrest::force_field(topology).with_wall(bottom, wca).with_wall(top, wca);
    Ok((p, ff))
}

fn system(f: &Flags, scene: &Scene, g: f64, eta: f64, ranks: &Ranks) -> lbmd::Result<System> {
    let (lower, upper) = (0.5 * scene.a, (f.width as f64 + 0.5) * scene.a);
    let (beads, ff) = chains(f, scene, lower, upper)?;
    match f.solvent {
        Solvent::Lb => {
            let [bottom, top] = slit_walls(lower, upper);
            let mut s = scene
                .system()?
                .wall(Wall::at_rest(bottom))
                .wall(Wall::at_rest(top))
                .beads(beads, ff)
                .coupling(FdtFriction::new(f.zeta, f.seed + 1)?)
                .execution(Execution::default().with_ranks(ranks.clone()))
                .build()?;
            s.set_body_force(Vector3::new(g, 0.0, 0.0))?;
            Ok(s)
        }
        Solvent::Langevin => {
            let h = upper - lower;
            let flow = ImposedFlow::Poiseuille { along: 0, across: 2, lower, upper, peak: g * h * h / (8.0 * eta) };
            SystemBuilder::new()
                .beads(beads, ff)
                .units(scene.units()?)
                .substeps(scene.substeps()?)
                .thermostat(Langevin::new(scene.kt, f.zeta, f.seed + 1)?.with_flow(flow)?)
                .build()
        }
    }
}

fn measure(f: &Flags, s: &mut System, vtk: Option<&mut VtkSeries>, steps: u64, warm: u64) -> lbmd::Result<Measured> {
    s.run(warm)?;
    let (lower, upper) = (0.5, f.width as f64 + 0.5);
    let h = upper - lower;
    let mut counts = vec![0.0; f.bins];
    let (mut extent, mut along, mut across, mut distance, mut samples) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let mut ends: Vec<Vec<Vector3<f64>>> = vec![Vec::new(); f.chains];
    let mut vtk = vtk;
    let mut sampled = 0;
    while sampled < steps {
        s.run(f.every)?;
        sampled += f.every;
        if let (Some(v), true) = (vtk.as_deref_mut(), f.vtk_every > 0 && sampled.is_multiple_of(f.vtk_every)) {
            v.write(s.fluid().expect("lb"), &s.units(), s.time())?;
        }
        let p = s.gather_particles().expect("beads");
        for c in 0..f.chains {
            let r = p.unwrapped_positions(c * f.beads..(c + 1) * f.beads)?;
            let com = r.iter().sum::<Vector3<f64>>() / f.beads as f64;
            let z = com.z.rem_euclid(p.simbox().length()[2]);
            let bin = (((z - lower) / h * f.bins as f64).floor().max(0.0) as usize).min(f.bins - 1);
            counts[bin] += 1.0;
            let xs = r.iter().map(|x| x.x);
            extent += xs.clone().fold(f64::NEG_INFINITY, f64::max) - xs.fold(f64::INFINITY, f64::min);
            along += r.iter().map(|x| (x.x - com.x).powi(2)).sum::<f64>() / f.beads as f64;
            across += r.iter().map(|x| (x.z - com.z).powi(2)).sum::<f64>() / f.beads as f64;
            distance += (z - lower).min(upper - z);
            samples += 1.0;
            ends[c].push(r[f.beads - 1] - r[0]);
        }
    }
    let mean = samples / f.bins as f64;
    Ok(Measured {
        distribution: counts.iter().map(|c| c / mean).collect(),
        extent: extent / samples,
        rg2_along: along / samples,
        rg2_across: across / samples,
        wall_distance: distance / samples,
        ends,
    })
}

/// The program (`cargo run --release --bin polymer_channel -- --help`).
pub fn main() {
    common::on_ranks(run);
}

fn run(ranks: Ranks) {
    let (f, out, mut summary) = parse::<Flags>("polymer_channel", |f| f.output.clone());
    let ranks = f.rank_grid.apply(ranks);
    let scene = Scene { grid: [f.grid, f.grid, f.width + 2], tau: f.tau, dt: f.tau, seed: f.seed, ..Scene::default() };
    let eta = scene.density * scene.viscosity;
    let h = f.width as f64;
    let steps = (f.tau_lj / f.tau).round() as u64;
    let warm = (f.equilibration / f.tau).round() as u64;
    let forces: Vec<f64> = std::iter::once(0.0).chain(f.force_density_list.iter().copied()).collect();
    let largest = forces.iter().copied().fold(0.0, f64::max);
    let root = ranks.is_root();
    let bar = if root { common::progress(forces.len() as u64, "runs") } else { indicatif::ProgressBar::hidden() };
    let mut runs = Vec::new();
    let mut fingerprint = None;
    for &g in &forces {
        let mut s = system(&f, &scene, g, eta, &ranks).unwrap_or_else(|e| common::fail(e));
        let mut vtk = (f.vtk_every > 0 && f.solvent == Solvent::Lb && g == largest && g > 0.0)
            .then(|| VtkSeries::new(out.join("vtk"), "fluid").unwrap_or_else(|e| common::fail(e)));
        runs.push(measure(&f, &mut s, vtk.as_mut(), steps, warm).unwrap_or_else(|e| common::fail(e)));
        fingerprint = s.fluid().map(|fluid| fluid.fingerprint());
        bar.inc(1);
    }
    bar.finish_and_clear();
    if !root {
        return;
    }
    // tau_1 from the run at rest: where its end-to-end autocorrelation crosses 1/e.
    let dt_sample = f.every as f64 * f.tau;
    let tau_1 = common::end_to_end_relaxation(&runs[0].ends, dt_sample);
    let wi = |g: f64| g * h / (2.0 * eta) * tau_1;
    let centres: Vec<f64> = (0..f.bins).map(|b| (b as f64 + 0.5) * h / f.bins as f64).collect();
    let header =
        std::iter::once("s".to_string()).chain(forces.iter().map(|g| format!("g={g}"))).collect::<Vec<_>>().join(",");
    write_csv(
        &out.join("com_distribution.csv"),
        &format!(
            "{header} (s: distance from the lower wall, sigma; the chains' centre-of-mass density, mean 1; solvent {:?})",
            f.solvent
        ),
        centres
            .iter()
            .enumerate()
            .map(|(b, s)| std::iter::once(*s).chain(runs.iter().map(|r| r.distribution[b])).collect()),
    );
    write_csv(
        &out.join("extension.csv"),
        "g,Wi,extent_x,rg2_x,rg2_z,wall_distance (g: epsilon/sigma^4; Wi = g H / (2 eta) tau_1; extent along the flow, \
         sigma; R_g^2 components, sigma^2; mean distance of the centre of mass from the nearer wall, sigma)",
        forces.iter().zip(&runs).map(|(g, r)| vec![*g, wi(*g), r.extent, r.rg2_along, r.rg2_across, r.wall_distance]),
    );
    let curves: Vec<Curve> = forces
        .iter()
        .zip(&runs)
        .map(|(g, r)| {
            Curve::line(
                format!("g = {g}, Wi = {:.2}", wi(*g)),
                centres.iter().copied().zip(r.distribution.iter().copied()).collect(),
            )
        })
        .collect();
    plot(
        &out.join("com_distribution.png"),
        &format!("Chains' centre of mass across the slit ({:?}, H = {})", f.solvent, f.width),
        "distance from the wall (sigma)",
        "density / mean",
        &curves,
        Scale::Linear,
    );
    // Against Wi where the run at rest was long enough to give tau_1, else against g.
    let (label, x): (&str, &dyn Fn(f64) -> f64) =
        if tau_1.is_finite() { ("Wi", &wi) } else { ("g (epsilon/sigma^4; tau_1 not reached: a longer run)", &|g| g) };
    plot(
        &out.join("extension.png"),
        &format!("Extension along the flow ({:?})", f.solvent),
        label,
        "extent along x (sigma)",
        &[Curve::markers("chains", forces.iter().zip(&runs).map(|(g, r)| (x(*g), r.extent)).collect())],
        Scale::Linear,
    );
    summary.report("tau_1", tau_1);
    summary.report("ranks", ranks.count() as f64);
    if let Some(print) = fingerprint {
        summary.note("fluid_fingerprint", format!("{print:016x}"));
    }
    for (g, r) in forces.iter().zip(&runs) {
        summary.report(&format!("wall_distance_g{g}"), r.wall_distance);
        summary.report(&format!("wi_g{g}"), wi(*g));
        summary.report(&format!("extent_g{g}"), r.extent);
    }
    summary.write(&out);
}
