//! A number type for the collision kernel: either one `f64` (edge cells) or a fixed-width
//! array of lanes (cells along x) whose element-wise loops the compiler turns into SIMD.
//! The collision is written once, generic over [`Num`].

use std::ops::{Add, Div, Mul, Neg, Sub};

/// What the collision needs of a number: arithmetic, a broadcast and a square root.
pub trait Num:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// How many cells one value holds.
    const LANES: usize;
    /// The same `x` in every lane.
    fn splat(x: f64) -> Self;
    /// Lane `l` from `f(l)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// Lane `l`.
    fn lane(self, l: usize) -> f64;
    /// Element-wise square root.
    fn sqrt(self) -> Self;
    /// Smallest lane.
    fn min_lane(self) -> f64 {
        (0..Self::LANES).fold(f64::INFINITY, |m, l| m.min(self.lane(l)))
    }
    /// Loads `LANES` consecutive values.
    #[inline(always)]
    fn load(src: &[f64]) -> Self {
        Self::from_fn(|l| src[l])
    }
    /// Sum over lanes, in lane order.
    #[inline(always)]
    fn sum_lanes(self) -> f64 {
        (0..Self::LANES).fold(0.0, |s, l| s + self.lane(l))
    }
}

impl Num for f64 {
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
}

/// `W` cells side by side.
#[derive(Clone, Copy, Debug)]
#[repr(align(64))]
pub struct Lanes<const W: usize>(pub [f64; W]);

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const W: usize> $tr for Lanes<W> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                let mut r = self.0;
                for l in 0..W {
                    r[l] = r[l] $op o.0[l];
                }
                Lanes(r)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<const W: usize> Neg for Lanes<W> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Lanes(self.0.map(|x| -x))
    }
}

impl<const W: usize> Num for Lanes<W> {
    const LANES: usize = W;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Lanes([x; W])
    }
    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Lanes(std::array::from_fn(f))
    }
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        self.0[l]
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Lanes(self.0.map(f64::sqrt))
    }
    #[inline(always)]
    fn load(src: &[f64]) -> Self {
        Lanes(src[..W].try_into().expect("W values"))
    }
}
