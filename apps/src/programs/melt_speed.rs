//! The bead side's speed against LAMMPS: an NVE Kremer-Grest melt (WCA + FENE, Lennard-Jones
//! units) from `KremerGrest::melt`, `--md-steps` velocity-Verlet steps of `--dt`, timed
//! `--repeats` times from the same start (median and range), and the same start written for
//! LAMMPS with an input script of the same model, so that both codes run the same steps.
//!
//! Output in `--out`: `melt_speed.csv` (`repeat,seconds,us_per_bead_step,list_builds`),
//! `speed.png`, `melt.data` and `in.melt` (run `lmp -in in.melt` there), and `summary.json`
//! with `us_per_bead_step` (median) and its `_min` / `_max`, `list_builds` per run, and the
//! total energy per bead at the start and the end of the first run.
//!
//! `cargo run --release --bin melt_speed -- --chains 640 --threads 1`

use crate::common;

use common::flags::{Run, at_least, non_negative, parse, positive};
use common::{Curve, Scale, plot, write_csv};
use lbmd::particles::{KremerGrest, integrator};

/// NVE Kremer-Grest melt: cost per bead-step, with the same start for LAMMPS (LJ units).
#[derive(clap::Parser, Debug)]
pub struct Flags {
    /// Chains in the melt
    #[arg(long, value_name = "COUNT", default_value_t = 640, value_parser = at_least::<usize, 1>)]
    chains: usize,
    /// Beads per chain
    #[arg(long, value_name = "COUNT", default_value_t = 50, value_parser = at_least::<usize, 2>)]
    length: usize,
    /// Bead number density
    #[arg(long, value_name = "1/SIGMA^3", default_value_t = 0.85, value_parser = positive)]
    density: f64,
    /// MD steps per timed run
    #[arg(long, value_name = "MD_STEPS", default_value_t = 1000, value_parser = at_least::<u64, 1>)]
    md_steps: u64,
    /// MD time step
    #[arg(long, value_name = "TAU_LJ", default_value_t = 0.005, value_parser = positive)]
    dt: f64,
    /// Verlet skin
    #[arg(long, value_name = "SIGMA", default_value_t = 0.4, value_parser = non_negative)]
    skin: f64,
    /// Timed repeats (median)
    #[arg(long, value_name = "COUNT", default_value_t = 3, value_parser = at_least::<usize, 1>)]
    repeats: usize,
    #[command(flatten)]
    run: Run,
}

/// The program (`cargo run --release --bin melt_speed -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("melt_speed", |f| f.run.output());
    let (chains, length, density, steps, dt, skin, repeat) =
        (f.chains, f.length, f.density, f.md_steps, f.dt, f.skin, f.repeats);
    let fail = |e: lbmd::Error| -> ! { common::fail(e) };
    let (start, force_field) = KremerGrest::melt(chains, length, density).unwrap_or_else(|e| fail(e));
    let force_field = force_field.with_skin(skin);
    let n = start.len();
    let molecule: Vec<usize> = (0..n).map(|i| i / length + 1).collect();
    let kinds = vec![1; n];
    let title = format!("Kremer-Grest melt of {chains} x {length} at density {density}");
    common::lammps::write_data(&out.join("melt.data"), &title, &start, (&kinds, &molecule), force_field.topology())
        .unwrap_or_else(|e| common::fail(format!("melt.data: {e}")));
    let script = format!(
        "# {title}: the model and the steps of lbmd's melt_speed\nunits lj\natom_style bond\n\
         special_bonds fene\nread_data melt.data\npair_style lj/cut 1.122462048\npair_modify shift yes\n\
         pair_coeff * * 1.0 1.0 1.122462048\nbond_style fene\nbond_coeff * 30.0 1.5 1.0 1.0\n\
         neighbor {skin} bin\nneigh_modify every 1 delay 0 check yes\nfix 1 all nve\ntimestep {dt}\n\
         thermo {steps}\nrun {steps}\n"
    );
    std::fs::write(out.join("in.melt"), script).unwrap_or_else(|e| common::fail(format!("in.melt: {e}")));
    let energy = |p: &lbmd::particles::Particles, u: f64| (p.kinetic_energy() + u) / n as f64;
    let run = || {
        let (mut p, mut ff) = (start.clone(), force_field.clone());
        let u0 = ff.compute(&mut p, 0).unwrap_or_else(|e| fail(e));
        let first = energy(&p, u0);
        let clock = std::time::Instant::now();
        let mut u = u0;
        for s in 0..steps {
            u = integrator::step(&mut p, &mut ff, dt, None, s).unwrap_or_else(|e| fail(e));
        }
        (clock.elapsed().as_secs_f64(), first, energy(&p, u), ff.stats().neighbor_builds as f64)
    };
    let runs: Vec<(f64, f64, f64, f64)> = (0..repeat).map(|_| run()).collect();
    let (e0, e1) = (runs[0].1, runs[0].2);
    let (seconds, builds): (Vec<f64>, Vec<f64>) = runs.iter().map(|r| (r.0, r.3)).unzip();
    let mut sorted = seconds.clone();
    sorted.sort_by(f64::total_cmp);
    let t = [sorted[repeat / 2], sorted[0], sorted[repeat - 1]];
    let per = |s: f64| s / (steps as f64 * n as f64) * 1e6;
    println!(
        "{n} beads, {steps} steps: {:.4} us per bead-step [{:.4} .. {:.4}], {} list builds per run, energy per \
         bead {e0:.5} -> {e1:.5}",
        per(t[0]),
        per(t[1]),
        per(t[2]),
        builds[0]
    );
    write_csv(
        &out.join("melt_speed.csv"),
        "repeat,seconds,us_per_bead_step,list_builds",
        seconds.iter().zip(&builds).enumerate().map(|(k, (s, b))| vec![k as f64, *s, per(*s), *b]),
    );
    plot(
        &out.join("speed.png"),
        &format!("NVE KG melt, {n} beads"),
        "run",
        "us per bead-step",
        &[Curve::markers("lbmd", seconds.iter().enumerate().map(|(k, s)| (k as f64, per(*s))).collect())],
        Scale::Linear,
    );
    for (key, value) in [
        ("us_per_bead_step", per(t[0])),
        ("us_per_bead_step_min", per(t[1])),
        ("us_per_bead_step_max", per(t[2])),
        ("list_builds", builds[0]),
        ("energy_per_bead_start", e0),
        ("energy_per_bead_end", e1),
    ] {
        summary.report(key, value);
    }
    summary.write(&out);
}
