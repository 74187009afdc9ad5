//! Integer kernels of the relative-weight path (`relative.rs`): squared distances of raw
//! fixed-point values as 32-bit mantissas with exponents, a reciprocal square root by a table and
//! Newton steps, and the power and sums of the weights.
//!
//! Everything is 32×32→64-bit multiplies, shifts and additions (single instructions on a
//! Cortex-M4, a few on an M0), with no division and no square root per rule, and the same bits on
//! every target.

/// A sum of squares `m · 2^k`: `m` in `[2^30, 2^32)` (its leading bits, truncated), `k` even, so
/// that `√` halves the exponent; zero is `m = 0, k = i32::MIN`, below every other sum. Relative
/// error below `2^-30` per square and per addition, and no range to leave: the exponent of a
/// squared difference of 64-bit raws is at most 128.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Sq {
    /// The mantissa.
    pub(super) m: u32,
    /// The exponent.
    pub(super) k: i32,
}

impl Sq {
    /// Zero.
    pub(super) const ZERO: Self = Self { m: 0, k: i32::MIN };

    /// `(a − b)²` for raw integers of `raw_width` bits (32 or 64).
    #[inline(always)]
    pub(super) fn of_difference(a: i64, b: i64, raw_width: u32) -> Self {
        // |a − b| = md · 2^kd with md's leading bit at 31 (exact below 2^32), then md² has its
        // leading bit at 63 or 62 and an even exponent.
        let (md, kd) = if raw_width <= 32 {
            let d = (a as i32).abs_diff(b as i32);
            let z = d.leading_zeros();
            (d.checked_shl(z).unwrap_or(0), -(z as i32))
        } else {
            let d = a.abs_diff(b);
            let (hi, lo) = ((d >> 32) as u32, d as u32);
            if hi != 0 {
                let z = hi.leading_zeros();
                let md = (hi << z) | lo.checked_shr(32 - z).unwrap_or(0);
                (md, 32 - z as i32)
            } else {
                let z = lo.leading_zeros();
                (lo.checked_shl(z).unwrap_or(0), -(z as i32))
            }
        };
        if md == 0 {
            return Self::ZERO;
        }
        Self {
            m: mul_hi(md, md),
            k: 2 * kd + 32,
        }
    }

    /// `self + other`, the smaller one's bits below the larger one's mantissa dropped.
    #[inline(always)]
    pub(super) fn add(self, other: Self) -> Self {
        let (big, small) = if self.k >= other.k {
            (self, other)
        } else {
            (other, self)
        };
        // Against zero (k = i32::MIN) the difference wraps to at least 2^31: nothing is added.
        let shift = big.k.wrapping_sub(small.k) as u32;
        let s = u64::from(big.m) + u64::from(small.m.checked_shr(shift).unwrap_or(0));
        if s >> 32 == 0 {
            Self {
                m: s as u32,
                k: big.k,
            }
        } else {
            Self {
                m: (s >> 2) as u32,
                k: big.k + 2,
            }
        }
    }
}

/// How a squared distance is summed over the dimensions: [`Exact32`] for 32-bit raws, [`Sq`]
/// for 64-bit ones (whose exact squares would take 128-bit arithmetic).
pub(super) trait SquareSum: Copy {
    /// Zero.
    const ZERO: Self;
    /// `(a − b)²` of two raw integers.
    fn of_difference(a: i64, b: i64) -> Self;
    /// `self + other`.
    fn plus(self, other: Self) -> Self;
    /// The sum as a mantissa and an exponent.
    fn to_sq(self) -> Sq;
}

impl SquareSum for Sq {
    const ZERO: Self = Sq::ZERO;
    #[inline(always)]
    fn of_difference(a: i64, b: i64) -> Self {
        Sq::of_difference(a, b, 64)
    }
    #[inline(always)]
    fn plus(self, other: Self) -> Self {
        self.add(other)
    }
    #[inline(always)]
    fn to_sq(self) -> Sq {
        self
    }
}

