//! The fused stream-and-collide step on one population array, in place (the AA pattern of
//! Bailey et al. 2009).
//!
//! Populations are stored as `pops[q * n_cells + cell]`, `cell = x + nx (y + ny z)`.
//! Two alternating steps keep one array and touch each value once per step (no write-allocate
//! traffic, half the memory of a two-array pull scheme):
//! - **even** step: read the populations of a node, collide, write each result into the slot
//!   of its *opposite* at the same node (purely local);
//! - **odd** step: at node `x` read population `q` from slot `opp(q)` at `x - c_q` (the result of
//!   the even step that streams into `x`), collide, write result `q` into slot `q` at `x + c_q`.
//!
//! After an odd step the array holds the plain streamed populations; after an even step the
//! streamed population `q` of node `x` sits in slot `opp(q)` at `x - c_q` ([`source`]). Node `x`
//! reads and writes the same set of locations in either step, and these sets are disjoint
//! between nodes: planes can run in parallel without races.

use super::Lattice;
use super::collision::{Relaxation, collide};
use super::lanes::{Lanes, Num};
use crate::rng::{self, Stream};

/// SIMD width in cells along x (eight doubles fill one AVX-512 register).
const W: usize = 8;

/// Everything one step needs besides the populations.
pub(crate) struct StepInput<'a> {
    pub size: [usize; 3],
    pub relax: &'a Relaxation,
    pub key: [u32; 2],
    pub step: u64,
    /// Force density components (x, y, z), each `n_cells` long; `None` when there is none.
    pub force: Option<[&'a [f64]; 3]>,
}

/// Where the streamed population `q` of node `cell` is stored (phase-aware).
#[inline]
pub(crate) fn source<L: Lattice>(size: [usize; 3], cell: usize, q: usize, after_even: bool) -> usize {
    let n = size[0] * size[1] * size[2];
    if !after_even {
        return q * n + cell;
    }
    let c = L::VELOCITIES[q];
    L::OPPOSITE[q] * n + shift(size, cell, [-c[0], -c[1], -c[2]])
}

/// The cell at `cell + d` with periodic wrap, `|d_a| <= 1`.
#[inline]
fn shift(size: [usize; 3], cell: usize, d: [i32; 3]) -> usize {
    let [nx, ny, _] = size;
    let (x, y, z) = (cell % nx, (cell / nx) % ny, cell / (nx * ny));
    let x = wrap(x, d[0], nx);
    let y = wrap(y, d[1], ny);
    let z = wrap(z, d[2], size[2]);
    x + nx * (y + ny * z)
}

#[inline(always)]
fn wrap(x: usize, d: i32, n: usize) -> usize {
    let v = x as isize + d as isize;
    if v < 0 {
        (v + n as isize) as usize
    } else if v >= n as isize {
        (v - n as isize) as usize
    } else {
        v as usize
    }
}

/// The population array shared between the plane tasks.
#[derive(Clone, Copy)]
struct Shared(*mut f64);
// SAFETY: every node reads and writes only its own set of locations (see the module docs), and
// these sets are disjoint, so tasks working on different planes never touch the same element.
unsafe impl Send for Shared {}
unsafe impl Sync for Shared {}

/// What a step learns about each plane on the way: its pre-collision mass (summed in a fixed
/// order, so it is identical for any thread count) and its smallest node density.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct PlaneSummary {
    pub mass: f64,
    pub min_density: f64,
}

impl PlaneSummary {
    #[inline(always)]
    fn add<T: Num>(&mut self, rho: T) {
        self.mass += rho.sum_lanes();
        self.min_density = self.min_density.min(rho.min_lane());
    }
    fn new() -> Self {
        PlaneSummary { mass: 0.0, min_density: f64::INFINITY }
    }
}

/// One step over all planes; `planes[z]` receives the summary of plane `z`.
pub(crate) fn step<L: Lattice>(pops: &mut [f64], even: bool, noise: u8, input: &StepInput, plane_mass: &mut [PlaneSummary]) {
    match (noise, input.force.is_some()) {
        (0, false) => run::<L, 0, false>(pops, even, input, plane_mass),
        (0, true) => run::<L, 0, true>(pops, even, input, plane_mass),
        (1, false) => run::<L, 1, false>(pops, even, input, plane_mass),
        (1, true) => run::<L, 1, true>(pops, even, input, plane_mass),
        (_, false) => run::<L, 2, false>(pops, even, input, plane_mass),
        (_, true) => run::<L, 2, true>(pops, even, input, plane_mass),
    }
}

