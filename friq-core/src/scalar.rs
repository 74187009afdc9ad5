//! The numeric type the FIVE computation runs in.
//!
//! Training always runs in `f64`; the deployed controller may run in `f32` or fixed point. Every
//! formula in the crate is written once, against [`Scalar`], so the three agree by construction
//! and differ only where their arithmetic does.

#[cfg(feature = "std")]
extern crate std;

use core::fmt::Debug;
use core::ops::{Add, Div, Mul, Neg, Sub};

/// Which concrete number type a [`Scalar`] is; recorded in model files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ScalarKind {
    /// IEEE-754 binary64.
    F64,
    /// IEEE-754 binary32.
    F32,
    /// Signed fixed point with `bits` bits in all, `frac` of them fractional (I16F16 is
    /// `Fixed { bits: 32, frac: 16 }`).
    Fixed {
        /// Total width in bits.
        bits: u8,
        /// Fractional bits.
        frac: u8,
    },
}

/// The small set of operations FIVE and the learner need.
///
/// Implementations must be deterministic: the same inputs give the same bits on every target, so
/// that the host and a microcontroller make the same decisions. All transcendental functions go
/// through `libm`, never through `std`.
pub trait Scalar:
    Copy
    + Default
    + PartialEq
    + PartialOrd
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// Additive identity.
    const ZERO: Self;
    /// Multiplicative identity.
    const ONE: Self;
    /// The kind tag of this type.
    const KIND: ScalarKind;
    /// `true` for types whose range cannot hold `1/d^λ` and `Σ w·q` (fixed point): FIVE then
    /// computes relative weights `(d_min/d)^λ` in integer arithmetic on the values' raw integers
    /// ([`Scalar::raw_bits`]; see `five/relative.rs`). `false` keeps the plain path, whose
    /// arithmetic is untouched.
    const RELATIVE_WEIGHTS: bool = false;
    /// For a type with [`Scalar::RELATIVE_WEIGHTS`]: the width of its raw integer (32 for
    /// I16F16, 64 for I32F32), which sizes the relative path's exact squares. 0 for the others.
    const RAW_WIDTH: u32 = 0;
    /// The smallest positive normal value as `f64` (0 for types without subnormals): a universe
    /// step below it is rejected, since subnormal gaps lose their relative precision and their
    /// Shepard weights overflow.
    const MIN_NORMAL: f64 = 0.0;
    /// Partial sums a Shepard sum is split into (1, 2, 4 or 8): rule `r` goes into partial sum
    /// `r mod SUM_LANES`, and the partial sums are added pairwise at the end (see
    /// [`crate::five::LaneSum`]). 1, the default, is the reference's order, rule after rule, which
    /// the `f64` results' bits depend on. `f32` takes 4, so that on a SIMD host its sums no
    /// longer wait on one chain of additions. The order is the same on every target, so a device
    /// still makes the host's decisions bit for bit. The order is part of a type's results:
    /// changing it changes their last bits.
    const SUM_LANES: usize = 1;
    /// The unit roundoff of the type's `+` and `·` (each result within a relative `ROUNDOFF` of
    /// the exact one, barring underflow below [`Scalar::MIN_NORMAL`]): 2⁻⁵³ for `f64`, 2⁻²⁴ for
    /// `f32`. The greedy step bounds with it the values it may then not need to compute (the
    /// greedy memo's bounds in `five`); 0, the default, claims nothing, and every value is
    /// computed.
    const ROUNDOFF: f64 = 0.0;
    /// For a type with [`Scalar::RELATIVE_WEIGHTS`]: the raw integer `x · 2^frac`, as `i64`
    /// (I16F16's `i32` sign-extended). 0 for the others, which never call it.
    #[inline]
    fn raw_bits(self) -> i64 {
        0
    }
    /// For a type with [`Scalar::RELATIVE_WEIGHTS`]: the value of the raw integer `raw`,
    /// saturated to the type's range. Zero for the others, which never call it.
    #[inline]
    fn from_raw_bits(raw: i64) -> Self {
        let _ = raw;
        Self::ZERO
    }

    /// Converts from `f64` (rounding to nearest where the type is narrower).
    fn from_f64(x: f64) -> Self;
    /// Converts to `f64` (exact for `f32` and `f64`).
    fn to_f64(self) -> f64;
    /// Square root, correctly rounded where the type allows it.
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// `false` for NaN and ±∞.
    fn is_finite(self) -> bool;
    /// Truncation toward zero to an integer, saturating at the `i64` range (C's `(int)x` for
    /// in-range values).
    fn trunc_to_i64(self) -> i64;
    /// Rounds half away from zero, as C's `round()`.
    fn round_half_away(self) -> Self;
    /// Largest integer not greater than `self`.
    fn floor(self) -> Self;

    /// `self` raised to the integer power `n`, computed as the left-to-right product
    /// `((self · self) · self) · …` (the "plain multiplied" power; `n = 0` gives one).
    #[inline]
    fn powi_chain(self, n: u32) -> Self {
        if n == 0 {
            return Self::ONE;
        }
        let mut acc = self;
        let mut i = 1;
        while i < n {
            acc = acc * self;
            i += 1;
        }
        acc
    }

    /// The Shepard power in its bit-exact form where the type has one (the x87 extended-precision
    /// chain of the C reference for `f64`); otherwise [`Scalar::powi_chain`].
    #[inline]
    fn powi_exact(self, n: u32) -> Self {
        self.powi_chain(n)
    }

    /// The value's bit pattern, as the key of a [`crate::five::WeightMemo`]: equal patterns are
    /// the same value bit for bit (so `-0.0` and `0.0` differ). `None` for types without one,
    /// whose weights are then not memoised.
    #[inline]
    fn memo_bits(self) -> Option<u64> {
        None
    }
}