/// An exact sum of squares of differences of 32-bit raws: a 64-bit word and the carries out of
/// it (fewer than `2^32` terms).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Exact32 {
    carry: u32,
    low: u64,
}

impl SquareSum for Exact32 {
    const ZERO: Self = Self { carry: 0, low: 0 };
    #[inline(always)]
    fn of_difference(a: i64, b: i64) -> Self {
        // 32-bit raws differ by less than 2^32: one UMULL.
        let d = u64::from((a as i32).abs_diff(b as i32));
        Self {
            carry: 0,
            low: d * d,
        }
    }
    #[inline(always)]
    fn plus(self, other: Self) -> Self {
        let (low, c) = self.low.overflowing_add(other.low);
        Self {
            carry: self
                .carry
                .wrapping_add(other.carry)
                .wrapping_add(u32::from(c)),
            low,
        }
    }
    #[inline(always)]
    fn to_sq(self) -> Sq {
        if self.carry == 0 {
            normalized(self.low)
        } else {
            // At least 2^64: the carries and the high half hold the leading bits.
            let x = normalized((u64::from(self.carry) << 32) | (self.low >> 32));
            Sq {
                m: x.m,
                k: x.k + 32,
            }
        }
    }
}

/// `x` as a mantissa and an exponent: its leading bit to 31 or 30 (an even shift).
#[inline(always)]
fn normalized(x: u64) -> Sq {
    let (hi, lo) = ((x >> 32) as u32, x as u32);
    if hi != 0 {
        let z = hi.leading_zeros() & !1;
        Sq {
            m: (hi << z) | lo.checked_shr(32 - z).unwrap_or(0),
            k: 32 - z as i32,
        }
    } else if lo != 0 {
        let z = lo.leading_zeros() & !1;
        Sq {
            m: lo << z,
            k: -(z as i32),
        }
    } else {
        Sq::ZERO
    }
}

/// `2^45 / √g >> 14` at the geometric mean `g` of each interval `[i·2^24, (i+1)·2^24)` of the
/// normalised mantissas `[2^30, 2^32)` (`i` from 64; the first 64 entries are unused, so that the
/// index needs no offset or bound check): about 8 correct bits, which two Newton steps take to
/// about 28.
const RSQRT_TABLE: [u16; 256] = {
    let mut t = [0u16; 256];
    let mut i = 64;
    while i < 256 {
        let lo = (i as u128) << 24;
        let hi = lo + (1 << 24);
        let g = (lo * hi).isqrt();
        let r = ((1u128 << 90) / g).isqrt();
        #[allow(clippy::indexing_slicing)] // evaluated at compile time
        {
            t[i] = (r >> 14) as u16;
        }
        i += 1;
    }
    t
};

/// The high word of `a · b`: one UMULL.
#[inline(always)]
fn mul_hi(a: u32, b: u32) -> u32 {
    ((u64::from(a) * u64::from(b)) >> 32) as u32
}

/// `2^45 / √m` for `m` in `[2^30, 2^32)` (a result in `(2^29, 2^30]`), within about `2^-28`
/// relative.
#[inline(always)]
pub(super) fn rsqrt(m: u32) -> u32 {
    let r = u32::from(RSQRT_TABLE.get((m >> 24) as usize).copied().unwrap_or(0)) << 14;
    newton_step(newton_step(r, m), m)
}

/// `r·(1 + e/2)` with `e = 1 − m·r²/2^90`: Newton's step for `2^45/√m`. `m·r²/2^90` is computed
/// at `2^28`, `e` at `2^31`, and `r·e/2` is the high word of a signed product (one SMMUL).
#[inline(always)]
fn newton_step(r: u32, m: u32) -> u32 {
    let a = mul_hi(r << 1, r << 1);
    let e = ((1u32 << 28).wrapping_sub(mul_hi(a, m)) as i32).wrapping_shl(3);
    r.wrapping_add(((i64::from(r as i32) * i64::from(e)) >> 32) as u32)
}

