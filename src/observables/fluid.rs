//! Fluid observables: node-averaged kinetic energy and density fluctuation, Fourier modes.

use nalgebra::Complex;

use crate::lattice::{Fluid, Lattice};

/// `(1/N) sum_nodes rho u_a^2` per component `a` (u the observed velocity): equipartition
/// gives `kT` per component (times the finite-box factor of `docs/validation.md`).
pub fn kinetic_energy_per_node<L: Lattice>(fluid: &Fluid<L>) -> [f64; 3] {
    let mut e = [0.0; 3];
    for cell in 0..fluid.n_nodes() {
        let rho = fluid.density(cell);
        let u = fluid.velocity(cell);
        (0..3).for_each(|a| e[a] += rho * u[a] * u[a]);
    }
    e.map(|v| v / fluid.n_nodes() as f64)
}

/// `(1/N) sum_nodes (rho - rho_mean)^2`: equipartition gives `rho kT / c_s^2`.
pub fn density_fluctuation<L: Lattice>(fluid: &Fluid<L>) -> f64 {
    let n = fluid.n_nodes() as f64;
    let rho: Vec<f64> = (0..fluid.n_nodes()).map(|c| fluid.density(c)).collect();
    let mean = rho.iter().sum::<f64>() / n;
    rho.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / n
}

/// The Fourier mode `j(k) = sum_r j(r) exp(-i k.r)` of the momentum density (observed
/// velocity times density), `k = 2 pi (n_x/L_x, n_y/L_y, n_z/L_z)`. Equipartition gives
/// `<|j_a(k)|^2> = N rho kT` for every component and every `k != 0`.
pub fn momentum_mode<L: Lattice>(fluid: &Fluid<L>, n: [i32; 3]) -> [Complex<f64>; 3] {
    let size = fluid.size();
    let mut out = [Complex::new(0.0, 0.0); 3];
    for cell in 0..fluid.n_nodes() {
        let r = fluid.coords(cell);
        let phase: f64 = (0..3).map(|a| -2.0 * std::f64::consts::PI * n[a] as f64 * r[a] as f64 / size[a] as f64).sum();
        let e = Complex::new(phase.cos(), phase.sin());
        let rho = fluid.density(cell);
        let u = fluid.velocity(cell);
        (0..3).for_each(|a| out[a] += e * (rho * u[a]));
    }
    out
}
