//! The periodic simulation box, plain or sheared by Lees-Edwards images.

use nalgebra::Vector3;

use crate::error::{Result, check_positive};
use crate::lees_edwards::LeesEdwards;

/// A rectangular periodic box `[0, L_x) x [0, L_y) x [0, L_z)`, optionally sheared by
/// Lees-Edwards images ([`SimBox::with_lees_edwards`]: the image one edge up along the normal
/// axis displaced by the offset along the shear axis and moving with its velocity).
///
/// ```
/// use lbmd::particles::SimBox;
/// use nalgebra::Vector3;
/// let b = SimBox::new([10.0, 10.0, 10.0]).unwrap();
/// let (x, image) = b.wrap(Vector3::new(-1e-17, 10.0, 25.0));
/// assert!(x.iter().all(|&c| (0.0..10.0).contains(&c)));
/// assert_eq!(image, [0, 1, 2]); // -1e-17 + 10 rounds to 10: folded to 0, image 0
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SimBox {
    length: [f64; 3],
    /// The Lees-Edwards images and where their time law stands.
    #[cfg_attr(feature = "serde", serde(default))]
    sheared: Option<Sheared>,
}

/// The images of a sheared box at the time of the last [`SimBox::set_time`] (scene units).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
struct Sheared {
    le: LeesEdwards,
    /// The offset, folded into `[0, L_shear)`.
    offset: f64,
    /// The whole shear edges in the offset: `le.offset(t) = offset + edges L_shear`.
    edges: i32,
    velocity: f64,
}

impl SimBox {
    /// A box with edges `length` (each finite and > 0).
    pub fn new(length: [f64; 3]) -> Result<Self> {
        for l in length {
            check_positive("box length", l)?;
        }
        Ok(SimBox { length, sheared: None })
    }

    /// The same box sheared by Lees-Edwards images (scene units: the offset a length, its time
    /// law in the scene's time; [`crate::lees_edwards`]), at time 0. A bead leaving through the
    /// top face along the normal re-enters at the bottom shifted by `-offset` along the shear
    /// axis and slower by `velocity`; the minimum image of a pair across the face includes the
    /// shift; [`crate::particles::Particles::unwrapped`] stays continuous (the images' offset is
    /// added per image crossed). Refused as [`LeesEdwards::validate`] refuses.
    pub fn with_lees_edwards(self, le: LeesEdwards) -> Result<Self> {
        le.validate()?;
        let mut b = SimBox { sheared: Some(Sheared { le, offset: 0.0, edges: 0, velocity: 0.0 }), ..self };
        b.set_time(0.0);
        Ok(b)
    }

    /// Its Lees-Edwards images, if sheared.
    pub fn lees_edwards(&self) -> Option<&LeesEdwards> {
        self.sheared.as_ref().map(|s| &s.le)
    }

    /// Moves a sheared box's images to time `t` (the integrator does it before each drift); no
    /// effect on a plain box.
    pub fn set_time(&mut self, t: f64) {
        let length = self.length;
        if let Some(s) = self.sheared.as_mut() {
            let (whole, l) = (s.le.offset(t), length[s.le.shear]);
            s.offset = whole.rem_euclid(l);
            s.edges = ((whole - s.offset) / l).round() as i32;
            s.velocity = s.le.velocity(t);
        }
    }

    /// The whole offset of the image above at the box's time (not folded), if sheared: what
    /// [`crate::particles::Particles::unwrapped`] adds per image crossed along the normal.
    pub fn whole_offset(&self) -> Option<f64> {
        self.sheared.as_ref().map(|s| s.offset + s.edges as f64 * self.length[s.le.shear])
    }

    /// The images' `(normal axis, shear axis, offset, velocity)` at the box's time, if sheared
    /// (the offset folded into the shear edge).
    #[inline]
    pub fn shear_state(&self) -> Option<(usize, usize, f64, f64)> {
        self.sheared.as_ref().map(|s| (s.le.normal, s.le.shear, s.offset, s.velocity))
    }

