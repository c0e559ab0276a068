//! Validation experiments shared by the tests (small) and the examples (full size), each
//! compared with the theory of `docs/validation.md`:
//! - [`fluid`]: shear-wave decay (viscosity, eq. 3), sound, the Kolmogorov flow, the thermal
//!   spectrum;
//! - [`beads`]: the kicked bead's long-time tail (AD98 Fig. 1), the bead temperature and the
//!   velocity autocorrelation in a thermal fluid (Figs. 2 and 3);
//! - [`walls`]: Poiseuille between plates and in a pipe, Couette (steady and start-up) with the
//!   wall force, the thermal fluid's equipartition per layer of a slit;
//! - [`sheared`]: Lees-Edwards faces: the Couette start-up, the shear stress, the sheared
//!   thermal fluid's temperature per layer.

#![allow(unused_imports)] // each example uses the part it needs

pub mod beads;
pub mod fluid;
pub mod sheared;
pub mod walls;

pub use beads::{
    BeadDiffusion, BeadDiffusionResult, Friction, ThermalBeads, ThermalBeadsResult, bead_diffusion, kicked_tail,
    kicked_tail_periodic, kicked_tail_periodic_with_sound, thermal_beads,
};
pub use fluid::{
    KolmogorovFlow, ShearWave, SoundWave, SpectrumPoint, ThermalEquilibrium, equipartition_factor, kolmogorov_flow,
    shear_wave, shear_wave_of, sound_wave, thermal_equilibrium,
};
