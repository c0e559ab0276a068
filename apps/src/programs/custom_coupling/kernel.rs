//! A user's coupling: friction through a kernel of `width` nodes per axis (trilinear, or Peskin's
//! 3- and 4-point regularised delta functions, Peskin, Acta Numerica 11, 479 (2002)), written with
//! the public API only (`lbmd::coupling`'s building blocks, `SubStep::units` for the unit seam,
//! `rng::Stream::User` for the random force).

use lbmd::coupling::{Coupling, CouplingContext, Deposit, FrictionCoupling, SubStep};
use lbmd::lattice::{Fluid, Lattice, Noise};
use lbmd::nalgebra::Vector3;
use lbmd::particles::Particles;
use lbmd::rng::{self, Stream};

/// A one-dimensional interpolation kernel `phi(r)`; the 3D weight of a node is
/// `phi(r_x - x) phi(r_y - y) phi(r_z - z)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kernel {
    /// `1 - |r|` on `|r| < 1`: trilinear interpolation (2 nodes per axis).
    Linear,
    /// Peskin's 3-point kernel (support `|r| < 3/2`).
    Peskin3,
    /// Peskin's 4-point kernel (support `|r| < 2`).
    Peskin4,
}

impl Kernel {
    pub const ALL: [Kernel; 3] = [Kernel::Linear, Kernel::Peskin3, Kernel::Peskin4];

    pub fn name(self) -> &'static str {
        match self {
            Kernel::Linear => "trilinear",
            Kernel::Peskin3 => "peskin3",
            Kernel::Peskin4 => "peskin4",
        }
    }
    /// Nodes per axis: twice the half-width of the support.
    pub fn width(self) -> usize {
        match self {
            Kernel::Linear => 2,
            Kernel::Peskin3 => 3,
            Kernel::Peskin4 => 4,
        }
    }
    pub fn phi(self, r: f64) -> f64 {
        let r = r.abs();
        match self {
            Kernel::Linear => (1.0 - r).max(0.0),
            Kernel::Peskin3 if r <= 0.5 => (1.0 + (1.0 - 3.0 * r * r).sqrt()) / 3.0,
            Kernel::Peskin3 if r < 1.5 => (5.0 - 3.0 * r - (1.0 - 3.0 * (1.0 - r).powi(2)).max(0.0).sqrt()) / 6.0,
            Kernel::Peskin4 if r <= 1.0 => (3.0 - 2.0 * r + (1.0 + 4.0 * r - 4.0 * r * r).sqrt()) / 8.0,
            Kernel::Peskin4 if r < 2.0 => (5.0 - 2.0 * r - (-7.0 + 12.0 * r - 4.0 * r * r).max(0.0).sqrt()) / 8.0,
            _ => 0.0,
        }
    }
    /// The first node along an axis and the weights of the `width` nodes from it, for the
    /// coordinate `x` (lattice units).
    pub fn axis(self, x: f64) -> (i64, [f64; 4]) {
        let first = (x - 0.5 * self.width() as f64).floor() as i64 + 1;
        let mut w = [0.0; 4];
        for (k, w) in w.iter_mut().enumerate().take(self.width()) {
            *w = self.phi(x - (first + k as i64) as f64);
        }
        (first, w)
    }
}

/// Friction `F = -zeta (V - u(R)) (+ f)` with `u` interpolated by `kernel`, and `-F dt` spread to
/// the same nodes with the same weights (the interpolation's transpose: the friction only
/// dissipates). With `seed`, the random force of AD98 eq. 17 at the fluid's `kT`
/// (`<f^2> = 2 kT zeta / dt` per component), drawn from a user stream of the crate's generator.
#[derive(Debug, Clone)]
pub struct KernelFriction {
    zeta: f64,
    kernel: Kernel,
    seed: Option<u64>,
    /// Each bead's nodes and weights of this sub-step (kept: no allocation per step).
    stencil: Vec<(usize, f64)>,
}

impl KernelFriction {
    pub fn new(kernel: Kernel, zeta: f64, seed: Option<u64>) -> Self {
        KernelFriction { zeta, kernel, seed, stencil: Vec::with_capacity(64) }
    }
}

impl<L: Lattice> Coupling<L> for KernelFriction {
    fn couple(
        &mut self,
        fluid: &Fluid<L>,
        p: &mut Particles,
        deposit: &mut Deposit,
        step: SubStep,
    ) -> lbmd::Result<()> {
        let units = step.units;
        let amplitude = (2.0 * step.kt * self.zeta / step.dt).sqrt();
        // Decided once per step: no random numbers without a seed or at kT = 0.
        let key = self.seed.filter(|_| step.kt > 0.0).map(rng::key);
        let n = self.kernel.width();
        for i in 0..p.len() {
            let r = units.position_to_lattice(p.positions()[i]);
            let axes = [r.x, r.y, r.z].map(|x| self.kernel.axis(x));
            self.stencil.clear();
            let mut u = Vector3::zeros();
            for c in 0..n {
                for b in 0..n {
                    for a in 0..n {
                        let w = axes[0].1[a] * axes[1].1[b] * axes[2].1[c];
                        let node =
                            fluid.node_wrapped([axes[0].0 + a as i64, axes[1].0 + b as i64, axes[2].0 + c as i64]);
                        u += Vector3::from(fluid.velocity(node)) * w;
                        self.stencil.push((node, w));
                    }
                }
            }
            let mut f = -(p.velocities()[i] - units.velocity_vector_from_lattice(u)) * self.zeta;
            if let Some(key) = key {
                let g = rng::gaussians3(key, Stream::User(0), i as u64, step.md_step);
                f += Vector3::from(g) * amplitude;
            }
            p.forces_mut()[i] += f;
            let impulse = units.impulse_to_lattice(f * -step.dt);
            for &(node, w) in &self.stencil {
                deposit.add(node, impulse * w);
            }
        }
        Ok(())
    }

    fn validate(&self, scene: &CouplingContext) -> lbmd::Result<()> {
        if self.seed.is_some() && !(scene.fluid.kt > 0.0 && scene.fluid.noise == Noise::AllModes) {
            return Err(lbmd::Error::invalid("fluid noise", format!("{:?}", scene.fluid.noise), "AllModes at kT > 0"));
        }
        Ok(())
    }
}

impl FrictionCoupling for KernelFriction {
    fn zeta(&self) -> f64 {
        self.zeta
    }
    fn with_zeta(&self, zeta: f64) -> lbmd::Result<Self> {
        if !(zeta > 0.0 && zeta.is_finite()) {
            return Err(lbmd::Error::invalid("friction zeta", zeta, "a finite number > 0"));
        }
        Ok(KernelFriction { zeta, ..self.clone() })
    }
}
