//! A scene in the user's physical units: one description of the solvent, the grid and the two
//! time steps, from which the fluid (lattice units), the unit conversion and the MD sub-steps
//! follow once. Beads, force fields, frictions and thermostats stay in the scene's units; the
//! [`crate::system::System`] converts at the coupling.
//!
//! Lennard-Jones units (`sigma = m = epsilon = 1`, `tau_LJ = sqrt(m sigma^2 / epsilon)`) are the
//! default, with the solvent of Ahlrichs & Duenweg (J. Chem. Phys. 111, 8225 (1999), and AD98
//! section 3.3): density `0.85 m / sigma^3`, kinematic viscosity `2.4 sigma^2 / tau_LJ`
//! (`eta = 2.04`), `kT = 1 epsilon`, `a = 1 sigma`, `tau = dt = 0.01 tau_LJ`. SI or any other
//! consistent units work the same way: every field is in the same system of units.
//!
//! The lattice's mass unit is the mass of the fluid in one lattice cell, `mu = rho a^3`, so
//! that the lattice density is one whatever the scene's units (well scaled in SI too).
//!
//! ```
//! use lbmd::prelude::*;
//! let scene = Scene { grid: [12; 3], ..Scene::default() };
//! let (chain, force_field) = KremerGrest::chain(10, 12.0, 1)?; // LJ units, like the scene
//! let mut system = scene.system()?.beads(chain, force_field).coupling(FdtFriction::new(20.0, 2)?).build()?;
//! system.run(10)?;
//! assert!((system.time() - 0.1).abs() < 1e-12); // tau_LJ
//! assert!((system.kt() - 1.0).abs() < 1e-12); // epsilon: the fluid's kT, stated once
//! # Ok::<(), lbmd::Error>(())
//! ```

use crate::coupling::{BeadTemperature, FrictionCoupling, FrictionLimit, Spreading, friction_limit_lattice};
use crate::error::{Error, Result, check_non_negative, check_positive, significant};
use crate::lattice::{D3Q19, FluidParams, Lattice, Noise, Precision, max_viscosity};
use crate::particles::{BondPotential, Fene, LennardJones, PairPotential, SimBox};
use crate::system::SystemBuilder;
use crate::units::Units;

/// Largest number of MD sub-steps per LB step a scene may ask for.
const MAX_SUBSTEPS: f64 = 1e6;

/// A solvent on a periodic grid with its time steps, all in the user's units (see the module
/// documentation; `Scene::default()` is the Lennard-Jones scene of AD98 section 3.3 on 16^3).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Scene {
    /// Lattice nodes along x, y, z; the box is `grid * a`.
    pub grid: [usize; 3],
    /// Lattice spacing `a` (length).
    pub a: f64,
    /// LB time step `tau` (time).
    pub tau: f64,
    /// MD time step `dt`; `tau / dt` must be a whole number `k >= 1` (MD sub-steps per LB step).
    pub dt: f64,
    /// Solvent mass density `rho` (mass / length^3).
    pub density: f64,
    /// Solvent kinematic viscosity `nu = eta / rho` (length^2 / time); `nu tau / a^2` must give a
    /// shear eigenvalue in `(-2, 0)` (eq. 3), i.e. `nu tau / a^2 > 0`, and the closer to `-2`,
    /// the closer to the stability edge (docs/stability.md).
    pub viscosity: f64,
    /// `k_B T` (energy), the one temperature of the scene: the fluid's, which an FDT coupling
    /// takes. 0: a deterministic fluid.
    pub kt: f64,
    /// Which fluid modes are thermalised at `kt > 0` ([`Noise::AllModes`]: every wavelength at
    /// `kT`, what a fluctuation-dissipation coupling needs).
    pub noise: Noise,
    /// Seed of the fluid's noise.
    pub seed: u64,
    /// How the fluid stores its populations ([`Precision::F32`]: 1.3-1.5x the speed, with the
    /// error of docs/accuracy-cost.md).
    #[cfg_attr(feature = "serde", serde(default))]
    pub precision: Precision,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            grid: [16; 3],
            a: 1.0,
            tau: 0.01,
            dt: 0.01,
            density: 0.85,
            viscosity: 2.4,
            kt: 1.0,
            noise: Noise::AllModes,
            seed: 0,
            precision: Precision::F64,
        }
    }
}

