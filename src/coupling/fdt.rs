//! [`FdtFriction`]: plain friction plus the random force of AD98 eqs. 17 and 20.

use nalgebra::Vector3;

use super::plain::Friction;
use super::temperature::BeadTemperature;
use super::{Coupling, CouplingContext, Deposit, FrictionCoupling, Spreading, SubStep, Update};
use crate::error::{Error, Result};
use crate::lattice::{Fluid, FluidParams, Lattice, Noise};
use crate::particles::Particles;
use crate::rng::{self, Stream};

/// `F = -zeta [V - u(R)] + f` with `<f_a f_b> = 2 kT zeta delta_ab / dt` per MD step (eq. 17,
/// discretised with the MD step), and `-F`, random part included, given to the fluid (eq. 20):
/// total momentum is conserved and bead and fluid share `kT` in the continuum limit.
///
/// The discrete update decides how closely they share it. The explicit one (default) runs hot
/// by an error [`crate::scene::Scene::bead_temperature`] predicts, and has the stability limit
/// [`crate::scene::Scene::friction_limit`]. [`Update::Midpoint`] is exact for one bead at a
/// fixed position; in a scene it stays within 2 % up to `zeta dt / m = 5` for beads that share
/// nodes (a chain: +18 % from 100 on) and up to 250 for free beads, and the builder warns past
/// [`super::MIDPOINT_EXACT`] and refuses past [`super::MIDPOINT_MAX`] (docs/stability.md).
///
/// `kT` is the fluid's ([`SubStep::kt`]): the scene states it once. The argument needs a fluid in
/// its Gibbs state, thermal noise on every non-conserved mode ([`Noise::AllModes`]);
/// [`Coupling::validate`] refuses a deterministic or stress-only fluid unless
/// [`FdtFriction::accept_incomplete_noise`] asks for that combination.
///
/// ```
/// use lbmd::coupling::FdtFriction;
/// assert!(FdtFriction::new(0.1, 3).is_ok());
/// ```
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FdtFriction {
    friction: Friction,
    seed: u64,
    incomplete_noise: bool,
}

impl FdtFriction {
    /// Bare friction `zeta > 0` (scene units, mass per time) and the seed of the random force.
    pub fn new(zeta: f64, seed: u64) -> Result<Self> {
        Ok(FdtFriction { friction: Friction::new(zeta)?, seed, incomplete_noise: false })
    }
    /// Accepts a fluid at `kT = 0` (the random force is then zero: plain friction) or with noise
    /// on the stress only. What goes wrong there: with stress-only noise the kinetic modes
    /// relax deterministically, so the fluid velocity at short wavelengths is colder than `kT`
    /// (AD98 Fig. 4's deviation) and the bead, which reads those wavelengths through its
    /// 8-node interpolation, equilibrates below `kT`; at `kT = 0` the coupling is plain
    /// friction under another name. For comparisons with the paper's stress-only model.
    #[must_use = "builder methods return the changed value"]
    pub fn accept_incomplete_noise(self) -> Self {
        FdtFriction { incomplete_noise: true, ..self }
    }
    /// The bare friction (scene units).
    pub fn zeta(&self) -> f64 {
        self.friction.zeta
    }
    /// The same, with the time discretisation `update` ([`Update::Midpoint`]: exact FDT).
    #[must_use = "builder methods return the changed value"]
    pub fn with_update(self, update: Update) -> Self {
        FdtFriction { friction: self.friction.with_update(update), ..self }
    }
    /// The same, giving the reaction (random part included) to the fluid by `spreading`.
    #[must_use = "builder methods return the changed value"]
    pub fn with_spreading(self, spreading: Spreading) -> Self {
        FdtFriction { friction: self.friction.with_spreading(spreading), ..self }
    }
}

