//! The figure and validation programs, one module each, with their `main` (the binaries of
//! `src/bin` call it): every physical parameter a flag, CSV + PNG + `summary.json` out
//! (`--help` lists the flags with their units).

pub mod accuracy_cost;
pub mod bead_diffusion;
pub mod chain_diffusion;
pub mod custom_coupling;
pub mod friction_mapping;
pub mod kicked_particle;
pub mod kremer_grest_chain;
pub mod melt_speed;
pub mod output_speed;
pub mod particle_temperature;
pub mod polymer_chain;
pub mod rouse_scaling;
pub mod shear_wave;
pub mod stability;
pub mod thermal_fluid;
pub mod vacf;
