//! Flows between walls against their exact solutions (lattice units; docs/validation.md,
//! "Walls", and docs/accuracy-cost.md, "Where the wall is").
//!
//! 1. Plane Poiseuille between walls `--width` nodes apart, driven by `--g-lattice`, at every
//!    shear eigenvalue of `--lambda-list`: with the odd ghosts at `--lambda-ghost` (the wall's
//!    slip against `(16 Lambda - 3)/12`, in units of `g / (2 rho nu)`) and at the magic product
//!    3/16 (the largest deviation from the parabola).
//! 2. Poiseuille in pipes of every radius of `--radius-list` (staircase walls): the flow rate
//!    against Hagen-Poiseuille at the radius and at the cross-section's own radius.
//! 3. Couette: the upper wall slides at `--speed-lattice` from step 0; the start-up against
//!    its Fourier series, the steady profile, and the force on the walls against `eta U / H`.
//! 4. A thermal fluid (`--kt-lattice`, all-mode noise) in an 8 x 8 x `--width` slit:
//!    `<rho u_a^2> / kT` per layer and component over `--samples` samples, against the
//!    `1 - 1/N` the conserved staggered momenta leave, and the wall force's fluctuations.
//!
//! Output in `--out`: `slip.csv`, `pipe.csv`, `couette.csv`, `poiseuille_profile.csv`,
//! `thermal.csv`, `slip.png`, `couette.png`, `pipe.png`, `thermal.png`, and `summary.json`.
//!
//! `cargo run --release --bin channel_flow -- --width 16 --lambda-list -1,-1.5,-1.9`

use crate::common;

use common::flags::{LatticeKind, Output, at_least, eigenvalue, positive};
use common::validation::walls::{couette, poiseuille_pipe, poiseuille_plates, thermal_slit};
use common::{Curve, Scale, plot, write_csv};
use lbmd::lattice::{CollisionParams, FluidParams, Lattice, Noise, POISEUILLE_EXACT, Precision};

/// Flows between walls: Poiseuille (plates, pipe) and Couette against their exact solutions.
#[derive(clap::Parser, Debug)]
pub struct Flags {
    /// Velocity set
    #[arg(long, value_enum, default_value_t = LatticeKind::D3q19)]
    lattice: LatticeKind,
    /// Shear eigenvalues of the Poiseuille runs (-2 < lambda < 0)
    #[arg(long, value_name = "EIGENVALUE", value_delimiter = ',', default_value = "-0.5,-1,-1.4,-1.7,-1.8,-1.9,-1.95", value_parser = eigenvalue, allow_negative_numbers = true)]
    lambda_list: Vec<f64>,
    /// Odd ghost eigenvalue of the plain runs (-2 < lambda-ghost < 0)
    #[arg(long, value_name = "EIGENVALUE", default_value_t = -1.0, value_parser = eigenvalue, allow_negative_numbers = true)]
    lambda_ghost: f64,
    /// Distance between the plates (fluid layers)
    #[arg(long, value_name = "NODES", default_value_t = 16, value_parser = at_least::<usize, 2>)]
    width: usize,
    /// Body force density driving Poiseuille
    #[arg(long, value_name = "MU/(A^2 TAU^2)", default_value_t = 1e-7, value_parser = positive)]
    g_lattice: f64,
    /// Pipe radii
    #[arg(long, value_name = "A", value_delimiter = ',', default_value = "4,6,8,12,16", value_parser = positive)]
    radius_list: Vec<f64>,
    /// Speed of the sliding wall in Couette flow
    #[arg(long, value_name = "A/TAU", default_value_t = 1e-3, value_parser = positive)]
    speed_lattice: f64,
    /// Shear eigenvalue of the Couette and the thermal runs
    #[arg(long, value_name = "EIGENVALUE", default_value_t = -1.5, value_parser = eigenvalue, allow_negative_numbers = true)]
    lambda: f64,
    /// Temperature of the thermal run
    #[arg(long, value_name = "MU*A^2/TAU^2", default_value_t = 1e-4, value_parser = positive)]
    kt_lattice: f64,
    /// Samples of the thermal run (4 LB steps apart)
    #[arg(long, value_name = "COUNT", default_value_t = 20000, value_parser = at_least::<usize, 40>)]
    samples: usize,
    #[command(flatten)]
    output: Output,
}

