//! The crate's integration tests: one binary, one module per topic.

mod common;
mod lattice_basics;
mod lattice_hydro;
mod lattice_thermal;
