//! Fixed-point controller scalars (feature `fixed`): [`Fx16`] (`I16F16`) and [`Fx32`] (`I32F32`).
//!
//! The `fixed` crate's operators wrap silently in release builds, so these newtypes implement
//! every operator with saturating arithmetic: no input panics or wraps. Division by zero gives the
//! largest value of the dividend's sign (zero for `0 / 0`); NaN converts to zero.
//!
//! `1/d^λ` and `Σ w·q` leave the range of `I16F16` on real rule bases (a single `1/d³` reaches
//! 6.4e4), so both types set [`Scalar::RELATIVE_WEIGHTS`]: FIVE computes the relative weights
//! `(d_min/d)^λ ∈ [0, 1]` in integer arithmetic on the raw integers ([`Scalar::raw_bits`]), with
//! exact squared distances and exact sums.

use crate::scalar::{Scalar, ScalarKind};
use core::ops::{Add, Div, Mul, Neg, Sub};
use fixed::types::{I16F16, I32F32};

macro_rules! saturating_fixed {
    ($name:ident, $inner:ty, $raw:ty, $bits:expr, $frac:expr, $doc:expr) => {
        #[doc = $doc]
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub struct $name(pub $inner);

        impl $name {
            /// The value with these raw bits.
            #[inline]
            pub const fn from_bits(raw: $raw) -> Self {
                Self(<$inner>::from_bits(raw))
            }
            /// The raw bits.
            #[inline]
            pub const fn to_bits(self) -> $raw {
                self.0.to_bits()
            }
            /// Largest value.
            pub const MAX: Self = Self(<$inner>::MAX);
            /// Smallest value.
            pub const MIN: Self = Self(<$inner>::MIN);
        }

        impl Add for $name {
            type Output = Self;
            #[inline]
            fn add(self, rhs: Self) -> Self {
                Self(self.0.saturating_add(rhs.0))
            }
        }
        impl Sub for $name {
            type Output = Self;
            #[inline]
            fn sub(self, rhs: Self) -> Self {
                Self(self.0.saturating_sub(rhs.0))
            }
        }
        impl Mul for $name {
            type Output = Self;
            #[inline]
            fn mul(self, rhs: Self) -> Self {
                Self(self.0.saturating_mul(rhs.0))
            }
        }
        impl Div for $name {
            type Output = Self;
            #[inline]
            fn div(self, rhs: Self) -> Self {
                if rhs.0 == <$inner>::ZERO {
                    return if self.0 > <$inner>::ZERO {
                        Self::MAX
                    } else if self.0 < <$inner>::ZERO {
                        Self::MIN
                    } else {
                        Self(<$inner>::ZERO)
                    };
                }
                Self(self.0.saturating_div(rhs.0))
            }
        }
        impl Neg for $name {
            type Output = Self;
            #[inline]
            fn neg(self) -> Self {
                Self(self.0.saturating_neg())
            }
        }

        impl $name {
            fn sqrt_raw(self) -> Self {
                let raw = self.to_bits();
                if raw <= 0 {
                    return Self(<$inner>::ZERO);
                }
                // sqrt(raw / 2^F) · 2^F = sqrt(raw · 2^F): floor of the exact root.
                let root = ((raw as u128) << $frac).isqrt();
                Self::from_bits(root as $raw)
            }
        }

        impl Scalar for $name {
            const ZERO: Self = Self(<$inner>::ZERO);
            const ONE: Self = Self(<$inner>::ONE);
            const KIND: ScalarKind = ScalarKind::Fixed {
                bits: $bits,
                frac: $frac,
            };
            const RELATIVE_WEIGHTS: bool = true;
            const RAW_WIDTH: u32 = $bits;

            #[inline]
            fn from_f64(x: f64) -> Self {
                if x.is_nan() {
                    return Self::ZERO;
                }
                // Rounds to nearest; ±∞ and out-of-range values saturate.
                Self(<$inner>::saturating_from_num(x))
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self.0.to_num::<f64>()
            }
            #[inline]
            fn sqrt(self) -> Self {
                self.sqrt_raw()
            }
            #[inline]
            fn abs(self) -> Self {
                Self(self.0.saturating_abs())
            }
            #[inline]
            fn is_finite(self) -> bool {
                true
            }
            #[inline]
            fn trunc_to_i64(self) -> i64 {
                let raw = self.to_bits() as i128;
                let t = if raw >= 0 {
                    raw >> $frac
                } else {
                    -((-raw) >> $frac)
                };
                t as i64
            }
            #[inline]
            fn round_half_away(self) -> Self {
                Self(self.0.saturating_round())
            }
            #[inline]
            fn floor(self) -> Self {
                Self(self.0.saturating_floor())
            }
            #[inline]
            fn raw_bits(self) -> i64 {
                i64::from(self.to_bits())
            }
            #[inline]
            fn from_raw_bits(raw: i64) -> Self {
                let raw = raw.clamp(i64::from(<$raw>::MIN), i64::from(<$raw>::MAX));
                Self::from_bits(raw as $raw)
            }
        }
    };
}

