//! A fluid sheared by Lees-Edwards faces against its exact solutions, and what the faces cost
//! (lattice units; docs/validation.md, "Lees-Edwards", docs/accuracy-cost.md, "Lees-Edwards
//! sampling", docs/performance.md, "Sheared faces").
//!
//! 1. Planar Couette start-up, faces normal to y sliding along x at `--speed-lattice`, `--width`
//!    nodes across: the profile against its Fourier series at the steps of `--at-list`, then the
//!    steady linear profile and the viscosity from the shear stress against the input one.
//! 2. The same start-up on all six pairs of axes (the worst error at step 200).
//! 3. A thermal fluid (`--kt-lattice`, all-mode noise) in a `8 x --thermal-width x 8` box under
//!    the same shear, with each sampling of the crossing populations (linear, variance-
//!    preserving, spectral): `<rho du_a^2> / kT` of the peculiar velocity per layer and component
//!    over `--samples` samples 4 steps apart, errors from 20 blocks.
//! 4. The cost: a `--cost-box`^3 fluid's step, periodic and sheared with each sampling (median of
//!    7 runs of 10 steps, on the threads of `--threads`).
//!
//! Output in `--out`: `startup.csv`, `axes.csv`, `thermal.csv`, `cost.csv`, `startup.png`,
//! `thermal.png` and `summary.json` (`startup_worst_error` from step 50 on, `steady_error`,
//! `nu_measured`, `nu_input`, `mass_change`, per sampling `thermal_<sampling>_face_normal` with
//! `_err` and `thermal_<sampling>_worst_deviation_in_errors`, `step_ms_periodic` and
//! `step_ms_<sampling>`).
//!
//! `cargo run --release --bin sheared_fluid -- --width 64 --speed-lattice 0.05`

use crate::common;

use common::flags::{LatticeKind, Output, at_least, eigenvalue, positive};
use common::validation::sheared::{sheared_start_up, sheared_temperature};
use common::{Curve, Scale, plot, timed, write_csv};
use lbmd::lattice::{CollisionParams, Fluid, FluidParams, Lattice, Noise};
use lbmd::lees_edwards::{LeesEdwards, ShearInterpolation};

/// Lees-Edwards faces: the Couette start-up, the stress, the sheared thermal fluid, the cost.
#[derive(clap::Parser, Debug)]
pub struct Flags {
    /// Velocity set
    #[arg(long, value_enum, default_value_t = LatticeKind::D3q19)]
    lattice: LatticeKind,
    /// Shear eigenvalue (-2 < lambda < 0; -1 is nu = 1/6)
    #[arg(long, value_name = "EIGENVALUE", default_value_t = -1.0, value_parser = eigenvalue, allow_negative_numbers = true)]
    lambda: f64,
    /// Nodes along the normal of the start-up
    #[arg(long, value_name = "NODES", default_value_t = 64, value_parser = at_least::<usize, 2>)]
    width: usize,
    /// Velocity jump across the sheared faces
    #[arg(long, value_name = "A/TAU", default_value_t = 0.05, value_parser = positive)]
    speed_lattice: f64,
    /// Steps at which the start-up is compared with its Fourier series
    #[arg(long, value_name = "STEPS", value_delimiter = ',', default_value = "10,50,200,1000,4000")]
    at_list: Vec<u64>,
    /// Nodes along the normal of the thermal runs
    #[arg(long, value_name = "NODES", default_value_t = 16, value_parser = at_least::<usize, 2>)]
    thermal_width: usize,
    /// Temperature of the thermal runs
    #[arg(long, value_name = "MU*A^2/TAU^2", default_value_t = 1e-4, value_parser = positive)]
    kt_lattice: f64,
    /// Samples of each thermal run (4 LB steps apart)
    #[arg(long, value_name = "COUNT", default_value_t = 8000, value_parser = at_least::<usize, 40>)]
    samples: usize,
    /// Edge of the cubic box whose step is timed
    #[arg(long, value_name = "NODES", default_value_t = 64, value_parser = at_least::<usize, 2>)]
    cost_box: usize,
    #[command(flatten)]
    output: Output,
}

const SAMPLINGS: [(ShearInterpolation, &str); 3] = [
    (ShearInterpolation::Linear, "linear"),
    (ShearInterpolation::VariancePreserving, "variance_preserving"),
    (ShearInterpolation::Spectral, "spectral"),
];

