use lbmd::lattice::*;
use lbmd::validation::*;
fn main() {
    for (l, noise) in [
        (-1.0, Noise::AllModes),
        (-1.9, Noise::AllModes),
        (-0.5, Noise::AllModes),
        (-1.0, Noise::Stress),
        (-1.75, Noise::Stress),
    ] {
        let p = FluidParams::new([5, 5, 5], CollisionParams::new(l)).with_temperature(1e-5, noise).with_seed(1);
        let t = std::time::Instant::now();
        let a = thermal_equilibrium::<D3Q19>(p, 100, 4000, 5, 20).unwrap();
        println!(
            "Q19 {l} {noise:?} kt {:.5}±{:.5} (want {:.5}) rho {:.5}±{:.5}  {:?}",
            a.kt_node_ratio.mean,
            a.kt_node_ratio.error,
            1.0 - 1.0 / 125.0,
            a.density_var_ratio.mean,
            a.density_var_ratio.error,
            t.elapsed()
        );
    }
    for l in [-1.0, -1.75] {
        let p =
            FluidParams::new([32, 4, 4], CollisionParams::new(l)).with_temperature(1e-5, Noise::Stress).with_seed(2);
        let a = thermal_equilibrium::<D3Q18>(p, 2000, 2000, 10, 20).unwrap();
        println!("Q18 stress {l} kt {:.4}", a.kt_node_ratio.mean);
        for s in &a.spectrum {
            println!(
                "  k {:.3} ST {:.4}±{:.4} SL {:.4}±{:.4}",
                s.k, s.transverse.mean, s.transverse.error, s.longitudinal.mean, s.longitudinal.error
            );
        }
    }
}
