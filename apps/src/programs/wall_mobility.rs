//! The mobility of a bead next to a wall (lattice units; docs/validation.md, "Walls"): a bead
//! dragged at a small constant velocity parallel to the walls of a slit and towards them, at
//! each height of `--height-list`, against the series for a sphere near a plane wall.
//!
//! The bead's hydrodynamic radius comes from the bulk: its mobility in a periodic cube of
//! `--bulk-grid` nodes, corrected for the periodic images (Hasimoto: `+ 2.837 / (6 pi eta L)`),
//! is `1 / (6 pi eta a_h)`. A point bead's mobility depends on where it sits in its lattice
//! cell and on the direction (by up to 7 % here), so the bulk reference of each height and
//! direction is measured at the same place in the cell and along the same axis. Parallel: Faxen's `1 - 9/16 x + 1/8 x^3 - 45/256 x^4 - 1/16 x^5`,
//! `x = a_h / h`. Perpendicular: the series that approximates Brenner's exact result,
//! `1 - 9/8 x + 1/2 x^3 - 57/100 x^4 + 1/5 x^5` (Schaffer, Norrelykke & Howard, Langmuir 23,
//! 3654 (2007)). The far wall, `H - h` away, enters by superposition:
//! `1 / (1/f(h) + 1/f(H - h) - 1)`.
//!
//! Output in `--out`: `mobility.csv`, `mobility.png`, `summary.json`.
//!
//! `cargo run --release --bin wall_mobility -- --grid 32 --width 32 --zeta-lattice 4`

use crate::common;

use common::flags::{Output, at_least, eigenvalue, parse, positive};
use common::validation::walls::{brenner, drag_mobility, faxen, isolated_mobility, two_walls};
use common::{Curve, Scale, plot, write_csv};
use lbmd::lattice::{CollisionParams, D3Q19, POISEUILLE_EXACT};

/// A bead's mobility against its distance from a wall.
#[derive(clap::Parser, Debug)]
pub struct Flags {
    /// Nodes across the slit (x and y) and the edge of the bulk cube
    #[arg(long, value_name = "NODES", default_value_t = 32, value_parser = at_least::<usize, 8>)]
    grid: usize,
    /// Edge of the periodic cube of the bulk reference
    #[arg(long, value_name = "NODES", default_value_t = 32, value_parser = at_least::<usize, 8>)]
    bulk_grid: usize,
    /// Fluid layers between the walls
    #[arg(long, value_name = "NODES", default_value_t = 32, value_parser = at_least::<usize, 4>)]
    width: usize,
    /// Bare friction
    #[arg(long, value_name = "MU/TAU", default_value_t = 4.0, value_parser = positive)]
    zeta_lattice: f64,
    /// Shear eigenvalue (the odd ghosts at the magic product)
    #[arg(long, value_name = "EIGENVALUE", default_value_t = -1.0, value_parser = eigenvalue, allow_negative_numbers = true)]
    lambda: f64,
    /// Heights of the bead above the lower wall
    #[arg(long, value_name = "A", value_delimiter = ',', default_value = "0.75,1,1.5,2,3,4,6,8,16", value_parser = positive)]
    height_list: Vec<f64>,
    #[command(flatten)]
    output: Output,
}

/// The program (`cargo run --release --bin wall_mobility -- --help`).
pub fn main() {
    let (f, out, mut summary) = parse::<Flags>("wall_mobility", |f| f.output.clone());
    let c = CollisionParams::new(f.lambda).with_magic(POISEUILLE_EXACT);
    let fail = |e: lbmd::Error| -> ! { common::fail(e) };
    // The isolated bead's mobility at the place of height `h` along axis `d`, and its radius.
    let bulk =
        |h: f64, d: usize| isolated_mobility::<D3Q19>(c, f.zeta_lattice, f.bulk_grid, h, d).unwrap_or_else(|e| fail(e));
    let h_total = f.width as f64;
    let bar = common::progress(f.height_list.len() as u64, "heights");
    let rows: Vec<Vec<f64>> = f
        .height_list
        .iter()
        .map(|&h| {
            let run = |d| {
                drag_mobility::<D3Q19>(c, f.zeta_lattice, (f.grid, Some(f.width)), h, d).unwrap_or_else(|e| fail(e))
            };
            let ((bulk_x, a_x), (bulk_z, a_z)) = (bulk(h, 0), bulk(h, 2));
            let (par, perp) = (run(0) / bulk_x, run(2) / bulk_z);
            bar.inc(1);
            vec![
                h,
                par,
                two_walls(faxen, a_x, h, h_total),
                faxen(a_x / h),
                perp,
                two_walls(brenner, a_z, h, h_total),
                brenner(a_z / h),
                a_x,
                a_z,
            ]
        })
        .collect();
    bar.finish_and_clear();
    write_csv(
        &out.join("mobility.csv"),
        "h,parallel,parallel_theory,faxen_one_wall,perpendicular,perpendicular_theory,brenner_one_wall,a_h_x,a_h_z (h: \
         height above the lower wall, a; mobilities over the bulk one at the same place in the cell and along the \
         same axis; theory: the near and the far wall superposed; a_h: the bulk radii)",
        rows.clone(),
    );
    let pick = |k: usize| rows.iter().map(|r| (r[7] / r[0], r[k])).collect::<Vec<_>>();
    plot(
        &out.join("mobility.png"),
        &format!("Bead mobility next to a wall, slit of {} a", f.width),
        "a_h / h",
        "mobility / bulk",
        &[
            Curve::markers("parallel", pick(1)),
            Curve::line("Faxen, two walls", pick(2)),
            Curve::markers("perpendicular", pick(4)),
            Curve::line("Brenner (series), two walls", pick(5)),
        ],
        Scale::Linear,
    );
    summary.report("hydrodynamic_radius_first_height_x", rows[0][7]);
    for r in &rows {
        summary.report(&format!("parallel_rel_error_h{}", r[0]), r[1] / r[2] - 1.0);
        summary.report(&format!("perpendicular_rel_error_h{}", r[0]), r[4] / r[5] - 1.0);
    }
    summary.write(&out);
}
