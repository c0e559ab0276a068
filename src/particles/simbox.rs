//! The periodic simulation box.

use nalgebra::Vector3;

use crate::error::{Result, check_positive};

/// A rectangular periodic box `[0, L_x) x [0, L_y) x [0, L_z)`.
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
}

impl SimBox {
    /// A box with edges `length` (each finite and > 0).
    pub fn new(length: [f64; 3]) -> Result<Self> {
        for l in length {
            check_positive("box length", l)?;
        }
        Ok(SimBox { length })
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

    /// `x` folded into the box, and the image counts `n` with `x = folded + n L`. The folded
    /// coordinates are strictly inside `[0, L)` even when `x` rounds onto an edge (`-1e-17`).
    pub fn wrap(&self, x: Vector3<f64>) -> (Vector3<f64>, [i32; 3]) {
        let mut out = x;
        let mut image = [0; 3];
        for a in 0..3 {
            let l = self.length[a];
            let mut n = (x[a] / l).floor();
            let mut y = x[a] - n * l;
            if y >= l {
                y -= l;
                n += 1.0;
            }
            if y < 0.0 {
                y = 0.0;
            }
            out[a] = y;
            image[a] = n as i32;
        }
        (out, image)
    }

    /// The minimum-image separation `a - b`.
    #[inline]
    pub fn minimum_image(&self, a: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
        let mut d = a - b;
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
}