    /// A cube of edge `l`.
    pub fn cubic(l: f64) -> Result<Self> {
        SimBox::new([l; 3])
    }

    /// Edge lengths.
    pub fn length(&self) -> [f64; 3] {
        self.length
    }

    /// Volume.
    pub fn volume(&self) -> f64 {
        self.length.iter().product()
    }

    /// `x` folded into the box, and the image counts `n` with `x = folded + n L` (sheared: plus
    /// `n_normal` times the whole offset along the shear axis, [`SimBox::whole_offset`]). The folded coordinates are strictly inside
    /// `[0, L)` even when `x` rounds onto an edge (`-1e-17`).
    pub fn wrap(&self, x: Vector3<f64>) -> (Vector3<f64>, [i32; 3]) {
        let mut out = x;
        let mut image = [0; 3];
        let sheared = self.sheared.as_ref().map(|sh| (sh.le.normal, sh.le.shear, sh.offset, sh.edges));
        if let Some((n, s, offset, _)) = sheared {
            // The normal first: each image crossed along it shifts the point along the shear
            // axis by the offset (its folded part here, its whole edges in the image count).
            let (y, k) = self.fold(n, x[n]);
            (out[n], image[n]) = (y, k);
            out[s] -= k as f64 * offset;
        }
        for a in (0..3).filter(|&a| sheared.is_none_or(|(n, ..)| a != n)) {
            (out[a], image[a]) = self.fold(a, out[a]);
        }
        if let Some((n, s, _, edges)) = sheared {
            image[s] -= image[n] * edges;
        }
        (out, image)
    }

    /// Coordinate `x` along axis `a` folded into `[0, L_a)`, and the edges crossed.
    fn fold(&self, a: usize, x: f64) -> (f64, i32) {
        let l = self.length[a];
        let mut n = (x / l).floor();
        let mut y = x - n * l;
        if y >= l {
            y -= l;
            n += 1.0;
        }
        if y < 0.0 {
            y = 0.0;
        }
        (y, n as i32)
    }

    /// The minimum-image separation `a - b` (sheared: the image across the normal shifted by the
    /// offset along the shear axis).
    #[inline]
    pub fn minimum_image(&self, a: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
        let mut d = a - b;
        if let Some((n, s, offset, _)) = self.shear_state() {
            let k = (d[n] / self.length[n]).round();
            d[n] -= k * self.length[n];
            d[s] -= k * offset;
        }
        for k in 0..3 {
            let l = self.length[k];
            d[k] -= l * (d[k] / l).round();
        }
        d
    }

    /// [`SimBox::minimum_image`] of two positions inside the box (`|a - b| < L` per axis, as
    /// for folded positions): one compare and select per axis instead of a division and a
    /// rounding, the hot loops' version. The same result but where `a - b` is within an ulp
    /// of half an edge, where either image is as near.
    #[inline(always)]
    pub(crate) fn minimum_image_in_box(&self, a: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
        let mut d = a - b;
        if let Some((n, s, offset, _)) = self.shear_state() {
            return self.sheared_image(d, n, s, offset);
        }
        for k in 0..3 {
            let l = self.length[k];
            debug_assert!(d[k].abs() < l, "minimum_image_in_box of positions outside the box");
            if d[k] >= 0.5 * l {
                d[k] -= l;
            } else if d[k] <= -0.5 * l {
                d[k] += l;
            }
        }
        d
    }

    /// The minimum image of the difference `d` of two folded positions in a sheared box: across
    /// the normal first, with the offset, then the other axes.
    #[inline]
    fn sheared_image(&self, mut d: Vector3<f64>, n: usize, s: usize, offset: f64) -> Vector3<f64> {
        let l = self.length;
        if d[n] >= 0.5 * l[n] {
            d[n] -= l[n];
            d[s] -= offset;
        } else if d[n] <= -0.5 * l[n] {
            d[n] += l[n];
            d[s] += offset;
        }
        for k in (0..3).filter(|&k| k != n) {
            d[k] -= l[k] * (d[k] / l[k]).round();
        }
        d
    }
}
