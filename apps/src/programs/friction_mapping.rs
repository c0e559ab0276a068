//! AD98 Fig. 4: the effective friction `zeta_eff = kT / D` against the bare one, from the
//! deterministic kicked-bead response by the Green-Kubo integral (eq. 21), and the inverse map
//! of section 3.3 (`--zeta-eff-lattice`: which bare friction gives this effective one?).
//!
//! Each `zeta_eff` is the cell average (of the mobility `1/zeta_eff`) by the Gauss-Legendre rule
//! of `--quadrature` points per axis on the cell's octant (`lbmd::mapping::cell_quadrature`);
//! its error is the change from the rule one order lower (the response itself is
//! deterministic). `zeta_eff` has the periodic box's zero-mode factor `(1 + m / rho L^3)^2`
//! divided out (`lbmd::mapping::effective_friction`). `1/zeta_eff - 1/zeta = 1/(g eta a) -
//! xi/(6 pi eta L)` (Hasimoto's periodic-box term) gives the lattice's `g` at each friction. Output in `--out`:
//! `friction_mapping.csv` (`zeta_bare,zeta_eff,zeta_eff_err,g,g_err`, frictions in mass per LB step),
//! `friction_mapping.png` (log-log, with the identity), and `summary.json` with `g_mean` and
//! `g_spread` (mean and max - min over the frictions), `g_err` (the largest quadrature error of `g`), `zeta_eff_max` (at the largest usable bare
//! friction: 0.99 of the explicit update's stability limit, 1e4 for the midpoint update), `zeta_bare_for_target` when `--zeta-eff-lattice` is given, and the parameters.
//!
//! `cargo run --release --bin friction_mapping -- --grid 16 --zeta-eff-lattice 0.05`

use crate::common;

use common::flags::{BeadCoupling, LatticeFluid, LatticeKind, Run, at_least, in_range, non_negative, parse, positive};
use common::{Curve, Scale, plot, write_csv};
use lbmd::coupling::PlainFriction;
use lbmd::lattice::{D3Q18, D3Q19, Lattice};
use lbmd::mapping::{KickedBead, bare_friction, effective_friction_of};

/// `(zeta_eff, err)` for each bare friction, `zeta_eff` at the largest usable friction, and the
/// inverse map.
fn sweep<L: Lattice>(
    base: &KickedBead,
    zetas: &[f64],
    order: usize,
    steps: usize,
    target: f64,
) -> (Vec<(f64, f64)>, f64, Option<f64>) {
    let measure = |zeta| {
        base.with_zeta(zeta)
            .and_then(|scene| effective_friction_of::<L>(&scene, order, steps))
            .unwrap_or_else(|e| common::fail(e))
    };
    let largest = base.largest_friction::<L>().unwrap_or_else(|e| common::fail(e));
    let points = zetas.iter().map(|&z| measure(z)).collect();
    let highest = measure(largest).0;
    let inverse =
        (target > 0.0).then(|| bare_friction::<L>(target, base, order, steps).unwrap_or_else(|e| common::fail(e)));
    (points, highest, inverse)
}

/// AD98 Fig. 4: effective against bare friction, and the inverse map (lattice units).
#[derive(clap::Parser, Debug)]
pub struct Flags {
    #[command(flatten)]
    fluid: LatticeFluid,
    /// Cubic box edge
    #[arg(long, value_name = "NODES", default_value_t = 16, value_parser = at_least::<usize, 3>)]
    grid: usize,
    /// Bead mass
    #[arg(long, value_name = "MU", default_value_t = 1.0, value_parser = positive)]
    mass_lattice: f64,
    /// Bare frictions
    #[arg(long, value_name = "MU/TAU", value_delimiter = ',', default_value = "0.01,0.02,0.05,0.1,0.2,0.5,1", value_parser = positive)]
    zeta_lattice_list: Vec<f64>,
    /// Effective friction to map back to a bare one (0: none)
    #[arg(long, value_name = "MU/TAU", default_value_t = 0.0, value_parser = non_negative)]
    zeta_eff_lattice: f64,
    #[command(flatten)]
    coupling: BeadCoupling,
    /// LB steps of each kicked response
    #[arg(long, value_name = "LB_STEPS", default_value_t = 5000, value_parser = at_least::<usize, 10>)]
    steps: usize,
    /// Gauss-Legendre points per axis of the cell average
    #[arg(long, value_name = "COUNT", default_value_t = 3, value_parser = in_range::<2, 4>)]
    quadrature: usize,
    #[command(flatten)]
    run: Run,
}