impl Scalar for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const KIND: ScalarKind = ScalarKind::F64;
    const MIN_NORMAL: f64 = f64::MIN_POSITIVE;
    const ROUNDOFF: f64 = f64::EPSILON / 2.0;

    #[inline]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline]
    fn sqrt(self) -> Self {
        sqrt_f64(self)
    }
    #[inline]
    fn abs(self) -> Self {
        libm::fabs(self)
    }
    #[inline]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline]
    fn trunc_to_i64(self) -> i64 {
        // `as` truncates toward zero and saturates; NaN maps to 0 (callers reject NaN first).
        self as i64
    }
    #[inline]
    fn round_half_away(self) -> Self {
        round_f64(self)
    }
    #[inline]
    fn floor(self) -> Self {
        libm::floor(self)
    }
    #[inline]
    fn powi_exact(self, n: u32) -> Self {
        pow_x87(self, n)
    }
    #[inline]
    fn memo_bits(self) -> Option<u64> {
        Some(self.to_bits())
    }
}

impl Scalar for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const KIND: ScalarKind = ScalarKind::F32;
    const MIN_NORMAL: f64 = f32::MIN_POSITIVE as f64;
    const ROUNDOFF: f64 = f32::EPSILON as f64 / 2.0;
    // Four partial sums, on every target (see `Scalar::SUM_LANES`).
    const SUM_LANES: usize = 4;

    #[inline]
    fn from_f64(x: f64) -> Self {
        x as f32
    }
    #[inline]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline]
    fn sqrt(self) -> Self {
        sqrt_f32(self)
    }
    #[inline]
    fn abs(self) -> Self {
        libm::fabsf(self)
    }
    #[inline]
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
    #[inline]
    fn trunc_to_i64(self) -> i64 {
        self as i64
    }
    #[inline]
    fn round_half_away(self) -> Self {
        libm::roundf(self)
    }
    #[inline]
    fn floor(self) -> Self {
        libm::floorf(self)
    }
    #[inline]
    fn memo_bits(self) -> Option<u64> {
        Some(u64::from(self.to_bits()))
    }
}

