//! One scene stepped a given number of times, for instruction counts that compare two versions
//! of the crate (docs/performance.md, "The house at the same speed"):
//!
//! `cargo build --release --bench instructions`, then
//! `RAYON_NUM_THREADS=1 valgrind --tool=callgrind target/release/deps/instructions-* SCENE STEPS`
//! with SCENE none, all, f32 (a D3Q19 32^3 fluid), slit (`none` with solid layers z = 0 and
//! 31 bouncing back), coupled (720 beads, FDT friction, 13^3) or
//! melt (5000 beads, NVE); the cost of `N2 - N1` steps is the difference of two counts.
use lbmd::coupling::FdtFriction;
use lbmd::lattice::{CollisionParams, D3Q19, Fluid, FluidParams, Noise, Precision, Wall};
use lbmd::particles::{Fene, ForceField, KremerGrest, LennardJones, Particles, SimBox, integrator};
use lbmd::shapes::Shape;
use lbmd::system::SystemBuilder;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    // `cargo bench` runs every bench with its own flags: this one only runs when asked.
    let (Some(scene), Some(Ok(steps))) = (a.get(1), a.get(2).map(|s| s.parse::<u64>())) else {
        eprintln!(
            "instructions SCENE STEPS (none, all, f32, slit, coupled, melt): for callgrind, see the file's header"
        );
        return;
    };
    let scene = scene.as_str();
    let fluid = |noise, prec| {
        let p = FluidParams::new([32; 3], CollisionParams::new(-1.75))
            .with_temperature(if noise == Noise::None { 0.0 } else { 1e-5 }, noise)
            .with_precision(prec)
            .with_seed(1);
        Fluid::<D3Q19>::new(p).unwrap()
    };
    match scene {
        "none" | "all" | "f32" | "slit" => {
            let mut f = match scene {
                "none" => fluid(Noise::None, Precision::F64),
                "slit" => {
                    let mut f = fluid(Noise::None, Precision::F64);
                    f.add_wall(Wall::at_rest(Shape::half_space([0.0, 0.0, 1.0], 0.5))).unwrap();
                    f.add_wall(Wall::at_rest(Shape::half_space([0.0, 0.0, -1.0], -30.5))).unwrap();
                    f
                }
                "all" => fluid(Noise::AllModes, Precision::F64),
                _ => fluid(Noise::AllModes, Precision::F32),
            };
            f.run(steps).unwrap();
            println!("{}", f.total_mass());
        }
        "coupled" => {
            let kt = 1e-4;
            let (melt, ff) = KremerGrest::melt(45, 16, 1.0).unwrap();
            let mut beads = Particles::new(SimBox::cubic(13.0).unwrap());
            for x in melt.positions() {
                beads.add(*x, nalgebra::Vector3::zeros(), 1.0, 0).unwrap();
            }
            let force_field = ForceField::new(1)
                .with_pair(0, 0, LennardJones::wca(kt, 1.0).unwrap())
                .with_bonds(ff.topology().clone(), Fene::new(30.0 * kt, 1.5).unwrap());
            let fluid = FluidParams::new([13; 3], CollisionParams::new(-1.5))
                .with_temperature(kt, Noise::AllModes)
                .with_seed(3);
            let mut s = SystemBuilder::<D3Q19, _, _>::new()
                .fluid(fluid)
                .beads(beads, force_field)
                .coupling(FdtFriction::new(0.1, 4).unwrap())
                .substeps(2)
                .build()
                .unwrap();
            s.run(steps).unwrap();
            println!("{}", s.potential_energy());
        }
        "melt" => {
            let (mut p, mut ff) = KremerGrest::melt(100, 50, 0.85).unwrap();
            ff.compute(&mut p, 0).unwrap();
            for s in 0..steps {
                integrator::step(&mut p, &mut ff, 0.005, None, s).unwrap();
            }
            println!("{}", p.temperature());
        }
        other => eprintln!("unknown scene {other}: none, all, f32, coupled or melt"),
    }
}
