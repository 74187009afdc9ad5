//! `f32` with the FPU's `VSQRT.F32`: IEEE-754 binary32 in every operation, square root included
//! (correctly rounded, like libm's `sqrtf`), so its decisions are those of `f32` bit for bit;
//! only faster. friq-core forbids `unsafe` and so cannot issue the instruction itself.

use core::arch::asm;
use core::ops::{Add, Div, Mul, Neg, Sub};
use friq_core::model::ModelScalar;
use friq_core::{Scalar, ScalarKind};

/// `f32` computing its square root on the FPU.
#[derive(Clone, Copy, Debug, Default, PartialEq, PartialOrd)]
pub struct HwF32(pub f32);

macro_rules! binop {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for HwF32 {
            type Output = Self;
            #[inline(always)]
            fn $f(self, rhs: Self) -> Self {
                HwF32(self.0 $op rhs.0)
            }
        }
    };
}
binop!(Add, add, +);
binop!(Sub, sub, -);
binop!(Mul, mul, *);
binop!(Div, div, /);

impl Neg for HwF32 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        HwF32(-self.0)
    }
}

impl Scalar for HwF32 {
    const ZERO: Self = HwF32(0.0);
    const ONE: Self = HwF32(1.0);
    const KIND: ScalarKind = ScalarKind::F32;
    // f32's summation order, so that the device's bits are the host's f32 bits.
    const SUM_LANES: usize = <f32 as Scalar>::SUM_LANES;

    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        HwF32(x as f32)
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        f64::from(self.0)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let out: u32;
        // SAFETY: FPU instructions on r0 and s0 (the FPU is enabled by cortex-m-rt); s0 is saved
        // and restored on the stack around them.
        unsafe {
            asm!(
                "vpush {{s0}}",
                "vmov s0, r0",
                "vsqrt.f32 s0, s0",
                "vmov r0, s0",
                "vpop {{s0}}",
                inout("r0") self.0.to_bits() => out,
                options(pure, nomem)
            );
        }
        HwF32(f32::from_bits(out))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        HwF32(f32::from_bits(self.0.to_bits() & 0x7fff_ffff))
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        self.0.is_finite()
    }
    #[inline(always)]
    fn trunc_to_i64(self) -> i64 {
        self.0 as i64
    }
    #[inline(always)]
    fn round_half_away(self) -> Self {
        HwF32(<f32 as Scalar>::round_half_away(self.0))
    }
    #[inline(always)]
    fn floor(self) -> Self {
        HwF32(<f32 as Scalar>::floor(self.0))
    }
}

impl ModelScalar for HwF32 {
    type Raw = f32;
    fn to_raw(self) -> f32 {
        self.0
    }
    fn from_raw(raw: f32) -> Self {
        HwF32(raw)
    }
    fn checked_from_f64(x: f64) -> Option<Self> {
        f32::checked_from_f64(x).map(HwF32)
    }
    fn to_key(self) -> i64 {
        self.0.to_key()
    }
    fn from_key(key: i64) -> Self {
        HwF32(f32::from_key(key))
    }
}
