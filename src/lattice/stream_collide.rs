//! The fused stream-and-collide step on one population array, in place: the AA pattern, whose
//! storage rule is [`super::layout`].
//!
//! Populations are stored as f64 or as f32 deviations from the rest state ([`Real`]), and
//! collided in the precision they are stored in. Node `x` reads and writes the same set of
//! locations in either step, and these sets are disjoint between nodes: planes can run in
//! parallel without races.

use std::sync::OnceLock;

use super::collision::{Relaxation, collide};
use super::layout::{read, write};
use super::storage::{Real, Store};
use super::{Lattice, Noise};
use super::{SLOTS, VARIATES};
use crate::domain::Domain;
use crate::rng::{self, Stream};

/// Cells per chunk along x: each chunk's collision is one loop over its cells that the
/// compiler vectorises (eight doubles fill an AVX-512 register).
const W: usize = 8;

/// How far ahead (8 cache lines) the kernel asks for the next lines of each of its 18-19
/// streams: the hardware prefetchers alone leave the loads waiting (docs/performance.md,
/// "Thresholds and constants, measured").
const PREFETCH_BYTES: usize = 512;

/// Everything one step needs besides the populations (`pub` only to appear in the sealed
/// kernel trait; this module is private).
pub struct StepInput<'a> {
    /// The nodes: their arrays' grid and global ids.
    pub(crate) domain: &'a Domain,
    pub(crate) relax: &'a Relaxation,
    pub(crate) key: [u32; 2],
    pub(crate) step: u64,
    /// Gaussian variates instead of uniform ones ([`super::Variates`]).
    pub(crate) gaussian: bool,
    /// The density `rho_0` of the rest state that centred storage subtracts ([`Real`]).
    pub(crate) rest_density: f64,
    /// Force density components (x, y, z), each `n_nodes` long; `None` when there is none.
    pub(crate) force: Option<[&'a [f64]; 3]>,
    /// Which blocks of [`FORCE_BLOCK`] cells carry a force: the others run the unforced kernel.
    pub(crate) forced_blocks: &'a [bool],
    /// The kernel variant to run ([`crate::execution::Execution::simd`]).
    pub(crate) simd: Simd,
}

/// Cells per flag of the force field (`cell / FORCE_BLOCK`): a bead's force makes the kernel
/// take its forced branch for the chunks of its 8 nodes (4-8 blocks), not for whole planes.
pub(crate) const FORCE_BLOCK: usize = W;

impl StepInput<'_> {
    /// Whether any of the `cells` cells from `cell0` carries a force (a chunk spans at most two
    /// blocks).
    #[inline(always)]
    fn forced(&self, cell0: usize, cells: usize) -> bool {
        self.forced_blocks[cell0 / FORCE_BLOCK] || self.forced_blocks[(cell0 + cells - 1) / FORCE_BLOCK]
    }
    /// Whether plane `z` of `plane` cells has a forced block.
    fn plane_forced(&self, z: usize, plane: usize) -> bool {
        self.force.is_some()
            && self.forced_blocks[z * plane / FORCE_BLOCK..=((z + 1) * plane - 1) / FORCE_BLOCK].contains(&true)
    }
}

