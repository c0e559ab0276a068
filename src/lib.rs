//! # lbmd
//!
//! Polymers in a solvent, after Ahlrichs & Duenweg (Int. J. Mod. Phys. C 9, 1429 (1998),
//! "AD98" below; equation numbers refer to it): a fluctuating lattice-Boltzmann fluid coupled
//! by friction to molecular-dynamics beads.
//!
//! - The fluid ([`lattice`]): populations `n_i` on a periodic D3Q18 or D3Q19 lattice relax
//!   towards the equilibrium of eq. 2 by a linear collision given by its eigenvalues
//!   (shear `lambda`, with `nu = -(2/lambda + 1)/6`, eq. 3; bulk; kinetic "ghost" modes), with
//!   thermal noise on the stress (eqs. 4-7) or on every non-conserved mode.
//! - The beads ([`particles`]): bead-spring polymers (WCA + FENE, the Kremer-Grest model),
//!   velocity Verlet (eq. 8), neighbour lists, a Langevin thermostat for scenes without fluid.
//! - The coupling ([`coupling`]): the friction force `F = -zeta (V - u(R))` (eq. 9) with its
//!   reaction on the fluid (eq. 10), and the random force that restores fluctuation-dissipation
//!   (eqs. 17, 20); [`system::System`] steps a scene with `k` MD sub-steps per LB step.
//! - Units: a [`scene::Scene`] states the solvent, the grid and the time steps once in the
//!   user's units (Lennard-Jones by default); the fluid runs in lattice units
//!   (`a = tau = mu = 1`), the beads, force fields, frictions and observables in the scene's,
//!   converted at the coupling by [`units::Units`]. [`mapping`] maps the bare friction of any
//!   coupling to the effective one (eq. 21) and back (section 3.3).
//!
//! The usual way in is `use lbmd::prelude::*;` and a [`scene::Scene`] (the README's program,
//! `examples/polymer_in_solvent.rs`: a Kremer-Grest chain in a thermal solvent).
//!
//! ```
//! use lbmd::lattice::{CollisionParams, D3Q19, Fluid, FluidParams};
//! // A shear wave decays with the viscosity of eq. 3.
//! let mut fluid = Fluid::<D3Q19>::new(FluidParams::new([16, 1, 1], CollisionParams::new(-1.0))).unwrap();
//! let k = 2.0 * std::f64::consts::PI / 16.0;
//! fluid.set_equilibrium(|[x, _, _]| (1.0, [0.0, 1e-3 * (k * x as f64).sin(), 0.0])).unwrap();
//! fluid.run(100).unwrap();
//! let u = fluid.velocity(fluid.node(4, 0, 0))[1]; // x = 4: sin(k x) = 1
//! let nu = 1.0 / 6.0;
//! assert!((u / 1e-3 - (-nu * k * k * 100.0).exp()).abs() < 1e-2);
//! ```
#![warn(missing_docs)]
// Index loops over lattice directions and components read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

pub mod coupling;
pub mod domain;
pub mod error;
pub mod execution;
pub mod lattice;
pub mod lees_edwards;
pub mod mapping;
pub mod observables;
pub mod output;
mod parallel;
pub mod particles;
pub mod prelude;
pub mod ranks;
pub mod rng;
pub mod scene;
pub mod shapes;
pub mod system;
pub mod units;

pub use error::{Error, Result};
/// The linear algebra crate of the public API (positions, velocities and forces are its
/// `Vector3<f64>`), re-exported so that a user's crate needs no version of its own.
pub use nalgebra;

/// docs/user-guide.md, whose code blocks run as doctests.
#[cfg(all(doctest, feature = "serde"))]
#[doc = include_str!("../docs/user-guide.md")]
pub struct UserGuide;
