//! The two velocity sets, D3Q18 (AD98 section 2.1, no rest population) and D3Q19.
//!
//! Order: (D3Q19 only: the rest vector), then the six `(+-1,0,0)`-type vectors, then the twelve
//! `(+-1,+-1,0)`-type vectors; opposite vectors are neighbours (`i ^ 1` after the rest vector).

use super::SLOTS;
use super::equilibrium::EquilibriumCoefficients;
use super::modes::{Mode, ModeGroup, from_modes, to_modes};
use super::storage::{Real, Store};
use super::stream_collide::{self, Block, PlaneSummary, StepInput};
use super::{Lattice, Noise, sealed};

/// The 18 moving velocities shared by both lattices, opposite pairs adjacent.
const MOVING: [[i32; 3]; 18] = [
    [1, 0, 0],
    [-1, 0, 0],
    [0, 1, 0],
    [0, -1, 0],
    [0, 0, 1],
    [0, 0, -1],
    [1, 1, 0],
    [-1, -1, 0],
    [1, -1, 0],
    [-1, 1, 0],
    [1, 0, 1],
    [-1, 0, -1],
    [1, 0, -1],
    [-1, 0, 1],
    [0, 1, 1],
    [0, -1, -1],
    [0, 1, -1],
    [0, -1, 1],
];

const fn with_rest() -> [[i32; 3]; 19] {
    let mut c = [[0; 3]; 19];
    let mut i = 0;
    while i < 18 {
        c[i + 1] = MOVING[i];
        i += 1;
    }
    c
}

const fn opposites<const Q: usize>(rest: bool) -> [usize; Q] {
    let mut o = [0; Q];
    let s = rest as usize;
    let mut i = s;
    while i < Q {
        o[i] = ((i - s) ^ 1) + s;
        i += 1;
    }
    o
}

const fn weights<const Q: usize>(rest: bool, w: [f64; 3]) -> [f64; Q] {
    let mut out = [0.0; Q];
    let s = rest as usize;
    if rest {
        out[0] = w[0];
    }
    let mut i = 0;
    while i < 18 {
        out[i + s] = if i < 6 { w[1] } else { w[2] };
        i += 1;
    }
    out
}

/// The 19 moment slots of the shared basis (`docs/theory.md` section 2):
/// group and polynomial name of each.
const fn mode(slot: usize, group: ModeGroup, name: &'static str, norm: f64) -> Mode {
    Mode { slot, group, name, norm }
}

/// D3Q18: the paper's 18-velocity model (Ladd 1994), `c_s^2 = 1/2`.
///
/// ```
/// use lbmd::lattice::{D3Q18, Lattice};
/// assert_eq!(D3Q18::Q, 18);
/// assert_eq!(D3Q18::CS2, 0.5);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct D3Q18;

/// D3Q19: D3Q18 plus a rest population, `c_s^2 = 1/3`.
///
/// ```
/// use lbmd::lattice::{D3Q19, Lattice};
/// assert_eq!(D3Q19::Q, 19);
/// assert_eq!(D3Q19::VELOCITIES[0], [0, 0, 0]);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct D3Q19;

const Q18_VELOCITIES: [[i32; 3]; 18] = MOVING;
const Q19_VELOCITIES: [[i32; 3]; 19] = with_rest();
const Q18_OPPOSITE: [usize; 18] = opposites(false);
const Q19_OPPOSITE: [usize; 19] = opposites(true);
const Q18_WEIGHTS: [f64; 18] = weights(false, [0.0, 1.0 / 12.0, 1.0 / 24.0]);
const Q19_WEIGHTS: [f64; 19] = weights(true, [1.0 / 3.0, 1.0 / 18.0, 1.0 / 36.0]);

use ModeGroup::{Bulk, EvenGhost, Mass, Momentum, OddGhost, Shear};

const Q19_MODES: [Mode; 19] = [
    mode(0, Mass, "1", 1.0),
    mode(1, Momentum, "c_x", 1.0 / 3.0),
    mode(2, Momentum, "c_y", 1.0 / 3.0),
    mode(3, Momentum, "c_z", 1.0 / 3.0),
    mode(4, Bulk, "c^2 - 1", 2.0 / 3.0),
    mode(5, Shear, "c_x^2 - c_y^2", 4.0 / 9.0),
    mode(6, Shear, "c_x^2 + c_y^2 - 2 c_z^2", 4.0 / 3.0),
    mode(7, Shear, "c_x c_y", 1.0 / 9.0),
    mode(8, Shear, "c_x c_z", 1.0 / 9.0),
    mode(9, Shear, "c_y c_z", 1.0 / 9.0),
    mode(10, OddGhost, "(3 c^2 - 5) c_x", 2.0 / 3.0),
    mode(11, OddGhost, "(3 c^2 - 5) c_y", 2.0 / 3.0),
    mode(12, OddGhost, "(3 c^2 - 5) c_z", 2.0 / 3.0),
    mode(13, OddGhost, "(c_y^2 - c_z^2) c_x", 2.0 / 9.0),
    mode(14, OddGhost, "(c_x^2 - c_z^2) c_y", 2.0 / 9.0),
    mode(15, OddGhost, "(c_x^2 - c_y^2) c_z", 2.0 / 9.0),
    mode(16, EvenGhost, "3 c^4 - 6 c^2 + 1", 2.0),
    mode(17, EvenGhost, "(2 c^2 - 3)(c_x^2 - c_y^2)", 4.0 / 9.0),
    mode(18, EvenGhost, "(2 c^2 - 3)(c_x^2 + c_y^2 - 2 c_z^2)", 4.0 / 3.0),
];