/// `x` rounded to the nearest integer, halfway cases away from zero: C's `round` (and
/// `libm::round`), bit for bit for every input, NaN, ±∞ and −0 included. Two conversions and a
/// compare instead of libm's bit manipulation: the observation quantizer calls it on every step.
#[inline]
pub fn round_f64(x: f64) -> f64 {
    // From 2^52 on every f64 is an integer; NaN and ±∞ return themselves.
    if x.is_nan() || libm::fabs(x) >= 4_503_599_627_370_496.0 {
        return x;
    }
    let t = (x as i64) as f64; // toward zero, exact below 2^52
    let frac = x - t; // exact: the bits of x below the binary point
    let r = if frac >= 0.5 {
        t + 1.0
    } else if frac <= -0.5 {
        t - 1.0
    } else {
        t
    };
    // r is zero or has x's sign: OR-ing in x's sign bit only turns round(-0.3) into -0.0.
    f64::from_bits(r.to_bits() | (x.to_bits() & (1 << 63)))
}

/// `d^n` exactly as the C reference computes it: an x87 80-bit `long double` accumulator (64-bit
/// significand, every product rounded ties-to-even), stored to `f64` at the end.
///
/// This is the reference's `pw(d)` (spec §4.3.1 and §A.9): for `n = 3`,
/// `round53(round64(round64(d·d)·d))`. It agrees with the plain product `d·d·d` to within an ulp or
/// two and is only needed for bit-for-bit equality of Q values. Non-normal or non-positive inputs,
/// and results outside the normal `f64` range, fall back to the plain product.
///
/// Integer emulation: with `d = M·2^E` (`M` of 53 bits) the accumulator is a 64-bit significand
/// with bit 63 set; each step is one 64×53-bit widening multiply (116 or 117 bits) rounded back
/// to 64 bits, and the final rounding to 53 bits assembles the `f64` directly.
#[inline]
pub fn pow_x87(d: f64, n: u32) -> f64 {
    if n == 0 {
        return 1.0;
    }
    if !(d.is_normal() && d > 0.0) {
        return d.powi_chain(n);
    }
    let bits = d.to_bits();
    let exponent = ((bits >> 52) & 0x7ff) as i32 - 1075;
    let significand = (bits & ((1u64 << 52) - 1)) | (1u64 << 52);
    // acc · 2^acc_exp is the running power; acc always has bit 63 set.
    let mut acc = significand << 11;
    let mut acc_exp = exponent - 11;
    // Every rounding below is computed, not branched on: whether a product rounds up has no
    // pattern to predict, and the branches cost more time than the arithmetic does.
    for _ in 1..n {
        let product = u128::from(acc) * u128::from(significand);
        let (hi, lo) = ((product >> 64) as u64, product as u64);
        // 2^63·2^52 ≤ product < 2^64·2^53: 116 or 117 bits, so 52 or 53 bits go.
        let shift = 52 + (hi >> 52) as u32;
        let q = (hi << (64 - shift)) | (lo >> shift);
        let rem = lo & ((1u64 << shift) - 1);
        let half = 1u64 << (shift - 1);
        // Ties to even: up when rem > half, or rem == half and q is odd (rem < 2^53: no overflow).
        let up = u64::from(rem + (q & 1) > half);
        let (q, carry) = q.overflowing_add(up);
        // Carried out of 64 bits, q is 0 and the significand 2^64 = 2^63·2.
        acc = q | (u64::from(carry) << 63);
        acc_exp += exponent + shift as i32 + i32::from(carry);
    }
    // Round the 64-bit significand to 53 bits, ties to even.
    let m = acc >> 11;
    let rem = acc & 0x7ff;
    let m = m + u64::from(rem + (m & 1) > 0x400);
    // Rounded up to 2^53, the significand is 2^52·2.
    let carry = (m >> 53) as u32;
    let m = m >> carry;
    let e = acc_exp + 11 + carry as i32;
    // The value is m·2^e with 2^52 ≤ m < 2^53, i.e. (m/2^52)·2^(e+52).
    let biased = e + 52 + 1023;
    if biased <= 0 || biased >= 0x7ff {
        return d.powi_chain(n);
    }
    f64::from_bits(((biased as u64) << 52) | (m & ((1u64 << 52) - 1)))
}

// The one exception to "libm, never std": square roots. IEEE 754 requires them correctly
// rounded, and both libm's and the platform's are, so the bits agree on every target. With the
// `std` feature the compiler sees std's square root as an intrinsic and vectorizes the Shepard
// loops with it; libm's x86 square root is inline assembly, which it cannot vectorize.
#[cfg(feature = "std")]
#[inline(always)]
fn sqrt_f64(x: f64) -> f64 {
    x.sqrt()
}

