//! The crate's integration tests: one binary, one module per topic.
#![allow(clippy::needless_range_loop)]

mod common;
mod coupling_kicked;
mod coupling_midpoint;
mod coupling_momentum;
mod coupling_stability;
mod coupling_thermal;
mod determinism;
mod example_flags;
mod hard_cases;
mod lattice_basics;
mod lattice_hydro;
mod lattice_thermal;
mod mapping;
mod particles_basics;
mod system_scenes;
