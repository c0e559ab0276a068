//! Mapping to an MD simulation (AD98 section 3.3), for any coupling with one bare friction
//! ([`FrictionCoupling`]): the kicked-bead response (section 3.1), the effective friction it
//! implies by the Green-Kubo integral (eq. 21) and the Einstein relation, the inverse map
//! `zeta_eff -> zeta_bare`, and the measured stability limit and bead temperature of a coupling
//! that has no linear-response analysis. Lattice units (a scene in physical units converts with
//! [`crate::scene::Scene::units`]).
//!
//! The user's workflow: "my explicit-solvent MD gives `D`; which bare `zeta` do I put in?" is
//! `bare_friction(kT / D, ...)`.

use nalgebra::Vector3;

use crate::coupling::{Coupling, FrictionCoupling, PlainFriction, Update};
use crate::error::{Error, Result, check_positive};
use crate::lattice::{FluidParams, Lattice, Noise};
use crate::observables::{BlockAverage, block_average};
use crate::particles::{ForceField, Particles, SimBox};
use crate::system::{System, SystemBuilder};

/// One bead kicked with velocity `V0` along x in a resting deterministic fluid (AD98 Fig. 1),
/// coupled by any [`FrictionCoupling`] (the built-in [`PlainFriction`] by default, a user's
/// coupling as well: `apps/src/programs/custom_coupling/kernel.rs`). Lattice units.
#[derive(Debug, Clone, PartialEq)]
pub struct KickedBead<C = PlainFriction> {
    /// The fluid (its temperature is ignored: the experiment is deterministic).
    pub fluid: FluidParams,
    /// Bead mass.
    pub mass: f64,
    /// The coupling, with its bare friction.
    pub coupling: C,
    /// MD sub-steps per LB step.
    pub substeps: u32,
}

/// Kick of [`KickedBead::response`]: small, so that the response is linear.
const KICK: f64 = 1e-6;

impl<C> KickedBead<C> {
    /// The lower corner of the cell in the middle of the box (where calibrations put the bead).
    pub fn middle_cell(&self) -> [f64; 3] {
        self.fluid.size.map(|n| (n / 2) as f64)
    }

    /// The plateau `m / (m + rho L^3)` the response tends to in a periodic box (momentum).
    pub fn plateau(&self) -> f64 {
        let volume: usize = self.fluid.size.iter().product();
        self.mass / (self.mass + self.fluid.density * volume as f64)
    }
}

impl<C: FrictionCoupling> KickedBead<C> {
    /// The same scene with bare friction `zeta`.
    pub fn with_zeta(&self, zeta: f64) -> Result<Self> {
        Ok(KickedBead { coupling: self.coupling.with_zeta(zeta)?, ..self.clone() })
    }

    /// The largest bare friction the scene can be stepped with
    /// ([`FrictionCoupling::largest_friction`]: 0.99 of [`crate::coupling::friction_limit_lattice`] for the
    /// built-in explicit frictions, 1e4 for the midpoint update; infinite where unknown).
    pub fn largest_friction<L: Lattice>(&self) -> Result<f64> {
        self.coupling.largest_friction::<L>(&self.fluid, self.mass, self.substeps)
    }

    /// `V_n / V0` for `n = 0..=steps` LB steps, the bead starting at `position`; `V_n` is the
    /// half-step velocity the friction acts on (docs/theory.md 7.4), `V_0 = V0`.
    pub fn response<L: Lattice>(&self, position: [f64; 3], steps: usize) -> Result<Vec<f64>>
    where
        C: Coupling<L>,
    {
        let mut system = self.system::<L>(position, Vector3::new(KICK, 0.0, 0.0))?;
        let half = 0.5 * system.dt() / self.mass;
        let mut out = Vec::with_capacity(steps + 1);
        out.push(1.0);
        for _ in 0..steps {
            system.step()?;
            let p = system.particles().expect("the scene has its bead");
            out.push((p.velocities()[0].x + p.forces()[0].x * half) / KICK);
        }
        Ok(out)
    }

