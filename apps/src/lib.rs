//! # lbmd-apps
//!
//! The programs that make lbmd's figures and validation numbers (`docs/`), compiled once for
//! all of them, and the experiments the crate's tests run in reduced form:
//! - [`programs`]: one module per program, each with its `main` (`cargo run --release --bin
//!   NAME -- --help`);
//! - [`common`]: their command line (every physical parameter a flag, with its unit), CSV,
//!   PNG and `summary.json` output, and a LAMMPS data writer;
//! - [`validation`]: the validation experiments, compared with the theory of
//!   `docs/validation.md`.
//!
//! Not published: a user's own program starts from `examples/` and the public API of `lbmd`.
#![allow(clippy::needless_range_loop)]

pub mod common;
pub mod programs;
pub mod validation;