fn run<L: Lattice>(f: &Flags, out: &std::path::Path, summary: &mut common::Summary) {
    let collision = CollisionParams::new(f.lambda);
    let v = f.speed_lattice;
    let le = LeesEdwards::steady(1, 0, v);
    let nu = collision.shear_viscosity();
    let settle = (5.0 * (f.width * f.width) as f64 / nu).ceil() as u64;
    let params = FluidParams::new([3, f.width, 2], collision);
    let r = sheared_start_up::<L>(params, le, &f.at_list, settle).unwrap_or_else(|e| common::fail(e));
    write_csv(
        &out.join("startup.csv"),
        "step,max_error (max |u - Fourier series| / v over every node)",
        r.start_up.iter().map(|&(t, e)| vec![t as f64, e]),
    );
    plot(
        &out.join("startup.png"),
        &format!("Lees-Edwards Couette start-up at step {}, {}", f.at_list.first().unwrap_or(&0), L::NAME),
        "y - (n - 1)/2 (a)",
        "u / v",
        &[
            Curve::markers("measured", r.profile.iter().map(|p| (p.0, p.1)).collect()),
            Curve::line("Fourier series", r.profile.iter().map(|p| (p.0, p.2)).collect()),
        ],
        Scale::Linear,
    );
    let late = r.start_up.iter().filter(|p| p.0 >= 50).map(|p| p.1).fold(0.0, f64::max);
    summary.report("startup_worst_error", late);
    summary.report("steady_error", r.steady_error);
    summary.report("nu_measured", r.nu_measured.0);
    summary.report("nu_layer_spread", r.nu_measured.1);
    summary.report("nu_input", r.nu_input);
    summary.report("mass_change", r.mass_change);
    println!("start-up: worst |u - series| / v from step 50 on {late:.3e}; steady {:.3e}", r.steady_error);
    println!("viscosity from the stress {:.9} (input {:.9})", r.nu_measured.0, r.nu_input);

    let mut axes = Vec::new();
    for (normal, shear) in [(1, 0), (2, 0), (0, 1), (2, 1), (0, 2), (1, 2)] {
        let le = LeesEdwards::steady(normal, shear, v);
        let mut size = [0; 3];
        (size[normal], size[shear], size[le.third_axis()]) = (f.width, 3, 2);
        let r =
            sheared_start_up::<L>(FluidParams::new(size, collision), le, &[200], 0).unwrap_or_else(|e| common::fail(e));
        axes.push(vec![normal as f64, shear as f64, r.start_up[0].1]);
    }
    write_csv(&out.join("axes.csv"), "normal,shear,max_error (at step 200, over v)", axes.clone());
    summary.report("axes_worst_error", axes.iter().map(|a| a[2]).fold(0.0, f64::max));

    let thermal = FluidParams::new([8, f.thermal_width, 8], collision)
        .with_temperature(f.kt_lattice, Noise::AllModes)
        .with_seed(3);
    let mut rows = Vec::new();
    let mut curves = Vec::new();
    for (sampling, name) in SAMPLINGS {
        let t = sheared_temperature::<L>(thermal, le.with_interpolation(sampling), (300, f.samples, 4, 20))
            .unwrap_or_else(|e| common::fail(e));
        for (y, b) in &t.layers {
            rows.push(vec![
                SAMPLINGS.iter().position(|s| s.0 == sampling).unwrap_or(0) as f64,
                *y,
                b[0].mean,
                b[0].error,
                b[1].mean,
                b[1].error,
                b[2].mean,
                b[2].error,
            ]);
        }
        curves.push(Curve::markers(format!("{name}, across"), t.layers.iter().map(|(y, b)| (*y, b[1].mean)).collect()));
        let face = &t.layers[0].1[1];
        let worst =
            t.layers.iter().flat_map(|(_, b)| b.iter().map(|c| ((c.mean - 1.0) / c.error).abs())).fold(0.0, f64::max);
        summary.report(&format!("thermal_{name}_face_normal"), face.mean);
        summary.report(&format!("thermal_{name}_face_normal_err"), face.error);
        summary.report(&format!("thermal_{name}_worst_deviation_in_errors"), worst);
        println!(
            "{name:>20}: <rho u_across^2>/kT beside the face {:.4} ± {:.4}; worst layer {worst:.1} errors from 1",
            face.mean, face.error
        );
    }
    write_csv(
        &out.join("thermal.csv"),
        "sampling,y,shear,shear_error,normal,normal_error,third,third_error (<rho du_a^2>/kT per layer of the \
         peculiar velocity, y + 1/2 the distance from the face below; sampling 0 linear, 1 variance-preserving, \
         2 spectral; errors from 20 block averages)",
        rows,
    );
    curves.push(Curve::line("kT", vec![(0.5, 1.0), (f.thermal_width as f64 - 0.5, 1.0)]));
    plot(
        &out.join("thermal.png"),
        &format!("Sheared thermal fluid, velocity across the faces, {}, v = {v}", L::NAME),
        "distance from the face below (a)",
        "<rho du_y^2> / kT",
        &curves,
        Scale::Linear,
    );

    let step_ms = |le: Option<LeesEdwards>| {
        let p = FluidParams::new([f.cost_box; 3], collision);
        let p = le.map_or(p, |le| p.with_lees_edwards(le));
        let mut fluid = Fluid::<L>::new(p).unwrap_or_else(|e| common::fail(e));
        fluid.run(4).unwrap_or_else(|e| common::fail(e));
        1e3 * timed(7, || fluid.run(10).unwrap_or_else(|e| common::fail(e)))[0] / 10.0
    };
    let periodic = step_ms(None);
    let mut cost = vec![vec![-1.0, periodic, 1.0]];
    summary.report("step_ms_periodic", periodic);
    println!("{:>20}: {periodic:.2} ms per step", "periodic");
    for (k, (sampling, name)) in SAMPLINGS.iter().enumerate() {
        let ms = step_ms(Some(le.with_interpolation(*sampling)));
        cost.push(vec![k as f64, ms, ms / periodic]);
        summary.report(&format!("step_ms_{name}"), ms);
        println!("{name:>20}: {ms:.2} ms per step, {:.3}x the periodic step", ms / periodic);
    }
    write_csv(
        &out.join("cost.csv"),
        "sampling,ms_per_step,ratio (sampling -1 periodic, 0 linear, 1 variance-preserving, 2 spectral; median of 7)",
        cost,
    );
}

common::main_on_lattice!("sheared_fluid");
