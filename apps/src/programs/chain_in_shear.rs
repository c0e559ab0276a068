//! A Kremer-Grest chain in simple shear without walls (Lennard-Jones units; docs/validation.md,
//! "Lees-Edwards"): its stretching and tumbling against the Weissenberg number, with
//! hydrodynamic interactions and without them as the control.
//!
//! One chain of `--beads` beads in a cubic Lees-Edwards box of `--grid` sigma (a = 1 sigma),
//! faces normal to y sliding along x: the flow is x, the gradient y, the vorticity z. A first
//! run at rest gives the chain's longest relaxation time `tau_1`, where the end-to-end vector's
//! autocorrelation falls to 1/e. Each Weissenberg number of `--wi-list` then sets the shear rate
//! `Wi / tau_1` (the images' velocity `rate * grid`), and a run measures the gyration tensor
//! `<G_ab>` (flow, gradient, vorticity and the flow-gradient component) and the tumbling
//! frequency: the end-to-end vector's flow component flipping sign (counted once it passes
//! `+-R/2`, so thermal jitter around zero is not a tumble), two flips a tumble. At large Wi the
//! frequency is known to grow as `Wi^(2/3)` (Schroeder, Teixeira, Shaqfeh & Chu, PRL 95,
//! 018301 (2005); Gerashchenko & Steinberg, PRL 96, 038304 (2006)).
//!
//! `--solvent lb`: the thermal LB fluid sheared by Lees-Edwards faces, FDT friction `--zeta`.
//! `--solvent langevin`: no fluid; a Langevin friction `--zeta` towards the box's linear flow
//! (free draining, no hydrodynamic interaction).
//!
//! Output in `--out`: `shear.csv` (per run: Wi, shear rate, `G_xx, G_yy, G_zz, G_xy`, flips,
//! tumbling frequency times `tau_1` with its Poisson error), `gyration.png`, `tumbling.png`,
//! `summary.json` (`tau_1`, per Wi `gxx_wi*`, `f_tau1_wi*`, and `tumbling_exponent`, the slope of
//! `log f` against `log Wi` between the two largest Wi).
//!
//! `cargo run --release --bin chain_in_shear -- --solvent lb --wi-list 3,10,30`

use crate::common;

use common::flags::{Output, SolventKind as Solvent, at_least, non_negative, parse, positive};
use common::{Curve, Scale, end_to_end_relaxation, plot, write_csv};
use lbmd::coupling::FdtFriction;
use lbmd::lees_edwards::LeesEdwards;
use lbmd::nalgebra::Vector3;
use lbmd::particles::{ImposedFlow, KremerGrest, Langevin, SimBox};
use lbmd::prelude::{Scene, System, SystemBuilder};

/// A chain in simple shear: gyration tensor and tumbling against the Weissenberg number.
#[derive(clap::Parser, Debug)]
pub struct Flags {
    /// What moves the chain
    #[arg(long, value_enum, default_value_t = Solvent::Lb)]
    solvent: Solvent,
    /// Beads of the chain
    #[arg(long, value_name = "COUNT", default_value_t = 10, value_parser = at_least::<usize, 2>)]
    beads: usize,
    /// Nodes along each axis of the cubic box (its edge in sigma)
    #[arg(long, value_name = "NODES", default_value_t = 20, value_parser = at_least::<usize, 8>)]
    grid: usize,
    /// Bare friction
    #[arg(long, value_name = "M/TAU_LJ", default_value_t = 20.8, value_parser = positive)]
    zeta: f64,
    /// LB time step (the MD step equals it)
    #[arg(long, value_name = "TAU_LJ", default_value_t = 0.01, value_parser = positive)]
    tau: f64,
    /// Weissenberg numbers of the sheared runs (a run at rest comes first)
    #[arg(long, value_name = "WI", value_delimiter = ',', default_value = "1,3,10,30", value_parser = positive)]
    wi_list: Vec<f64>,
    /// Equilibration time of each run
    #[arg(long, value_name = "TAU_LJ", default_value_t = 50.0, value_parser = non_negative)]
    equilibration: f64,
    /// Measured time of each run
    #[arg(long, value_name = "TAU_LJ", default_value_t = 2000.0, value_parser = positive)]
    tau_lj: f64,
    /// LB steps between samples
    #[arg(long, value_name = "LB_STEPS", default_value_t = 10, value_parser = at_least::<u64, 1>)]
    every: u64,
    /// Seed of the chain, the noise and the random force
    #[arg(long, value_name = "SEED", default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    output: Output,
}

