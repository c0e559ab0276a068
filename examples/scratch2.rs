use lbmd::lattice::*;
fn main() {
    rayon::ThreadPoolBuilder::new().num_threads(1).build_global().unwrap();
    let p = FluidParams::new([32, 32, 32], CollisionParams::new(-1.5));
    let mut f = Fluid::<D3Q19>::new(p).unwrap();
    f.run(10).unwrap();
}
