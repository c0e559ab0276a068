use lbmd::lattice::*;
use std::time::Instant;
fn bench<L: Lattice>(n: usize, noise: Noise) -> f64 {
    let p = FluidParams::new([n, n, n], CollisionParams::new(-1.5)).with_temperature(1e-5, noise);
    let mut f = Fluid::<L>::new(p).unwrap();
    f.run(2).unwrap();
    let mut v = vec![];
    for _ in 0..7 { let t = Instant::now(); f.run(4).unwrap(); v.push((n*n*n*4) as f64 / t.elapsed().as_secs_f64() / 1e6); }
    v.sort_by(|a,b| a.partial_cmp(b).unwrap());
    v[3]
}
fn main() {
    let threads: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(1);
    rayon::ThreadPoolBuilder::new().num_threads(threads).build_global().unwrap();
    println!("{threads}t none {:.1}", bench::<D3Q19>(128, Noise::None)); for _ in 0..10 { bench::<D3Q19>(128, Noise::None); }
}