    /// The scene with its bead at `position` moving with `velocity`, in the deterministic fluid.
    fn system<L: Lattice>(&self, position: [f64; 3], velocity: Vector3<f64>) -> Result<System<L>>
    where
        C: Coupling<L>,
    {
        let fluid = FluidParams { kt: 0.0, noise: Noise::None, ..self.fluid };
        let mut beads = Particles::new(SimBox::new(fluid.size.map(|n| n as f64))?);
        beads.add(Vector3::from(position), velocity, self.mass, 0)?;
        SystemBuilder::new()
            .fluid(fluid)
            .beads(beads, ForceField::new(1))
            .coupling(self.coupling.clone())
            .substeps(self.substeps)
            .build()
    }
}

/// Growth of the kicked response beyond which a friction counts as unstable in
/// [`measured_friction_limit`].
const UNSTABLE_GROWTH: f64 = 10.0;

/// The stability limit of any coupling's bare friction, measured: the largest `zeta` (to 0.1 %)
/// for which a bead kicked at `position` in `scene`'s fluid does not grow past ten times its
/// kick within `steps` LB steps (a bisection of kicked runs, from `scene`'s friction upwards). For
/// the built-in frictions [`crate::coupling::friction_limit_lattice`] computes it from linear response,
/// minimised over the cell; this is the tool for a coupling without such an analysis. Refuses
/// a scene already unstable at its own friction; reports `f64::INFINITY` if `zeta` up to
/// `1e6` stays stable.
pub fn measured_friction_limit<L: Lattice>(
    scene: &KickedBead<impl FrictionCoupling + Coupling<L>>,
    position: [f64; 3],
    steps: usize,
) -> Result<f64> {
    let stable = |zeta: f64| -> Result<bool> {
        match scene.with_zeta(zeta)?.response::<L>(position, steps) {
            Ok(r) => Ok(r.iter().all(|v| v.abs() <= UNSTABLE_GROWTH)),
            Err(Error::NonFinite { .. } | Error::NegativeDensity { .. }) => Ok(false),
            Err(e) => Err(e),
        }
    };
    let mut lo = scene.coupling.zeta();
    if !stable(lo)? {
        return Err(Error::invalid(
            "friction zeta of the scene",
            lo,
            "a stable start for the search (a smaller bare friction)",
        ));
    }
    let mut hi = 2.0 * lo;
    while stable(hi)? {
        (lo, hi) = (hi, 2.0 * hi);
        if hi > 1e6 {
            return Ok(f64::INFINITY);
        }
    }
    while hi - lo > 1e-3 * lo {
        let mid = 0.5 * (lo + hi);
        if stable(mid)? { lo = mid } else { hi = mid }
    }
    Ok(lo)
}

/// The bead temperature any coupling gives, measured: `beads` non-interacting beads of `mass`
/// spread over the box of the thermal `fluid` (lattice units) with `coupling`, `substeps` MD
/// sub-steps per LB step, equilibrated for a quarter of `steps` and then sampled every LB step;
/// returns `m <V^2> / 3 kT` of the full-step velocities with its standard error (20 block
/// averages). The generic counterpart of [`crate::coupling::FrictionCoupling::bead_temperature_lattice`]'s
/// prediction.
pub fn measured_bead_temperature<L: Lattice>(
    fluid: &FluidParams,
    coupling: impl Coupling<L> + 'static,
    mass: f64,
    (beads, substeps): (usize, u32),
    steps: usize,
) -> Result<BlockAverage> {
    let kt = check_positive("fluid temperature kT", fluid.kt)?;
    let length = fluid.size.map(|n| n as f64);
    let mut p = Particles::new(SimBox::new(length)?);
    for r in cell_positions(beads, [0.0; 3]) {
        let x = Vector3::from(std::array::from_fn(|a| r[a] * length[a]));
        p.add(x, Vector3::zeros(), mass, 0)?;
    }
    let mut system: System<L> = SystemBuilder::new()
        .fluid(*fluid)
        .beads(p, ForceField::new(1))
        .coupling(coupling)
        .substeps(substeps)
        .build()?;
    system.run(steps as u64 / 4)?;
    let mut samples = Vec::with_capacity(steps);
    system.run_with(steps as u64, 1, |s| samples.push(s.particles().expect("beads").temperature() / kt))?;
    block_average(&samples, 20)
}

