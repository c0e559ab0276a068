//! Explicit solvent: the chain among WCA solvent particles at number density `rho` (Duenweg &
//! Kremer 1993's model of a good solvent), built from this crate's particles module. Every pair
//! (chain-chain, chain-solvent, solvent-solvent) is WCA with `epsilon = sigma = 1`, FENE along
//! the chain. The start is an fcc lattice with the chain on a self-avoiding walk of
//! nearest-neighbour sites (bond `a_fcc / sqrt 2 = 1.18 sigma` at 0.864), so no pair overlaps.

use std::collections::HashSet;
use std::path::Path;

use lbmd::particles::{Fene, ForceField, LennardJones, Particles, SimBox, Topology};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// The fcc nearest-neighbour steps in half-cell units.
const STEPS: [[i64; 3]; 12] = [
    [1, 1, 0],
    [1, -1, 0],
    [-1, 1, 0],
    [-1, -1, 0],
    [1, 0, 1],
    [1, 0, -1],
    [-1, 0, 1],
    [-1, 0, -1],
    [0, 1, 1],
    [0, 1, -1],
    [0, -1, 1],
    [0, -1, -1],
];

/// A chain of `n` beads (particles `0..n`) among solvent particles on an fcc lattice of the
/// number of cells closest to `box_length / a_fcc` (density exactly `rho`), at rest.
pub fn solvated_chain(
    n: usize,
    box_length: f64,
    rho: f64,
    seed: u64,
) -> Result<(Particles, ForceField<LennardJones, Fene>), String> {
    let (cells, edge) = fcc_box(box_length, rho);
    let a = edge / cells as f64;
    let side = 2 * cells;
    if n as i64 > side * side {
        return Err(format!("--n {n}: valid is at most {} for an explicit box of {cells} fcc cells", side * side));
    }
    let chain = walk(n, side, seed)?;
    let used: HashSet<[i64; 3]> = chain.iter().copied().collect();
    let site = |s: [i64; 3]| Vector3::new(s[0] as f64, s[1] as f64, s[2] as f64) * (a / 2.0);
    let simbox = SimBox::cubic(edge).map_err(|e| e.to_string())?;
    let mut p = Particles::new(simbox);
    let mut add = |s: [i64; 3]| p.add(site(s), Vector3::zeros(), 1.0, 0).map(|_| ()).map_err(|e| e.to_string());
    chain.iter().try_for_each(|&s| add(s))?;
    for i in 0..side {
        for j in 0..side {
            for k in (0..side).filter(|k| (i + j + k) % 2 == 0) {
                if !used.contains(&[i, j, k]) {
                    add([i, j, k])?;
                }
            }
        }
    }
    let wca = LennardJones::wca(1.0, 1.0).map_err(|e| e.to_string())?;
    Ok((p, ForceField::new(1).with_pair(0, 0, wca).with_bonds(Topology::linear_chain(0, n), Fene::kremer_grest())))
}

/// The fcc cells closest to `box_length` at density `rho`, and the box edge they make.
pub fn fcc_box(box_length: f64, rho: f64) -> (i64, f64) {
    let a = (4.0 / rho).cbrt();
    let cells = (box_length / a).round().max(2.0) as i64;
    (cells, cells as f64 * a)
}

/// A self-avoiding walk of `n` fcc sites (half-cell coordinates, periodic in `side`) grown at
/// random from the box centre, restarted when it traps itself.
fn walk(n: usize, side: i64, seed: u64) -> Result<Vec<[i64; 3]>, String> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let wrap = |s: [i64; 3]| s.map(|x| x.rem_euclid(side));
    'attempt: for _ in 0..1000 {
        let c = side / 2;
        let start = wrap([c, c, c + c % 2]);
        let (mut path, mut used) = (vec![start], HashSet::from([start]));
        while path.len() < n {
            let last = *path.last().expect("starts with one site");
            let free: Vec<[i64; 3]> = STEPS
                .iter()
                .map(|d| wrap([last[0] + d[0], last[1] + d[1], last[2] + d[2]]))
                .filter(|s| !used.contains(s))
                .collect();
            if free.is_empty() {
                continue 'attempt;
            }
            let next = free[rng.random_range(0..free.len())];
            used.insert(next);
            path.push(next);
        }
        return Ok(path);
    }
    Err(format!("--n {n}: no self-avoiding walk found in 1000 attempts"))
}

/// Writes `particles` as a LAMMPS data file: the chain `0..n` is molecule 1, type 1; the
/// solvent molecule 2, type 2; FENE bonds along the chain.
pub fn write_lammps_data(path: &Path, particles: &Particles, n: usize) -> std::io::Result<()> {
    let kinds: Vec<usize> = (0..particles.len()).map(|i| if i < n { 1 } else { 2 }).collect();
    let title = format!("KG chain of {n} in WCA solvent");
    crate::common::lammps::write_data(path, &title, particles, (&kinds, &kinds), &Topology::linear_chain(0, n))
}
