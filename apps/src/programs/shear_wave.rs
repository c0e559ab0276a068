//! Viscosity and sound speed of the lattice fluid, measured against theory.
//!
//! A transverse wave `u_y = U sin(k x)` in an `L x 1 x 1` periodic box decays as
//! `exp(-nu k^2 t)`; the measured `nu` (with the lattice's own O(k^2) term removed, see
//! `docs/validation.md`) is compared with eq. 3. A density wave `rho = 1 + eps cos(k x)` gives
//! the speed of sound from its zero crossings.
//!
//! Output in `--out`: `shear_wave.csv` (`step,shear_amplitude,shear_theory`),
//! `sound_wave.csv` (`step,density_amplitude`), `shear_wave.png`, `sound_wave.png`, and
//! `summary.json` with `nu_measured`, `nu_uncorrected`, `nu_theory`, `nu_rel_error`,
//! `cs_measured`, `cs_theory`, `cs_rel_error` and the parameters.
//!
//! `cargo run --release --bin shear_wave -- --lattice d3q19 --lambda -1.9 --nx 64`

use crate::common;

use common::flags::{Collision, LatticeKind, Output, at_least, parse, positive};
use common::validation::{ShearWave, SoundWave, shear_wave, sound_wave};
use common::{Curve, Scale, plot, write_csv};
use lbmd::lattice::{CollisionParams, D3Q18, D3Q19, Lattice};

fn run<L: Lattice>(c: CollisionParams, length: usize, e_folds: f64, periods: f64) -> (ShearWave, SoundWave) {
    let s = shear_wave::<L>(c, length, e_folds).unwrap_or_else(|e| common::fail(e));
    let w = sound_wave::<L>(c, length, periods).unwrap_or_else(|e| common::fail(e));
    (s, w)
}

/// Shear-wave decay (viscosity, AD98 eq. 3) and sound speed of the LB fluid (lattice units).
#[derive(clap::Parser, Debug)]
pub struct Flags {
    #[command(flatten)]
    collision: Collision,
    /// Box length L along the wave (x; the box is L x 1 x 1)
    #[arg(long, value_name = "NODES", default_value_t = 32, value_parser = at_least::<usize, 4>)]
    nx: usize,
    /// Shear-wave decay fitted over this many e-folds
    #[arg(long, value_name = "COUNT", default_value_t = 2.0, value_parser = positive)]
    e_folds: f64,
    /// Sound periods simulated
    #[arg(long, value_name = "COUNT", default_value_t = 6.0, value_parser = positive)]
    periods: f64,
    #[command(flatten)]
    output: Output,
}

/// The program (`cargo run --release --bin shear_wave -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("shear_wave", |f| f.output.clone());
    let (lattice, c, length, e_folds, periods) =
        (f.collision.lattice, f.collision.params(), f.nx, f.e_folds, f.periods);
    let (s, w) = if lattice == LatticeKind::D3q18 {
        run::<D3Q18>(c, length, e_folds, periods)
    } else {
        run::<D3Q19>(c, length, e_folds, periods)
    };
    let k = 2.0 * std::f64::consts::PI / length as f64;
    let theory = |t: u64| (-s.nu_theory * k * k * t as f64).exp();
    write_csv(
        &out.join("shear_wave.csv"),
        "step,shear_amplitude,shear_theory (u_y amplitude / U; theory exp(-nu k^2 t))",
        s.series.iter().map(|&(t, a)| vec![t as f64, a, theory(t)]),
    );
    write_csv(
        &out.join("sound_wave.csv"),
        "step,density_amplitude (delta rho amplitude / eps)",
        w.series.iter().map(|&(t, a)| vec![t as f64, a]),
    );
    plot(
        &out.join("shear_wave.png"),
        &format!("Shear wave, {lattice}, lambda = {}", c.shear),
        "t (LB steps)",
        "amplitude / U",
        &[
            Curve::line("measured", s.series.iter().map(|&(t, a)| (t as f64, a)).collect()),
            Curve::line("exp(-nu k^2 t), nu of eq. 3", s.series.iter().map(|&(t, _)| (t as f64, theory(t))).collect()),
        ],
        Scale::LogY,
    );
    plot(
        &out.join("sound_wave.png"),
        &format!("Sound wave, {lattice}"),
        "t (LB steps)",
        "density amplitude / eps",
        &[Curve::line("measured", w.series.iter().map(|&(t, a)| (t as f64, a)).collect())],
        Scale::Linear,
    );
    summary.report("nu_measured", s.nu_measured);
    summary.report("nu_uncorrected", s.nu_uncorrected);
    summary.report("nu_theory", s.nu_theory);
    summary.report("nu_rel_error", s.nu_measured / s.nu_theory - 1.0);
    summary.report("cs_measured", w.cs_measured);
    summary.report("cs_theory", w.cs_theory);
    summary.report("cs_rel_error", w.cs_measured / w.cs_theory - 1.0);
    summary.write(&out);
}
