//! Lees-Edwards faces on a shared fluid: a thermal fluid under oscillatory shear with the faces
//! normal to z (they lie between the last rank's slab and the first's, across the periodic
//! wrap) and one with the faces normal to y (a row of every slab), both with a body force along
//! the third axis. The run prints both fluids' fingerprints and their momenta as bits (`.ci/mpi`
//! compares 1 to 4 ranks, and a checkpoint written on 3 ranks and resumed on 2 and on 1; the
//! lines must be equal), then the refusal of a shear axis along z on ranks and, on 2 ranks or
//! more, of a grid of ranks that cuts y (the faces' rows run across y: a sheared box is cut into
//! slabs of z planes).
//!
//! `ranks_sheared [STEPS] [--checkpoint PREFIX | --resume PREFIX]`: `STEPS` LB steps (default 40)
//! from a thermalised start, writing `PREFIX.z.ckpt` and `PREFIX.y.ckpt` at the end; or resuming
//! them and running to `STEPS`.
//!
//! `cargo build --release --features mpi --example ranks_sheared` and
//! `mpirun -np 3 target/release/examples/ranks_sheared`

use lbmd::execution::Execution;
use lbmd::lattice::{CollisionParams, D3Q19, Fluid, FluidParams, Noise};
use lbmd::lees_edwards::LeesEdwards;
use lbmd::nalgebra::Vector3;
use lbmd::ranks::Mpi;
use lbmd::system::SystemBuilder;

fn main() -> lbmd::Result<()> {
    let mpi = Mpi::init()?;
    let ranks = mpi.world();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let steps: u64 = args.first().and_then(|s| s.parse().ok()).unwrap_or(40);
    let file = |flag: &str| args.windows(2).find(|w| w[0] == flag).map(|w| w[1].clone());
    let execution = Execution::default().with_ranks(ranks.clone());
    // 12 planes: slabs of 6, 4 or 3 planes on 2, 3 or 4 ranks; odd and even rows.
    let fluid =
        FluidParams::new([7, 8, 12], CollisionParams::new(-1.3)).with_temperature(1e-4, Noise::AllModes).with_seed(21);
    let mut line = Vec::new();
    for (name, le, g) in [
        ("z", LeesEdwards::oscillatory(2, 0, 2.3, 0.05), [0.0, 1e-5, 0.0]),
        ("y", LeesEdwards::oscillatory(1, 0, 1.7, 0.07), [0.0, 0.0, 1e-5]),
    ] {
        let mut system =
            SystemBuilder::<D3Q19>::new().fluid(fluid.with_lees_edwards(le)).execution(execution.clone()).build()?;
        system.set_body_force(Vector3::from(g))?;
        match file("--resume") {
            Some(prefix) => system.restore(format!("{prefix}.{name}.ckpt"))?,
            None => system.fluid_mut().expect("a fluid").thermalize(7),
        }
        system.run(steps.saturating_sub(system.steps()))?;
        if let Some(prefix) = file("--checkpoint") {
            system.write_checkpoint(format!("{prefix}.{name}.ckpt"))?;
        }
        let fluid = system.fluid().expect("a fluid");
        let p = fluid.total_momentum().map(f64::to_bits);
        line.push(format!("{name}: {:016x} momentum {:016x} {:016x} {:016x}", fluid.fingerprint(), p[0], p[1], p[2]));
    }
    let sheared = fluid.with_lees_edwards(LeesEdwards::steady(1, 2, 0.01));
    let along_z = Fluid::<D3Q19>::with_execution(sheared, execution);
    let cut_y = (ranks.count() > 1).then(|| {
        let bricks = Execution::default().with_ranks(ranks.clone().with_grid([1, ranks.count(), 1])?);
        Fluid::<D3Q19>::with_execution(fluid.with_lees_edwards(LeesEdwards::steady(2, 0, 0.01)), bricks).map(|_| ())
    });
    if ranks.is_root() {
        println!("fingerprints {}", line.join("; "));
        match along_z {
            Err(e) if ranks.count() > 1 => println!("shear along z on {} ranks: refused: {e}", ranks.count()),
            Err(e) => println!("shear along z on one process: refused: {e}"),
            Ok(_) => println!("shear along z on {} rank: runs", ranks.count()),
        }
        match cut_y {
            Some(Err(e)) => println!("sheared box on a 1x{}x1 grid: refused: {e}", ranks.count()),
            Some(Ok(())) => println!("sheared box on a 1x{}x1 grid: runs", ranks.count()),
            None => {}
        }
    }
    Ok(())
}
