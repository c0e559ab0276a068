use lbmd::lattice::*;
use std::time::Instant;
fn bench<L: Lattice>(n: usize, noise: Noise) {
    let p = FluidParams::new([n, n, n], CollisionParams::new(-1.5)).with_temperature(1e-5, noise);
    let mut f = Fluid::<L>::new(p).unwrap();
    f.run(2).unwrap();
    let mut v = vec![];
    for _ in 0..5 { let t = Instant::now(); let s = 4 * (128 * 128 * 128 / (n * n * n)).max(1); f.run(s as u64).unwrap(); v.push((n*n*n*s) as f64 / t.elapsed().as_secs_f64() / 1e6); }
    v.sort_by(|a,b| a.partial_cmp(b).unwrap());
    println!("{} {n} {:?}: median {:.1} MLUPS {:?}", L::NAME, noise, v[2], v);
}
fn main() {
    let threads: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(1);
    rayon::ThreadPoolBuilder::new().num_threads(threads).build_global().unwrap();
    for noise in [Noise::None, Noise::Stress, Noise::AllModes] { bench::<D3Q19>(128, noise); }

}