impl Scene {
    /// The lattice's base units in the scene's: `a`, `tau` and `mu = rho a^3`.
    pub fn units(&self) -> Result<Units> {
        check_positive("solvent density", self.density)?;
        Units::new(self.a, self.tau, self.density * self.a.powi(3))
    }

    /// MD sub-steps per LB step, `k = tau / dt`, refused unless a whole number in `1..=10^6`.
    pub fn substeps(&self) -> Result<u32> {
        let ratio = check_positive("LB time step tau", self.tau)? / check_positive("MD time step dt", self.dt)?;
        let k = ratio.round();
        if !(1.0..=MAX_SUBSTEPS).contains(&k) || (ratio - k).abs() > 1e-9 * k {
            return Err(Error::invalid(
                "tau / dt",
                significant(ratio),
                "a whole number from 1 to 10^6 (MD sub-steps per LB step)",
            ));
        }
        Ok(k as u32)
    }

    /// The fluid in lattice units: shear eigenvalue from `nu tau / a^2` (eq. 3), density 1,
    /// `kT tau^2 / (mu a^2)`, the scene's noise, seed and precision; refused outside the fluid's ranges
    /// ([`FluidParams::validate`]).
    pub fn fluid<L: Lattice>(&self) -> Result<FluidParams> {
        let units = self.units()?;
        check_positive("kinematic viscosity nu", self.viscosity)?;
        check_non_negative("kT", self.kt)?;
        let fluid = FluidParams::from_physical(&units, self.grid, self.viscosity, self.density, self.kt)
            .map_err(|e| self.in_scene_units(e, &units))?;
        let noise = if self.kt > 0.0 { self.noise } else { Noise::None };
        let fluid = fluid.with_temperature(fluid.kt, noise).with_seed(self.seed).with_precision(self.precision);
        fluid.validate::<L>().map_err(|e| self.in_scene_units(e, &units))?;
        Ok(fluid)
    }

    /// A refusal of the lattice fluid said in the scene's terms: which of its fields it comes
    /// from, with their values, the valid range in scene units and what would fix it.
    fn in_scene_units(&self, err: Error, units: &Units) -> Error {
        let Error::InvalidParameter { name, valid, .. } = &err else { return err };
        let (nu, kt) = (significant(self.viscosity), significant(self.kt));
        let (a, tau, rho) = (significant(self.a), significant(self.tau), significant(self.density));
        let nu_lattice = significant(units.viscosity_to_lattice(self.viscosity));
        // A `nu tau / a^2` that underflows to 0 fails the lattice's positivity check: too small, not too large.
        let name = match *name {
            "kinematic viscosity nu" if units.viscosity_to_lattice(self.viscosity) == 0.0 => "shear eigenvalue lambda",
            other => other,
        };
        match name {
            "shear eigenvalue lambda" => Error::invalid(
                "kinematic viscosity nu",
                format!("{nu} (scene units)"),
                format!(
                    "nu tau / a^2 (here {nu_lattice}, with tau = {tau} and a = {a}) large enough that the shear \
                     eigenvalue -2 / (6 nu tau / a^2 + 1) stays above -2, which it rounds to: a larger viscosity, \
                     a larger tau or a smaller a"
                ),
            ),
            "kinematic viscosity nu" => {
                let nu_max = units.viscosity_from_lattice(max_viscosity(self.grid));
                Error::invalid(
                    "kinematic viscosity nu",
                    format!("{nu} (scene units; nu tau / a^2 = {nu_lattice})"),
                    format!(
                        "< {} (scene units) on the grid {:?} with tau = {tau} and a = {a} (above it the box's \
                         longest shear wave oscillates instead of decaying: the fluid is not Newtonian): a longer \
                         grid, a smaller viscosity, or a smaller tau",
                        significant(nu_max),
                        self.grid
                    ),
                )
            }
            "temperature kT" => Error::invalid(
                "kT",
                format!("{kt} (scene units)"),
                format!(
                    "a lattice temperature kT tau^2 / (rho a^5) (here {}, from kT = {kt}, tau = {tau}, rho = {rho}, \
                     a = {a}) within the fluid's range, {valid}: a smaller kT or tau, a larger density or a",
                    significant(units.energy_to_lattice(self.kt))
                ),
            ),
            _ => err,
        }
    }

