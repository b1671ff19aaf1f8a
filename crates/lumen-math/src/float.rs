//! The float functions that `core` lacks (`sqrt`, `powf`, `sin`, `cos`,
//! `floor`, ...) as methods of [`Float`], on the libm crate, for builds
//! without `std` (feature `libm`).
//!
//! The crate's code calls them with method syntax (`x.sqrt()`). With `std`
//! those are std's inherent methods; without it this trait is imported and
//! the same calls reach libm. This glue is written here rather than taken
//! from num-traits' `Float` because num-traits switches to std's functions
//! as soon as any crate of the build enables its `std` feature (proptest
//! does, in the tests), so a host test could never exercise libm.
//!
//! libm's `sqrtf` is correctly rounded like std's; the transcendental
//! functions (`powf`, `sin`, `cos`, ...) can differ from the platform's in
//! the last bit (see `tests/libm.rs` for which results reach the pixels).

/// `f32` and `f64` functions of the libm crate, named as std names them.
pub trait Float: Sized {
    /// `sqrt(x)`, correctly rounded.
    fn sqrt(self) -> Self;
    /// `x^y`.
    fn powf(self, y: Self) -> Self;
    /// `2^x`.
    fn exp2(self) -> Self;
    /// `e^x`.
    fn exp(self) -> Self;
    /// `ln x`.
    fn ln(self) -> Self;
    /// `log2 x`.
    fn log2(self) -> Self;
    /// `sin x` (radians).
    fn sin(self) -> Self;
    /// `cos x` (radians).
    fn cos(self) -> Self;
    /// `(sin x, cos x)`.
    fn sin_cos(self) -> (Self, Self);
    /// `tan x` (radians).
    fn tan(self) -> Self;
    /// `acos x` in `[0, pi]`.
    fn acos(self) -> Self;
    /// `asin x` in `[-pi/2, pi/2]`.
    fn asin(self) -> Self;
    /// `atan x`.
    fn atan(self) -> Self;
    /// `atan2(self, x)`: the angle of `(x, self)`.
    fn atan2(self, x: Self) -> Self;
    /// The largest integer `<= x`.
    fn floor(self) -> Self;
    /// The smallest integer `>= x`.
    fn ceil(self) -> Self;
    /// The nearest integer, ties away from zero.
    fn round(self) -> Self;
    /// The integer part (towards zero).
    fn trunc(self) -> Self;
    /// `x - trunc(x)`.
    fn fract(self) -> Self;
    /// `sqrt(x^2 + y^2)` without undue overflow.
    fn hypot(self, y: Self) -> Self;
    /// `self * a + b` with one rounding (a fused multiply-add).
    fn mul_add(self, a: Self, b: Self) -> Self;
}

macro_rules! float_impl {
    ($t:ty, $sqrt:ident, $pow:ident, $exp2:ident, $exp:ident, $log:ident, $log2:ident,
     $sin:ident, $cos:ident, $sincos:ident, $tan:ident, $acos:ident, $asin:ident,
     $atan:ident, $atan2:ident, $floor:ident, $ceil:ident, $round:ident, $trunc:ident,
     $hypot:ident, $fma:ident) => {
        impl Float for $t {
            #[inline]
            fn sqrt(self) -> Self {
                libm::$sqrt(self)
            }
            #[inline]
            fn powf(self, y: Self) -> Self {
                libm::$pow(self, y)
            }
            #[inline]
            fn exp2(self) -> Self {
                libm::$exp2(self)
            }
            #[inline]
            fn exp(self) -> Self {
                libm::$exp(self)
            }
            #[inline]
            fn ln(self) -> Self {
                libm::$log(self)
            }
            #[inline]
            fn log2(self) -> Self {
                libm::$log2(self)
            }
            #[inline]
            fn sin(self) -> Self {
                libm::$sin(self)
            }
            #[inline]
            fn cos(self) -> Self {
                libm::$cos(self)
            }
            #[inline]
            fn sin_cos(self) -> (Self, Self) {
                libm::$sincos(self)
            }
            #[inline]
            fn tan(self) -> Self {
                libm::$tan(self)
            }
            #[inline]
            fn acos(self) -> Self {
                libm::$acos(self)
            }
            #[inline]
            fn asin(self) -> Self {
                libm::$asin(self)
            }
            #[inline]
            fn atan(self) -> Self {
                libm::$atan(self)
            }
            #[inline]
            fn atan2(self, x: Self) -> Self {
                libm::$atan2(self, x)
            }
            #[inline]
            fn floor(self) -> Self {
                libm::$floor(self)
            }
            #[inline]
            fn ceil(self) -> Self {
                libm::$ceil(self)
            }
            #[inline]
            fn round(self) -> Self {
                libm::$round(self)
            }
            #[inline]
            fn trunc(self) -> Self {
                libm::$trunc(self)
            }
            #[inline]
            fn fract(self) -> Self {
                self - libm::$trunc(self)
            }
            #[inline]
            fn hypot(self, y: Self) -> Self {
                libm::$hypot(self, y)
            }
            #[inline]
            fn mul_add(self, a: Self, b: Self) -> Self {
                libm::$fma(self, a, b)
            }
        }
    };
}

float_impl!(
    f32, sqrtf, powf, exp2f, expf, logf, log2f, sinf, cosf, sincosf, tanf, acosf, asinf, atanf,
    atan2f, floorf, ceilf, roundf, truncf, hypotf, fmaf
);
float_impl!(
    f64, sqrt, pow, exp2, exp, log, log2, sin, cos, sincos, tan, acos, asin, atan, atan2, floor,
    ceil, round, trunc, hypot, fma
);
