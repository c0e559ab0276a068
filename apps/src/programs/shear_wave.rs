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
//! `cargo run --release --bin shear_wave -- --lattice d3q19 --lambda -1.9 --box 64`

use crate::common;

use common::validation::{ShearWave, SoundWave, shear_wave, sound_wave};
use common::{Args, Curve, Scale, plot, write_csv};
use lbmd::lattice::{CollisionParams, D3Q18, D3Q19, Lattice};

fn run<L: Lattice>(c: CollisionParams, length: usize, e_folds: f64, periods: f64) -> (ShearWave, SoundWave) {
    let s = shear_wave::<L>(c, length, e_folds).unwrap_or_else(|e| common::fail(e));
    let w = sound_wave::<L>(c, length, periods).unwrap_or_else(|e| common::fail(e));
    (s, w)
}

/// The program (`cargo run --release --bin shear_wave -- --help`).
pub fn main() {
    let mut args = Args::parse("Shear-wave decay (viscosity, AD98 eq. 3) and sound speed of the LB fluid.");
    let lattice = args.lattice();
    let c = args.collision(-1.75);
    let length: usize = args.at_least("box", 32, 4, "box length L along the wave (nodes)");
    let e_folds: f64 = args.positive("e-folds", 2.0, "shear-wave decay fitted over this many e-folds");
    let periods: f64 = args.positive("periods", 6.0, "sound periods simulated");
    let out = args.finish("shear_wave");
    if length < 4 {
        common::fail("--box must be >= 4");
    }
    let (s, w) = if lattice == "d3q18" {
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
    args.report("nu_measured", s.nu_measured);
    args.report("nu_uncorrected", s.nu_uncorrected);
    args.report("nu_theory", s.nu_theory);
    args.report("nu_rel_error", s.nu_measured / s.nu_theory - 1.0);
    args.report("cs_measured", w.cs_measured);
    args.report("cs_theory", w.cs_theory);
    args.report("cs_rel_error", w.cs_measured / w.cs_theory - 1.0);
    args.write_summary(&out);
}