/// D3Q18 keeps every D3Q19 polynomial but the c^4 ghost (slot 16), with bulk `c^2 - 3/2`;
/// under the weights `A_q = 3/2 w_q` every norm is 3/2 of D3Q19's, the bulk's is 1/4.
const Q18_MODES: [Mode; 18] = {
    let mut m = [mode(0, Mass, "1", 1.0); 18];
    let mut k = 1;
    while k < 18 {
        let src = Q19_MODES[if k < 16 { k } else { k + 1 }];
        m[k] = mode(src.slot, src.group, src.name, src.norm * 1.5);
        k += 1;
    }
    m[4] = mode(4, Bulk, "c^2 - 3/2", 0.25);
    m
};

impl sealed::Kernel for D3Q18 {
    #[inline(never)]
    fn step(pops: &mut Store, even: bool, noise: Noise, input: &StepInput, at: Block, planes: &mut [PlaneSummary]) {
        stream_collide::step_store::<D3Q18>(pops, even, noise, input, at, planes)
    }
    #[inline(always)]
    fn to_modes<R: Real>(f: &[R; SLOTS]) -> [R; SLOTS] {
        to_modes::<R, false>(f, -0.5, 0.5)
    }
    #[inline(always)]
    fn from_modes<R: Real, const GHOSTS: bool>(m: &[R; SLOTS], f: &mut [R; SLOTS]) {
        from_modes::<R, false, GHOSTS>(m, f, &Q18_INV_NORMS, -0.5, 0.5, &[0.0, 1.0 / 12.0, 1.0 / 24.0])
    }
}

impl sealed::Kernel for D3Q19 {
    #[inline(never)]
    fn step(pops: &mut Store, even: bool, noise: Noise, input: &StepInput, at: Block, planes: &mut [PlaneSummary]) {
        stream_collide::step_store::<D3Q19>(pops, even, noise, input, at, planes)
    }
    #[inline(always)]
    fn to_modes<R: Real>(f: &[R; SLOTS]) -> [R; SLOTS] {
        to_modes::<R, true>(f, 0.0, 1.0)
    }
    #[inline(always)]
    fn from_modes<R: Real, const GHOSTS: bool>(m: &[R; SLOTS], f: &mut [R; SLOTS]) {
        from_modes::<R, true, GHOSTS>(m, f, &Q19_INV_NORMS, 0.0, 1.0, &[1.0 / 3.0, 1.0 / 18.0, 1.0 / 36.0])
    }
}

const fn inv_norms<const N: usize>(modes: &[Mode; N]) -> [f64; SLOTS] {
    let mut inv = [0.0; SLOTS];
    let mut k = 0;
    while k < N {
        inv[modes[k].slot] = 1.0 / modes[k].norm;
        k += 1;
    }
    inv
}
const Q18_INV_NORMS: [f64; SLOTS] = inv_norms(&Q18_MODES);
const Q19_INV_NORMS: [f64; SLOTS] = inv_norms(&Q19_MODES);

impl Lattice for D3Q18 {
    const Q: usize = 18;
    const NAME: &'static str = "D3Q18";
    const VELOCITIES: &'static [[i32; 3]] = &Q18_VELOCITIES;
    const OPPOSITE: &'static [usize] = &Q18_OPPOSITE;
    const WEIGHTS: &'static [f64] = &Q18_WEIGHTS;
    const CS2: f64 = 0.5;
    const COEFFICIENTS: &'static [EquilibriumCoefficients] = &[
        EquilibriumCoefficients { shell: 1, a: 1.0 / 12.0, b: 1.0 / 6.0, c: -0.25, d: 0.25 },
        EquilibriumCoefficients { shell: 2, a: 1.0 / 24.0, b: 1.0 / 12.0, c: 0.0, d: 0.125 },
    ];
    const MODES: &'static [Mode] = &Q18_MODES;
    type Populations = [f64; 18];
}

impl Lattice for D3Q19 {
    const Q: usize = 19;
    const NAME: &'static str = "D3Q19";
    const VELOCITIES: &'static [[i32; 3]] = &Q19_VELOCITIES;
    const OPPOSITE: &'static [usize] = &Q19_OPPOSITE;
    const WEIGHTS: &'static [f64] = &Q19_WEIGHTS;
    const CS2: f64 = 1.0 / 3.0;
    const COEFFICIENTS: &'static [EquilibriumCoefficients] = &[
        EquilibriumCoefficients { shell: 0, a: 1.0 / 3.0, b: 1.0, c: -0.5, d: 1.5 },
        EquilibriumCoefficients { shell: 1, a: 1.0 / 18.0, b: 1.0 / 6.0, c: -1.0 / 12.0, d: 0.25 },
        EquilibriumCoefficients { shell: 2, a: 1.0 / 36.0, b: 1.0 / 12.0, c: -1.0 / 24.0, d: 0.125 },
    ];
    const MODES: &'static [Mode] = &Q19_MODES;
    type Populations = [f64; 19];
}
