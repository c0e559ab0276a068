//! Brownian dynamics with hydrodynamic interaction: the implicit-solvent method a user would pick
//! instead of a fluid (Ermak & McCammon, J. Chem. Phys. 69, 1352 (1978)). Each step
//! `dR = D F dt / kT + sqrt(2 dt) B xi` with the `3N x 3N` Rotne-Prager-Yamakawa diffusion matrix
//! `D` (Rotne & Prager 1969, Yamakawa 1970; divergence-free, so no drift term), its Cholesky
//! factor `B B^T = D` and Gaussian `xi`. The factorisation costs `(3N)^3 / 3` per step, which is
//! the method's `N^3`. Infinite space: no periodic images of the hydrodynamic interaction.

use std::f64::consts::PI;

use lbmd::particles::{Fene, ForceField, LennardJones, Particles};
use nalgebra::{Cholesky, DMatrix, DVector, Matrix3, Vector3};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;

/// One chain in Brownian dynamics (overdamped, positions only).
pub struct Brownian {
    particles: Particles,
    force_field: ForceField<LennardJones, Fene>,
    /// Hydrodynamic bead radius `a` (`kT / (6 pi eta a)` is one bead's diffusion coefficient).
    radius: f64,
    eta: f64,
    kt: f64,
    dt: f64,
    steps: u64,
    rng: Xoshiro256PlusPlus,
    /// The diffusion matrix, then its Cholesky factor: one buffer reused every step.
    matrix: DMatrix<f64>,
    force: DVector<f64>,
    noise: DVector<f64>,
}

impl Brownian {
    /// `particles` in a box wide enough that the chain never meets its periodic image.
    pub fn new(
        particles: Particles,
        force_field: ForceField<LennardJones, Fene>,
        radius: f64,
        eta: f64,
        kt: f64,
        dt: f64,
        seed: u64,
    ) -> Self {
        let dim = 3 * particles.len();
        Brownian {
            particles,
            force_field,
            radius,
            eta,
            kt,
            dt,
            steps: 0,
            rng: Xoshiro256PlusPlus::seed_from_u64(seed),
            matrix: DMatrix::zeros(dim, dim),
            force: DVector::zeros(dim),
            noise: DVector::zeros(dim),
        }
    }

    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// One Ermak-McCammon step.
    pub fn step(&mut self) -> lbmd::Result<()> {
        self.force_field.compute(&mut self.particles, self.steps)?;
        let n = self.particles.len();
        let r = self.particles.unwrapped_positions(0..n).expect("the chain's beads");
        for (i, f) in self.particles.forces().iter().enumerate() {
            self.force.fixed_rows_mut::<3>(3 * i).copy_from(f);
        }
        let (a, self_d) = (self.radius, self.kt / (6.0 * PI * self.eta * self.radius));
        for i in 0..n {
            self.matrix.fixed_view_mut::<3, 3>(3 * i, 3 * i).copy_from(&(Matrix3::identity() * self_d));
            for j in i + 1..n {
                let block = rpy(r[j] - r[i], a, self_d);
                self.matrix.fixed_view_mut::<3, 3>(3 * i, 3 * j).copy_from(&block);
                self.matrix.fixed_view_mut::<3, 3>(3 * j, 3 * i).copy_from(&block);
            }
        }
        let drift = &self.matrix * &self.force * (self.dt / self.kt);
        let matrix = std::mem::replace(&mut self.matrix, DMatrix::zeros(0, 0));
        let Some(cholesky) = Cholesky::new(matrix) else {
            unreachable!("the RPY matrix is positive definite for every configuration")
        };
        self.matrix = cholesky.unpack_dirty();
        // The factor sits in the lower triangle; the upper one still holds D.
        self.matrix.fill_upper_triangle(0.0, 1);
        self.noise.iter_mut().for_each(|x| *x = StandardNormal.sample(&mut self.rng));
        let kick = &self.matrix * &self.noise * (2.0 * self.dt).sqrt() + drift;
        for (i, v) in self.particles.velocities_mut().iter_mut().enumerate() {
            *v = kick.fixed_rows::<3>(3 * i) / self.dt;
        }
        self.particles.drift(self.dt);
        self.steps += 1;
        Ok(())
    }
}

/// The RPY pair block `D_ij` for `r = R_j - R_i` and beads of radius `a`, in units of the self
/// term `d0 = kT / (6 pi eta a)`: Oseen's tensor with the `a^2 / r^2` correction for `r >= 2a`,
/// the regular overlap form below.
fn rpy(r: Vector3<f64>, a: f64, d0: f64) -> Matrix3<f64> {
    let d = r.norm();
    let rr = r * r.transpose() / (d * d);
    let id = Matrix3::identity();
    if d >= 2.0 * a {
        let s = a * a / (d * d);
        (id * (1.0 + 2.0 * s / 3.0) + rr * (1.0 - 2.0 * s)) * (0.75 * d0 * a / d)
    } else {
        (id * (1.0 - 9.0 * d / (32.0 * a)) + rr * (3.0 * d / (32.0 * a))) * d0
    }
}
