//! The types a scene is made of, in one import: `use lbmd::prelude::*;`.
//!
//! ```
//! use lbmd::prelude::*;
//! let fluid = FluidParams::new([8, 8, 8], CollisionParams::new(-1.75)).with_density(0.85);
//! let mut beads = Particles::new(SimBox::cubic(8.0)?);
//! beads.add(Vector3::new(4.0, 4.0, 4.0), Vector3::new(1e-3, 0.0, 0.0), 1.0, 0)?;
//! let mut system = SystemBuilder::<D3Q19, LennardJones, Fene>::new()
//!     .fluid(fluid)
//!     .beads(beads, ForceField::new(1))
//!     .coupling(PlainFriction::new(0.1)?)
//!     .build()?;
//! system.run(10)?;
//! # Ok::<(), lbmd::Error>(())
//! ```

pub use crate::coupling::{Coupling, FdtFriction, PlainFriction, Spreading, Update};
pub use crate::error::{Error, Result};
pub use crate::lattice::{
    CollisionParams, D3Q18, D3Q19, Fluid, FluidParams, Lattice, NodeKind, Noise, POISEUILLE_EXACT, Precision, Wall,
};
pub use crate::particles::{Fene, ForceField, KremerGrest, Langevin, LennardJones, Particles, SimBox, Topology};
pub use crate::scene::Scene;
pub use crate::shapes::Shape;
pub use crate::system::{System, SystemBuilder};
pub use crate::units::Units;
pub use nalgebra::Vector3;
