//! How the friction force of one MD step is evaluated: AD98's explicit update, or the
//! time-centred (midpoint) one, which satisfies the fluctuation-dissipation theorem exactly.

/// The time discretisation of the friction `F = -zeta (V - u(R)) (+ f)` for one MD step of `dt`.
///
/// - [`Update::Explicit`] (default, AD98): `V` is the velocity after the first half kick and `u`
///   the fluid velocity at the start of the LB step, without this step's reaction. The bead
///   temperature then exceeds the fluid's by a discretisation error that grows with
///   `zeta tau / (rho a^3)` (1 % at 0.1 for `m = 1`, `rho = 0.85`; see
///   [`super::FrictionCoupling::bead_temperature_lattice`]), and the update has a stability limit ([`super::friction_limit_lattice`]).
/// - [`Update::Midpoint`]: both velocities at the middle of the step: the bead's
///   `(V_n + V_{n+1})/2` and the fluid's observed velocity `(j + f/2)/rho` with the bead's own
///   reaction `f` included. Solved exactly for the bead's own share,
///   `F = [-zeta (V + F_c dt/2m - u) + f] / (1 + zeta dt (1/m + S)/2)` with
///   `S = sum_n w_n^2 / rho_n` (the inverse of the fluid mass the bead exchanges momentum with)
///   and `F_c` the conservative force. For one bead and one MD step per LB step this is a
///   trapezoidal generalised Langevin equation with a passive friction kernel: the velocity the
///   friction acts on, `V + F dt/2m` after the step, is Maxwell-distributed at the fluid's `kT`
///   for every `zeta` (random force included), and the update is stable for every `zeta` and `m`
///   (`src/coupling/temperature.rs` and `docs/validation.md` have the derivation and the
///   measurements). That holds for a bead at a fixed position, alone in its stencil. **Its
///   range** in a real scene is `zeta dt / m <= 5` within 2 % for beads that share nodes, as a
///   chain's neighbours do (their reactions of the same step are explicit to each other, with
///   a gain that saturates at `2 S_ij / (1/m + S_ii)`: a Kremer-Grest chain runs 2.6 % hot at 5,
///   13 % at 50, 18-20 % from 100 on), and `<= 250` for free beads (the bead moves against the
///   stencil its earlier impulses were left on: 1.8 % at 250, 3.7 % at 500, 31 % at 2500). The
///   builder warns past 5 and refuses past 250 (`MIDPOINT_EXACT`, `MIDPOINT_MAX`;
///   docs/stability.md). With `k > 1` MD sub-steps per LB step the fluid steps once per `k`: the
///   bead then reads, besides the fluid's velocity at the start of the LB step, the answer to
///   its own impulses of the earlier sub-steps of this LB step (`-S` times their sum: the
///   momentum they left at its nodes until the fluid steps), so that every sub-step is the same
///   time-centred map as for `k = 1`; linear response ([`super::FrictionCoupling::bead_temperature_lattice`])
///   gives the fluid's temperature at every `k`, and so do the runs (docs/validation.md 7.3b).
///   Other beads' reactions of the same step are not included (they enter one LB step later, as
///   in the explicit update).
///
/// **Which velocity is thermal.** The midpoint update makes the half-step velocity
/// ([`crate::particles::Particles::half_step_velocity`], `V + F dt/2m`, the velocity of each
/// drift) Maxwell-distributed at `kT`; the stored full-step velocity, the mean of two half
/// steps, is colder by about `1 / (1 + zeta dt / 2m)`. Measure the bead temperature with
/// [`crate::particles::Particles::half_step_temperature`] (as LAMMPS's `fix langevin ... gjf
/// vhalf` reports the half-step velocity of its time-centred Langevin integrator). Positions,
/// and so every static and diffusive observable, do not depend on that choice.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Update {
    /// AD98: explicit in the bead and the fluid velocity.
    #[default]
    Explicit,
    /// Time-centred in both, solved for the bead's own reaction; exact FDT for any `k`.
    Midpoint,
}

impl Update {
    /// The factor the raw force is divided by (1 for the explicit update).
    #[inline]
    pub(crate) fn divisor(self, zeta: f64, dt: f64, mass: f64, s: f64) -> f64 {
        match self {
            Update::Explicit => 1.0,
            Update::Midpoint => 1.0 + 0.5 * zeta * dt * (1.0 / mass + s),
        }
    }
}
