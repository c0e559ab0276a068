//! Bonds, chain builders and the Kremer-Grest bead-spring model.

use nalgebra::Vector3;
use rand::SeedableRng;
use rand_distr::{Distribution, UnitSphere};
use rand_xoshiro::Xoshiro256PlusPlus;

use super::{Fene, ForceField, LennardJones, Particles, SimBox};
use crate::error::{Error, Result, check_positive};

/// A bond between the beads of ids `i` and `j` ([`Particles::ids`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Bond {
    /// First bead's id.
    pub i: u64,
    /// Second bead's id.
    pub j: u64,
}

/// The bonded structure: which beads are bonded, by their ids (angles will go here too).
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Topology {
    bonds: Vec<Bond>,
}

impl Topology {
    /// No bonds.
    pub fn new() -> Self {
        Topology::default()
    }
    /// Bonds `first - first+1 - ... - first+n-1` (ids): a linear chain of `n` beads.
    pub fn linear_chain(first: u64, n: usize) -> Self {
        Topology { bonds: (first..first + n.saturating_sub(1) as u64).map(|i| Bond { i, j: i + 1 }).collect() }
    }
    /// Adds a bond between the beads of ids `i` and `j`; refuses `i == j`.
    pub fn add_bond(&mut self, i: u64, j: u64) -> Result<()> {
        if i == j {
            return Err(Error::invalid("bond", format!("{i}-{j}"), "two different beads"));
        }
        self.bonds.push(Bond { i, j });
        Ok(())
    }
    /// Appends the bonds of `other`.
    pub fn extend(&mut self, other: Topology) {
        self.bonds.extend(other.bonds);
    }
    /// The bonds.
    pub fn bonds(&self) -> &[Bond] {
        &self.bonds
    }
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.bonds.is_empty()
    }
    /// Drops the bonds of the bead of id `id` (the id [`Particles::remove`] returns); the other
    /// bonds are untouched, their beads keep their ids.
    pub fn remove_bead(&mut self, id: u64) {
        self.bonds.retain(|b| b.i != id && b.j != id);
    }
}

/// Positions of a self-avoiding random walk of `n` beads with bond length `bond`, no two beads
/// but bonded neighbours closer than `min_distance` (minimum image in `simbox`), starting at `start`. Each bead tries
/// up to 1000 random directions; the walk restarts if it is trapped.
pub fn self_avoiding_chain(
    n: usize,
    bond: f64,
    min_distance: f64,
    simbox: &SimBox,
    start: Vector3<f64>,
    seed: u64,
) -> Result<Vec<Vector3<f64>>> {
    check_positive("bond length", bond)?;
    if n == 0 {
        return Err(Error::invalid("chain length", n, ">= 1 bead"));
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    'restart: for _ in 0..100 {
        let mut r = vec![start];
        while r.len() < n {
            let last = r[r.len() - 1];
            let found = (0..1000).find_map(|_| {
                let d: [f64; 3] = UnitSphere.sample(&mut rng);
                let x = last + Vector3::from(d) * bond;
                let others = &r[..r.len() - 1];
                others.iter().all(|y| simbox.minimum_image(&x, y).norm() >= min_distance).then_some(x)
            });
            match found {
                Some(x) => r.push(x),
                None => continue 'restart,
            }
        }
        return Ok(r);
    }
    Err(Error::invalid("chain length", n, "short enough to fit the box without overlaps"))
}

/// The Kremer-Grest bead-spring model (Kremer & Grest, J. Chem. Phys. 92, 5057 (1990)), in
/// Lennard-Jones units `eps = sigma = m = 1`: WCA between all beads, FENE with
/// `k = 30 eps/sigma^2`, `R0 = 1.5 sigma` along the chain (added to the WCA).
pub struct KremerGrest;

/// The smallest bead spacing of [`KremerGrest::melt`]'s start, in sigma: its WCA force, 3e2
/// epsilon / sigma, moves a bead by 0.03 sigma in an MD step of 0.01 tau_LJ.
const MIN_MELT_SPACING: f64 = 0.85;

impl KremerGrest {
    /// The force field: WCA between beads of type 0, FENE along `topology`.
    pub fn force_field(topology: Topology) -> ForceField<LennardJones, Fene> {
        ForceField::new(1)
            .with_pair(0, 0, LennardJones::wca(1.0, 1.0).expect("valid constants"))
            .with_bonds(topology, Fene::kremer_grest())
    }

    /// One chain of `n` beads (bond 0.97 sigma, self-avoiding) at rest in a cubic box of edge
    /// `box_length`.
    pub fn chain(n: usize, box_length: f64, seed: u64) -> Result<(Particles, ForceField<LennardJones, Fene>)> {
        Self::chain_in(n, &SimBox::cubic(box_length)?, seed)
    }

    /// [`KremerGrest::chain`] in `simbox` (a sheared one too), from its centre.
    pub fn chain_in(n: usize, simbox: &SimBox, seed: u64) -> Result<(Particles, ForceField<LennardJones, Fene>)> {
        let simbox = *simbox;
        let centre = Vector3::from(simbox.length()) / 2.0;
        let r = self_avoiding_chain(n, 0.97, 1.0, &simbox, centre, seed)?;
        let mut p = Particles::new(simbox);
        for x in r {
            p.add(x, Vector3::zeros(), 1.0, 0)?;
        }
        Ok((p, KremerGrest::force_field(Topology::linear_chain(0, n))))
    }

    /// A melt of `n_chains` chains of `chain_length` beads at number density `density`, laid
    /// on a simple cubic lattice (spacing `density^(-1/3)`, below the FENE range for
    /// `density > 0.3`) along a serpentine path: a start for equilibration and benchmarks.
    /// Refused above `0.85^-3 = 1.63` (the spacing below 0.85 sigma: WCA overlaps).
    pub fn melt(
        n_chains: usize,
        chain_length: usize,
        density: f64,
    ) -> Result<(Particles, ForceField<LennardJones, Fene>)> {
        check_positive("density", density)?;
        let n = n_chains * chain_length;
        let side = (n as f64).cbrt().ceil() as usize;
        let a = density.powf(-1.0 / 3.0);
        if a >= 1.45 {
            return Err(Error::invalid("density", density, "> 0.3 (lattice spacing below the FENE range)"));
        }
        if a < MIN_MELT_SPACING {
            return Err(Error::invalid(
                "density",
                density,
                format!(
                    "<= {} (a simple-cubic start of spacing >= {MIN_MELT_SPACING} sigma; denser starts overlap)",
                    MIN_MELT_SPACING.powi(-3)
                ),
            ));
        }
        let simbox = SimBox::cubic(side as f64 * a)?;
        let mut p = Particles::new(simbox);
        let mut topo = Topology::new();
        // Serpentine order: consecutive sites are lattice neighbours.
        let mut k = 0;
        'fill: for z in 0..side {
            for yy in 0..side {
                let y = if z % 2 == 0 { yy } else { side - 1 - yy };
                for xx in 0..side {
                    let x = if (z * side + yy).is_multiple_of(2) { xx } else { side - 1 - xx };
                    if k == n {
                        break 'fill;
                    }
                    let pos = Vector3::new(x as f64 + 0.5, y as f64 + 0.5, z as f64 + 0.5) * a;
                    p.add(pos, Vector3::zeros(), 1.0, 0)?;
                    if k % chain_length != 0 {
                        topo.add_bond(k as u64 - 1, k as u64)?;
                    }
                    k += 1;
                }
            }
        }
        Ok((p, KremerGrest::force_field(topo)))
    }
}
