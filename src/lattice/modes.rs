//! The moment (mode) basis in which the collision is diagonal.
//!
//! Mode `k` is `m_k = sum_i e_k(c_i) n_i` with the polynomials of `docs/theory.md`
//! section 2 (the D3Q19 rows are Duenweg, Schiller & Ladd 2007 in ESPResSo's integer
//! normalisation). They are orthogonal under the weights `w_i`: `sum_i w_i e_k e_l = b_k delta_kl`,
//! so `n_i = w_i sum_k e_k(c_i) m_k / b_k`. Every lattice uses the same 19 slots; D3Q18 has no
//! slot 16 (the `c^4` ghost needs a third speed shell).

use super::SLOTS;
use super::storage::Real;

/// What a mode is, physically: conserved, hydrodynamic stress, or kinetic ("ghost").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeGroup {
    /// Density (conserved).
    Mass,
    /// Momentum density (conserved).
    Momentum,
    /// Trace of the stress: relaxes with the bulk eigenvalue.
    Bulk,
    /// Traceless stress: relaxes with the shear eigenvalue of AD98 eq. 3.
    Shear,
    /// Kinetic mode odd in `c` (a third moment).
    OddGhost,
    /// Kinetic mode even in `c` (a fourth moment).
    EvenGhost,
}

/// One row of the mode basis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// Slot in the shared 19-slot numbering (the same on both lattices).
    pub slot: usize,
    /// Which eigenvalue relaxes it.
    pub group: ModeGroup,
    /// The polynomial `e_k(c)`, in words.
    pub name: &'static str,
    /// Its norm `b_k = sum_i w_i e_k(c_i)^2`.
    pub norm: f64,
}

/// The basis polynomial of `slot` at velocity `c`, on a lattice with sound speed squared `cs2`
/// (which sets the bulk row `c^2 - 3 c_s^2`). A reference for tests and users; the kernel uses
/// the factorised transforms below.
pub fn polynomial(slot: usize, c: [i32; 3], cs2: f64) -> f64 {
    let [x, y, z] = c.map(f64::from);
    let c2 = x * x + y * y + z * z;
    match slot {
        0 => 1.0,
        1 => x,
        2 => y,
        3 => z,
        4 => c2 - 3.0 * cs2,
        5 => x * x - y * y,
        6 => x * x + y * y - 2.0 * z * z,
        7 => x * y,
        8 => x * z,
        9 => y * z,
        10 => (3.0 * c2 - 5.0) * x,
        11 => (3.0 * c2 - 5.0) * y,
        12 => (3.0 * c2 - 5.0) * z,
        13 => (y * y - z * z) * x,
        14 => (x * x - z * z) * y,
        15 => (x * x - y * y) * z,
        16 => 3.0 * c2 * c2 - 6.0 * c2 + 1.0,
        17 => (2.0 * c2 - 3.0) * (x * x - y * y),
        18 => (2.0 * c2 - 3.0) * (x * x + y * y - 2.0 * z * z),
        _ => panic!("mode slot {slot} does not exist (0..=18)"),
    }
}

/// Populations -> modes, factorised over opposite pairs: even rows use pair sums, odd rows pair
/// differences. `REST` adds the rest population at index 0; `e4q1`, `e4q2` are the bulk row on
/// the two moving shells (`c^2 - 3 c_s^2`). Slot 16 is zero without a rest population.
#[inline(always)]
pub(crate) fn to_modes<R: Real, const REST: bool>(f: &[R; SLOTS], e4q1: f64, e4q2: f64) -> [R; SLOTS] {
    let s = REST as usize;
    let pair = |p: usize| (f[s + 2 * p] + f[s + 2 * p + 1], f[s + 2 * p] - f[s + 2 * p + 1]);
    let (sx, dx) = pair(0);
    let (sy, dy) = pair(1);
    let (sz, dz) = pair(2);
    let (sa, da) = pair(3); // (1,1,0)
    let (sb, db) = pair(4); // (1,-1,0)
    let (sc, dc) = pair(5); // (1,0,1)
    let (sd, dd) = pair(6); // (1,0,-1)
    let (se, de) = pair(7); // (0,1,1)
    let (sf, df) = pair(8); // (0,1,-1)
    let two = R::of(2.0);
    let q1 = sx + sy + sz;
    let ab = sa + sb;
    let cdef = sc + sd + se + sf;
    let q2 = ab + cdef;
    let xy_split = sc + sd - se - sf;
    let planar = two * ab - cdef;
    let jx = dx + da + db + dc + dd;
    let jy = dy + da - db + de + df;
    let jz = dz + dc - dd + de - df;
    let zero = R::of(0.0);
    let (m0, m4, m16) = if REST {
        let f0 = f[0];
        (f0 + q1 + q2, q2 - f0, f0 - two * q1 + q2)
    } else {
        (q1 + q2, R::of(e4q1) * q1 + R::of(e4q2) * q2, zero)
    };
    let three = R::of(3.0);
    [
        m0,
        jx,
        jy,
        jz,
        m4,
        sx - sy + xy_split,
        sx + sy - two * sz + planar,
        sa - sb,
        sc - sd,
        se - sf,
        jx - three * dx,
        jy - three * dy,
        jz - three * dz,
        da + db - dc - dd,
        da - db - de - df,
        dc - dd - de + df,
        m16,
        sy - sx + xy_split,
        two * sz - sx - sy + planar,
    ]
}

