//! The crate's integration tests: one binary, one module per topic.
#![allow(clippy::needless_range_loop)]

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
mod example_flags;
mod hard_cases;
/// The user's coupling of `examples/custom_coupling`, tested by `custom_coupling`.
#[allow(dead_code)]
#[path = "../../examples/custom_coupling/kernel.rs"]
mod kernel;
mod lattice_basics;
mod lattice_hydro;
mod lattice_precision;
mod lattice_thermal;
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
mod system_scenes;
/// The validation experiments, shared with the examples (which run them at full size).
#[allow(dead_code)]
#[path = "../../examples/common/validation/mod.rs"]
mod validation;