/// `√(m·2^32)` for `m` in `[2^30, 2^32)` (in `[2^31, 2^32)`), by [`rsqrt`].
#[inline(always)]
pub(super) fn sqrt_shifted(m: u32) -> u32 {
    ((u64::from(m) * u64::from(rsqrt(m))) >> 29).min(u64::from(u32::MAX)) as u32
}

/// One, in the weights' format: `2^30`.
pub(super) const W_ONE: u32 = 1 << 30;

/// The unit of relative weights: the squared distance `m·2^k` of the nearest rule so far, and
/// its root `sqrt_shifted(m)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Unit {
    /// `sqrt_shifted(m)`.
    pub(super) root: u32,
    /// The normalised squared distance.
    pub(super) m: u32,
    /// Its exponent.
    pub(super) k: i32,
}

impl Unit {
    /// Above every distance: the first rule becomes the unit.
    pub(super) const NONE: Self = Self {
        root: 0,
        m: 0,
        k: i32::MAX,
    };

    /// The unit of the squared distance `x` (not zero).
    #[inline(always)]
    pub(super) fn new(x: Sq) -> Self {
        Self {
            root: sqrt_shifted(x.m),
            m: x.m,
            k: x.k,
        }
    }

    /// `√(unit / x)` in units of `2^-30`, for `x` with an exponent at least the unit's (as
    /// [`W_ONE`]: about one for the unit itself).
    #[inline(always)]
    pub(super) fn ratio(self, x: Sq) -> u32 {
        // √(unit/x) = root·rsqrt(m)·2^-61 · 2^((k_unit − k)/2).
        let shift = x.k.saturating_sub(self.k).max(0) as u32 >> 1;
        mul_hi(self.root, rsqrt(x.m) << 1)
            .checked_shr(shift)
            .unwrap_or(0)
    }
}

/// `t^λ` for `t` in units of `2^-30` (`W_ONE` for `λ = 0`); below `2^31` if `t` is below
/// [`ratio_limit`].
#[inline(always)]
pub(super) fn power_of(t: u32, power: u32) -> u32 {
    let times = |w: u32| mul_hi(w, t) << 2;
    // The common powers without a loop.
    match power {
        0 => W_ONE,
        1 => t,
        2 => times(t),
        3 => times(times(t)),
        4 => times(times(times(t))),
        5 => times(times(times(times(t)))),
        _ => {
            let mut w = t;
            for _ in 1..power {
                w = times(w);
            }
            w
        }
    }
}

/// The largest ratio a rule nearer than the unit may have before it takes over as the unit:
/// `1 + 2^-j` with `2^j ≥ 2λ`, so that `t^λ ≤ e^(1/2)` and weights stay below `2^31` (one SMULL
/// with a consequent). Nearer rules within it do not rescale the sums.
#[inline(always)]
pub(super) fn ratio_limit(power: u32) -> u32 {
    let j = 33 - power.leading_zeros();
    W_ONE + W_ONE.checked_shr(j).unwrap_or(0)
}

/// `(num, den)` times `f / 2^30` (`f ≤ 2^31`), truncated: the sums so far, when a nearer rule
/// takes over as the weights' unit.
#[inline(always)]
pub(super) fn rescale(num: i128, den: u64, f: u32) -> (i128, u64) {
    let f = i128::from(f);
    let (hi, lo) = (num >> 32, num & 0xffff_ffff);
    let num = ((hi * f) << 2) + ((lo * f) >> 30);
    let den = (u128::from(den) * f as u128) >> 30;
    (num, den as u64)
}

