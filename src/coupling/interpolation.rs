//! Trilinear weights of the 8 lattice nodes around a point (AD98 section 2.3: "linear
//! interpolation of the u values from the nearest neighbor grid points").

/// The 8 nodes around `r` (lattice units: nodes at integer coordinates of a periodic grid of
/// `size` nodes) with weights `w_n = prod_a (1 - |r_a - x_{n,a}|)`, which sum to one. `r` must be
/// folded into `[0, size)`; a coordinate that rounds onto the upper edge is treated as 0.
///
/// ```
/// use lbmd::coupling::trilinear;
/// let w = trilinear([4, 4, 4], [0.25, 3.5, 0.0]);
/// assert!((w.iter().map(|(_, w)| w).sum::<f64>() - 1.0).abs() < 1e-15);
/// assert!(w.iter().any(|&(cell, _)| cell == 3 * 4)); // the node (0, 3, 0)
/// ```
#[inline]
pub fn trilinear(size: [usize; 3], r: [f64; 3]) -> [(usize, f64); 8] {
    let mut lo = [0usize; 3];
    let mut frac = [0.0f64; 3];
    for a in 0..3 {
        let f = r[a].floor();
        let i = (f as isize).rem_euclid(size[a] as isize) as usize;
        lo[a] = i;
        frac[a] = (r[a] - f).clamp(0.0, 1.0);
    }
    let hi: [usize; 3] = std::array::from_fn(|a| if lo[a] + 1 == size[a] { 0 } else { lo[a] + 1 });
    let [nx, ny, _] = size;
    std::array::from_fn(|k| {
        let pick = [k & 1, (k >> 1) & 1, (k >> 2) & 1];
        let mut w = 1.0;
        let mut c = [0usize; 3];
        for a in 0..3 {
            if pick[a] == 1 {
                w *= frac[a];
                c[a] = hi[a];
            } else {
                w *= 1.0 - frac[a];
                c[a] = lo[a];
            }
        }
        (c[0] + nx * (c[1] + ny * c[2]), w)
    })
}