fn run<L: Lattice, const NOISE: u8, const FORCE: bool>(
    pops: &mut [f64],
    even: bool,
    input: &StepInput,
    plane_mass: &mut [PlaneSummary],
) {
    let [nx, ny, nz] = input.size;
    assert_eq!(pops.len(), L::Q * nx * ny * nz);
    assert_eq!(plane_mass.len(), nz);
    let shared = Shared(pops.as_mut_ptr());
    let plane = |z: usize| {
        let sh = shared;
        if even {
            even_plane::<L, NOISE, FORCE>(sh, z, input)
        } else {
            odd_plane::<L, NOISE, FORCE>(sh, z, input)
        }
    };
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        plane_mass.par_iter_mut().enumerate().for_each(|(z, m)| *m = plane(z));
    }
    #[cfg(not(feature = "parallel"))]
    for (z, m) in plane_mass.iter_mut().enumerate() {
        *m = plane(z);
    }
}

/// Unit variates for the cells `cell0 .. cell0 + T::LANES`: 4 per Philox block.
#[inline(always)]
fn variates<T: Num, const NOISE: u8>(input: &StepInput, cell0: usize) -> [T; 16] {
    let blocks = if NOISE == 1 { 2 } else { 4 };
    let mut u = [[0.0f64; W]; 16];
    for l in 0..T::LANES {
        for b in 0..blocks {
            let r = rng::block(input.key, Stream::FluidModes, b as u32, (cell0 + l) as u64, input.step);
            for j in 0..4 {
                u[4 * b + j][l] = rng::unit_uniform(r[j]);
            }
        }
    }
    std::array::from_fn(|k| T::load(&u[k]))
}

/// Collides the cells `cell0 ..` whose populations are already in `f`.
#[inline(always)]
fn collide_cells<L: Lattice, T: Num, const NOISE: u8, const FORCE: bool>(
    f: &mut [T; 19],
    cell0: usize,
    input: &StepInput,
) -> T {
    let zero = T::splat(0.0);
    let force = match input.force {
        Some(fd) if FORCE => [T::load(&fd[0][cell0..]), T::load(&fd[1][cell0..]), T::load(&fd[2][cell0..])],
        _ => [zero; 3],
    };
    let rnd = if NOISE > 0 { variates::<T, NOISE>(input, cell0) } else { [zero; 16] };
    collide::<L, T, NOISE, FORCE>(f, force, &rnd, input.relax)
}

fn even_plane<L: Lattice, const NOISE: u8, const FORCE: bool>(sh: Shared, z: usize, input: &StepInput) -> PlaneSummary {
    let [nx, ny, nz] = input.size;
    let n = nx * ny * nz;
    let (start, end) = (z * nx * ny, (z + 1) * nx * ny);
    let chunk = |cell0: usize| -> Lanes<W> {
        let mut f = [Lanes::<W>::splat(0.0); 19];
        for (q, fq) in f.iter_mut().enumerate().take(L::Q) {
            // SAFETY: cells cell0..cell0+W of this plane belong to this task (module docs).
            *fq = Lanes::load(unsafe { std::slice::from_raw_parts(sh.0.add(q * n + cell0), W) });
        }
        let rho = collide_cells::<L, Lanes<W>, NOISE, FORCE>(&mut f, cell0, input);
        for (q, fq) in f.iter().enumerate().take(L::Q) {
            let dst = L::OPPOSITE[q] * n + cell0;
            for l in 0..W {
                // SAFETY: as above.
                unsafe { *sh.0.add(dst + l) = fq.0[l] };
            }
        }
        rho
    };
    let single = |cell: usize| -> f64 {
        let mut f = [0.0f64; 19];
        for (q, fq) in f.iter_mut().enumerate().take(L::Q) {
            // SAFETY: as above.
            *fq = unsafe { *sh.0.add(q * n + cell) };
        }
        let rho = collide_cells::<L, f64, NOISE, FORCE>(&mut f, cell, input);
        for (q, fq) in f.iter().enumerate().take(L::Q) {
            // SAFETY: as above.
            unsafe { *sh.0.add(L::OPPOSITE[q] * n + cell) = *fq };
        }
        rho
    };
    let mut sum = PlaneSummary::new();
    let mut cell = start;
    while cell + W <= end {
        sum.add(chunk(cell));
        cell += W;
    }
    while cell < end {
        sum.add(single(cell));
        cell += 1;
    }
    sum
}

