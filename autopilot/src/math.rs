//! The floating-point functions the crate needs beyond `core`, through
//! nalgebra's [`ComplexField`]: with the `std` feature they are the standard
//! library's (simba forwards to `f64::sqrt` etc., so std builds are
//! bit-identical to calling the inherent methods), without it libm's.

use nalgebra::ComplexField;

/// `√x`.
#[inline]
pub(crate) fn sqrt(x: f64) -> f64 {
    <f64 as ComplexField>::sqrt(x)
}

/// `(sin x, cos x)`.
#[inline]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    <f64 as ComplexField>::sin_cos(x)
}

/// Smallest integer value `≥ x`.
#[inline]
pub(crate) fn ceil(x: f64) -> f64 {
    <f64 as ComplexField>::ceil(x)
}

/// `xⁿ` for real `n`.
#[inline]
pub(crate) fn powf(x: f64, n: f64) -> f64 {
    <f64 as ComplexField>::powf(x, n)
}