    /// The largest bare friction (scene units, mass / time) for which a bead of `mass` (scene
    /// units) anywhere in a cell of this scene's fluid on lattice `L`, giving its reaction by
    /// `spreading`, is linearly stable with the scene's sub-steps under the explicit update, and
    /// the tightest place: [`crate::coupling::friction_limit_lattice`] in the scene's units.
    ///
    /// ```
    /// use lbmd::prelude::*;
    /// let scene = Scene { grid: [8; 3], ..Scene::default() }; // LJ units, tau = dt = 0.01
    /// let limit = scene.friction_limit::<D3Q19>(Spreading::Trilinear, 1.0)?;
    /// assert!(limit.zeta > 100.0 && limit.zeta < 200.0); // m / tau_LJ: 2 m / dt is 200
    /// # Ok::<(), lbmd::Error>(())
    /// ```
    pub fn friction_limit<L: Lattice>(&self, spreading: Spreading, mass: f64) -> Result<FrictionLimit> {
        let units = self.units()?;
        check_positive("bead mass", mass)?;
        let fluid = self.fluid::<L>()?;
        let limit = friction_limit_lattice::<L>(&fluid, spreading, units.mass_to_lattice(mass), self.substeps()?)?;
        Ok(FrictionLimit { zeta: units.friction_from_lattice(limit.zeta), ..limit })
    }

    /// The bead temperature over the fluid's that `coupling` (its `zeta` in the scene's units)
    /// gives a bead of `mass` (scene units) in this scene's thermal fluid on lattice `L`, with
    /// the scene's sub-steps, by linear response on `(2 points)^3` positions of the cell
    /// ([`FrictionCoupling::bead_temperature_lattice`] in the scene's units; all-mode noise).
    ///
    /// ```
    /// use lbmd::prelude::*;
    /// let scene = Scene { grid: [6; 3], ..Scene::default() }; // LJ units
    /// let t = scene.bead_temperature::<D3Q19>(&FdtFriction::new(1.0, 1)?, 1.0, 1)?;
    /// assert!((t.full_step - 1.0).abs() < 0.01); // zeta tau / (rho a^3) = 0.012: the FDT holds
    /// # Ok::<(), lbmd::Error>(())
    /// ```
    pub fn bead_temperature<L: Lattice>(
        &self,
        coupling: &impl FrictionCoupling,
        mass: f64,
        points: usize,
    ) -> Result<BeadTemperature> {
        let units = self.units()?;
        check_positive("bead mass", mass)?;
        let lattice = coupling.with_zeta(units.friction_to_lattice(coupling.zeta()))?;
        lattice.bead_temperature_lattice::<L>(
            &self.fluid::<L>()?,
            units.mass_to_lattice(mass),
            self.substeps()?,
            points,
        )
    }

    /// The periodic box of the beads, `grid * a`.
    pub fn simbox(&self) -> Result<SimBox> {
        SimBox::new(self.grid.map(|n| n as f64 * self.a))
    }

    /// A [`SystemBuilder`] on D3Q19 for Kremer-Grest beads (Lennard-Jones pairs, FENE bonds)
    /// with the scene's fluid, units and sub-steps: add beads (in the scene's units), a
    /// coupling and build.
    pub fn system(&self) -> Result<SystemBuilder> {
        self.system_on::<D3Q19, LennardJones, Fene>()
    }

    /// [`Scene::system`] on lattice `L` with pair potential `P` and bond potential `B`.
    pub fn system_on<L: Lattice, P: PairPotential, B: BondPotential>(&self) -> Result<SystemBuilder<L, P, B>> {
        Ok(SystemBuilder::new().fluid(self.fluid::<L>()?).units(self.units()?).substeps(self.substeps()?))
    }
}
