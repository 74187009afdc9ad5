//! The relative-weight Shepard path for scalars with a small range (fixed point; see
//! [`Scalar::RELATIVE_WEIGHTS`]).
//!
//! `Σ w_r q_r / Σ w_r` is unchanged when every weight is multiplied by a common factor, so this
//! path uses `w_r = (d_u / d_r)^λ = (ss_u / ss_r)^(λ/2)` with `ss` the squared VE distance and `u`
//! the nearest rule met so far: weights about one or less. It computes on the values' raw integers
//! ([`Scalar::raw_bits`]) with the kernels of `fixed_kernel`: squared distances exact for 32-bit
//! raws and as a mantissa and an exponent for 64-bit ones, weights in units of `2^-30` by a
//! reciprocal square root, `Σ w·q` and `Σ w` exact, one division per conclusion. One pass over
//! the rules: when a rule is clearly nearer than the unit, the sums so far are rescaled and it
//! becomes the unit (rarely, once the nearest rules have been met). The actions of a greedy step
//! share the state part of each rule's distance. The float types never take this path.

use super::fixed_kernel::{
    power_of, quotient, ratio_limit, rescale, Exact32, Sq, SquareSum, Unit, W_ONE,
};
use super::outcome::Conclusion;
use crate::rulebase::RuleBase;
use crate::scalar::Scalar;
use crate::space::{Located, Space};

/// Rules whose state parts of the squared distance are computed together, in one stack buffer.
const BLOCK: usize = 16;

/// Actions per pass over the rules.
const GROUP: usize = 4;

/// Shepard conclusion at a full VE query by relative weights. A zero distance is a hit on the
/// first such rule, as in [`crate::five`].
pub(crate) fn shepard<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    query_ve: &[S; D],
) -> Conclusion<S> {
    let action = query_ve.get(D - 1).copied().unwrap_or(S::ZERO);
    let mut out = [Conclusion {
        value: S::ZERO,
        hit: None,
    }];
    group(space, rules, query_ve, &[action], &mut out);
    let [c] = out;
    c
}

/// `Q(s, a)` for the actions in `pending` (those without an exact hit) at the located state,
/// written to `out[a]`.
pub(crate) fn pending_values<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    located: &Located<S, D>,
    pending: &[u16],
    out: &mut [S],
) {
    let action_ve = space.action_ves();
    for chunk in pending.chunks(GROUP) {
        let mut actions = [S::ZERO; GROUP];
        for (v, &a) in actions.iter_mut().zip(chunk) {
            *v = action_ve.get(usize::from(a)).copied().unwrap_or(S::ZERO);
        }
        let k = chunk.len();
        let mut values = [Conclusion {
            value: S::ZERO,
            hit: None,
        }; GROUP];
        if let (Some(actions), Some(values)) = (actions.get(..k), values.get_mut(..k)) {
            group(space, rules, &located.ve, actions, values);
        }
        for (c, &a) in values.iter().zip(chunk) {
            if let Some(slot) = out.get_mut(usize::from(a)) {
                *slot = c.value;
            }
        }
    }
}

/// The conclusions at the state `state_ve` (its action slot ignored) with each of `actions` in
/// the action slot, into `out` (at most [`GROUP`]).
#[inline(always)]
fn group<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state_ve: &[S; D],
    actions: &[S],
    out: &mut [Conclusion<S>],
) {
    if S::RAW_WIDTH <= 32 {
        if rules.has_dont_care() {
            group_in::<S, Exact32, D, N, P, true>(space, rules, state_ve, actions, out);
        } else {
            group_in::<S, Exact32, D, N, P, false>(space, rules, state_ve, actions, out);
        }
    } else if rules.has_dont_care() {
        group_in::<S, Sq, D, N, P, true>(space, rules, state_ve, actions, out);
    } else {
        group_in::<S, Sq, D, N, P, false>(space, rules, state_ve, actions, out);
    }
}

/// The squared distances over the state dimensions (all but the last) of rules
/// `start .. start + ss.len()` to `state`.
#[inline(always)]
fn state_part<S: Scalar, T: SquareSum, const D: usize>(
    columns: &[&[S]; D],
    state: &[S; D],
    start: usize,
    ss: &mut [T],
) {
    for s in ss.iter_mut() {
        *s = T::ZERO;
    }
    let len = ss.len();
    for (column, &x) in columns.iter().zip(state.iter()).take(D - 1) {
        let x = x.raw_bits();
        let column = column.get(start..start + len).unwrap_or(&[]);
        for (s, &v) in ss.iter_mut().zip(column) {
            *s = s.plus(T::of_difference(v.raw_bits(), x));
        }
    }
}

/// [`state_part`] for a rule base with don't cares: a don't-care antecedent adds a zero square
/// (the rule's value there is taken to be the state's, see [`RuleBase::ve_toward`]).
#[inline(never)]
fn state_part_masked<S: Scalar, T: SquareSum, const D: usize, const N: usize>(
    rules: &RuleBase<S, D, N>,
    state: &[S; D],
    start: usize,
    ss: &mut [T],
) {
    for (i, s) in ss.iter_mut().enumerate() {
        *s = T::ZERO;
        if let Some(ve) = rules.ve_toward(start + i, state) {
            for (&v, &x) in ve.iter().zip(state.iter()).take(D - 1) {
                *s = s.plus(T::of_difference(v.raw_bits(), x.raw_bits()));
            }
        }
    }
}

