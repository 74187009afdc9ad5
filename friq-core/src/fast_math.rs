//! [`FastF32`] (feature `fast-math`): `f32` whose square root is micromath's approximation.
//!
//! micromath trades accuracy for code size and speed (its `sqrt` is off by up to about 6 %). The
//! FIVE distances go through `sqrt`, so decisions can change; `friq-core/README.md` reports how
//! many. Everything else is plain `f32` arithmetic. It loads `f32` model files.

use crate::scalar::{Scalar, ScalarKind};
use core::ops::{Add, Div, Mul, Neg, Sub};

/// `f32` with micromath's approximate `sqrt`.
#[derive(Clone, Copy, Debug, Default, PartialEq, PartialOrd)]
pub struct FastF32(pub f32);

macro_rules! binop {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for FastF32 {
            type Output = Self;
            #[inline]
            fn $f(self, rhs: Self) -> Self {
                FastF32(self.0 $op rhs.0)
            }
        }
    };
}
binop!(Add, add, +);
binop!(Sub, sub, -);
binop!(Mul, mul, *);
binop!(Div, div, /);

impl Neg for FastF32 {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        FastF32(-self.0)
    }
}

impl Scalar for FastF32 {
    const ZERO: Self = FastF32(0.0);
    const ONE: Self = FastF32(1.0);
    const KIND: ScalarKind = ScalarKind::F32;
    const MIN_NORMAL: f64 = f32::MIN_POSITIVE as f64;
    // Speed over reproducibility, like the square root: eight partial sums, two SSE vectors.
    const SUM_LANES: usize = 8;

    #[inline]
    fn from_f64(x: f64) -> Self {
        FastF32(x as f32)
    }
    #[inline]
    fn to_f64(self) -> f64 {
        f64::from(self.0)
    }
    #[inline]
    fn sqrt(self) -> Self {
        FastF32(micromath::F32Ext::sqrt(self.0))
    }
    #[inline]
    fn abs(self) -> Self {
        FastF32(libm::fabsf(self.0))
    }
    #[inline]
    fn is_finite(self) -> bool {
        self.0.is_finite()
    }
    #[inline]
    fn trunc_to_i64(self) -> i64 {
        self.0 as i64
    }
    #[inline]
    fn round_half_away(self) -> Self {
        FastF32(libm::roundf(self.0))
    }
    #[inline]
    fn floor(self) -> Self {
        FastF32(libm::floorf(self.0))
    }
}