/// One row of `slip.csv`.
struct SlipRow {
    lambda: f64,
    nu: f64,
    magic: f64,
    slip: f64,
    theory: f64,
    magic_error: f64,
    magic_slip: f64,
}

fn run<L: Lattice>(f: &Flags, out: &std::path::Path, summary: &mut common::Summary) {
    let h = f.width as f64;
    let mut rows = Vec::new();
    let mut profile = Vec::new();
    for &lambda in &f.lambda_list {
        let c = CollisionParams::new(lambda).with_ghosts(f.lambda_ghost, -1.0);
        let plain = poiseuille_plates::<L>(c, f.width, f.g_lattice, Precision::F64).unwrap_or_else(|e| common::fail(e));
        let exact = poiseuille_plates::<L>(c.with_magic(POISEUILLE_EXACT), f.width, f.g_lattice, Precision::F64)
            .unwrap_or_else(|e| common::fail(e));
        if profile.is_empty() {
            profile = plain.profile.iter().zip(&exact.profile).map(|(p, e)| vec![p.0, p.1, e.1, p.2]).collect();
        }
        rows.push(SlipRow {
            lambda,
            nu: c.shear_viscosity(),
            magic: c.magic(),
            slip: plain.slip,
            theory: plain.slip_theory,
            magic_error: exact.max_error,
            magic_slip: exact.slip,
        });
    }
    write_csv(
        &out.join("slip.csv"),
        "lambda,nu,Lambda,slip,slip_theory,wall_shift,flow_error,magic_max_error (slip: mean offset from the parabola \
         in g/(2 rho nu); theory (16 Lambda - 3)/12; wall_shift = slip/H in a; flow_error = 6 slip / H^2, the \
         relative error of the flow rate; magic_max_error: max |u - parabola| / u_max at Lambda = 3/16)",
        rows.iter().map(|r| {
            vec![r.lambda, r.nu, r.magic, r.slip, r.theory, r.slip / h, 6.0 * r.slip / (h * h), r.magic_error]
        }),
    );
    write_csv(
        &out.join("poiseuille_profile.csv"),
        "s,u_plain,u_magic,u_parabola (s = z - 1/2, lattice units, at the first lambda of the list)",
        profile,
    );
    plot(
        &out.join("slip.png"),
        &format!("Half-way bounce-back: Poiseuille slip, {}, H = {}", L::NAME, f.width),
        "nu (a^2/tau)",
        "slip / (g / 2 rho nu)",
        &[
            Curve::markers("measured, odd ghosts fixed", rows.iter().map(|r| (r.nu, r.slip)).collect()),
            Curve::line("(16 Lambda - 3)/12", rows.iter().map(|r| (r.nu, r.theory)).collect()),
            Curve::markers("measured, Lambda = 3/16", rows.iter().map(|r| (r.nu, r.magic_slip)).collect()),
        ],
        Scale::Linear,
    );
    let worst_slip = rows.iter().map(|r| (r.slip - r.theory).abs()).fold(0.0, f64::max);
    let worst_magic = rows.iter().map(|r| r.magic_error).fold(0.0, f64::max);
    summary.report("slip_worst_deviation_from_theory", worst_slip);
    summary.report("magic_worst_profile_error", worst_magic);

    let pipes: Vec<Vec<f64>> = f
        .radius_list
        .iter()
        .map(|&r| {
            let c = CollisionParams::new(-1.0).with_magic(POISEUILLE_EXACT);
            let p = poiseuille_pipe::<L>(c, r, f.g_lattice).unwrap_or_else(|e| common::fail(e));
            vec![r, p.flow_rate / p.flow_rate_theory - 1.0, p.flow_rate / p.flow_rate_area - 1.0, p.max_error]
        })
        .collect();
    write_csv(
        &out.join("pipe.csv"),
        "radius,flow_error,flow_error_area,profile_error (flow rate / Hagen-Poiseuille - 1 at R and at the \
         cross-section's radius; max |u - u_theory| / u_max; lambda = -1 at Lambda = 3/16)",
        pipes.clone(),
    );
    plot(
        &out.join("pipe.png"),
        &format!("Poiseuille in a pipe (staircase wall), {}", L::NAME),
        "R (a)",
        "|flow rate error|",
        &[
            Curve::markers("at R", pipes.iter().map(|p| (p[0], p[1].abs().max(1e-6))).collect()),
            Curve::markers(
                "at the cross-section's radius",
                pipes.iter().map(|p| (p[0], p[2].abs().max(1e-6))).collect(),
            ),
        ],
        Scale::LogLog,
    );
    if let Some(last) = pipes.last() {
        summary.report("pipe_flow_error_area_largest_radius", last[2]);
    }

    let c = couette::<L>(CollisionParams::new(f.lambda), f.width, f.speed_lattice).unwrap_or_else(|e| common::fail(e));
    write_csv(
        &out.join("couette.csv"),
        "step,max_error (start-up: max |u - Fourier series| / U)",
        c.startup.iter().map(|&(t, e)| vec![t as f64, e]),
    );
    plot(
        &out.join("couette.png"),
        &format!("Couette start-up at t = H^2/(10 nu), {}", L::NAME),
        "z - 1/2 (a)",
        "u / U",
        &[
            Curve::markers("measured", c.startup_profile.iter().map(|p| (p.0, p.1)).collect()),
            Curve::line("Fourier series", c.startup_profile.iter().map(|p| (p.0, p.2)).collect()),
        ],
        Scale::Linear,
    );
    summary.report("couette_startup_worst_error", c.startup.iter().map(|p| p.1).fold(0.0, f64::max));
    summary.report("couette_steady_error", c.steady_error);
    summary.report("couette_wall_force_rel_error", c.wall_force[0] / c.wall_force_theory - 1.0);

    let params = FluidParams::new([8, 8, 0], CollisionParams::new(f.lambda).with_magic(POISEUILLE_EXACT))
        .with_temperature(f.kt_lattice, Noise::AllModes)
        .with_seed(26);
    let t = thermal_slit::<L>(params, f.width, 500, f.samples, 4, 20).unwrap_or_else(|e| common::fail(e));
    write_csv(
        &out.join("thermal.csv"),
        "s,ux,ux_error,uy,uy_error,uz,uz_error,expected_x,expected_y,expected_z (<rho u_a^2>/kT per layer, s = z -          1/2 the distance from the lower wall; errors from 20 block averages; expected 1 - 1/N per conserved          staggered momentum)",
        t.layers.iter().map(|(s, b)| {
            vec![
                *s,
                b[0].mean,
                b[0].error,
                b[1].mean,
                b[1].error,
                b[2].mean,
                b[2].error,
                t.expected[0],
                t.expected[1],
                t.expected[2],
            ]
        }),
    );
    let names = ["u_x", "u_y", "u_z"];
    let curves: Vec<Curve> = (0..3)
        .map(|a| Curve::markers(names[a], t.layers.iter().map(|(s, b)| (*s, b[a].mean)).collect()))
        .chain([Curve::line("1 - 1/N", t.layers.iter().map(|(s, _)| (*s, t.expected[0])).collect())])
        .collect();
    plot(
        &out.join("thermal.png"),
        &format!("Equipartition between walls, {}, kT = {}", L::NAME, f.kt_lattice),
        "distance from the wall (a)",
        "<rho u^2> / kT",
        &curves,
        Scale::Linear,
    );
    let worst = t
        .layers
        .iter()
        .flat_map(|(_, b)| (0..3).map(move |a| ((b[a].mean - t.expected[a]) / b[a].error).abs()))
        .fold(0.0, f64::max);
    summary.report("thermal_worst_layer_deviation_in_errors", worst);
    for (a, name) in ["x", "y", "z"].iter().enumerate() {
        summary.report(&format!("wall_force_{name}_mean"), t.wall_force[a].0);
        summary.report(&format!("wall_force_{name}_std"), t.wall_force[a].1);
    }
}

common::main_on_lattice!("channel_flow");