/// The effective friction `zeta_eff = kT / D` of a kicked response (lattice units), with
/// `D = (kT/m) integral [V(t) - V(inf)] / V0 dt` (eq. 21 through the FDT). The discrete integral
/// follows from the mean-square displacement of the velocities the drift uses (physics of the
/// discrete map: `src/coupling/temperature.rs`): `tau sum_{n >= 0} (V_n / V0 - plateau)` for the
/// explicit update (exact for its Euler map) and the trapezoidal rule, half the `n = 0` term,
/// for the midpoint update (exact for its map). For `k > 1` sub-steps the sum on LB steps is a
/// first-order rule.
///
/// In a periodic box the bead exchanges momentum with the fluid's zero mode (mass `M = rho N`)
/// too, and relaxes relative to it with `zeta (1/m + 1/M)`: the raw integral gives
/// `zeta (1 + m/M)^2` for a bead in a fluid at rest. That factor, `1 / (1 - plateau)^2` with
/// `plateau = m / (m + M)`, is divided out, so that `zeta_eff` is the friction against the
/// fluid's centre of mass and the Euler map gives back `zeta` exactly whatever the box.
pub fn effective_friction(response: &[f64], mass: f64, plateau: f64, update: Update) -> f64 {
    let mut integral: f64 = response.iter().map(|v| v - plateau).sum();
    if update == Update::Midpoint {
        integral -= 0.5 * (response.first().copied().unwrap_or(plateau) - plateau);
    }
    mass * (1.0 - plateau).powi(2) / integral
}

/// Gauss-Legendre nodes and weights on `[0, 1]`, orders 1 to 4.
const GAUSS_LEGENDRE: [&[(f64, f64)]; 4] = [
    &[(0.5, 1.0)],
    &[(0.211_324_865_405_187_1, 0.5), (0.788_675_134_594_812_9, 0.5)],
    &[(0.112_701_665_379_258_3, 5.0 / 18.0), (0.5, 8.0 / 18.0), (0.887_298_334_620_741_7, 5.0 / 18.0)],
    &[
        (0.069_431_844_202_973_7, 0.173_927_422_568_726_9),
        (0.330_009_478_207_571_9, 0.326_072_577_431_273_1),
        (0.669_990_521_792_428_1, 0.326_072_577_431_273_1),
        (0.930_568_155_797_026_3, 0.173_927_422_568_726_9),
    ],
];

/// The cell average as a quadrature rule: bead positions (offset by `origin`) with weights that
/// sum to one. The kicked response along x is the same for a bead mirrored about the middle of
/// its cell along any axis (the lattice and both spreadings are mirror symmetric), so the rule
/// is the `order`-point Gauss-Legendre product rule on the octant `[0, 1/2]^3`, where the
/// response is smooth (`order^3` positions, `order` from 1 to 4).
pub fn cell_quadrature(order: usize, origin: [f64; 3]) -> Result<Vec<([f64; 3], f64)>> {
    let rule = GAUSS_LEGENDRE
        .get(order.wrapping_sub(1))
        .ok_or_else(|| Error::invalid("quadrature order", order, "1, 2, 3 or 4 points per axis"))?;
    let mut out = Vec::with_capacity(order.pow(3));
    for &(z, wz) in *rule {
        for &(y, wy) in *rule {
            for &(x, wx) in *rule {
                let r = [x, y, z];
                out.push((std::array::from_fn(|a| origin[a] + 0.5 * r[a]), wx * wy * wz));
            }
        }
    }
    Ok(out)
}