/// The program (`cargo run --release --bin friction_mapping -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("friction_mapping", |f| f.run.output());
    let (lattice, l, mass, target, steps, order) =
        (f.fluid.collision.lattice, f.grid, f.mass_lattice, f.zeta_eff_lattice, f.steps, f.quadrature);
    let (zetas, c, rho) = (&f.zeta_lattice_list, f.fluid.collision.params(), f.fluid.rho_lattice);
    let coupling = PlainFriction::new(1.0).unwrap_or_else(|e| common::fail(e));
    let base = KickedBead {
        fluid: f.fluid.params(l),
        mass,
        coupling: coupling.with_spreading(f.coupling.deposit.into()).with_update(f.coupling.update.into()),
        substeps: f.coupling.substeps,
    };
    let (points, highest, inverse) = if lattice == LatticeKind::D3q18 {
        sweep::<D3Q18>(&base, zetas, order, steps, target)
    } else {
        sweep::<D3Q19>(&base, zetas, order, steps, target)
    };
    let eta = rho * c.shear_viscosity();
    let hasimoto = 2.837297 / (6.0 * std::f64::consts::PI * eta * l as f64);
    let g: Vec<f64> =
        zetas.iter().zip(&points).map(|(&z, &(ze, _))| 1.0 / (eta * (1.0 / ze - 1.0 / z + hasimoto))).collect();
    // d g / d zeta_eff = g^2 eta / zeta_eff^2.
    let g_err: Vec<f64> = points.iter().zip(&g).map(|(&(ze, err), &g)| g * g * eta * err / (ze * ze)).collect();
    write_csv(
        &out.join("friction_mapping.csv"),
        "zeta_bare,zeta_eff,zeta_eff_err,g,g_err (frictions in mass per LB step; g from 1/zeta_eff - 1/zeta = 1/(g eta) - xi/(6 pi eta L); errors: quadrature over the cell)",
        zetas
            .iter()
            .zip(&points)
            .zip(g.iter().zip(&g_err))
            .map(|((&z, &(ze, err)), (&g, &ge))| vec![z, ze, err, g, ge]),
    );
    let span = (zetas.iter().cloned().fold(f64::INFINITY, f64::min), zetas.iter().cloned().fold(0.0, f64::max));
    plot(
        &out.join("friction_mapping.png"),
        &format!("Effective vs bare friction, {lattice}, lambda = {}, rho = {rho}, L = {l}", c.shear),
        "bare friction zeta (mass / LB step)",
        "effective friction kT / D",
        &[
            Curve::markers(
                "zeta_eff (Green-Kubo, kicked bead)",
                zetas.iter().zip(&points).map(|(&z, p)| (z, p.0)).collect(),
            ),
            Curve::line("zeta_eff = zeta_bare", vec![(span.0, span.0), (span.1, span.1)]),
        ],
        Scale::LogLog,
    );
    let g_mean = g.iter().sum::<f64>() / g.len() as f64;
    let g_spread =
        g.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - g.iter().cloned().fold(f64::INFINITY, f64::min);
    summary.report("g_mean", g_mean);
    summary.report("g_spread", g_spread);
    summary.report("g_err", g_err.iter().cloned().fold(0.0, f64::max));
    summary.report("zeta_eff_max", highest);
    if let Some(z) = inverse {
        summary.report("zeta_bare_for_target", z);
    }
    summary.write(&out);
}
