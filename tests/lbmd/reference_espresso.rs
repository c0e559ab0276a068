//! lbmd against ESPResSo 4.2, the reference implementation of the method, on one deterministic
//! scene (docs/validation.md 8.5): 20 beads at the positions of a Kremer-Grest chain in the AD99
//! solvent at kT = 0 (16^3, D3Q19, rho 0.85, nu 2.4, a = 1 sigma, tau = dt = 0.01 tau_LJ, plain
//! friction 20 m/tau_LJ), every bead kicked by 0.001 sigma/tau_LJ along x. ESPResSo's numbers
//! below were printed by its own LB and coupling (`LBFluid`, `thermostat.set_lb`) with the beads
//! shifted by half a lattice spacing (its nodes sit at cell centres, lbmd's at cell corners).
//! The two codes run the same scheme: the free beads agree to round-off over 500 steps and the
//! chain to 5e-7 (not the forces, which agree to 1e-14 at the start, nor the size of the internal
//! motion: with the potentials 100x softer it is still 2e-7 at step 100; not traced). A disagreement
//! between their thermal runs is therefore in the noise or in the statistics, not in the LB, the
//! friction, the interpolation, the spreading or the order of the MD step.

use lbmd::coupling::PlainFriction;
use lbmd::particles::{Fene, ForceField, LennardJones, Particles, Topology};
use lbmd::scene::Scene;
use nalgebra::Vector3;

/// `KremerGrest::chain(20, 16.0, 1)` (sigma), written out so that the reference does not depend
/// on the chain generator.
const CHAIN: [[f64; 3]; 20] = [
    [8.0, 8.0, 8.0],
    [8.732799641789944, 8.58110135411624, 7.742656064309257],
    [8.199889755015302, 8.90925366408025, 7.001560177096864],
    [7.276577069021402, 9.17419062903425, 7.13647529294269],
    [6.490906250056413, 8.980478817584558, 6.601594840568738],
    [6.994627390776791, 9.136971985630284, 5.7875463771795035],
    [6.39302365549775, 9.88620384802602, 5.654788846058585],
    [5.452810895591258, 9.647803958705875, 5.662879512357547],
    [4.611986989367727, 9.977213853015071, 6.017004180030114],
    [4.982820935794756, 10.744566251843947, 6.480202280402865],
    [5.322470180089603, 11.287403066716646, 7.208808198076337],
    [5.349994853276743, 11.740485393962572, 8.066047252893227],
    [4.729561331415514, 12.111483309835746, 7.4192684720348625],
    [5.436284698624237, 12.448094367632466, 6.846437713424488],
    [5.1055958035252065, 13.349572495067726, 6.9838496503659355],
    [5.369296424571145, 13.70873235523347, 7.845456392044358],
    [5.739865820234175, 12.82437439339004, 7.992048746285865],
    [6.558171734087827, 13.054710620556428, 8.459189681986102],
    [6.307344541947835, 13.014461706844655, 9.395333765249031],
    [5.572417705840433, 12.386650982912663, 9.313870641781094],
];

/// The MD steps at which the centre-of-mass velocity is compared.
const MARKS: [u64; 4] = [1, 10, 100, 500];

/// ESPResSo 4.2: `V_com,x / v0` of the free beads after each of `MARKS`.
const FREE: [f64; 4] = [0.9, 0.22816190236540834, 0.04229598169181103, 0.009272647502287549];

/// ESPResSo 4.2: the same for the chain (WCA between all beads, FENE 30 / 1.5 along it), the
/// kicked run minus the run at rest.
const CHAIN_RESPONSE: [f64; 4] = [0.8999999999999995, 0.22853276386227242, 0.04217770921176046, 0.009254489533400285];

/// ESPResSo 4.2: the centre of mass's x of the chain at rest after 500 steps (sigma; its drift
/// from 6.13132228 is the chain's own relaxation, carried by the fluid).
const CHAIN_AT_REST_X: f64 = 6.131667383326976;

/// `V_com,x` after each of `MARKS` (sigma / tau_LJ) and the centre of mass's x at the end.
fn centre_of_mass(bonded: bool, kick: f64) -> ([f64; 4], f64) {
    let scene = Scene { kt: 0.0, ..Scene::default() };
    let mut beads = Particles::new(scene.simbox().unwrap());
    for r in CHAIN {
        beads.add(Vector3::from(r), Vector3::new(kick, 0.0, 0.0), 1.0, 0).unwrap();
    }
    let force_field = if bonded {
        ForceField::new(1)
            .with_pair(0, 0, LennardJones::wca(1.0, 1.0).unwrap())
            .with_bonds(Topology::linear_chain(0, CHAIN.len()), Fene::kremer_grest())
    } else {
        ForceField::new(1)
    };
    let mut system =
        scene.system().unwrap().beads(beads, force_field).coupling(PlainFriction::new(20.0).unwrap()).build().unwrap();
    let mut v = [0.0; 4];
    for (k, &mark) in MARKS.iter().enumerate() {
        system.run(mark - system.steps()).unwrap();
        let p = system.particles().unwrap();
        v[k] = p.velocities().iter().map(|v| v.x).sum::<f64>() / CHAIN.len() as f64;
    }
    let p = system.particles().unwrap();
    (v, (0..CHAIN.len()).map(|i| p.unwrapped(i).x).sum::<f64>() / CHAIN.len() as f64)
}

/// The free beads follow ESPResSo to 1e-9 (measured: 1.3e-10, round-off; at a 10x larger kick
/// the codes differ by 1.2e-9, growing with the kick: their terms of second order in the flow
/// velocity differ slightly);
/// the chain's response to 1e-6 (measured: 4.9e-7 at step 10, 1.2e-7 at step 100, the same at
/// any kick), and its relaxation at rest to 1e-10 (measured 3.6e-11).
#[test]
fn kicked_chain_follows_espresso() {
    let kick = 0.001;
    let (free, _) = centre_of_mass(false, kick);
    let (kicked, _) = centre_of_mass(true, kick);
    let (rest, rest_x) = centre_of_mass(true, 0.0);
    for k in 0..MARKS.len() {
        let got = free[k] / kick;
        assert!((got / FREE[k] - 1.0).abs() < 1e-9, "free beads, step {}: {got} against {}", MARKS[k], FREE[k]);
        let got = (kicked[k] - rest[k]) / kick;
        let want = CHAIN_RESPONSE[k];
        assert!((got / want - 1.0).abs() < 1e-6, "chain, step {}: {got} against {want}", MARKS[k]);
    }
    assert!((rest_x - CHAIN_AT_REST_X).abs() < 1e-10, "chain at rest: x {rest_x} against {CHAIN_AT_REST_X}");
}
