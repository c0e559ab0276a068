//! Measurements on a running scene, and the statistics to put error bars on them.

mod fluid;
mod statistics;

pub use fluid::{density_fluctuation, kinetic_energy_per_node, momentum_mode};
pub use statistics::{BlockAverage, block_average};