fn odd_plane<L: Lattice, const NOISE: u8, const FORCE: bool>(sh: Shared, z: usize, input: &StepInput) -> PlaneSummary {
    let [nx, ny, nz] = input.size;
    let n = nx * ny * nz;
    let mut sum = PlaneSummary::new();
    for y in 0..ny {
        // Row starts of the source (x - c) and destination (x + c) rows of every velocity.
        let mut src = [0usize; 19];
        let mut dst = [0usize; 19];
        for q in 0..L::Q {
            let c = L::VELOCITIES[q];
            let row = |dy: i32, dz: i32| (wrap(y, dy, ny) + ny * wrap(z, dz, nz)) * nx;
            src[q] = L::OPPOSITE[q] * n + row(-c[1], -c[2]);
            dst[q] = q * n + row(c[1], c[2]);
        }
        let cell_row = (y + ny * z) * nx;
        // Chunk at x0 with T::LANES cells; `contiguous` when no lane wraps around in x.
        let chunk = |x0: usize, contiguous: bool, f: &mut [Lanes<W>; 19]| -> Lanes<W> {
            for q in 0..L::Q {
                let cx = L::VELOCITIES[q][0];
                f[q] = if contiguous {
                    let s = (src[q] as isize + x0 as isize - cx as isize) as usize;
                    // SAFETY: node-disjoint access, module docs.
                    Lanes::load(unsafe { std::slice::from_raw_parts(sh.0.add(s), W) })
                } else {
                    // SAFETY: as above.
                    Lanes::from_fn(|l| unsafe { *sh.0.add(src[q] + wrap(x0 + l, -cx, nx)) })
                };
            }
            let rho = collide_cells::<L, Lanes<W>, NOISE, FORCE>(f, cell_row + x0, input);
            for q in 0..L::Q {
                let cx = L::VELOCITIES[q][0];
                for l in 0..W {
                    let d = if contiguous {
                        (dst[q] as isize + (x0 + l) as isize + cx as isize) as usize
                    } else {
                        dst[q] + wrap(x0 + l, cx, nx)
                    };
                    // SAFETY: as above.
                    unsafe { *sh.0.add(d) = f[q].0[l] };
                }
            }
            rho
        };
        let single = |x: usize| -> f64 {
            let mut f = [0.0f64; 19];
            for q in 0..L::Q {
                let cx = L::VELOCITIES[q][0];
                // SAFETY: as above.
                f[q] = unsafe { *sh.0.add(src[q] + wrap(x, -cx, nx)) };
            }
            let rho = collide_cells::<L, f64, NOISE, FORCE>(&mut f, cell_row + x, input);
            for q in 0..L::Q {
                let cx = L::VELOCITIES[q][0];
                // SAFETY: as above.
                unsafe { *sh.0.add(dst[q] + wrap(x, cx, nx)) = f[q] };
            }
            rho
        };
        let mut f = [Lanes::<W>::splat(0.0); 19];
        let mut x = 0;
        while x + W <= nx {
            sum.add(chunk(x, x >= 1 && x + W < nx, &mut f));
            x += W;
        }
        while x < nx {
            sum.add(single(x));
            x += 1;
        }
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::{D3Q18, D3Q19};

    /// Streaming is a permutation: after an even step, the map (cell, q) -> storage location is
    /// a bijection, for odd and even sizes and sizes of one.
    fn stream_is_permutation<L: Lattice>() {
        for size in [[1, 1, 1], [3, 1, 2], [4, 5, 3], [9, 2, 1]] {
            let n: usize = size.iter().product();
            let mut seen = vec![false; L::Q * n];
            for cell in 0..n {
                for q in 0..L::Q {
                    let s = source::<L>(size, cell, q, true);
                    assert!(!seen[s], "{} {size:?}: location {s} reached twice", L::NAME);
                    seen[s] = true;
                }
            }
            assert!(seen.iter().all(|&s| s));
        }
    }

    #[test]
    fn streaming_is_a_permutation() {
        stream_is_permutation::<D3Q18>();
        stream_is_permutation::<D3Q19>();
    }
}