/// One action's sums, with weights relative to `unit`, the nearest rule met so far (within
/// [`ratio_limit`]): rescaled when a nearer one comes.
#[derive(Clone, Copy)]
struct Sums {
    unit: Unit,
    /// The first rule at distance zero: a hit.
    hit: Option<usize>,
    num: i128,
    den: u64,
}

impl Sums {
    const EMPTY: Self = Self {
        unit: Unit::NONE,
        hit: None,
        num: 0,
        den: 0,
    };

    /// Rule `r` at the squared distance `x`, nearer than the unit: the new unit. Returns the
    /// rule's weight.
    #[cold]
    #[inline(never)]
    fn nearer(&mut self, x: Sq, r: usize, power: u32) -> u32 {
        if x == Sq::ZERO {
            // Against a zero unit every later weight is zero; the hit decides.
            if self.hit.is_none() {
                self.hit = Some(r);
            }
            self.unit = Unit {
                root: 0,
                m: x.m,
                k: x.k,
            };
            return 0;
        }
        let unit = Unit::new(x);
        if self.den != 0 {
            let old = Sq {
                m: self.unit.m,
                k: self.unit.k,
            };
            let f = power_of(unit.ratio(old), power);
            (self.num, self.den) = rescale(self.num, self.den, f);
        }
        self.unit = unit;
        W_ONE
    }
}

/// Significant bits of the consequents in the sums: with weights below `2^31`, `BLOCK` products
/// add up below `2^63`.
const Q_BITS: u32 = 63 - 31 - BLOCK.ilog2();

/// The shift that brings every raw consequent of `q` within [`Q_BITS`] bits (0 for most bases
/// in I16F16: a shift loses resolution only where the consequents reach `2^(Q_BITS − 1)` raw).
fn consequent_shift<S: Scalar>(q: &[S]) -> u32 {
    // The bit length of the OR of the magnitudes is that of the largest.
    let most = q.iter().fold(0, |acc, x| acc | x.raw_bits().unsigned_abs());
    (64 - most.leading_zeros() + 1).saturating_sub(Q_BITS)
}

/// `q` shifted right by `shift`, rounded to nearest (ties up), in 32-bit arithmetic for 32-bit
/// raws.
#[inline(always)]
fn shifted<S: Scalar>(q: i64, shift: u32) -> i32 {
    if shift == 0 {
        q as i32
    } else if S::RAW_WIDTH <= 32 {
        (((q as i32) >> (shift - 1)) + 1) >> 1
    } else {
        (((q >> (shift - 1)) + 1) >> 1) as i32
    }
}

/// [`group`] with squared distances summed as `T`: one pass over the rules; `MASKED` for a rule
/// base with a don't care.
#[inline(never)]
fn group_in<
    S: Scalar,
    T: SquareSum,
    const D: usize,
    const N: usize,
    const P: usize,
    const MASKED: bool,
>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state_ve: &[S; D],
    actions: &[S],
    out: &mut [Conclusion<S>],
) {
    let columns = rules.ve_columns();
    let action_column = columns.get(D - 1).copied().unwrap_or(&[]);
    let q = rules.q();
    let n = rules.len();
    let power = space.shepard().power;
    let limit = ratio_limit(power);
    let q_shift = consequent_shift(q);
    let mut sums = [Sums::EMPTY; GROUP];
    let mut ss = [T::ZERO; BLOCK];
    let mut qb = [0i32; BLOCK];
    let mut start = 0;
    while start < n {
        let len = (n - start).min(BLOCK);
        let (Some(ss), Some(qb), Some(ra), Some(qs)) = (
            ss.get_mut(..len),
            qb.get_mut(..len),
            action_column.get(start..start + len),
            q.get(start..start + len),
        ) else {
            break;
        };
        // A copy of the loop per case (`MASKED`), so that a rule base without a don't care
        // runs the loop it ran before they existed.
        if MASKED {
            state_part_masked(rules, state_ve, start, ss);
        } else {
            state_part(&columns, state_ve, start, ss);
        }
        for (b, &x) in qb.iter_mut().zip(qs) {
            *b = shifted::<S>(x.raw_bits(), q_shift);
        }
        for (acc, &a) in sums.iter_mut().zip(actions) {
            let a = a.raw_bits();
            let mut s = *acc;
            // The block's `Σ q·w`, exact in 64 bits (see `Q_BITS`).
            let mut part = 0i64;
            for (r, ((&x, &v), &qr)) in ss.iter().zip(ra).zip(qb.iter()).enumerate() {
                let x = x.plus(T::of_difference(v.raw_bits(), a)).to_sq();
                let t = if x.k < s.unit.k {
                    u32::MAX
                } else {
                    s.unit.ratio(x)
                };
                let w = if t <= limit {
                    power_of(t, power)
                } else {
                    s.num = s.num.wrapping_add(i128::from(part));
                    part = 0;
                    s.nearer(x, start + r, power)
                };
                part = part.wrapping_add(i64::from(qr) * i64::from(w as i32));
                s.den = s.den.wrapping_add(u64::from(w));
            }
            s.num = s.num.wrapping_add(i128::from(part));
            *acc = s;
        }
        start += len;
    }
    for (c, s) in out.iter_mut().zip(&sums) {
        *c = match s.hit {
            Some(h) => Conclusion {
                value: q.get(h).copied().unwrap_or(S::ZERO),
                hit: Some(h),
            },
            None => Conclusion {
                value: S::from_raw_bits(quotient(s.num << q_shift, s.den)),
                hit: None,
            },
        };
    }
}
