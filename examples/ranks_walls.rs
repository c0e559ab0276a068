//! Walls cut with a shared fluid's bricks: a plane wall that closes x and cuts every slab, a
//! cylinder across the periodic wrap of z, a moving sphere across slab faces, a thermal fluid
//! driven by a body force, and beads with a bond next to the solid nodes. The run prints the
//! fluid's and the beads' fingerprints, every wall's impulse and the total momentum, bit for bit
//! (`.ci/mpi` compares 1 to 4 ranks, and a checkpoint written on 3 ranks and resumed on 2 and
//! on 1; the lines must be equal).
//!
//! `ranks_walls [STEPS] [--checkpoint FILE | --resume FILE] [--rank-grid 1xPyxPz]`: `STEPS` LB
//! steps (default 40) from a thermalised start, writing a checkpoint at the end; or resuming one
//! and running to `STEPS`; on the grid of ranks given (bricks cut along y and z), or the one
//! lbmd picks (slabs of z planes here).
//!
//! `cargo build --release --features mpi --example ranks_walls` and
//! `mpirun -np 3 target/release/examples/ranks_walls`

use lbmd::coupling::FdtFriction;
use lbmd::execution::Execution;
use lbmd::lattice::{CollisionParams, D3Q19, FluidParams, Noise, Wall};
use lbmd::nalgebra::Vector3;
use lbmd::particles::{Fene, ForceField, LennardJones, Particles, SimBox, Topology};
use lbmd::ranks::Mpi;
use lbmd::shapes::Shape;
use lbmd::system::SystemBuilder;

fn main() -> lbmd::Result<()> {
    let mpi = Mpi::init()?;
    let args: Vec<String> = std::env::args().skip(1).collect();
    let steps: u64 = args.first().and_then(|s| s.parse().ok()).unwrap_or(40);
    let file = |flag: &str| args.windows(2).find(|w| w[0] == flag).map(|w| w[1].clone());
    let ranks = match file("--rank-grid") {
        Some(grid) => mpi.world().with_grid(lbmd::ranks::parse_grid(&grid)?)?,
        None => mpi.world(),
    };
    // 12 planes: slabs of 6, 4 or 3 planes on 2, 3 or 4 ranks.
    let size = [8, 7, 12];
    let mut beads = Particles::new(SimBox::new(size.map(|n| n as f64))?);
    beads.add(Vector3::new(0.95, 3.0, 6.0), Vector3::zeros(), 1.0, 0)?; // its cell in the x wall, on a face
    beads.add(Vector3::new(4.5, 3.5, 3.9), Vector3::new(0.0, 0.0, -0.05), 1.0, 0)?; // at the sphere
    beads.add(Vector3::new(4.0, 5.0, 11.8), Vector3::new(0.0, 0.0, 0.2), 1.0, 0)?; // at the cylinder, wraps
    beads.add(Vector3::new(4.0, 5.0, 0.9), Vector3::zeros(), 1.0, 0)?;
    let mut bonds = Topology::new();
    bonds.add_bond(2, 3)?;
    let plane = Shape::half_space([1.0, 0.0, 0.0], 0.5);
    let force_field = ForceField::new(1)
        .with_pair(0, 0, LennardJones::wca(1e-4, 0.8)?)
        .with_bonds(bonds, Fene::new(30.0 * 1e-4, 1.5)?)
        .with_wall(plane.clone(), LennardJones::wca(1e-4, 0.3)?);
    let fluid = FluidParams::new(size, CollisionParams::new(-1.2)).with_temperature(1e-4, Noise::AllModes);
    let mut system = SystemBuilder::<D3Q19, _, _>::new()
        .fluid(fluid)
        .wall(Wall::at_rest(plane))
        .wall(Wall::at_rest(Shape::cylinder([4.0, 0.0, 0.0], [0.0, 1.0, 0.0], 1.6)))
        .wall(Wall::moving(Shape::sphere([4.5, 3.5, 6.2], 2.1), [0.0, 0.01, 0.0]))
        .beads(beads, force_field)
        .coupling(FdtFriction::new(0.5, 3)?)
        .substeps(2)
        .execution(Execution::default().with_ranks(ranks.clone()))
        .build()?;
    system.set_body_force(Vector3::new(0.0, 1e-5, 0.0))?;
    match file("--resume") {
        Some(path) => system.restore(path)?,
        None => system.fluid_mut().expect("a fluid").thermalize(7),
    }
    system.run(steps.saturating_sub(system.steps()))?;
    if let Some(path) = file("--checkpoint") {
        system.write_checkpoint(path)?;
    }
    let fluid = system.fluid().expect("a fluid");
    let (fluid_print, beads_print) = (fluid.fingerprint(), system.gather_particles().expect("beads").fingerprint());
    let impulses: Vec<String> =
        (0..fluid.walls().len()).map(|w| format!("{:016x}", fluid.wall_impulse(w)[1].to_bits())).collect();
    let p = system.total_momentum();
    if ranks.is_root() {
        println!(
            "fingerprints {fluid_print:016x} {beads_print:016x}; wall impulses (y) {}; momentum {:016x} {:016x} {:016x}",
            impulses.join(" "),
            p.x.to_bits(),
            p.y.to_bits(),
            p.z.to_bits()
        );
        println!(
            "{} fluid nodes, {} ranks, periodic {:?}, step {}",
            fluid.n_fluid_nodes(),
            ranks.count(),
            fluid.domain().periodic(),
            system.steps()
        );
    }
    Ok(())
}