#[cfg(not(feature = "std"))]
#[inline(always)]
fn sqrt_f64(x: f64) -> f64 {
    libm::sqrt(x)
}

#[cfg(feature = "std")]
#[inline(always)]
fn sqrt_f32(x: f32) -> f32 {
    x.sqrt()
}

#[cfg(not(feature = "std"))]
#[inline(always)]
fn sqrt_f32(x: f32) -> f32 {
    libm::sqrtf(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_f64_is_libm_round_bit_for_bit() {
        let same = |x: f64| {
            let (ours, libm) = (round_f64(x), libm::round(x));
            assert!(
                ours.to_bits() == libm.to_bits() || (ours.is_nan() && libm.is_nan()),
                "round({x:e} = {:#x}): {ours:e} against libm's {libm:e}",
                x.to_bits()
            );
        };
        let edges = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            -1.5,
            2.5,
            0.49999999999999994,
            -0.49999999999999994,
            4_503_599_627_370_495.5,
            4_503_599_627_370_496.0,
            9_007_199_254_740_993.0,
            5e-324,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for x in edges {
            same(x);
            same(-x);
        }
        for k in -2000..2000 {
            let half = f64::from(k) + 0.5;
            for x in [
                half,
                f64::from_bits(half.to_bits() + 1),
                f64::from_bits(half.to_bits() - 1),
            ] {
                same(x);
            }
        }
        // Every exponent, random significands (a fixed LCG, so the test is deterministic).
        let mut state = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..200_000 {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            same(f64::from_bits(state));
            same(f64::from_bits(state >> 12 | 0x4000_0000_0000_0000)); // [2, 4): small values
        }
    }

    fn hex(s: &str) -> f64 {
        // Tiny hex-float parser for test vectors of the form [-]0x1.<hex>p<exp>.
        let (neg, rest) = match s.strip_prefix('-') {
            Some(r) => (true, r),
            None => (false, s),
        };
        let rest = rest.strip_prefix("0x").unwrap();
        let (mant, exp) = rest.split_once('p').unwrap();
        let (int, frac) = mant.split_once('.').unwrap_or((mant, ""));
        let mut m: u64 = u64::from_str_radix(int, 16).unwrap();
        for c in frac.chars() {
            m = m * 16 + c.to_digit(16).unwrap() as u64;
        }
        let e: i32 = exp.parse::<i32>().unwrap() - 4 * frac.len() as i32;
        let v = (m as f64) * 2f64.powi(e);
        if neg {
            -v
        } else {
            v
        }
    }

    /// The first, straightforward emulation (u128 significands and exponents, `scalbn`), kept as
    /// the oracle of the fast one.
    fn round_significand(m: u128, bits: u32) -> (u128, i32) {
        let len = 128 - m.leading_zeros();
        if len <= bits {
            return (m, 0);
        }
        let shift = len - bits;
        let mut q = m >> shift;
        let rem = m & ((1u128 << shift) - 1);
        let half = 1u128 << (shift - 1);
        if rem > half || (rem == half && q & 1 == 1) {
            q += 1;
            if q >> bits != 0 {
                return (q >> 1, shift as i32 + 1);
            }
        }
        (q, shift as i32)
    }

    fn pow_x87_oracle(d: f64, n: u32) -> f64 {
        if n == 0 {
            return 1.0;
        }
        if !(d.is_normal() && d > 0.0) {
            return d.powi_chain(n);
        }
        let bits = d.to_bits();
        let exponent = ((bits >> 52) & 0x7ff) as i32 - 1075;
        let significand = u128::from((bits & ((1u64 << 52) - 1)) | (1u64 << 52));
        let mut acc = significand;
        let mut acc_exp = exponent;
        for _ in 1..n {
            let (rounded, shift) = round_significand(acc * significand, 64);
            acc = rounded;
            acc_exp += exponent + shift;
        }
        let (rounded, shift) = round_significand(acc, 53);
        acc_exp += shift;
        let result = libm::scalbn(rounded as f64, acc_exp);
        if result.is_normal() {
            result
        } else {
            d.powi_chain(n)
        }
    }

    proptest::proptest! {
        #[test]
        fn fast_x87_power_equals_the_oracle(d in 1e-3f64..1e3, n in 0u32..9) {
            proptest::prop_assert_eq!(pow_x87(d, n).to_bits(), pow_x87_oracle(d, n).to_bits());
        }

        #[test]
        fn fast_x87_power_equals_the_oracle_at_range_edges(bits in 0u64..0x7ff0_0000_0000_0000, n in 0u32..9) {
            let d = f64::from_bits(bits);
            proptest::prop_assert_eq!(pow_x87(d, n).to_bits(), pow_x87_oracle(d, n).to_bits());
        }
    }

    #[test]
    fn fast_x87_power_rounding_carries() {
        // Significands of all ones make every product round up with a carry.
        for d in [
            f64::from_bits(0x3fff_ffff_ffff_ffff),
            f64::from_bits(0x3ff0_0000_0000_0001),
            1.0,
            2.0,
            0.5,
        ] {
            for n in 0..12 {
                assert_eq!(
                    pow_x87(d, n).to_bits(),
                    pow_x87_oracle(d, n).to_bits(),
                    "{d:e}^{n}"
                );
            }
        }
    }

    #[test]
    fn fast_x87_power_rounds_ties_to_even() {
        // (1 + j·2^-32)² = 1 + j·2^-31 + j²·2^-64: with j odd the first product lies exactly
        // halfway between two 64-bit significands, and later products and the final rounding
        // to 53 bits meet ties of their own in the other families. Random inputs almost never do.
        for scale in [-32, -31, -27, -26, -21] {
            for j in 1..2048u32 {
                let d = 1.0 + f64::from(j) * libm::scalbn(1.0, scale);
                for n in 2..9 {
                    assert_eq!(
                        pow_x87(d, n).to_bits(),
                        pow_x87_oracle(d, n).to_bits(),
                        "{d:e}^{n}"
                    );
                }
            }
        }
    }

    #[test]
    fn x87_cube_matches_worked_example() {
        // Spec §4.15: distance 0.03 to rule 8, rounded x87 cube.
        let d = hex("0x1.eb851eb851eb8p-6");
        assert_eq!(pow_x87(d, 3), hex("0x1.c4fc1df3300ddp-16"));
    }

    #[test]
    fn x87_fifth_power_matches_cartpole_vectors() {
        // Spec §A.9 test vectors (d, x87 chain, plain product).
        let vectors = [
            (
                "0x1.eb851eb851eb8p-6",
                "0x1.a17887bc7c917p-26",
                "0x1.a17887bc7c918p-26",
            ),
            (
                "0x1.6a09e667f3bcdp-1",
                "0x1.6a09e667f3bcfp-3",
                "0x1.6a09e667f3bcep-3",
            ),
            (
                "0x1.7f85fe611386ep-5",
                "0x1.e2fdd7bf50028p-23",
                "0x1.e2fdd7bf50027p-23",
            ),
            (
                "0x1.e324623f3e9abp+1",
                "0x1.7f15a76da8002p+9",
                "0x1.7f15a76da8003p+9",
            ),
            (
                "0x1.180794a56c382p+2",
                "0x1.90ec0acde0585p+10",
                "0x1.90ec0acde0584p+10",
            ),
        ];
        for (d, x87, plain) in vectors {
            let d = hex(d);
            assert_eq!(pow_x87(d, 5), hex(x87), "x87 chain of {d:e}");
            assert_eq!(d.powi_chain(5), hex(plain), "plain product of {d:e}");
        }
    }

    #[test]
    fn power_edge_cases() {
        assert_eq!(pow_x87(2.0, 0), 1.0);
        assert_eq!(pow_x87(0.0, 3), 0.0);
        assert_eq!(pow_x87(2.0, 3), 8.0);
        assert_eq!(3.0f64.powi_chain(0), 1.0);
        assert_eq!(3.0f32.powi_exact(2), 9.0);
    }
}