/// What one run measured.
struct Measured {
    /// `<G_xx>, <G_yy>, <G_zz>, <G_xy>` of the gyration tensor (sigma^2).
    gyration: [f64; 4],
    /// Sign flips of the end-to-end vector's flow component past `+-R/2`.
    flips: usize,
    /// The end-to-end vectors, one per sample.
    ends: Vec<Vector3<f64>>,
}

/// The system of one run: the chain in the box sheared at `rate` (none: at rest).
fn system(f: &Flags, scene: &Scene, rate: f64) -> lbmd::Result<System> {
    let l = f.grid as f64 * scene.a;
    let mut simbox = SimBox::cubic(l)?;
    if rate > 0.0 {
        simbox = simbox.with_lees_edwards(LeesEdwards::steady(1, 0, rate * l))?;
    }
    let (chain, ff) = KremerGrest::chain_in(f.beads, &simbox, f.seed)?;
    match f.solvent {
        Solvent::Lb => scene.system()?.beads(chain, ff).coupling(FdtFriction::new(f.zeta, f.seed + 1)?).build(),
        Solvent::Langevin => {
            let flow = if rate > 0.0 { ImposedFlow::lees_edwards(&simbox)? } else { ImposedFlow::Rest };
            SystemBuilder::new()
                .beads(chain, ff)
                .units(scene.units()?)
                .substeps(scene.substeps()?)
                .thermostat(Langevin::new(scene.kt, f.zeta, f.seed + 1)?.with_flow(flow)?)
                .build()
        }
    }
}

fn measure(f: &Flags, s: &mut System, steps: u64, warm: u64) -> lbmd::Result<Measured> {
    s.run(warm)?;
    let (mut gyration, mut samples, mut flips) = ([0.0; 4], 0.0, 0);
    let mut ends = Vec::new();
    let mut side = 0i8;
    let mut sampled = 0;
    while sampled < steps {
        s.run(f.every)?;
        sampled += f.every;
        let r = s.particles().expect("beads").unwrapped_positions(0..f.beads)?;
        let com = r.iter().sum::<Vector3<f64>>() / f.beads as f64;
        for (k, (a, b)) in [(0, 0), (1, 1), (2, 2), (0, 1)].into_iter().enumerate() {
            gyration[k] += r.iter().map(|x| (x[a] - com[a]) * (x[b] - com[b])).sum::<f64>() / f.beads as f64;
        }
        samples += 1.0;
        let end = r[f.beads - 1] - r[0];
        let now = if end.x > 0.5 * end.norm() {
            1
        } else if end.x < -0.5 * end.norm() {
            -1
        } else {
            side
        };
        if side != 0 && now != side {
            flips += 1;
        }
        side = now;
        ends.push(end);
    }
    Ok(Measured { gyration: gyration.map(|g| g / samples), flips, ends })
}

