//! Bad inputs through the public API (issue "every input answered", the class that panicked or
//! aborted): each is refused with `Error::InvalidParameter` whose message names the parameter,
//! the value given and the valid range. The programs' flags have theirs in
//! `apps/tests/example_flags.rs`.

use lbmd::Error;
use lbmd::execution::Execution;
use lbmd::lattice::{CollisionParams, D3Q19, Fluid, FluidParams, Precision};
use lbmd::particles::{Fene, KremerGrest, Particles, SimBox, Topology};
use lbmd::system::SystemBuilder;
use nalgebra::Vector3;

/// What a refusal must say: its parameter, the value given and the valid range.
fn refused<T>(case: &str, result: lbmd::Result<T>, name: &str, value: &str, valid: &str) {
    let Err(err) = result else { panic!("{case}: accepted") };
    let text = err.to_string();
    assert!(matches!(err, Error::InvalidParameter { .. }), "{case}: {err:?}");
    for part in [name, value, valid] {
        assert!(text.contains(part), "{case}: {text:?} lacks {part:?}");
    }
}

#[test]
fn inputs_that_panicked_or_aborted_are_refused_by_name() {
    // A bond to a bead that does not exist (was: index out of bounds at build).
    let (chain, force_field) = KremerGrest::chain(4, 10.0, 1).unwrap();
    let mut bonds = Topology::new();
    bonds.add_bond(0, 99).unwrap();
    let built = SystemBuilder::<D3Q19>::new().beads(chain, force_field.with_bonds(bonds, Fene::kremer_grest())).build();
    refused("bond to bead 99 of 4", built, "bond", "0-99", "bonds between beads of the scene");

    // A grid whose populations cannot be allocated (was: the process aborted): refused before
    // any allocation, with the bytes it needs. 1.76e14 bytes are more than a 47-bit address
    // space holds, so no overcommit setting grants them (3000^3, 4.75e12 bytes, is refused on
    // a machine that does not overcommit).
    let p = FluidParams::new([10_000; 3], CollisionParams::new(-1.5)).with_precision(Precision::F64);
    let huge = Fluid::<D3Q19>::new(p);
    refused("10^12 nodes", huge, "grid", "176000000000000 bytes", "memory this process can allocate");

    // Thread counts the system cannot give or that only take turns (100 000 were still starting after 100 s).
    for n in [0, 100_000] {
        refused("threads", Execution::with_threads(n), "threads", &n.to_string(), "per core");
    }

    // A bead so far outside the box that its image count does not fit (was: saturated silently).
    let mut beads = Particles::new(SimBox::cubic(10.0).unwrap());
    let far = beads.add(Vector3::new(1e300, 0.0, 0.0), Vector3::zeros(), 1.0, 0);
    refused("bead at x = 1e300", far, "bead position", "1e300", "2^31 box lengths");
    assert!(beads.add(Vector3::new(-1e9, 5.0, 5.0), Vector3::zeros(), 1.0, 0).is_ok(), "1e8 box lengths out");

    // A chain of no beads (was: a chain of one).
    refused("chain of 0", KremerGrest::chain(0, 10.0, 1), "chain length", "0", ">= 1");

    // An observable over beads past the end, or over none (was: index out of bounds).
    let (chain, _) = KremerGrest::chain(3, 10.0, 1).unwrap();
    refused("beads 0..5 of 3", chain.unwrapped_positions(0..5), "bead range", "0..5", "of the 3 beads");
    refused("no beads", chain.unwrapped_positions(1..1), "bead range", "1..1", "non-empty");
}

#[test]
fn output_that_was_written_as_nonsense_is_refused_by_name() {
    use lbmd::output::{CsvWriter, Positions, VtkSeries, XyzWriter};
    let dir = std::env::temp_dir().join("lbmd-bad-inputs");
    std::fs::create_dir_all(&dir).unwrap();
    // A CSV column whose name or unit carries a comma, a quote or a line break shifted every
    // later column; a file of no columns had only an empty header.
    for column in [("rg,2", "sigma^2"), ("rg2", "sigma\n2"), ("\"rg2\"", "sigma^2")] {
        let csv = CsvWriter::create(dir.join("bad.csv"), &[("time", "tau_LJ"), column]);
        refused("CSV column", csv, "CSV column", "rg", "without commas, quotes or line breaks");
    }
    refused("no CSV columns", CsvWriter::create(dir.join("none.csv"), &[]), "CSV columns", "none", "at least one");
    // A frame at a time that is not finite went into the .pvd index and the XYZ header as NaN.
    let fluid = Fluid::<D3Q19>::new(FluidParams::new([4; 3], CollisionParams::new(-1.5))).unwrap();
    let mut vtk = VtkSeries::new(dir.join("vtk"), "fluid").unwrap();
    refused("VTK at NaN", vtk.write(&fluid, &lbmd::units::Units::default(), f64::NAN), "output time", "NaN", "finite");
    let (chain, _) = KremerGrest::chain(3, 10.0, 1).unwrap();
    let mut xyz = XyzWriter::create(dir.join("beads.xyz"), Positions::Unwrapped).unwrap();
    refused("XYZ at inf", xyz.write(&chain, f64::INFINITY), "output time", "inf", "finite");
}
