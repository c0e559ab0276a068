//! The README's program: a Kremer-Grest chain of 20 beads in a thermal D3Q19 solvent, coupled
//! by fluctuation-dissipation-correct friction, in Lennard-Jones units with no conversion by
//! hand. It is a user's program, not one of the flag-driven validation examples: it prints its
//! two numbers (the tests run it, shortened).
//!
//! `cargo run --release --example polymer_in_solvent` (about 20 s)

use lbmd::observables::polymer::gyration_radius_sq;
use lbmd::observables::{BlockAverage, block_average};
use lbmd::prelude::*;

/// Equilibrates 100 tau_LJ, then samples R_g^2 and the bead temperature every tau_LJ for
/// `steps` LB steps of 0.01 tau_LJ; returns both with block-average errors.
pub fn polymer_in_solvent(steps: u64) -> lbmd::Result<(BlockAverage, BlockAverage)> {
    // Lennard-Jones units: the solvent of Ahlrichs & Duenweg 1999 (rho 0.85, nu 2.4, kT 1) on
    // 16^3 nodes of a = 1 sigma, tau = dt = 0.01 tau_LJ.
    let scene = Scene::default();
    let (chain, force_field) = KremerGrest::chain(20, 16.0, 1)?;
    let mut system = scene.system()?.beads(chain, force_field).coupling(FdtFriction::new(20.0, 2)?).build()?;
    system.run(10_000)?;
    let (mut rg2, mut kt) = (vec![], vec![]);
    system.run_with(steps, 100, |s| {
        let beads = s.particles().expect("the scene has beads");
        let chain = beads.unwrapped_positions(0..20).expect("the chain's 20 beads");
        rg2.push(gyration_radius_sq(&chain).expect("a chain of 20 beads"));
        kt.push(beads.temperature());
    })?;
    Ok((block_average(&rg2, 10)?, block_average(&kt, 10)?))
}

fn main() -> lbmd::Result<()> {
    let (rg2, kt) = polymer_in_solvent(100_000)?;
    println!(
        "R_g^2 = {:.3} +- {:.3} sigma^2, bead kT = {:.4} +- {:.4} epsilon",
        rg2.mean, rg2.error, kt.mean, kt.error
    );
    Ok(())
}
