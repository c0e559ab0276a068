//! Beads where a shared fluid's bricks meet: one exactly on the plane where two ranks' slabs
//! meet, one that crosses a slab face and the periodic wrap of z in the same LB step, and a
//! bond across both; one exactly on the row where bricks cut along y meet (on 2 and 3 ranks
//! along y), one that crosses the periodic wrap of y, and a bond across that wrap; and a bond
//! longer than the ghost reach across a slab face. Every bead is owned by one rank at a time
//! and migrates as it crosses; the run prints the fluid's and the beads'
//! fingerprints and the momentum drift (`.ci/mpi` compares 1 rank with 3 ranks as slabs and
//! 1 x 3 x 1, and 4 ranks as 1 x 2 x 2; the fingerprints must be equal).
//!
//! `ranks_boundary_beads [--rank-grid 1xPyxPz]`
//!
//! `cargo build --release --features mpi --example ranks_boundary_beads` and
//! `mpirun -np 3 target/release/examples/ranks_boundary_beads`

use lbmd::coupling::FdtFriction;
use lbmd::execution::Execution;
use lbmd::lattice::{CollisionParams, D3Q19, FluidParams, Noise};
use lbmd::nalgebra::Vector3;
use lbmd::particles::{Fene, ForceField, LennardJones, Particles, SimBox, Topology};
use lbmd::ranks::Mpi;
use lbmd::system::SystemBuilder;

fn main() -> lbmd::Result<()> {
    let mpi = Mpi::init()?;
    let args: Vec<String> = std::env::args().skip(1).collect();
    let ranks = match args.windows(2).find(|w| w[0] == "--rank-grid") {
        Some(w) => mpi.world().with_grid(lbmd::ranks::parse_grid(&w[1])?)?,
        None => mpi.world(),
    };
    // 9 planes: on 3 ranks the slabs are 0..3, 3..6, 6..9.
    let mut beads = Particles::new(SimBox::new([6.0, 6.0, 9.0])?);
    beads.add(Vector3::new(2.5, 3.0, 3.0), Vector3::zeros(), 1.0, 0)?; // on the plane z = 3
    beads.add(Vector3::new(2.5, 3.0, 8.9), Vector3::new(0.0, 0.0, 0.3), 1.0, 0)?; // wraps to z = 0
    beads.add(Vector3::new(2.5, 3.0, 0.8), Vector3::zeros(), 1.0, 0)?;
    // 6 rows: bricks of rows 0..3, 3..6 along y on 2 ranks, 0..2, 2..4, 4..6 on 3.
    beads.add(Vector3::new(4.5, 4.0, 5.5), Vector3::zeros(), 1.0, 0)?; // on the row y = 4
    beads.add(Vector3::new(4.5, 5.9, 4.6), Vector3::new(0.0, 0.3, 0.0), 1.0, 0)?; // wraps to y = 0
    beads.add(Vector3::new(4.5, 0.6, 4.6), Vector3::zeros(), 1.0, 0)?;
    // A bond of 1.9 across the slab face z = 3: bead 6 lies beyond the ghost reach of the slab
    // above (1.7 here), which holds it as its bead 7's bond partner.
    beads.add(Vector3::new(1.0, 1.5, 1.2), Vector3::zeros(), 1.0, 0)?;
    beads.add(Vector3::new(1.0, 1.5, 3.1), Vector3::zeros(), 1.0, 0)?;
    let mut bonds = Topology::new();
    bonds.add_bond(1, 2)?;
    bonds.add_bond(4, 5)?;
    bonds.add_bond(6, 7)?;
    let force_field = ForceField::new(1)
        .with_pair(0, 0, LennardJones::wca(1e-4, 0.8)?)
        .with_bonds(bonds, Fene::new(30.0 * 1e-4, 2.5)?);
    let fluid = FluidParams::new([6, 6, 9], CollisionParams::new(-1.2)).with_temperature(1e-4, Noise::AllModes);
    let mut system = SystemBuilder::<D3Q19, _, _>::new()
        .fluid(fluid)
        .beads(beads, force_field)
        .coupling(FdtFriction::new(0.5, 3)?)
        .substeps(2)
        .execution(Execution::default().with_ranks(ranks.clone()))
        .build()?;
    let p0 = system.total_momentum();
    system.run(40)?;
    let drift = (system.total_momentum() - p0).norm();
    let fluid = system.fluid().expect("a fluid").fingerprint();
    let p = system.gather_particles().expect("beads");
    let beads_print = p.fingerprint();
    if ranks.is_root() {
        let wrapped = (p.positions()[1].z, p.positions()[4].y);
        println!(
            "fingerprints {fluid:016x} {beads_print:016x}; wrapped beads at z = {:.3}, y = {:.3}",
            wrapped.0, wrapped.1
        );
        println!("momentum drift {drift:.3e}");
    }
    Ok(())
}
