//! The crate's integration tests: one binary, one module per topic.
#![allow(clippy::needless_range_loop)]

mod bad_inputs;
#[cfg(feature = "serde")]
mod checkpoint;
mod common;
mod correlator;
mod coupling_kicked;
mod coupling_midpoint;
mod coupling_momentum;
mod coupling_stability;
mod coupling_thermal;
mod custom_coupling;
mod determinism;
mod hard_cases;
mod lattice_basics;
mod lattice_hydro;
mod lattice_precision;
mod lattice_thermal;
mod lees_edwards;
mod mapping;
mod output;
mod particles_basics;
/// The README's program, run by `polymer_solution`.
#[allow(dead_code)]
#[path = "../../examples/polymer_in_solvent.rs"]
mod polymer_in_solvent;
mod polymer_solution;
mod reference_espresso;
mod scene;
mod scene_fields;
mod system_scenes;
mod walls;
/// The user's coupling of the `custom_coupling` program, tested by `custom_coupling`.
use lbmd_apps::programs::custom_coupling::kernel;
/// The validation experiments, shared with the programs (which run them at full size).
use lbmd_apps::validation;
