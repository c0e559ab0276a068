//! AD98 Fig. 4: the effective friction `zeta_eff = kT / D` against the bare one, from the
//! deterministic kicked-bead response by the Green-Kubo integral (eq. 21), and the inverse map
//! of section 3.3 (`--zeta-eff`: which bare friction gives this effective one?).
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
//! friction: 0.99 of the explicit update's stability limit, 1e4 for the midpoint update), `zeta_bare_for_target` when `--zeta-eff` is given, and the parameters.
//!
//! `cargo run --release --bin friction_mapping -- --box 16 --zeta-eff 0.05`

use crate::common;

use common::{Args, Curve, Scale, plot, write_csv};
use lbmd::coupling::PlainFriction;
use lbmd::lattice::{D3Q18, D3Q19, FluidParams, Lattice};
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

/// The program (`cargo run --release --bin friction_mapping -- --help`).
pub fn main() {
    let mut args = Args::parse("AD98 Fig. 4: effective against bare friction, and the inverse map.");
    let lattice = args.lattice();
    let c = args.collision(-1.75);
    let rho: f64 = args.positive("rho", 0.85, "fluid density (mass per node)");
    let l: usize = args.at_least("box", 16, 3, "cubic box edge (nodes)");
    let mass: f64 = args.positive("mass", 1.0, "bead mass");
    let zetas = args.positive_list("zeta-list", "0.01,0.02,0.05,0.1,0.2,0.5,1", "bare frictions (mass per LB step)");
    let target: f64 = args.non_negative("zeta-eff", 0.0, "effective friction to map back to a bare one (0: none)");
    let spreading = args.spreading();
    let update = args.update();
    let substeps: u32 = args.at_least("substeps", 1, 1, "MD sub-steps per LB step (tau = k dt)");
    let steps: usize = args.at_least("steps", 5000, 10, "LB steps of each kicked response");
    let order: usize = args.in_range("quadrature", 3, (2, 4), "Gauss-Legendre points per axis of the cell average");
    args.threads();
    let out = args.finish("friction_mapping");
    let coupling = PlainFriction::new(1.0).unwrap_or_else(|e| common::fail(e));
    let base = KickedBead {
        fluid: FluidParams::new([l; 3], c).with_density(rho),
        mass,
        coupling: coupling.with_spreading(spreading).with_update(update),
        substeps,
    };
    let (points, highest, inverse) = if lattice == "d3q18" {
        sweep::<D3Q18>(&base, &zetas, order, steps, target)
    } else {
        sweep::<D3Q19>(&base, &zetas, order, steps, target)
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
    args.report("g_mean", g_mean);
    args.report("g_spread", g_spread);
    args.report("g_err", g_err.iter().cloned().fold(0.0, f64::max));
    args.report("zeta_eff_max", highest);
    if let Some(z) = inverse {
        args.report("zeta_bare_for_target", z);
    }
    args.write_summary(&out);
}