/// The program (`cargo run --release --bin chain_in_shear -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("chain_in_shear", |f| f.output.clone());
    let scene = Scene { grid: [f.grid; 3], tau: f.tau, dt: f.tau, seed: f.seed, ..Scene::default() };
    let steps = (f.tau_lj / f.tau).round() as u64;
    let warm = (f.equilibration / f.tau).round() as u64;
    let bar = common::progress(1 + f.wi_list.len() as u64, "runs");
    let mut rest = system(&f, &scene, 0.0).unwrap_or_else(|e| common::fail(e));
    let at_rest = measure(&f, &mut rest, steps, warm).unwrap_or_else(|e| common::fail(e));
    bar.inc(1);
    let tau_1 = end_to_end_relaxation(std::slice::from_ref(&at_rest.ends), f.every as f64 * f.tau);
    if !tau_1.is_finite() {
        common::fail(format!("tau_1 not reached in {} tau_LJ at rest: a longer --tau-lj", f.tau_lj));
    }
    let mut rows = vec![(0.0, 0.0, at_rest)];
    for &wi in &f.wi_list {
        let rate = wi / tau_1;
        let mut s = system(&f, &scene, rate).unwrap_or_else(|e| common::fail(e));
        rows.push((wi, rate, measure(&f, &mut s, steps, warm).unwrap_or_else(|e| common::fail(e))));
        bar.inc(1);
    }
    bar.finish_and_clear();
    let time = steps as f64 * f.tau;
    // Two flips are one tumble; the count's Poisson error.
    let frequency = |flips: usize| (0.5 * flips as f64 / time * tau_1, 0.5 * (flips as f64).sqrt() / time * tau_1);
    write_csv(
        &out.join("shear.csv"),
        &format!(
            "Wi,rate,gxx,gyy,gzz,gxy,flips,f_tau1,f_tau1_error (rate 1/tau_LJ; gyration tensor sigma^2, flow x, \
             gradient y, vorticity z; tumbling frequency times tau_1 = {tau_1:.2} tau_LJ; solvent {:?})",
            f.solvent
        ),
        rows.iter().map(|(wi, rate, m)| {
            let (fr, err) = frequency(m.flips);
            vec![*wi, *rate, m.gyration[0], m.gyration[1], m.gyration[2], m.gyration[3], m.flips as f64, fr, err]
        }),
    );
    let sheared = &rows[1..];
    let names = ["G_xx (flow)", "G_yy (gradient)", "G_zz (vorticity)", "G_xy"];
    let curves: Vec<Curve> = (0..4)
        .map(|k| Curve::markers(names[k], sheared.iter().map(|(wi, _, m)| (*wi, m.gyration[k])).collect()))
        .collect();
    plot(
        &out.join("gyration.png"),
        &format!("Chain of {} in shear, gyration tensor ({:?})", f.beads, f.solvent),
        "Wi",
        "<G_ab> (sigma^2)",
        &curves,
        Scale::Linear,
    );
    let measured: Vec<(f64, f64)> =
        sheared.iter().filter(|(_, _, m)| m.flips > 0).map(|(wi, _, m)| (*wi, frequency(m.flips).0)).collect();
    let mut tumbling = vec![Curve::markers("measured", measured.clone())];
    if let Some(&(wi, fr)) = measured.last() {
        tumbling
            .push(Curve::line("Wi^(2/3)", sheared.iter().map(|(w, ..)| (*w, fr * (w / wi).powf(2.0 / 3.0))).collect()));
    }
    plot(
        &out.join("tumbling.png"),
        &format!("Tumbling frequency, chain of {} ({:?})", f.beads, f.solvent),
        "Wi",
        "f tau_1",
        &tumbling,
        Scale::LogLog,
    );
    summary.report("tau_1", tau_1);
    for (wi, _, m) in &rows {
        summary.report(&format!("gxx_wi{wi}"), m.gyration[0]);
        summary.report(&format!("gyy_wi{wi}"), m.gyration[1]);
        summary.report(&format!("gxy_wi{wi}"), m.gyration[3]);
        summary.report(&format!("f_tau1_wi{wi}"), frequency(m.flips).0);
        summary.report(&format!("f_tau1_err_wi{wi}"), frequency(m.flips).1);
    }
    if let [.., (w1, f1), (w2, f2)] = measured[..] {
        summary.report("tumbling_exponent", (f2 / f1).ln() / (w2 / w1).ln());
    }
    println!("tau_1 = {tau_1:.2} tau_LJ ({:?})", f.solvent);
    for (wi, rate, m) in &rows {
        let (fr, err) = frequency(m.flips);
        println!(
            "Wi {wi:>5}: rate {rate:.4}, G_xx {:.3} G_yy {:.3} G_zz {:.3} G_xy {:.3}; {} flips, f tau_1 = {fr:.3} ± {err:.3}",
            m.gyration[0], m.gyration[1], m.gyration[2], m.gyration[3], m.flips
        );
    }
    summary.write(&out);
}