/// `num / den` rounded to nearest (ties away from zero), saturated to `i64` (a weighted mean of
/// raws, so in range); 0 for `den = 0`. `den` is cut to its leading 32 bits (`num` with it), a
/// relative `2^-31` at most, below the weights' own error: then the division is one 64-by-32-bit
/// step per 32-bit digit of `num` instead of a 128-bit division, a long software routine on a
/// 32-bit core.
#[inline(never)]
pub(super) fn quotient(num: i128, den: u64) -> i64 {
    let cut = (64 - den.leading_zeros()).saturating_sub(32);
    let d = den >> cut;
    if d == 0 {
        return 0;
    }
    let n = (num.unsigned_abs() >> cut).saturating_add(u128::from(d / 2));
    let (mut q, mut rem) = (0u128, 0u64);
    for shift in [96u32, 64, 32, 0] {
        // rem < d < 2^32, so cur < 2^64 and the digit below 2^32.
        let cur = (rem << 32) | u64::from((n >> shift) as u32);
        let digit = if cur < d { 0 } else { cur / d };
        rem = cur - digit * d;
        q = (q << 32) | u128::from(digit);
    }
    let q = i128::try_from(q).unwrap_or(i128::MAX);
    let q = if num < 0 { -q } else { q };
    q.clamp(i128::from(i64::MIN), i128::from(i64::MAX)) as i64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rsqrt_is_within_2_pow_minus_28_everywhere() {
        let mut worst = 0.0f64;
        let mut m = 1u64 << 30;
        while m < 1 << 32 {
            for x in [m, m + 1, m + 12_345] {
                let x = x.min(u64::from(u32::MAX)) as u32;
                let exact = 2f64.powi(45) / f64::from(x).sqrt();
                let rel = (f64::from(rsqrt(x)) - exact).abs() / exact;
                worst = worst.max(rel);
            }
            m += 1 << 17;
        }
        assert!(worst < 2f64.powi(-28), "worst relative error {worst:e}");
        assert!(rsqrt(u32::MAX) >= (1 << 29) - 4);
        assert!(rsqrt(1 << 30) <= 1 << 30);
        let root = f64::from(sqrt_shifted(3 << 30));
        assert!((root - (3f64 * 2f64.powi(62)).sqrt()).abs() < 16.0);
    }

    /// The value of a sum of squares.
    fn value(x: Sq) -> f64 {
        f64::from(x.m) * 2f64.powi(x.k)
    }

    #[test]
    fn squares_and_sums_keep_31_leading_bits() {
        let raws32 = [
            0i64,
            1,
            -1,
            3,
            1 << 20,
            -(1 << 20) + 7,
            i64::from(i32::MIN),
            i64::from(i32::MAX),
        ];
        for &a in &raws32 {
            for &b in &raws32 {
                let x = Sq::of_difference(a, b, 32);
                let exact = ((a - b) as f64).powi(2);
                if a == b {
                    assert_eq!(x, Sq::ZERO);
                    continue;
                }
                assert!((1 << 30..=u32::MAX).contains(&x.m) && x.k % 2 == 0, "{x:?}");
                assert!(
                    (value(x) - exact).abs() <= exact * 2f64.powi(-30),
                    "{a} {b}: {x:?}"
                );
            }
        }
        let raws64 = [
            0i64,
            1,
            -(1 << 40) + 3,
            0x1234_5678_9abc,
            i64::MIN,
            i64::MAX,
        ];
        for &a in &raws64 {
            for &b in &raws64 {
                let x = Sq::of_difference(a, b, 64);
                let exact = (a as f64 - b as f64).powi(2);
                assert!(
                    (value(x) - exact).abs() <= exact * 2f64.powi(-29),
                    "{a} {b}: {x:?}"
                );
            }
        }
        // Sums: in order or not, with zero, across exponents, with a carry into the exponent.
        let xs = [
            Sq::of_difference(3, 0, 32),
            Sq::of_difference(1 << 20, 0, 32),
            Sq::of_difference(i64::MIN, i64::MAX, 64),
            Sq::of_difference(i64::MAX, i64::MIN, 64),
            Sq::ZERO,
        ];
        for &x in &xs {
            for &y in &xs {
                let s = x.add(y);
                assert_eq!(s, y.add(x));
                let exact = value(x) + value(y);
                assert!(
                    (value(s) - exact).abs() <= exact * 2f64.powi(-29),
                    "{x:?} + {y:?}"
                );
                assert!(s == Sq::ZERO || ((1 << 30..=u32::MAX).contains(&s.m) && s.k % 2 == 0));
            }
        }
        assert_eq!(Sq::ZERO.add(Sq::ZERO), Sq::ZERO);
        // Exact sums of 32-bit raws, their carries included, as the same mantissas.
        let big = Exact32::of_difference(i64::from(i32::MIN), i64::from(i32::MAX));
        let three = big.plus(big).plus(big);
        assert_eq!(three.carry, 2);
        let exact = 3.0 * (u32::MAX as f64).powi(2);
        let x = three.to_sq();
        assert!((value(x) - exact).abs() <= exact * 2f64.powi(-30) && x.k % 2 == 0);
        assert_eq!(Exact32::ZERO.to_sq(), Sq::ZERO);
        for (a, b) in [(5, 7), (3, 0), (1 << 20, -(1 << 20))] {
            assert_eq!(
                Exact32::of_difference(a, b).to_sq(),
                Sq::of_difference(a, b, 32)
            );
        }
        assert_eq!(Sq::of_difference(5, 7, 32), Sq { m: 1 << 30, k: -28 });
    }

    #[test]
    fn weights_follow_the_distance_ratio() {
        // unit = 2^40, ss = 4·2^40: √ratio = 1/2, so w = 2^-λ.
        let x0 = Sq::of_difference(1 << 20, 0, 32);
        let unit = Unit::new(x0);
        let x = Sq::of_difference(1 << 21, 0, 32);
        for power in 0..6 {
            let w = power_of(unit.ratio(x), power);
            let w = f64::from(w) / f64::from(W_ONE);
            assert!(
                (w - 0.5f64.powi(power as i32)).abs() < 1e-8,
                "λ = {power}: {w}"
            );
        }
        // The unit itself weighs one (up to the roots' rounding).
        assert!(unit.ratio(x0).abs_diff(W_ONE) < 16);
        // 2^11 times the distance: 2^-33, below the weights' resolution.
        let far = Sq::of_difference(i64::from(i32::MAX), 0, 32);
        assert_eq!(power_of(unit.ratio(far), 3), 0);
        // Below the limit, t^λ stays below 2^31.
        for power in [1, 2, 3, 5, 8, 16, 31, 100] {
            let limit = ratio_limit(power);
            assert!(limit > W_ONE);
            assert!(power_of(limit, power) < 1 << 31, "λ = {power}");
        }
    }

    #[test]
    fn quotients_are_rounded_and_rescaling_exact() {
        assert_eq!(quotient(7, 2), 4);
        assert_eq!(quotient(-7, 2), -4);
        assert_eq!(quotient(5, 3), 2);
        assert_eq!(quotient(-5, 3), -2);
        assert_eq!(quotient(i128::from(i64::MIN) << 30, 1 << 30), i64::MIN);
        assert_eq!(quotient(1, 0), 0);
        // A divisor of more than 32 bits: within 2^-31 relative.
        let (num, den) = (-(987_654_321_987_654_321i128 << 20), 0x1234_5678_9abcu64);
        let exact = num as f64 / den as f64;
        let q = quotient(num, den) as f64;
        assert!(
            (q - exact).abs() <= exact.abs() * 2f64.powi(-31) + 1.0,
            "{q} against {exact}"
        );
        let (n, d) = rescale(-(3i128 << 80), 1 << 40, W_ONE / 4);
        assert_eq!((n, d), (-(3i128 << 78), 1 << 38));
    }
}