/// Effective friction of a scene averaged over the bead's position in its cell: the mean of
/// `1/zeta_eff` (the mobility, which is what averages) by the [`cell_quadrature`] of `order`
/// (2 to 4), returned as `(zeta_eff, error)` with `error` the change from the rule one order
/// lower (the rules converge fast: the error is an upper bound of the quadrature error).
/// Costs `order^3 + (order - 1)^3` kicked responses of `steps` LB steps.
pub fn effective_friction_of<L: Lattice>(
    scene: &KickedBead<impl FrictionCoupling + Coupling<L>>,
    order: usize,
    steps: usize,
) -> Result<(f64, f64)> {
    if !(2..=4).contains(&order) {
        return Err(Error::invalid(
            "quadrature order",
            order,
            "2, 3 or 4 points per axis (the error needs one order lower)",
        ));
    }
    let mobility = |order: usize| mean_mobility::<L>(scene, &cell_quadrature(order, scene.middle_cell())?, steps);
    let (fine, coarse) = (mobility(order)?, mobility(order - 1)?);
    Ok((1.0 / fine, (1.0 / fine - 1.0 / coarse).abs()))
}

/// `sum_i w_i / zeta_eff(r_i)` over the quadrature `rule`.
fn mean_mobility<L: Lattice>(
    scene: &KickedBead<impl FrictionCoupling + Coupling<L>>,
    rule: &[([f64; 3], f64)],
    steps: usize,
) -> Result<f64> {
    let update = scene.coupling.update();
    rule.iter().try_fold(0.0, |sum, &(r, w)| {
        let response = scene.response::<L>(r, steps)?;
        Ok(sum + w / effective_friction(&response, scene.mass, scene.plateau(), update))
    })
}

/// Positions spread over one lattice cell (a Halton sequence in bases 2, 3, 5), offset by
/// `origin`: the cell average of a position-dependent quantity.
pub fn cell_positions(count: usize, origin: [f64; 3]) -> Vec<[f64; 3]> {
    let halton = |mut i: usize, b: usize| {
        let (mut f, mut r) = (1.0, 0.0);
        while i > 0 {
            f /= b as f64;
            r += f * (i % b) as f64;
            i /= b;
        }
        r
    };
    (1..=count).map(|i| [origin[0] + halton(i, 2), origin[1] + halton(i, 3), origin[2] + halton(i, 5)]).collect()
}

/// The inverse map of section 3.3: the bare friction whose kicked response gives `zeta_eff`
/// (cell-averaged by the [`cell_quadrature`] of `order`, `steps` LB steps each). Uses that
/// `1/zeta_eff - 1/zeta` (the lattice's and the box's share of the mobility) depends only weakly
/// on `zeta`: iterates `zeta <- 1 / (1/zeta_eff - c(zeta))` until `zeta_eff` is matched to `1e-6`
/// relative. Refuses a target the scene cannot reach: above the effective friction at
/// [`KickedBead::largest_friction`] where that is known, or above `1 / c` (the lattice's own
/// mobility share, the limit of infinite bare friction) otherwise.
pub fn bare_friction<L: Lattice>(
    zeta_eff: f64,
    scene: &KickedBead<impl FrictionCoupling + Coupling<L>>,
    order: usize,
    steps: usize,
) -> Result<f64> {
    let target = check_positive("effective friction", zeta_eff)?;
    let largest = scene.largest_friction::<L>()?;
    let rule = cell_quadrature(order, scene.middle_cell())?;
    let measure = |zeta: f64| mean_mobility::<L>(&scene.with_zeta(zeta)?, &rule, steps).map(|b| 1.0 / b);
    if largest.is_finite() {
        let highest = measure(largest)?;
        if target >= highest {
            return Err(Error::invalid(
                "effective friction",
                target,
                format!("< {highest:.5}, the effective friction at the largest usable bare friction {largest:.4}"),
            ));
        }
    }
    let mut zeta = target;
    for _ in 0..50 {
        let got = measure(zeta)?;
        if ((got - target) / target).abs() < 1e-6 {
            return Ok(zeta);
        }
        let share = 1.0 / got - 1.0 / zeta;
        let d = 1.0 / target - share;
        if d <= 0.0 {
            return Err(Error::invalid(
                "effective friction",
                target,
                format!(
                    "< {:.5}, the effective friction of infinite bare friction (1 / the lattice's mobility share)",
                    1.0 / share
                ),
            ));
        }
        zeta = if d * largest > 1.0 { 1.0 / d } else { largest };
    }
    Err(Error::NotConverged { what: "bare friction", iterations: 50, target })
}
