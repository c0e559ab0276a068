//! Counter-based random numbers: every noise value is a pure function of
//! (seed, step, global id, stream), so results do not depend on the thread count or on the
//! order of the loops, and a restart needs only the step counter.
//!
//! The generator is Philox4x32-10 (Salmon et al., SC'11), the one ESPResSo and lbmpy use.
//! Noise is drawn as uniform variates with mean exactly zero and unit variance: for
//! Langevin-type noise only the first two moments matter (Duenweg & Paul 1991).

/// The 64-bit FNV-1a hash over 64-bit words taken byte by byte: the state fingerprints
/// ([`crate::lattice::Fluid::fingerprint`], [`crate::particles::Particles::fingerprint`]), not a
/// random stream.
pub(crate) struct Fnv(pub(crate) u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    /// Mixes in `word`.
    pub(crate) fn add(&mut self, word: u64) {
        for b in word.to_le_bytes() {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

/// Which consumer a random number belongs to; part of the counter, so streams never overlap.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stream {
    /// Thermal noise of the fluid's non-conserved modes (key: global cell id).
    FluidModes,
    /// Langevin thermostat of beads without a fluid (key: bead id).
    Beads,
    /// Random force of the fluctuation-dissipation-correct coupling, AD98 eq. 17 (key: bead id).
    Coupling,
    /// One of 256 streams for a user's coupling or thermostat: never the same numbers as the
    /// library's streams or another user stream, for any key and counter.
    User(u8),
}

impl Stream {
    /// The stream's bits in the counter's second word: its number in bits 8-15, and bit 31 set
    /// for the user streams (blocks stay below 2^15, bits 16-30).
    #[inline(always)]
    fn bits(self) -> u32 {
        match self {
            Stream::FluidModes => 0,
            Stream::Beads => 1 << 8,
            Stream::Coupling => 2 << 8,
            Stream::User(k) => (1 << 31) | ((k as u32) << 8),
        }
    }
}

/// The Philox4x32-10 block function: 128-bit counter, 64-bit key, 128 random bits out.
#[inline(always)]
pub fn philox4x32(ctr: [u32; 4], key: [u32; 2]) -> [u32; 4] {
    const M0: u64 = 0xD251_1F53;
    const M1: u64 = 0xCD9E_8D57;
    const W0: u32 = 0x9E37_79B9;
    const W1: u32 = 0xBB67_AE85;
    #[inline(always)]
    fn round(c: [u32; 4], k: [u32; 2]) -> [u32; 4] {
        let p0 = M0 * c[0] as u64;
        let p1 = M1 * c[2] as u64;
        [(p1 >> 32) as u32 ^ c[1] ^ k[0], p1 as u32, (p0 >> 32) as u32 ^ c[3] ^ k[1], p0 as u32]
    }
    #[inline(always)]
    fn bump(k: [u32; 2]) -> [u32; 2] {
        [k[0].wrapping_add(W0), k[1].wrapping_add(W1)]
    }
    // Ten rounds, written out so that the compiler vectorises the caller's loop over cells.
    let k1 = bump(key);
    let k2 = bump(k1);
    let k3 = bump(k2);
    let k4 = bump(k3);
    let k5 = bump(k4);
    let k6 = bump(k5);
    let k7 = bump(k6);
    let k8 = bump(k7);
    let k9 = bump(k8);
    let c = round(round(round(round(round(ctr, key), k1), k2), k3), k4);
    round(round(round(round(round(c, k5), k6), k7), k8), k9)
}

/// The key for a given seed.
#[inline(always)]
pub fn key(seed: u64) -> [u32; 2] {
    [seed as u32, (seed >> 32) as u32]
}

/// Four values for (`stream`, `block`, `id`, `step`): block `b < 2^15` of the id's draw this step (`id < 2^40`).
#[inline(always)]
pub fn block(key: [u32; 2], stream: Stream, block: u32, id: u64, step: u64) -> [u32; 4] {
    debug_assert!(id < 1 << 40 && block < 1 << 15);
    #[cfg(debug_assertions)]
    count_blocks(1);
    unchecked_block(key, stream, block, id, step)
}

/// [`block`] without its range check and count, for loops over cells that the compiler
/// vectorises: a branch or a thread-local access per block keeps it from doing so (which made
/// the noise kernel up to 2.6x slower in the test build). The caller checks the range and counts
/// once per batch.
#[inline(always)]
pub(crate) fn unchecked_block(key: [u32; 2], stream: Stream, block: u32, id: u64, step: u64) -> [u32; 4] {
    let hi = ((id >> 32) as u32) | stream.bits() | (block << 16);
    philox4x32([id as u32, hi, step as u32, (step >> 32) as u32], key)
}

#[cfg(debug_assertions)]
thread_local! {
    static BLOCKS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// Philox blocks drawn on the calling thread so far by lbmd's noise (the fluid, the coupling,
/// the thermostat), counted in builds with debug assertions only (the tests): they assert that
/// a scene without noise draws no random number.
#[cfg(debug_assertions)]
#[doc(hidden)]
pub fn blocks_drawn_on_this_thread() -> u64 {
    BLOCKS.with(|b| b.get())
}

/// Adds `n` drawn blocks to the calling thread's count.
#[cfg(debug_assertions)]
#[inline]
pub(crate) fn count_blocks(n: u64) {
    BLOCKS.with(|b| b.set(b.get() + n));
}

/// Uniform on (-sqrt(3), sqrt(3)), symmetric about zero (so the mean over the 2^32 values is
/// exactly zero) with unit variance (to 2^-64): `(2 x - (2^32 - 1)) sqrt(3) / 2^32`, formed as
/// `(k + 1/2) 2 sqrt(3) / 2^32` with the signed `k = x - 2^31` (exact in f64, and a
/// signed 32-bit conversion, which AVX2 vectorises; a 64-bit one it does not).
#[inline(always)]
pub fn unit_uniform(x: u32) -> f64 {
    const SCALE: f64 = 2.0 * 1.732_050_807_568_877_2 / 4_294_967_296.0; // 2 sqrt(3) / 2^32
    ((x ^ 0x8000_0000) as i32 as f64 + 0.5) * SCALE
}

/// Two standard normal variates from two uniform words (Box-Muller): `sqrt(-2 ln u1)` times the
/// cosine and the sine of `2 pi u2`, with `u1, u2` in (0, 1) (never 0, so the logarithm is finite).
#[inline]
pub fn gaussian_pair(x1: u32, x2: u32) -> (f64, f64) {
    let open = |x: u32| (x as f64 + 0.5) / 4_294_967_296.0;
    let r = (-2.0 * open(x1).ln()).sqrt();
    let (s, c) = (2.0 * std::f64::consts::PI * open(x2)).sin_cos();
    (r * c, r * s)
}

/// Three standard normal variates (Box-Muller on two Philox blocks) for `id` at `counter`.
#[inline]
pub fn gaussians3(key: [u32; 2], stream: Stream, id: u64, counter: u64) -> [f64; 3] {
    let a = block(key, stream, 0, id, counter);
    let b = block(key, stream, 1, id, counter);
    let (g0, g1) = gaussian_pair(a[0], a[1]);
    let (g2, _) = gaussian_pair(b[0], b[1]);
    [g0, g1, g2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn philox_known_answers() {
        // Random123's kat_vectors for philox4x32_10.
        assert_eq!(philox4x32([0; 4], [0; 2]), [0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8]);
        assert_eq!(philox4x32([u32::MAX; 4], [u32::MAX; 2]), [0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd]);
        assert_eq!(
            philox4x32([0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344], [0xa4093822, 0x299f31d0]),
            [0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1]
        );
    }

    #[test]
    fn uniform_has_zero_mean_unit_variance() {
        assert_eq!(unit_uniform(0) + unit_uniform(u32::MAX), 0.0);
        // The signed-conversion form is the plain one, `(2 x - (2^32 - 1)) sqrt(3) / 2^32`, bit for bit.
        for x in (0..=u32::MAX).step_by(65_521).chain([1, 0x7FFF_FFFF, 0x8000_0000, u32::MAX]) {
            let plain = (2 * x as i64 - 0xFFFF_FFFF) as f64 * (3f64.sqrt() / 4_294_967_296.0);
            assert_eq!(unit_uniform(x).to_bits(), plain.to_bits(), "{x}");
        }
        let k = key(42);
        let (mut s, mut s2, n) = (0.0, 0.0, 200_000u64);
        for i in 0..n / 4 {
            for x in block(k, Stream::FluidModes, 0, i, 7) {
                let u = unit_uniform(x);
                s += u;
                s2 += u * u;
            }
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        // Standard errors: 1/sqrt(n) for the mean, sqrt(0.8/n) for the variance of a uniform.
        assert!(mean.abs() < 4.0 / (n as f64).sqrt(), "mean {mean}");
        assert!((var - 1.0).abs() < 4.0 * (0.8 / n as f64).sqrt(), "var {var}");
    }

    #[test]
    fn gaussian_pairs_have_normal_moments() {
        let k = key(42);
        let (mut s, mut s2, mut s4, n) = (0.0, 0.0, 0.0, 200_000u64);
        for i in 0..n / 4 {
            let r = block(k, Stream::FluidModes, 0, i, 7);
            let (a, b) = gaussian_pair(r[0], r[1]);
            let (c, d) = gaussian_pair(r[2], r[3]);
            for g in [a, b, c, d] {
                (s, s2, s4) = (s + g, s2 + g * g, s4 + g.powi(4));
            }
        }
        let n = n as f64;
        let (mean, var, kurt) = (s / n, s2 / n, s4 / n / (s2 / n).powi(2) - 3.0);
        // Standard errors of a normal sample: 1/sqrt(n), sqrt(2/n), sqrt(24/n).
        assert!(mean.abs() < 4.0 / n.sqrt(), "mean {mean}");
        assert!((var - 1.0).abs() < 4.0 * (2.0 / n).sqrt(), "var {var}");
        assert!(kurt.abs() < 4.0 * (24.0 / n).sqrt(), "excess kurtosis {kurt}");
    }

    /// Seeds are keys, not counter offsets: a bead's random force with seed 1 is uncorrelated
    /// with seed 2's at every shift of the step. (ESPResSo 4.2's LB coupling takes its seed as
    /// the start of its counter, so its runs with seeds `s` and `s + 1` share their random forces,
    /// one MD step apart: docs/validation.md 8.5.)
    #[test]
    fn neighbouring_seeds_are_independent_at_every_step_shift() {
        let n = 20_000u64;
        let force = |seed: u64, step: u64| gaussians3(key(seed), Stream::Coupling, 0, step)[0];
        let first: Vec<f64> = (0..n).map(|t| force(1, t)).collect();
        for shift in 0..4 {
            let r: f64 = first.iter().zip(shift..).map(|(a, t)| a * force(2, t)).sum::<f64>() / n as f64;
            // The standard error of the correlation of independent unit normals is 1/sqrt(n).
            assert!(r.abs() < 4.0 / (n as f64).sqrt(), "shift {shift}: correlation {r}");
        }
    }
}
