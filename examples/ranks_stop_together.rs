//! A fluid shared over MPI ranks given an input bad only in the last rank's planes, then one in
//! which one rank's node goes bad. The input is refused on every rank (the last with its own
//! message, the others with `Error::OtherRank`) and nothing changes; the bad node stops its rank
//! with the error naming the node, every other rank with `Error::OtherRank` at the same step,
//! and the job ends instead of hanging (`.ci/mpi` runs it on 3 ranks).
//!
//! `cargo build --release --features mpi --example ranks_stop_together` and
//! `mpirun -np 3 target/release/examples/ranks_stop_together`

use lbmd::execution::Execution;
use lbmd::lattice::{CollisionParams, D3Q19, Fluid, FluidParams, Noise};
use lbmd::ranks::Mpi;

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
    Ok(())
}
