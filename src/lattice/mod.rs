//! The fluctuating lattice-Boltzmann fluid (AD98 section 2.1).
//!
//! - [`D3Q18`] (the paper's) and [`D3Q19`] behind one [`Lattice`] trait;
//! - the equilibrium of eq. 2 with public coefficients ([`equilibrium`]);
//! - a linear collision given by its eigenvalues ([`CollisionParams`], eq. 3);
//! - body forces applied with second-order accuracy ([`forcing`]);
//! - thermal noise ([`Noise`]: none, the stress noise of eqs. 4-7, or all modes);
//! - populations stored in f64 or, as deviations from the rest state, in f32 ([`Precision`]);
//! - [`Fluid`]: a box stepped by one fused stream-and-collide kernel, periodic or closed by
//!   [`Wall`]s (half-way link bounce-back, moving walls, the force on each wall), or sheared
//!   without walls by Lees-Edwards faces ([`FluidParams::with_lees_edwards`]).

mod collision;
mod equilibrium;
mod flow_limit;
mod fluid;
pub mod forcing;
mod halo;
mod layout;
mod modes;
mod noise;
mod sheared_faces;
pub(crate) mod storage;
mod stream_collide;
mod velocities;
mod walls;

pub use collision::{
    CollisionParams, POISEUILLE_EXACT, bulk_eigenvalue, bulk_viscosity, shear_eigenvalue, shear_viscosity,
};
pub use equilibrium::{EquilibriumCoefficients, coefficients, equilibrium};
pub use flow_limit::flow_limit;
#[cfg(feature = "serde")]
pub(crate) use fluid::FluidState;
pub use fluid::{CommTime, Fluid, FluidParams, max_viscosity};
pub use modes::{Mode, ModeGroup, polynomial};
pub use noise::{Noise, Variates};
pub use storage::Precision;
pub use stream_collide::Simd;
pub use velocities::{D3Q18, D3Q19};
pub use walls::{MAX_WALLS, NodeKind, Wall};

/// Population and mode slots of the kernel: D3Q19's 19 (D3Q18 leaves the last population slot
/// and one even ghost mode empty), so that both lattices share one kernel shape.
pub(crate) const SLOTS: usize = 19;

/// Random variates per node and step: D3Q19's 15 non-conserved modes rounded up to four Philox
/// blocks of four.
pub(crate) const VARIATES: usize = 16;

pub(crate) mod sealed {
    use super::storage::{Real, Store};
    use super::stream_collide::{Block, PlaneSummary, StepInput};
    use super::{Noise, SLOTS};

    /// The kernel's side of a lattice: the factorised mode transforms, and the whole step as a
    /// concrete function per lattice, compiled once in this crate (a generic one would be
    /// program that steps a fluid: docs/architecture.md, "The step is compiled once").
    pub trait Kernel {
        /// One stream-and-collide step of `pops` ([`super::stream_collide`]).
        fn step(pops: &mut Store, even: bool, noise: Noise, input: &StepInput, at: Block, planes: &mut [PlaneSummary]);
        /// Populations (first `Q` entries) -> the mode slots.
        fn to_modes<R: Real>(f: &[R; SLOTS]) -> [R; SLOTS];
        /// Mode slots -> populations (first `Q` entries); the ghost slots taken as zero
        /// without `GHOSTS`.
        fn from_modes<R: Real, const GHOSTS: bool>(m: &[R; SLOTS], f: &mut [R; SLOTS]);
    }
}

/// A velocity set with its equilibrium and mode basis. Implemented by [`D3Q18`] and [`D3Q19`]
/// (sealed: the kernel is specialised for these two).
pub trait Lattice: sealed::Kernel + Copy + Default + std::fmt::Debug + Send + Sync + 'static {
    /// Number of velocities.
    const Q: usize;
    /// "D3Q18" or "D3Q19".
    const NAME: &'static str;
    /// The velocities `c_i` (lattice units).
    const VELOCITIES: &'static [[i32; 3]];
    /// `OPPOSITE[i]` is the index of `-c_i`.
    const OPPOSITE: &'static [usize];
    /// The weights `w_i` (`= A_q` of eq. 2): the rest-state populations per unit density and the
    /// metric of the mode basis.
    const WEIGHTS: &'static [f64];
    /// Speed of sound squared, `c_s^2`, lattice units.
    const CS2: f64;
    /// The coefficients `A_q..D_q` of eq. 2, one entry per speed shell.
    const COEFFICIENTS: &'static [EquilibriumCoefficients];
    /// The mode basis in which the collision is diagonal.
    const MODES: &'static [Mode];
    /// One node's populations, `[f64; Q]`.
    type Populations: Copy + Default + std::fmt::Debug + AsRef<[f64]> + AsMut<[f64]>;
}
