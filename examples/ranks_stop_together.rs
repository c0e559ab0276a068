//! A fluid shared over MPI ranks given an input bad only in the last rank's planes, then one in
//! which one rank's node goes bad, then beads whose bond breaks on the last rank only. The input
//! is refused on every rank (the last with its own message, the others with `Error::OtherRank`)
//! and nothing changes; the bad node stops its rank with the error naming the node, the broken
//! bond the lowest rank that holds it (the kicked bead's new owner) with the error naming the
//! bond, every other rank with `Error::OtherRank` at the same step, and the job ends instead of
//! hanging (`.ci/mpi` runs it on 3 ranks).
//!
//! `cargo build --release --features mpi --example ranks_stop_together` and
//! `mpirun -np 3 target/release/examples/ranks_stop_together`

use lbmd::coupling::FdtFriction;
use lbmd::execution::Execution;
use lbmd::lattice::{CollisionParams, D3Q19, Fluid, FluidParams, Noise};
use lbmd::nalgebra::Vector3;
use lbmd::particles::{Fene, ForceField, LennardJones, Particles, SimBox, Topology};
use lbmd::ranks::Mpi;
use lbmd::system::SystemBuilder;

fn main() -> lbmd::Result<()> {
    let mpi = Mpi::init()?;
    let ranks = mpi.world();
    let params = FluidParams::new([6, 5, 8], CollisionParams::new(-1.3)).with_temperature(1e-4, Noise::AllModes);
    let mut fluid = Fluid::<D3Q19>::with_execution(params, Execution::default().with_ranks(ranks.clone()))?;
    fluid.run(3)?;
    // A density that is negative only in the box's top plane, which the last rank owns.
    let top = fluid.size()[2] - 1;
    if let Err(e) = fluid.set_equilibrium(|[_, _, z]| (if z == top { -1.0 } else { 1.0 }, [0.0; 3])) {
        println!("rank {}: refused: {e}", ranks.rank());
    }
    if ranks.rank() == ranks.count() / 2 {
        // A negative rest population at one owned node of the middle rank.
        let node = fluid.owned_nodes().nth(7).expect("a rank owns more than 7 nodes");
        let mut populations = fluid.populations(node);
        populations.as_mut()[0] = -5.0;
        fluid.set_populations(node, &populations);
    }
    match fluid.run(5) {
        Ok(()) => println!("rank {}: no error", ranks.rank()),
        Err(e) => println!("rank {}: {e}", ranks.rank()),
    }
    // A bonded pair in the top planes (the last rank's); its owner kicks one bead so hard that
    // it moves into the middle rank's planes and the bond breaks in the next MD step.
    let mut beads = Particles::new(SimBox::new([6.0, 5.0, 8.0])?);
    beads.add(Vector3::new(1.0, 1.0, 6.5), Vector3::zeros(), 1.0, 0)?;
    beads.add(Vector3::new(1.0, 1.0, 7.3), Vector3::zeros(), 1.0, 0)?;
    let mut bond = Topology::new();
    bond.add_bond(0, 1)?;
    let force_field =
        ForceField::new(1).with_pair(0, 0, LennardJones::wca(1e-4, 0.8)?).with_bonds(bond, Fene::new(3e-3, 1.5)?);
    let mut system = SystemBuilder::<D3Q19, _, _>::new()
        .fluid(params)
        .beads(beads, force_field)
        .coupling(FdtFriction::new(0.5, 3)?)
        .execution(Execution::default().with_ranks(ranks.clone()))
        .build()?;
    system.run(2)?;
    if let Some(own) = system.particles_mut().filter(|p| !p.is_empty()) {
        own.velocities_mut()[0].z = -2.0;
    }
    match system.run(3) {
        Ok(()) => println!("rank {}: beads: no error", ranks.rank()),
        Err(e) => println!("rank {}: beads: {e}", ranks.rank()),
    }
    Ok(())
}
