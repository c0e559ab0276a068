//! How a fluid stores its populations, and in which precision its step computes: f64, or f32
//! holding each population's deviation from the rest state `w_i rho_0` (half the memory traffic
//! and twice the values per vector; docs/performance.md).

use std::borrow::Cow;

/// The storage precision of the populations ([`super::FluidParams::with_precision`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Precision {
    /// Every population as an f64.
    #[default]
    F64,
    /// Every population as the f32 deviation `n_i - w_i rho_0` from the rest state at the mean
    /// density, so its 24 bits resolve the flow and the fluctuations rather than the rest
    /// mass (relative round-off 6e-8 of the deviation per operation; docs/accuracy-cost.md).
    /// The step computes in f32 too; mass and momentum are conserved to that round-off, not to
    /// f64's.
    F32,
}

impl Precision {
    /// Bytes of one stored population.
    pub fn bytes(self) -> usize {
        match self {
            Precision::F64 => 8,
            Precision::F32 => 4,
        }
    }
    /// Its machine epsilon, the relative rounding of a stored population.
    pub fn epsilon(self) -> f64 {
        match self {
            Precision::F64 => f64::EPSILON,
            Precision::F32 => f32::EPSILON as f64,
        }
    }
    /// "f64" or "f32".
    pub fn name(self) -> &'static str {
        match self {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
        }
    }
}

impl std::fmt::Display for Precision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// From its [`Precision::name`]:
///
/// ```
/// use lbmd::lattice::Precision;
/// assert_eq!("f32".parse::<Precision>().unwrap(), Precision::F32);
/// assert!("f16".parse::<Precision>().is_err());
/// ```
impl std::str::FromStr for Precision {
    type Err = crate::error::Error;
    fn from_str(s: &str) -> crate::error::Result<Self> {
        match s {
            "f64" => Ok(Precision::F64),
            "f32" => Ok(Precision::F32),
            _ => Err(crate::error::Error::invalid("precision", s, "f64 or f32")),
        }
    }
}

/// The number type the kernel stores and computes in (sealed: its module is private): f64 holds the populations themselves,
/// f32 their deviations `n_i - w_i rho_0` from the rest state (lbmpy's "zero-centred" storage),
/// so the mode transforms and the collision act on deviations and f32's 24 bits resolve the flow
/// and the fluctuations, not the rest mass.
pub trait Real:
    Copy
    + Default
    + Send
    + Sync
    + 'static
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Div<Output = Self>
    + std::ops::AddAssign
    + std::ops::MulAssign
{
    /// Whether a stored value is the deviation from the rest value `w_i rho_0`.
    const CENTRED: bool;
    /// `x` rounded to this type.
    fn of(x: f64) -> Self;
    fn to_f64(self) -> f64;
    fn sqrt(self) -> Self;
}

impl Real for f64 {
    const CENTRED: bool = false;
    #[inline(always)]
    fn of(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
}

impl Real for f32 {
    const CENTRED: bool = true;
    #[inline(always)]
    fn of(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
}

/// A stored value `v` of a population of rest value `rest`, in f64.
#[inline(always)]
pub(crate) fn load<R: Real>(v: R, rest: f64) -> f64 {
    if R::CENTRED { v.to_f64() + rest } else { v.to_f64() }
}

/// Population `x` (rest value `rest`) as stored.
#[inline(always)]
fn store<R: Real>(x: f64, rest: f64) -> R {
    if R::CENTRED { R::of(x - rest) } else { R::of(x) }
}

/// A fluid's population array, `[slot q][cell]` (slot `q` of every cell, then slot `q + 1`);
/// `pub` only to appear in the sealed kernel trait (this module is private).
#[derive(Debug, Clone)]
pub enum Store {
    F64(Vec<f64>),
    F32(Vec<f32>),
}

impl Store {
    /// `len` values, all zero (f32: every population at its rest value); the fluid sets its
    /// state next.
    pub(crate) fn new(precision: Precision, len: usize) -> Self {
        match precision {
            Precision::F64 => Store::F64(vec![0.0; len]),
            Precision::F32 => Store::F32(vec![0.0; len]),
        }
    }
    pub(crate) fn len(&self) -> usize {
        match self {
            Store::F64(v) => v.len(),
            Store::F32(v) => v.len(),
        }
    }
    /// Value `i`, which belongs to a population of rest value `rest`.
    #[inline]
    pub(crate) fn get(&self, i: usize, rest: f64) -> f64 {
        match self {
            Store::F64(v) => load(v[i], rest),
            Store::F32(v) => load(v[i], rest),
        }
    }
    /// Sets value `i` (rest value `rest`) to `x`.
    #[inline]
    pub(crate) fn set(&mut self, i: usize, x: f64, rest: f64) {
        match self {
            Store::F64(v) => v[i] = store(x, rest),
            Store::F32(v) => v[i] = store(x, rest),
        }
    }
    /// Asks the cache for the line holding value `i` (a hint: never faults, any `i`).
    #[inline(always)]
    pub(crate) fn prefetch(&self, i: usize) {
        match self {
            Store::F64(v) => super::stream_collide::prefetch(v.as_ptr(), i),
            Store::F32(v) => super::stream_collide::prefetch(v.as_ptr(), i),
        }
    }
    /// Copies `other`, of the same precision and length.
    pub(crate) fn copy_from(&mut self, other: &Store) {
        match (self, other) {
            (Store::F64(a), Store::F64(b)) => a.copy_from_slice(b),
            (Store::F32(a), Store::F32(b)) => a.copy_from_slice(b),
            _ => unreachable!("fluids of the same parameters store the same precision"),
        }
    }
    /// The values as a checkpoint keeps them, bit for bit.
    #[cfg(feature = "serde")]
    pub(crate) fn state(&self) -> StoredValues<'_> {
        match self {
            Store::F64(v) => StoredValues::F64(Cow::Borrowed(v)),
            Store::F32(v) => StoredValues::F32(Cow::Borrowed(v)),
        }
    }
}

/// [`Store`] in a checkpoint: borrowed when written, owned when read.
#[cfg(feature = "serde")]
#[derive(Debug, serde::Serialize, serde::Deserialize)]
pub(crate) enum StoredValues<'a> {
    F64(Cow<'a, [f64]>),
    F32(Cow<'a, [f32]>),
}

#[cfg(feature = "serde")]
impl StoredValues<'_> {
    pub fn len(&self) -> usize {
        match self {
            StoredValues::F64(v) => v.len(),
            StoredValues::F32(v) => v.len(),
        }
    }
    /// The store these values fill, if they are of `precision`.
    pub fn into_store(self, precision: Precision) -> Option<Store> {
        match (self, precision) {
            (StoredValues::F64(v), Precision::F64) => Some(Store::F64(v.into_owned())),
            (StoredValues::F32(v), Precision::F32) => Some(Store::F32(v.into_owned())),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An f32 slot holds the deviation: a population near its rest value keeps f32's relative
    /// precision in the deviation, not in the whole value.
    #[test]
    fn f32_keeps_the_deviation_to_f32_round_off() {
        let rest = 1.0 / 3.0;
        for dev in [1e-3, -2.5e-6, 1e-9, 0.2] {
            let back = load(store::<f32>(rest + dev, rest), rest);
            assert!(((back - rest) - dev).abs() <= 6.0e-8 * dev.abs() + 1e-16, "{dev}: {back}");
        }
        assert_eq!(store::<f32>(rest, rest), 0.0);
    }
}