impl FrictionCoupling for FdtFriction {
    fn zeta(&self) -> f64 {
        self.friction.zeta
    }
    fn with_zeta(&self, zeta: f64) -> Result<Self> {
        Ok(FdtFriction { friction: self.friction.with_zeta(zeta)?, ..self.clone() })
    }
    fn update(&self) -> Update {
        self.friction.update
    }
    fn largest_friction<L: Lattice>(&self, fluid: &FluidParams, mass: f64, substeps: u32) -> Result<f64> {
        self.friction.largest_friction::<L>(fluid, mass, substeps)
    }
    /// The bead temperature over the fluid's that this friction gives a bead of `mass` in a
    /// thermal `fluid` with all-mode noise (lattice units) with `substeps` MD steps per LB step,
    /// as a run sampled after each LB step sees it, predicted by linear response and averaged
    /// over the cell on `(2 points)^3` positions
    /// (`src/coupling/temperature.rs`). One in the continuum limit; the explicit update exceeds
    /// it by a discretisation error that grows with `zeta tau / (rho a^3)` and with the sub-steps
    /// (the velocity the bead reads is older), the midpoint update gives exactly the fluid's
    /// (times `1 - m/M`, the zero mode's share) for the half-step velocity at any `substeps`.
    ///
    /// ```
    /// use lbmd::coupling::{FdtFriction, FrictionCoupling, Update};
    /// use lbmd::lattice::{CollisionParams, D3Q18, FluidParams, Noise};
    /// let fluid = FluidParams::new([5; 3], CollisionParams::new(-1.75))
    ///     .with_density(0.85)
    ///     .with_temperature(1e-5, Noise::AllModes);
    /// let t = FdtFriction::new(0.01, 1).unwrap().bead_temperature_lattice::<D3Q18>(&fluid, 1.0, 1, 1).unwrap();
    /// assert!((t.full_step - 1.0).abs() < 0.01); // small zeta: the FDT holds
    /// let mid = FdtFriction::new(5.0, 1).unwrap().with_update(Update::Midpoint);
    /// let t = mid.bead_temperature_lattice::<D3Q18>(&fluid, 1.0, 1, 1).unwrap();
    /// assert!((t.half_step - (1.0 - 1.0 / (0.85 * 125.0 + 1.0))).abs() < 1e-4);
    /// let t = mid.bead_temperature_lattice::<D3Q18>(&fluid, 1.0, 4, 1).unwrap(); // 4 MD steps per LB step
    /// assert!((t.half_step - (1.0 - 1.0 / (0.85 * 125.0 + 1.0))).abs() < 1e-4);
    /// ```
    fn bead_temperature_lattice<L: Lattice>(
        &self,
        fluid: &FluidParams,
        mass: f64,
        substeps: u32,
        points: usize,
    ) -> Result<BeadTemperature> {
        self.friction.bead_temperature::<L>(fluid, (mass, substeps), points, true)
    }
}

impl<L: Lattice> Coupling<L> for FdtFriction {
    fn describe(&self) -> String {
        format!(
            "FdtFriction {{ zeta: {}, seed: {}, spreading: {:?}, update: {:?}, incomplete_noise: {} }}",
            self.friction.zeta, self.seed, self.friction.spreading, self.friction.update, self.incomplete_noise
        )
    }

    #[cfg(feature = "serde")]
    fn parameter_bytes(&self) -> Vec<u8> {
        postcard::to_stdvec(self).expect("plain data encodes")
    }

    fn couple(&mut self, fluid: &Fluid<L>, p: &mut Particles, deposit: &mut Deposit, step: SubStep) -> Result<()> {
        let key = rng::key(self.seed);
        let amplitude = (2.0 * step.kt * self.friction.zeta / step.dt).sqrt();
        let md_step = step.md_step;
        // The bead's unit random force, keyed by its id (no noise drawn at kT = 0).
        let noise = move |beads: &Particles, i: usize| {
            Vector3::from(rng::gaussians3(key, Stream::Coupling, beads.ids()[i], md_step))
        };
        self.friction.couple((fluid, p, deposit), step, (step.kt > 0.0).then_some((amplitude, noise)));
        Ok(())
    }

    fn validate(&self, scene: &CouplingContext) -> Result<()> {
        let fluid = scene.fluid;
        let gibbs = fluid.kt > 0.0 && fluid.noise == Noise::AllModes;
        if !gibbs && !self.incomplete_noise {
            let what = if fluid.kt == 0.0 || fluid.noise == Noise::None {
                "a deterministic fluid (kT 0 or no noise)".to_string()
            } else {
                format!("a fluid with {:?} noise", fluid.noise)
            };
            return Err(Error::mismatch(
                "FDT coupling and fluid noise",
                "the fluctuation-dissipation friction (its random force takes the fluid's kT and needs every mode at it)",
                what,
                "a thermal fluid with Noise::AllModes; PlainFriction for a deterministic fluid; or accept this \
                 combination by name with FdtFriction::accept_incomplete_noise",
            ));
        }
        if !gibbs {
            log::warn!(
                "FDT friction on a fluid with {:?} noise at kT {} (accepted by accept_incomplete_noise): \
                 the beads do not reach the fluid's temperature",
                fluid.noise,
                fluid.kt
            );
        }
        self.friction.validate::<L>(scene)
    }
}