/// Asks the cache for the line holding `base[i]` (a hint: it never faults, for any `i`).
#[inline(always)]
pub(crate) fn prefetch<T>(base: *const T, i: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        // SAFETY: a prefetch is a hint; it does not dereference the address.
        unsafe { _mm_prefetch::<_MM_HINT_T0>(base.wrapping_add(i) as *const i8) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (base, i);
}

/// The population array shared between the plane tasks.
#[derive(Clone, Copy)]
struct Shared<T>(*mut T);
// SAFETY: every node reads and writes only its own set of locations (see the module docs), and
// these sets are disjoint, so tasks working on different planes never touch the same element.
// The tasks move values of `T` between threads, as `&mut [T]` split across threads would:
// sound for `T: Send` only.
unsafe impl<T: Send> Send for Shared<T> {}
unsafe impl<T: Send> Sync for Shared<T> {}

impl<T: Real> Shared<T> {
    /// How far ahead [`Shared::prefetch`] is asked for, in values.
    const PREFETCH: usize = PREFETCH_BYTES / std::mem::size_of::<T>();

    /// `W` consecutive values from `i` as one vector load.
    ///
    /// # Safety
    /// `i + W` must be in bounds and no other task may write these values (module docs).
    #[inline(always)]
    unsafe fn load(self, i: usize) -> [T; W] {
        unsafe { self.0.add(i).cast::<[T; W]>().read_unaligned() }
    }
    /// `W` consecutive values at `i` as one vector store. Safety as [`Shared::load`].
    #[inline(always)]
    unsafe fn store(self, i: usize, v: [T; W]) {
        unsafe { self.0.add(i).cast::<[T; W]>().write_unaligned(v) }
    }
    /// Asks the cache for the line holding element `i` (a hint: never faults, any `i`).
    #[inline(always)]
    fn prefetch(self, i: usize) {
        prefetch(self.0, i);
    }
    /// One value. Safety as [`Shared::load`].
    #[inline(always)]
    unsafe fn get(self, i: usize) -> T {
        unsafe { *self.0.add(i) }
    }
    /// One value. Safety as [`Shared::load`].
    #[inline(always)]
    unsafe fn set(self, i: usize, v: T) {
        unsafe { *self.0.add(i) = v }
    }
}

/// What a step learns about each plane on the way: its pre-collision mass (summed in a fixed
/// order, so it is identical for any thread count) and its smallest node density.
#[derive(Debug, Clone, Copy)]
pub struct PlaneSummary {
    pub(crate) mass: f64,
    pub(crate) min_density: f64,
}

impl Default for PlaneSummary {
    /// Nothing seen yet.
    fn default() -> Self {
        PlaneSummary { mass: 0.0, min_density: f64::INFINITY }
    }
}

impl PlaneSummary {
    /// Adds what a step saw in more rows of the plane.
    fn add(&mut self, more: PlaneSummary) {
        self.mass += more.mass;
        self.min_density = self.min_density.min(more.min_density);
    }
}

/// Per-lane running sums of a plane (independent lanes keep the adds off one dependency chain).
struct Accumulator {
    mass: [f64; W],
    min: [f64; W],
}

impl Accumulator {
    fn new() -> Self {
        Accumulator { mass: [0.0; W], min: [f64::INFINITY; W] }
    }
    #[inline(always)]
    fn add<R: Real, const LANES: usize>(&mut self, rho: &[R; LANES]) {
        for l in 0..LANES {
            let rho = rho[l].to_f64();
            self.mass[l] += rho;
            self.min[l] = self.min[l].min(rho);
        }
    }
    fn finish(self) -> PlaneSummary {
        PlaneSummary {
            mass: self.mass.iter().sum(),
            min_density: self.min.iter().copied().fold(f64::INFINITY, f64::min),
        }
    }
}

/// One step of `pops`, in the precision they are stored in: the body of
/// [`super::sealed::Kernel::step`], so that every kernel variant is compiled once, in this crate.
pub(crate) fn step_store<L: Lattice>(
    pops: &mut Store,
    even: bool,
    noise: Noise,
    input: &StepInput,
    at: Block,
    planes: &mut [PlaneSummary],
) {
    match pops {
        Store::F64(pops) => step::<L, f64>(pops, even, noise, input, at, planes),
        Store::F32(pops) => step::<L, f32>(pops, even, noise, input, at, planes),
    }
}

/// The part of the arrays a call of the kernel steps: the rows `rows` (y) of the planes
/// `z0 ..` (as many as it is given summaries for). `pub` only to appear in the sealed kernel
/// trait, as [`StepInput`].
#[derive(Debug, Clone)]
pub struct Block {
    pub(crate) z0: usize,
    pub(crate) rows: std::ops::Range<usize>,
}

/// One step of the rows `at.rows` of the planes `at.z0 .. at.z0 + planes.len()` of the arrays;
/// `planes[k]` adds the summary of those rows of plane `at.z0 + k`.
fn step<L: Lattice, T: Real>(
    pops: &mut [T],
    even: bool,
    noise: Noise,
    input: &StepInput,
    at: Block,
    planes: &mut [PlaneSummary],
) {
    // The kernel's `NOISE` (a const generic, so an integer): 0 none, 1 stress, 2 all modes.
    match noise {
        Noise::None => run::<L, T, 0>(pops, even, input, at, planes),
        Noise::Stress => run::<L, T, 1>(pops, even, input, at, planes),
        Noise::AllModes => run::<L, T, 2>(pops, even, input, at, planes),
    }
}

/// The planes `z0 ..`, each with the forced kernel only if it carries a force, and that kernel
/// takes its forced branch only for the chunks that do (one bead forces the few chunks around
/// it, not the whole lattice).
fn run<L: Lattice, T: Real, const NOISE: u8>(
    pops: &mut [T],
    even: bool,
    input: &StepInput,
    at: Block,
    planes: &mut [PlaneSummary],
) {
    assert_eq!(pops.len(), L::Q * input.domain.len());
    let grid = input.domain.grid();
    assert!(at.z0 + planes.len() <= grid.size()[2] && at.rows.end <= grid.size()[1]);
    let shared = Shared(pops.as_mut_ptr());
    let isa = input.simd;
    let rows = &at.rows;
    let plane = |z: usize| {
        let sh = shared;
        if input.plane_forced(z, grid.stride()[2]) {
            isa.plane::<L, T, NOISE, true>(even, sh, z, rows.clone(), input)
        } else {
            isa.plane::<L, T, NOISE, false>(even, sh, z, rows.clone(), input)
        }
    };
    #[cfg(feature = "parallel")]
    if crate::parallel::worth_it(planes.len() * rows.len() * grid.stride()[1], MIN_PARALLEL_NODES) {
        use rayon::prelude::*;
        planes.par_iter_mut().enumerate().for_each(|(k, m)| m.add(plane(at.z0 + k)));
        return;
    }
    for (k, m) in planes.iter_mut().enumerate() {
        m.add(plane(at.z0 + k));
    }
}

/// The instruction sets the LB kernel is compiled for, picked at run time ([`Simd::best`],
/// [`crate::execution::Execution::with_simd`]): a crate that depends on lbmd builds it for the baseline x86-64 (SSE2) unless it
/// asks for more, and the kernel's 8-lane loops and the Philox generator's 64-bit multiplies want
/// AVX-512 or AVX2. Every variant does the same arithmetic in the same order (Rust never fuses
/// `a * b + c` on its own), so the results are bit-identical.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Simd {
    /// AVX-512 F/DQ/VL/BW with AVX2, FMA and BMI2, 512-bit vectors.
    Avx512,
    /// AVX2 with FMA and BMI2.
    Avx2,
    /// What the crate was compiled for (SSE2 in a plain build of a dependent crate).
    Baseline,
}

