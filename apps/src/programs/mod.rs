//! The figure and validation programs, one module each, with their `main` (the binaries of
//! `src/bin` call it): every physical parameter a flag, CSV + PNG + `summary.json` out
//! (`--help` lists the flags with their units).

pub mod accuracy_cost;
pub mod bead_diffusion;
pub mod chain_diffusion;
pub mod chain_in_shear;
pub mod channel_flow;
pub mod custom_coupling;
pub mod friction_mapping;
pub mod kicked_particle;
pub mod kremer_grest_chain;
pub mod melt_speed;
pub mod output_speed;
pub mod particle_temperature;
pub mod polymer_chain;
pub mod polymer_channel;
pub mod polymer_solution;
pub mod rouse_scaling;
pub mod scaling_model;
pub mod shear_wave;
pub mod sheared_fluid;
pub mod stability;
pub mod thermal_fluid;
pub mod vacf;
pub mod wall_beads;
pub mod wall_mobility;

/// Every program's name and flags (its clap command), for the checks across programs
/// (`apps/tests/example_flags.rs`: one unit per flag name).
pub fn commands() -> Vec<(&'static str, clap::Command)> {
    use clap::CommandFactory;
    vec![
        ("accuracy_cost", accuracy_cost::Flags::command()),
        ("bead_diffusion", bead_diffusion::Flags::command()),
        ("chain_in_shear", chain_in_shear::Flags::command()),
        ("chain_diffusion", chain_diffusion::Flags::command()),
        ("channel_flow", channel_flow::Flags::command()),
        ("custom_coupling", custom_coupling::Flags::command()),
        ("friction_mapping", friction_mapping::Flags::command()),
        ("kicked_particle", kicked_particle::Flags::command()),
        ("kremer_grest_chain", kremer_grest_chain::Flags::command()),
        ("melt_speed", melt_speed::Flags::command()),
        ("output_speed", output_speed::Flags::command()),
        ("particle_temperature", particle_temperature::Flags::command()),
        ("polymer_chain", polymer_chain::Flags::command()),
        ("polymer_channel", polymer_channel::Flags::command()),
        ("polymer_solution", polymer_solution::Flags::command()),
        ("rouse_scaling", rouse_scaling::Flags::command()),
        ("scaling_model", scaling_model::Flags::command()),
        ("shear_wave", shear_wave::Flags::command()),
        ("sheared_fluid", sheared_fluid::Flags::command()),
        ("stability", stability::Flags::command()),
        ("thermal_fluid", thermal_fluid::Flags::command()),
        ("vacf", vacf::Flags::command()),
        ("wall_beads", wall_beads::Flags::command()),
        ("wall_mobility", wall_mobility::Flags::command()),
    ]
}
