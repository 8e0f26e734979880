//! The number type of the kernel.
//!
//! Every transcendental function goes through [`libm`] (a port of musl's), on the host and
//! on the target alike, so the interpreter and the generated code compute the same bits.

use core::cmp::Ordering;
use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// A floating-point type the kernel computes in (`f64`, `f32`).
pub trait Float:
    Copy
    + Debug
    + PartialEq
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// 1/2.
    const HALF: Self;
    /// 2.
    const TWO: Self;
    /// pi.
    const PI: Self;
    /// `+inf`.
    const INFINITY: Self;
    /// `-inf`.
    const NEG_INFINITY: Self;
    /// NaN.
    const NAN: Self;
    /// The machine epsilon (the distance from 1 to the next larger number).
    const EPSILON: Self;

    /// `x` rounded to this type (for constants).
    fn of(x: f64) -> Self;
    /// `n` rounded to this type.
    fn of_usize(n: usize) -> Self;
    /// `n` rounded to this type.
    fn of_u32(n: u32) -> Self;
    /// `e^self`.
    fn exp(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// `self^y`.
    fn powf(self, y: Self) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Cosine (radians).
    fn cos(self) -> Self;
    /// Arc cosine, in `[0, pi]`.
    fn acos(self) -> Self;
    /// `|self|`.
    fn abs(self) -> Self;
    /// The larger, ignoring a NaN operand (IEEE `maxNum`, as `f64::max`).
    fn max(self, other: Self) -> Self;
    /// The smaller, ignoring a NaN operand (as `f64::min`).
    fn min(self, other: Self) -> Self;
    /// Whether NaN.
    fn is_nan(self) -> bool;
    /// Whether neither infinite nor NaN.
    fn is_finite(self) -> bool;
    /// IEEE total order.
    fn total_cmp(&self, other: &Self) -> Ordering;
}

macro_rules! float_impl {
    ($t:ty, $exp:path, $ln:path, $pow:path, $sqrt:path, $fabs:path, $cos:path, $acos:path) => {
        impl Float for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const HALF: Self = 0.5;
            const TWO: Self = 2.0;
            const PI: Self = core::f64::consts::PI as $t;
            const INFINITY: Self = <$t>::INFINITY;
            const NEG_INFINITY: Self = <$t>::NEG_INFINITY;
            const NAN: Self = <$t>::NAN;
            const EPSILON: Self = <$t>::EPSILON;

            #[inline(always)]
            fn of(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn of_usize(n: usize) -> Self {
                n as $t
            }
            #[inline(always)]
            fn of_u32(n: u32) -> Self {
                n as $t
            }
            #[inline(always)]
            fn exp(self) -> Self {
                $exp(self)
            }
            #[inline(always)]
            fn ln(self) -> Self {
                $ln(self)
            }
            #[inline(always)]
            fn powf(self, y: Self) -> Self {
                $pow(self, y)
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                $sqrt(self)
            }
            #[inline(always)]
            fn cos(self) -> Self {
                $cos(self)
            }
            #[inline(always)]
            fn acos(self) -> Self {
                $acos(self)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                $fabs(self)
            }
            #[inline(always)]
            fn max(self, other: Self) -> Self {
                <$t>::max(self, other)
            }
            #[inline(always)]
            fn min(self, other: Self) -> Self {
                <$t>::min(self, other)
            }
            #[inline(always)]
            fn is_nan(self) -> bool {
                <$t>::is_nan(self)
            }
            #[inline(always)]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            #[inline(always)]
            fn total_cmp(&self, other: &Self) -> Ordering {
                <$t>::total_cmp(self, other)
            }
        }
    };
}

float_impl!(
    f64,
    libm::exp,
    libm::log,
    libm::pow,
    libm::sqrt,
    libm::fabs,
    libm::cos,
    libm::acos
);
float_impl!(
    f32,
    libm::expf,
    libm::logf,
    libm::powf,
    libm::sqrtf,
    libm::fabsf,
    libm::cosf,
    libm::acosf
);