/// The best variant this CPU runs, detected once: the crate's one process-wide state.
static BEST: OnceLock<Simd> = OnceLock::new();

impl Simd {
    /// Every variant, fastest first.
    pub const ALL: [Simd; 3] = [Simd::Avx512, Simd::Avx2, Simd::Baseline];

    /// The fastest variant this CPU runs (detected once per process).
    ///
    /// ```
    /// assert!(lbmd::lattice::Simd::best().available());
    /// ```
    pub fn best() -> Simd {
        *BEST.get_or_init(|| Simd::ALL.into_iter().find(|s| s.available()).unwrap_or(Simd::Baseline))
    }

    /// Whether this CPU runs the variant.
    pub fn available(self) -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::is_x86_feature_detected as has;
            let avx2 = has!("avx2") && has!("fma") && has!("bmi2");
            match self {
                Simd::Avx512 => avx2 && has!("avx512f") && has!("avx512dq") && has!("avx512vl") && has!("avx512bw"),
                Simd::Avx2 => avx2,
                Simd::Baseline => true,
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            self == Simd::Baseline
        }
    }

    /// One plane of the even or odd step with this variant.
    #[inline]
    fn plane<L: Lattice, T: Real, const NOISE: u8, const FORCE: bool>(
        self,
        even: bool,
        sh: Shared<T>,
        z: usize,
        rows: std::ops::Range<usize>,
        input: &StepInput,
    ) -> PlaneSummary {
        // Checked and counted here, once per plane, not per chunk: in the test build a check
        // and a thread-local count per chunk cost a fifth of the thermal step in small boxes.
        #[cfg(debug_assertions)]
        if NOISE > 0 && !rows.is_empty() {
            let [_, row, plane] = input.domain.grid().stride();
            debug_assert!(input.domain.global_id(z * plane + rows.end * row - 1) < 1 << 40, "node ids below 2^40");
            rng::count_blocks((noise_blocks(NOISE) * rows.len() * row) as u64);
        }
        match self {
            // SAFETY: `Simd::best` and `Execution::with_simd` choose only a variant this CPU runs.
            #[cfg(target_arch = "x86_64")]
            Simd::Avx512 => unsafe { plane_avx512::<L, T, NOISE, FORCE>(even, sh, z, rows, input) },
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2 => unsafe { plane_avx2::<L, T, NOISE, FORCE>(even, sh, z, rows, input) },
            _ => plane_baseline::<L, T, NOISE, FORCE>(even, sh, z, rows, input),
        }
    }
}