/// Modes -> populations, `n_i = w_i sum_k e_k(c_i) m_k / b_k`, factorised like [`to_modes`].
/// `inv_norm[k] = 1 / b_k` (zero for an absent slot), `w = [rest, shell 1, shell 2]`.
///
/// `GHOSTS = false` takes the ghost slots 10..=18 as zero (a collision that projects them out
/// and draws no noise for them): their 9 scalings and 38 adds are skipped. Every ghost term
/// comes last in its sum, so with ghosts the sums are the same operations in the same order.
#[inline(always)]
pub(crate) fn from_modes<R: Real, const REST: bool, const GHOSTS: bool>(
    m: &[R; SLOTS],
    f: &mut [R; SLOTS],
    inv_norm: &[f64; SLOTS],
    e4q1: f64,
    e4q2: f64,
    w: &[f64; 3],
) {
    let kept = if GHOSTS { SLOTS } else { 10 };
    let mut mm = [R::default(); SLOTS];
    for k in 0..kept {
        mm[k] = m[k] * R::of(inv_norm[k]);
    }
    // `a + b` and `a - b` for a ghost term `b`: `a` alone when the ghosts are zero.
    let gadd = |a: R, b: R| if GHOSTS { a + b } else { a };
    let gsub = |a: R, b: R| if GHOSTS { a - b } else { a };
    let two = R::of(2.0);
    let base1 = gsub(mm[0] + R::of(e4q1) * mm[4], two * mm[16]);
    let base2 = gadd(mm[0] + R::of(e4q2) * mm[4], mm[16]);
    let ex = gsub(gsub(base1 + mm[5] + mm[6], mm[17]), mm[18]);
    let ey = gsub(gadd(base1 - mm[5] + mm[6], mm[17]), mm[18]);
    let ez = gadd(base1 - two * mm[6], two * mm[18]);
    let eab = gadd(base2 + two * mm[6], two * mm[18]);
    let ecd = gsub(gadd(base2 + mm[5] - mm[6], mm[17]), mm[18]);
    let eef = gsub(gsub(base2 - mm[5] - mm[6], mm[17]), mm[18]);
    let ox = gsub(mm[1], two * mm[10]);
    let oy = gsub(mm[2], two * mm[11]);
    let oz = gsub(mm[3], two * mm[12]);
    let xy = mm[10] + mm[11];
    let xyd = mm[10] - mm[11];
    let oa = gadd(gadd(gadd(mm[1] + mm[2], xy), mm[13]), mm[14]);
    let ob = gsub(gadd(gadd(mm[1] - mm[2], xyd), mm[13]), mm[14]);
    let oc = gadd(gsub(gadd(gadd(mm[1] + mm[3], mm[10]), mm[12]), mm[13]), mm[15]);
    let od = gsub(gsub(gsub(gadd(mm[1] - mm[3], mm[10]), mm[12]), mm[13]), mm[15]);
    let oe = gsub(gsub(gadd(gadd(mm[2] + mm[3], mm[11]), mm[12]), mm[14]), mm[15]);
    let of = gadd(gsub(gsub(gadd(mm[2] - mm[3], mm[11]), mm[12]), mm[14]), mm[15]);
    let s = REST as usize;
    if REST {
        f[0] = R::of(w[0]) * gadd(mm[0] - mm[4], mm[16]);
    }
    let (w1, w2) = (R::of(w[1]), R::of(w[2]));
    let mut put = |p: usize, w: R, e: R, o: R| {
        f[s + 2 * p] = w * (e + o);
        f[s + 2 * p + 1] = w * (e - o);
    };
    put(0, w1, ex, ox);
    put(1, w1, ey, oy);
    put(2, w1, ez, oz);
    put(3, w2, eab + mm[7], oa);
    put(4, w2, eab - mm[7], ob);
    put(5, w2, ecd + mm[8], oc);
    put(6, w2, ecd - mm[8], od);
    put(7, w2, eef + mm[9], oe);
    put(8, w2, eef - mm[9], of);
}
