use lbmd::lattice::*;
fn main() {
    let p = FluidParams::new([8, 8, 1], CollisionParams::new(-1.99).with_bulk(-1.99));
    let mut f = Fluid::<D3Q18>::new(p).unwrap();
    let k = std::f64::consts::PI / 4.0;
    f.set_external_force_density(|[x, y, _]| [0.01 * (k * y as f64).sin(), 0.01 * (k * x as f64).sin(), 0.0]).unwrap();
    for i in 0..20 { let r = f.run(100); println!("{i} {:?} {:?} {}", r, f.velocity(0), f.density(0)); if r.is_err() {break} }
}