saturating_fixed!(
    Fx16,
    I16F16,
    i32,
    32,
    16,
    "`I16F16` (range ±32768, resolution 2⁻¹⁶ ≈ 1.5e-5) with saturating arithmetic."
);
saturating_fixed!(
    Fx32,
    I32F32,
    i64,
    64,
    32,
    "`I32F32` (range ±2.1e9, resolution 2⁻³² ≈ 2.3e-10) with saturating arithmetic."
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_saturates_instead_of_wrapping() {
        let big = Fx16::from_f64(30000.0);
        assert_eq!(big + big, Fx16::MAX);
        assert_eq!(-big - big, Fx16::MIN);
        assert_eq!(big * big, Fx16::MAX);
        assert_eq!(Fx16::ONE / Fx16::ZERO, Fx16::MAX);
        assert_eq!(-Fx16::ONE / Fx16::ZERO, Fx16::MIN);
        assert_eq!(Fx16::ZERO / Fx16::ZERO, Fx16::ZERO);
        assert_eq!(-Fx16::MIN, Fx16::MAX);
        assert_eq!(Fx16::from_f64(f64::NAN), Fx16::ZERO);
        assert_eq!(Fx16::from_f64(f64::INFINITY), Fx16::MAX);
        assert_eq!(Fx16::from_f64(1e9), Fx16::MAX);
    }

    #[test]
    fn roots_and_roundings() {
        assert_eq!(Fx16::from_f64(2.25).sqrt(), Fx16::from_f64(1.5));
        assert_eq!(Fx32::from_f64(0.0625).sqrt(), Fx32::from_f64(0.25));
        assert!((Fx16::from_f64(2.0).sqrt().to_f64() - core::f64::consts::SQRT_2).abs() < 2e-5);
        assert_eq!(Fx16::from_f64(-3.0).sqrt(), Fx16::ZERO);
        assert_eq!(Fx16::from_f64(-2.5).trunc_to_i64(), -2);
        assert_eq!(Fx16::from_f64(2.5).trunc_to_i64(), 2);
        assert_eq!(Fx16::from_f64(-2.5).round_half_away(), Fx16::from_f64(-3.0));
        assert_eq!(Fx16::from_f64(-2.5).floor(), Fx16::from_f64(-3.0));
    }

    #[test]
    fn raw_integers_round_trip_and_saturate() {
        let x = Fx16::from_bits(-123_457);
        assert_eq!(x.raw_bits(), -123_457);
        assert_eq!(Fx16::from_raw_bits(x.raw_bits()), x);
        assert_eq!(Fx16::from_raw_bits(1 << 40), Fx16::MAX);
        assert_eq!(Fx16::from_raw_bits(-(1 << 40)), Fx16::MIN);
        let y = Fx32::from_f64(-1.5);
        assert_eq!(y.raw_bits(), -3 << 31);
        assert_eq!(Fx32::from_raw_bits(i64::MIN), Fx32::MIN);
    }
}