/// Rows of a plane of the even ([`even_plane`]) or odd ([`odd_plane`]) step as a function of its own,
/// with the attributes given: the plane kernels are inlined into it, so they are compiled with
/// its target features.
macro_rules! plane_variant {
    ($(#[$attr:meta])* $name:ident) => {
        $(#[$attr])*
        fn $name<L: Lattice, T: Real, const NOISE: u8, const FORCE: bool>(
            even: bool,
            sh: Shared<T>,
            z: usize,
            rows: std::ops::Range<usize>,
            input: &StepInput,
        ) -> PlaneSummary {
            if even {
                even_plane::<L, T, NOISE, FORCE>(sh, z, rows, input)
            } else {
                odd_plane::<L, T, NOISE, FORCE>(sh, z, rows, input)
            }
        }
    };
}

plane_variant!(
    /// Compiled for the crate's own target features.
    plane_baseline
);
plane_variant!(
    /// Compiled with AVX2 + FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma,bmi2")]
    plane_avx2
);
plane_variant!(
    /// Compiled with AVX-512.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx512bw,avx2,fma,bmi2")]
    plane_avx512
);

/// Smaller boxes step on the calling thread: handing a step of a few hundred nodes to the thread
/// pool costs more than it saves; the line is between 8^3 and 16^3 (docs/performance.md,
/// "Thresholds and constants, measured").
#[cfg(feature = "parallel")]
const MIN_PARALLEL_NODES: usize = 2048;

/// Philox blocks per node and step of the noise kind `NOISE` (1: stress, 2: all modes).
const fn noise_blocks(noise: u8) -> usize {
    if noise == 1 { 2 } else { 4 }
}

/// Unit variates for the non-conserved modes of the cells `cell0 .. cell0 + LANES`, as
/// `u[k][lane]`: 4 per Philox block, 2 blocks for the stress modes, 4 for all modes.
#[inline(always)]
fn variates<R: Real, const NOISE: u8, const LANES: usize>(input: &StepInput, cell0: usize) -> [[R; W]; VARIATES] {
    if input.gaussian {
        return gaussian_variates::<R, NOISE, LANES>(input, cell0);
    }
    draw::<R, NOISE, LANES>(input, cell0, |r| r.map(rng::unit_uniform))
}

/// The Gaussian variates of [`variates`] (Box-Muller on the same words), out of line: its
/// transcendental functions cost far more than the call, and the uniform loop stays small.
#[inline(never)]
fn gaussian_variates<R: Real, const NOISE: u8, const LANES: usize>(
    input: &StepInput,
    cell0: usize,
) -> [[R; W]; VARIATES] {
    draw::<R, NOISE, LANES>(input, cell0, |r| {
        let (g0, g1) = rng::gaussian_pair(r[0], r[1]);
        let (g2, g3) = rng::gaussian_pair(r[2], r[3]);
        [g0, g1, g2, g3]
    })
}

/// The Philox blocks of the cells `cell0 ..`, each turned into four unit variates by `unit`
/// (in f64, then rounded to `R`).
#[inline(always)]
fn draw<R: Real, const NOISE: u8, const LANES: usize>(
    input: &StepInput,
    cell0: usize,
    unit: impl Fn([u32; 4]) -> [f64; 4],
) -> [[R; W]; VARIATES] {
    let mut u = [[R::default(); W]; VARIATES];
    // The chunk's nodes are consecutive in the whole box too (a process owns whole x rows, and
    // its rows of a plane are consecutive there); their
    // ids are below 2^40 and the blocks counted, once per plane ([`Simd::plane`]).
    let id0 = input.domain.global_id(cell0);
    for b in 0..noise_blocks(NOISE) {
        for l in 0..LANES {
            // `wrapping_add` never wraps here (checked per plane); unlike `+` it carries no
            // overflow check per lane, which would keep the loop scalar in the test build.
            let id = id0.wrapping_add(l as u64);
            let v = unit(rng::unchecked_block(input.key, Stream::FluidModes, b as u32, id, input.step));
            for j in 0..4 {
                u[4 * b + j][l] = R::of(v[j]);
            }
        }
    }
    u
}

/// Collides the first `LANES` cells of a chunk, `cell0 ..`, whose populations are in
/// `f[q][lane]`, with their force if `FORCE` (a plane with a force) and any of them has one.
/// Returns the pre-collision densities.
#[inline(always)]
fn collide_chunk<L: Lattice, R: Real, const NOISE: u8, const FORCE: bool, const LANES: usize>(
    f: &mut [[R; W]; SLOTS],
    cell0: usize,
    input: &StepInput,
) -> [R; LANES] {
    match (FORCE && input.forced(cell0, LANES), input.relax.ghosts_vanish::<R, NOISE>()) {
        (true, false) => collide_cells::<L, R, NOISE, true, true, LANES>(f, cell0, input),
        (true, true) => collide_cells::<L, R, NOISE, true, false, LANES>(f, cell0, input),
        (false, false) => collide_cells::<L, R, NOISE, false, true, LANES>(f, cell0, input),
        (false, true) => collide_cells::<L, R, NOISE, false, false, LANES>(f, cell0, input),
    }
}

/// [`collide_chunk`] with the force (`FORCE`) or without, with the ghosts or without them
/// (`GHOSTS`, [`collide`]): one flat loop over the cells, vectorised by the compiler.
#[inline(always)]
fn collide_cells<L: Lattice, R: Real, const NOISE: u8, const FORCE: bool, const GHOSTS: bool, const LANES: usize>(
    f: &mut [[R; W]; SLOTS],
    cell0: usize,
    input: &StepInput,
) -> [R; LANES] {
    let zero = [R::default(); LANES];
    let (fx, fy, fz) = match input.force {
        Some(fd) if FORCE => {
            let part = |a: usize| -> [R; LANES] {
                let cells: &[f64; LANES] = fd[a][cell0..cell0 + LANES].try_into().expect("LANES cells");
                cells.map(R::of)
            };
            (part(0), part(1), part(2))
        }
        _ => (zero, zero, zero),
    };
    let u = if NOISE > 0 { variates::<R, NOISE, LANES>(input, cell0) } else { [[R::default(); W]; VARIATES] };
    let rest_density = R::of(input.rest_density);
    let mut rho = zero;
    for l in 0..LANES {
        let mut p = [R::default(); SLOTS];
        for q in 0..L::Q {
            p[q] = f[q][l];
        }
        let rnd: [R; VARIATES] = std::array::from_fn(|k| u[k][l]);
        rho[l] = collide::<L, R, NOISE, FORCE, GHOSTS>(&mut p, [fx[l], fy[l], fz[l]], &rnd, input.relax, rest_density);
        for q in 0..L::Q {
            f[q][l] = p[q];
        }
    }
    rho
}

#[inline(always)]
fn even_plane<L: Lattice, T: Real, const NOISE: u8, const FORCE: bool>(
    sh: Shared<T>,
    z: usize,
    rows: std::ops::Range<usize>,
    input: &StepInput,
) -> PlaneSummary {
    let grid = *input.domain.grid();
    let n = grid.len();
    let [_, row, plane] = grid.stride();
    let (start, end) = (z * plane + rows.start * row, z * plane + rows.end * row);
    // The even step is local (its offsets are zero, layout test): node x reads plane
    // `from(q)` and writes plane `to(q)`, both at x, so a chunk may run across rows.
    let from = |q: usize| read::<L>(q, true).0 * n;
    let to = |q: usize| write::<L>(q, true).0 * n;
    let mut sum = Accumulator::new();
    let mut f = [[T::default(); W]; SLOTS];
    let mut cell = start;
    // SAFETY (all accesses): cells of this plane belong to this task (module docs), in bounds.
    while cell + W <= end {
        for q in 0..L::Q {
            sh.prefetch(from(q) + cell + Shared::<T>::PREFETCH);
            f[q] = unsafe { sh.load(from(q) + cell) };
        }
        sum.add(&collide_chunk::<L, T, NOISE, FORCE, W>(&mut f, cell, input));
        for q in 0..L::Q {
            unsafe { sh.store(to(q) + cell, f[q]) };
        }
        cell += W;
    }
    while cell < end {
        for q in 0..L::Q {
            f[q][0] = unsafe { sh.get(from(q) + cell) };
        }
        sum.add(&collide_chunk::<L, T, NOISE, FORCE, 1>(&mut f, cell, input));
        for q in 0..L::Q {
            unsafe { sh.set(to(q) + cell, f[q][0]) };
        }
        cell += 1;
    }
    sum.finish()
}

#[inline(always)]
fn odd_plane<L: Lattice, T: Real, const NOISE: u8, const FORCE: bool>(
    sh: Shared<T>,
    z: usize,
    rows: std::ops::Range<usize>,
    input: &StepInput,
) -> PlaneSummary {
    let grid = *input.domain.grid();
    let n = grid.len();
    let nx = grid.size()[0];
    // The x offsets of where node x reads (x - c_q) and writes (x + c_q) population q.
    let from_x = |q: usize| read::<L>(q, false).1[0] as isize;
    let to_x = |q: usize| write::<L>(q, false).1[0] as isize;
    let mut sum = Accumulator::new();
    let mut f = [[T::default(); W]; SLOTS];
    for y in rows {
        // Row starts of the source and destination rows of every velocity.
        let row =
            |d: [i32; 3]| grid.index([0, grid.step_axis(1, y, d[1] as isize), grid.step_axis(2, z, d[2] as isize)]);
        let mut src = [0usize; SLOTS];
        let mut dst = [0usize; SLOTS];
        for q in 0..L::Q {
            let ((from, d_from), (to, d_to)) = (read::<L>(q, false), write::<L>(q, false));
            src[q] = from * n + row(d_from);
            dst[q] = to * n + row(d_to);
        }
        let cell_row = grid.index([0, y, z]);
        // SAFETY (all accesses): node-disjoint (module docs); in bounds because the
        // contiguous chunks have 1 <= x and x + W < nx, and all others wrap.
        let mut x = 0;
        while x + W <= nx {
            if x >= 1 && x + W < nx {
                for q in 0..L::Q {
                    sh.prefetch(src[q] + x + Shared::<T>::PREFETCH);
                    f[q] = unsafe { sh.load((src[q] + x).wrapping_add_signed(from_x(q))) };
                }
                sum.add(&collide_chunk::<L, T, NOISE, FORCE, W>(&mut f, cell_row + x, input));
                for q in 0..L::Q {
                    unsafe { sh.store((dst[q] + x).wrapping_add_signed(to_x(q)), f[q]) };
                }
            } else {
                // A chunk at a periodic x edge: `xs[1 + d][l]` is x + l + d, wrapped.
                let xs: [[usize; W]; 3] =
                    std::array::from_fn(|d| std::array::from_fn(|l| grid.step_axis(0, x + l, d as isize - 1)));
                for q in 0..L::Q {
                    let from = &xs[(1 + from_x(q)) as usize];
                    f[q] = std::array::from_fn(|l| unsafe { sh.get(src[q] + from[l]) });
                }
                sum.add(&collide_chunk::<L, T, NOISE, FORCE, W>(&mut f, cell_row + x, input));
                for q in 0..L::Q {
                    let to = &xs[(1 + to_x(q)) as usize];
                    for l in 0..W {
                        unsafe { sh.set(dst[q] + to[l], f[q][l]) };
                    }
                }
            }
            x += W;
        }
        while x < nx {
            for q in 0..L::Q {
                f[q][0] = unsafe { sh.get(src[q] + grid.step_axis(0, x, from_x(q))) };
            }
            sum.add(&collide_chunk::<L, T, NOISE, FORCE, 1>(&mut f, cell_row + x, input));
            for q in 0..L::Q {
                unsafe { sh.set(dst[q] + grid.step_axis(0, x, to_x(q)), f[q][0]) };
            }
            x += 1;
        }
    }
    sum.finish()
}
