//! The lattice's linear answer to a bead's impulse, the common ground of the coupled scheme's
//! linear analyses ([`super::friction_limit`], [`super::bead_temperature`]).

use super::interpolation::Cell;
use super::{Deposit, Spreading, trilinear};
use crate::error::Result;
use crate::lattice::{Fluid, FluidParams, Lattice, Noise};

/// Impulse of the probe: small, so that the response is linear (`u << c_s`).
const PROBE_IMPULSE: f64 = 1e-6;

/// `R_l`, the fluid velocity read at `r` (trilinear, along x) `l = 1..=lags` LB steps after an
/// x-impulse given there by `spreading` in the step after it was read, per unit impulse; in a
/// deterministic copy of `fluid` at rest (its box, density and collision).
pub(super) fn response<L: Lattice>(
    fluid: &FluidParams,
    spreading: Spreading,
    r: [f64; 3],
    lags: usize,
) -> Result<Vec<f64>> {
    let probe = FluidParams { kt: 0.0, noise: Noise::None, ..*fluid };
    let mut f = Fluid::<L>::new(probe)?;
    let cell = Cell::of(probe.size, r);
    let mut deposit = Deposit::default();
    spreading.spread(&cell, [PROBE_IMPULSE, 0.0, 0.0], &mut deposit);
    deposit.apply(&mut f);
    let read = trilinear(probe.size, r);
    (0..lags)
        .map(|_| {
            f.step()?;
            let u: f64 = read.iter().map(|&(c, w)| w * f.velocity(c)[0]).sum();
            Ok(u / PROBE_IMPULSE)
        })
        .collect()
}
