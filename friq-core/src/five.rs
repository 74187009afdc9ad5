//! Fuzzy Rule Interpolation in Vague Environment: scaled distances, Shepard conclusion, weights,
//! exact hits and the greedy action (paper eq. (2), (3), (7); spec §4.6–4.9).
//!
//! Every `f64` sum runs in the reference's order (dimensions in order from zero; rules in rule
//! order), so the `f64` results are bit-identical to FRIRL-C's; `f32` splits its Shepard sums
//! into four partial sums ([`LaneSum`]), the same on every target. Each loop separates the work
//! that is independent per rule (squares, square roots, powers and divisions, which the compiler
//! vectorizes) from the sums: on hosts in chunks of eight rules (32 with split sums), so that
//! the processor overlaps one chunk's chain of additions with the next chunk's divisions; on
//! 32-bit Arm in two phases per block of 64 rules, which suits an in-order core without SIMD.

use crate::error::{Error, Result};
use crate::rulebase::{cell_key, RuleBase};
use crate::scalar::Scalar;
use crate::space::{Located, PowerMode, Space};
use heapless::Vec;

/// Rules per block of the two-phase loops: the Shepard loops where [`FUSED_CHUNKS`] is off,
/// [`weights`], and the search for the first non-finite weight.
const BLOCK: usize = 64;

/// Rules per chunk of the Shepard loops. The weights of a chunk are independent and vectorize;
/// the sums after them are a chain of dependent additions in rule order. In one loop the
/// processor overlaps the chain of one chunk with the square roots and divisions of the next,
/// which two phases per block of 64 rules kept apart: conclusions at 4096 rules ran at 1.5 to
/// 1.8 times the throughput in f64 and 1.2 times in f32 (criterion, side by side). Eight is a
/// multiple of every [`Scalar::SUM_LANES`], so a chunk's terms go to the partial sums in the
/// same order as rule by rule.
const CHUNK: usize = 8;

/// Whether the Shepard loops run in chunks of [`CHUNK`] (fused) rather than in two phases per
/// block of [`BLOCK`]. The fused loops pay off where the compiler has vector registers and the
/// processor runs out of order; on a Cortex-M4F (no SIMD, in order) they made an interpolated
/// f32 decision cost 20,233 instructions instead of 14,145, so 32-bit Arm keeps the blocks. Both
/// give the same bits (a unit test compares them).
const FUSED_CHUNKS: bool = !cfg!(target_arch = "arm");

/// Whether split Shepard sums add whole groups of [`Scalar::SUM_LANES`] rules with the lanes
/// written out one by one (partial sums in locals) rather than as loops over the lanes. On
/// 32-bit Arm at `opt-level = "s"` the loops were not unrolled and kept the partial sums in
/// memory: with four partial sums an interpolated f32 decision on the Cortex-M4F cost 19,902
/// instructions, written out 14,279 (one partial sum: 14,144). On hosts the compiler vectorizes
/// the loops, and written out they measured slower (f32 at 4096 rules, interpolated, before the
/// chunks of [`WIDE`]: conclusion 0.87 instead of 0.93 G/s, best action 0.94 instead of 1.29).
/// Both give the same bits.
const UNROLLED_LANES: bool = cfg!(target_arch = "arm");

/// Pending actions per pass over the rules of the direct greedy step.
const PENDING_GROUP: usize = 4;

/// Most partial sums of a [`LaneSum`].
const MAX_LANES: usize = 8;

/// `$body` once for each lane `L` of `0..$k`, with `L` a constant: partial sums indexed by it
/// stay in registers even where the compiler unrolls no loops (`opt-level = "s"` on the
/// Cortex-M4F, where a loop over the lanes kept them in memory and made an interpolated decision
/// with four partial sums 41 % dearer).
macro_rules! each_lane {
    (2, $body:block) => {
        each_lane!(@[0 1], $body)
    };
    (4, $body:block) => {
        each_lane!(@[0 1 2 3], $body)
    };
    (8, $body:block) => {
        each_lane!(@[0 1 2 3 4 5 6 7], $body)
    };
    (@[$($lane:literal)*], $body:block) => {{
        $({
            const L: usize = $lane;
            $body
        })*
    }};
}

/// Runs `$body` on every whole group of `$k` (2, 4 or 8, at run time; anything else counts as
/// 8) elements of `$xs` (and of `$ys`), as arrays, one lane `L` at a time; evaluates to the
/// number of elements taken.
macro_rules! lane_groups {
    (@$k:tt, $xs:expr, |$x:ident| $body:expr) => {{
        let mut taken = 0;
        for chunk in $xs.chunks_exact($k) {
            if let Some($x) = chunk.first_chunk::<$k>() {
                each_lane!($k, {
                    $body;
                });
            }
            taken += $k;
        }
        taken
    }};
    (@$k:tt, $xs:expr, $ys:expr, |$x:ident, $y:ident| $body:expr) => {{
        let mut taken = 0;
        for (cx, cy) in $xs.chunks_exact($k).zip($ys.chunks_exact($k)) {
            if let (Some($x), Some($y)) = (cx.first_chunk::<$k>(), cy.first_chunk::<$k>()) {
                each_lane!($k, {
                    $body;
                });
            }
            taken += $k;
        }
        taken
    }};
    ($k:expr, $($rest:tt)*) => {
        match $k {
            2 => lane_groups!(@2, $($rest)*),
            4 => lane_groups!(@4, $($rest)*),
            _ => lane_groups!(@8, $($rest)*),
        }
    };
}

/// A Shepard sum (`Σ w` or `Σ w·q` over the rules) in [`Scalar::SUM_LANES`] partial sums: rule
/// `r` goes into partial sum `r mod SUM_LANES`, and [`LaneSum::total`] adds the partial sums
/// pairwise. With one lane (`f64`, fixed point) it is the plain sum in rule order, the
/// reference's; `f32` has four. Every FIVE path and every [`WeightCache`] sums through it, so
/// cached and direct results are the same bits for every type, and a device's the host's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneSum<S> {
    lanes: [S; MAX_LANES],
}

impl<S: Scalar> Default for LaneSum<S> {
    fn default() -> Self {
        Self {
            lanes: [S::ZERO; MAX_LANES],
        }
    }
}

impl<S: Scalar> LaneSum<S> {
    /// The number of partial sums in use (checked at compile time: 1, 2, 4 or 8).
    const LANES: usize = {
        assert!(
            matches!(S::SUM_LANES, 1 | 2 | 4 | 8),
            "Scalar::SUM_LANES is 1, 2, 4 or 8"
        );
        S::SUM_LANES
    };

    /// Adds rule `rule`'s term.
    #[inline(always)]
    pub fn add(&mut self, rule: usize, x: S) {
        if let Some(l) = self.lanes.get_mut(rule & (Self::LANES - 1)) {
            *l = *l + x;
        }
    }

    /// Adds the terms of rules `start ..`, in rule order.
    #[inline(always)]
    pub fn add_all(&mut self, start: usize, xs: &[S]) {
        if UNROLLED_LANES && Self::LANES > 1 {
            let taken = groups_unrolled(None, Some(&mut self.lanes), Self::LANES, start, xs, xs);
            for (i, &x) in xs.iter().enumerate().skip(taken) {
                self.add(start + i, x);
            }
            return;
        }
        if let (1, Some(l0)) = (Self::LANES, self.lanes.first_mut()) {
            for &x in xs {
                *l0 = *l0 + x;
            }
            return;
        }
        if !start.is_multiple_of(Self::LANES) {
            for (i, &x) in xs.iter().enumerate() {
                self.add(start + i, x);
            }
            return;
        }
        let Some(lanes) = self.lanes.get_mut(..Self::LANES) else {
            return;
        };
        let mut chunks = xs.chunks_exact(Self::LANES);
        for block in &mut chunks {
            for (l, &x) in lanes.iter_mut().zip(block) {
                *l = *l + x;
            }
        }
        for (l, &x) in lanes.iter_mut().zip(chunks.remainder()) {
            *l = *l + x;
        }
    }

    /// Adds the products `w[i]·q[i]` of rules `start + i`, in rule order.
    #[inline(always)]
    pub fn add_products(&mut self, start: usize, w: &[S], q: &[S]) {
        if UNROLLED_LANES && Self::LANES > 1 {
            let taken = groups_unrolled(Some(&mut self.lanes), None, Self::LANES, start, w, q);
            for (i, (&wi, &qi)) in w.iter().zip(q).enumerate().skip(taken) {
                self.add(start + i, wi * qi);
            }
            return;
        }
        if let (1, Some(l0)) = (Self::LANES, self.lanes.first_mut()) {
            for (&wi, &qi) in w.iter().zip(q) {
                *l0 = *l0 + wi * qi;
            }
            return;
        }
        if !start.is_multiple_of(Self::LANES) {
            for (i, (&wi, &qi)) in w.iter().zip(q).enumerate() {
                self.add(start + i, wi * qi);
            }
            return;
        }
        let n = w.len().min(q.len());
        let (Some(lanes), Some(w), Some(q)) =
            (self.lanes.get_mut(..Self::LANES), w.get(..n), q.get(..n))
        else {
            return;
        };
        let (mut wc, mut qc) = (w.chunks_exact(Self::LANES), q.chunks_exact(Self::LANES));
        for (wb, qb) in (&mut wc).zip(&mut qc) {
            for ((l, &wi), &qi) in lanes.iter_mut().zip(wb).zip(qb) {
                *l = *l + wi * qi;
            }
        }
        for ((l, &wi), &qi) in lanes.iter_mut().zip(wc.remainder()).zip(qc.remainder()) {
            *l = *l + wi * qi;
        }
    }

    /// Adds `w[i]·q[i]` to `num` and `w[i]` to `den` for rules `start + i`: with one lane, or
    /// on 32-bit Arm, in a single pass (the chains interleave), otherwise as
    /// [`LaneSum::add_products`] and [`LaneSum::add_all`].
    #[inline(always)]
    pub fn add_weighted(num: &mut Self, den: &mut Self, start: usize, w: &[S], q: &[S]) {
        if UNROLLED_LANES && Self::LANES > 1 {
            let taken = groups_unrolled(
                Some(&mut num.lanes),
                Some(&mut den.lanes),
                Self::LANES,
                start,
                w,
                q,
            );
            for (i, (&wi, &qi)) in w.iter().zip(q).enumerate().skip(taken) {
                num.add(start + i, wi * qi);
                den.add(start + i, wi);
            }
            return;
        }
        if let (1, Some(n0), Some(d0)) = (Self::LANES, num.lanes.first_mut(), den.lanes.first_mut())
        {
            for (&wi, &qi) in w.iter().zip(q) {
                *n0 = *n0 + wi * qi;
                *d0 = *d0 + wi;
            }
            return;
        }
        num.add_products(start, w, q);
        den.add_all(start, w);
    }

    /// The sum: the partial sums added pairwise, neighbours first
    /// (`((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7))` for eight).
    #[inline(always)]
    pub fn total(&self) -> S {
        let [l0, l1, l2, l3, l4, l5, l6, l7] = self.lanes;
        match Self::LANES {
            1 => l0,
            2 => l0 + l1,
            4 => (l0 + l1) + (l2 + l3),
            _ => ((l0 + l1) + (l2 + l3)) + ((l4 + l5) + (l6 + l7)),
        }
    }
}

/// The whole groups of `k` (2, 4 or 8) rules of `w` added to partial sums as [`LaneSum`] adds
/// them, with the lanes written out (see [`UNROLLED_LANES`]): `w[i]·q[i]` to `num[i mod k]` and
/// `w[i]` to `den[i mod k]`, for whichever of the two is given. `start`, the first rule's
/// index, must be a multiple of `k` (otherwise nothing is added). Returns the number of rules
/// added; the caller adds the rest one by one.
#[inline(always)]
fn groups_unrolled<S: Scalar>(
    num: Option<&mut [S; MAX_LANES]>,
    den: Option<&mut [S; MAX_LANES]>,
    k: usize,
    start: usize,
    w: &[S],
    q: &[S],
) -> usize {
    if !start.is_multiple_of(k) {
        return 0;
    }
    let n = w.len().min(q.len());
    match (num, den) {
        (None, None) => 0,
        (None, Some(den)) => {
            let mut b = *den;
            let taken = lane_groups!(k, w, |w| b[L] = b[L] + w[L]);
            *den = b;
            taken
        }
        (Some(num), None) => {
            let (w, q) = (w.get(..n).unwrap_or(&[]), q.get(..n).unwrap_or(&[]));
            let mut a = *num;
            let taken = lane_groups!(k, w, q, |w, q| a[L] = a[L] + w[L] * q[L]);
            *num = a;
            taken
        }
        (Some(num), Some(den)) => {
            let (w, q) = (w.get(..n).unwrap_or(&[]), q.get(..n).unwrap_or(&[]));
            let (mut a, mut b) = (*num, *den);
            let taken = lane_groups!(k, w, q, |w, q| {
                a[L] = a[L] + w[L] * q[L];
                b[L] = b[L] + w[L];
            });
            (*num, *den) = (a, b);
            taken
        }
    }
}

/// The result of a FIVE conclusion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conclusion<S> {
    /// The interpolated (or exactly hit) Q value.
    pub value: S,
    /// The rule hit exactly, if the query sits on a rule's universe point.
    pub hit: Option<usize>,
}

/// How a weight computation came out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Weighting {
    /// The query sits exactly on rule `h`; no weights are computed.
    Hit(usize),
    /// Normalised weights were written for every rule.
    Spread,
}

/// Euclidean distance in VE units between two located points, summed in dimension order from
/// zero (the reference's order; the result's bits depend on it).
#[inline(always)]
pub(crate) fn distance<S: Scalar, const D: usize>(a: &[S; D], b: &[S; D]) -> S {
    let mut s = S::ZERO;
    for (&x, &y) in a.iter().zip(b.iter()) {
        let d = x - y;
        s = s + d * d;
    }
    s.sqrt()
}

/// Calls `$body` with `$w` bound to a weight function `d ↦ 1/d^λ` specialised for the common
/// powers, so the inner loops see a constant power (no loop, no branch per rule).
macro_rules! with_weight {
    ($shepard:expr, |$w:ident| $body:expr) => {{
        let shepard = $shepard;
        match (shepard.mode, shepard.power) {
            (PowerMode::Multiplied, 3) => {
                let $w = |d: S| S::ONE / (d * d * d);
                $body
            }
            (PowerMode::Multiplied, 5) => {
                let $w = |d: S| S::ONE / ((((d * d) * d) * d) * d);
                $body
            }
            (PowerMode::Multiplied, 2) => {
                let $w = |d: S| S::ONE / (d * d);
                $body
            }
            (PowerMode::Multiplied, p) => {
                let $w = move |d: S| S::ONE / d.powi_chain(p);
                $body
            }
            (PowerMode::Exact, p) => {
                let $w = move |d: S| S::ONE / d.powi_exact(p);
                $body
            }
        }
    }};
}

/// Phase one for rules `start .. start + out.len()`: the squared state-and-action distance of
/// every rule of the block to `query` over the first `dims` antecedents, summed in dimension
/// order.
#[inline(always)]
fn block_sum_of_squares<S: Scalar, const D: usize>(
    columns: &[&[S]; D],
    query: &[S; D],
    dims: usize,
    start: usize,
    out: &mut [S],
) {
    for s in out.iter_mut() {
        *s = S::ZERO;
    }
    let len = out.len();
    for (column, &q) in columns.iter().zip(query.iter()).take(dims) {
        let column = column.get(start..start + len).unwrap_or(&[]);
        for (s, &v) in out.iter_mut().zip(column) {
            let d = v - q;
            *s = *s + d * d;
        }
    }
}

/// Phases one and two of a block: the Shepard weights of rules `start .. start + w.len()` at
/// `query`, written to `w`. Returns the first rule whose weight is not finite (a zero or
/// underflowed distance), which the callers treat as an exact hit.
#[inline(always)]
fn block_weights<S: Scalar, const D: usize, const P: usize>(
    space: &Space<S, D, P>,
    columns: &[&[S]; D],
    query: &[S; D],
    start: usize,
    w: &mut [S],
) -> Option<usize> {
    block_sum_of_squares(columns, query, D, start, w);
    let mut zero = false;
    with_weight!(space.shepard(), |weight| {
        for x in w.iter_mut() {
            let d = x.sqrt();
            *x = weight(d);
            zero |= !x.is_finite();
        }
    });
    if zero {
        Some(
            w.iter()
                .position(|x| !x.is_finite())
                .map_or(start, |i| start + i),
        )
    } else {
        None
    }
}

/// The squared distance of rule `r` to `query` over the first `dims` antecedents, summed in
/// dimension order from zero (as [`block_sum_of_squares`] and [`chunk_sum_of_squares`]).
#[inline(always)]
fn rule_sum_of_squares<S: Scalar, const D: usize>(
    columns: &[&[S]; D],
    query: &[S; D],
    dims: usize,
    r: usize,
) -> S {
    let mut s = S::ZERO;
    for (column, &q) in columns.iter().zip(query.iter()).take(dims) {
        let d = column.get(r).copied().unwrap_or(S::ZERO) - q;
        s = s + d * d;
    }
    s
}

/// The squared distances of rules `start .. start + K` to `query` over the first `dims`
/// antecedents, summed in dimension order from zero; `None` past the last whole chunk.
#[inline(always)]
fn chunk_sum_of_squares<S: Scalar, const D: usize, const K: usize>(
    columns: &[&[S]; D],
    query: &[S; D],
    dims: usize,
    start: usize,
) -> Option<[S; K]> {
    let mut s = [S::ZERO; K];
    for (column, &q) in columns.iter().zip(query.iter()).take(dims) {
        let column = column.get(start..start + K)?;
        for (x, &v) in s.iter_mut().zip(column) {
            let d = v - q;
            *x = *x + d * d;
        }
    }
    Some(s)
}

/// Rules per chunk of the host's Shepard conclusion for types with split sums
/// ([`Scalar::SUM_LANES`] > 1), whose sums no longer bound the loop: the compiler then computes
/// a chunk's weights four rules wide. f32 at 4096 rules, interpolated (criterion, one run each,
/// with weights computed rule by rule into blocks of these sizes): 1.02 G rules/s in blocks of
/// 32, 0.97 in 16, 0.87 in 64 and 128, 0.93 in the [`CHUNK`] of eight; as chunks of 32,
/// 1.07. `f64` keeps [`CHUNK`]: in blocks of 32 its conclusion fell from 0.39 to 0.35 G/s.
const WIDE: usize = 32;

/// The first of rules `0..n` whose weight at `query` is not finite (see [`shepard`]).
fn first_non_finite<S: Scalar, const D: usize, const P: usize>(
    space: &Space<S, D, P>,
    columns: &[&[S]; D],
    query: &[S; D],
    n: usize,
) -> Option<usize> {
    let mut block = [S::ZERO; BLOCK];
    let mut start = 0;
    while start < n {
        let len = (n - start).min(BLOCK);
        let w = block.get_mut(..len)?;
        if let Some(r) = block_weights(space, columns, query, start, w) {
            return Some(r);
        }
        start += len;
    }
    None
}

/// Shepard interpolation over all rules: `Σ w_r q_r / Σ w_r` with `w_r = 1 / d_r^λ`.
///
/// Callers have ruled out an exact hit via the cell index; a weight can still be infinite (or
/// NaN) when a distance is zero or so small that `1/d^λ` overflows — two universe points sharing
/// a VE value in a low-precision type, or VE gaps whose squares underflow — and that rule is then
/// treated as a hit (the first such rule), as the reference's scan would. A zero distance with a
/// finite weight (λ = 0, where every weight is 1) is an ordinary weight: λ = 0 gives the mean.
/// The cached paths decline every computation with a non-finite weight sum, so they agree with
/// this one bit for bit (found by the `five_eval` fuzz target).
fn shepard<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    query_ve: &[S; D],
) -> Conclusion<S> {
    if S::RELATIVE_WEIGHTS {
        return crate::relative::shepard(space, rules, query_ve);
    }
    if FUSED_CHUNKS && S::SUM_LANES > 1 {
        shepard_fused::<S, D, N, P, WIDE, false>(space, rules, query_ve)
    } else if FUSED_CHUNKS {
        shepard_fused::<S, D, N, P, CHUNK, true>(space, rules, query_ve)
    } else {
        shepard_blocked(space, rules, query_ve)
    }
}

/// [`shepard`] in chunks of `K` rules, each chunk's weights then its terms; with `DEFER`, a
/// chunk's terms are added after the next chunk's weights are computed.
///
/// `DEFER` is for one chain of sums in rule order (f64): the divider then has the next chunk's
/// square roots and divisions queued while the chunk's additions wait on each other, and the
/// processor keeps both busy. f64 at 4096 rules, interpolated (criterion, nine rounds in a quiet
/// hour alternating with the build before): 0.394–0.418 G rules/s instead of 0.373–0.395, and at
/// 110 rules about the same; in a noisy hour, within the noise. The divider alone bounds it at
/// about 0.48 here (a square root and a division take 2.06 ns a rule in a loop of nothing else;
/// docs/performance-log.md, item 27). With f32's four partial sums in
/// chunks of [`WIDE`] it cost 10 % (1.03 → 0.92 G/s), so f32 adds each chunk's terms at once.
/// The order of every sum is the same either way, and so are the bits.
#[inline(always)]
fn shepard_fused<
    S: Scalar,
    const D: usize,
    const N: usize,
    const P: usize,
    const K: usize,
    const DEFER: bool,
>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    query_ve: &[S; D],
) -> Conclusion<S> {
    let columns = rules.ve_columns();
    let q = rules.q();
    let n = rules.len();
    let mut num = LaneSum::default();
    let mut den = LaneSum::default();
    let mut zero = false;
    with_weight!(space.shepard(), |weight| {
        let mut start = 0;
        // With `DEFER`, the chunk before: its weights, consequents and first rule.
        let mut deferred: Option<([S; K], &[S], usize)> = None;
        while let (Some(ss), Some(qs)) = (
            chunk_sum_of_squares::<S, D, K>(&columns, query_ve, D, start),
            q.get(start..start + K),
        ) {
            let w = ss.map(|x| weight(x.sqrt()));
            zero |= w.iter().any(|x| !x.is_finite());
            if DEFER {
                if let Some((w, qs, first)) = deferred.replace((w, qs, start)) {
                    LaneSum::add_weighted(&mut num, &mut den, first, &w, qs);
                }
            } else {
                LaneSum::add_weighted(&mut num, &mut den, start, &w, qs);
            }
            start += K;
        }
        if let Some((w, qs, first)) = deferred {
            LaneSum::add_weighted(&mut num, &mut den, first, &w, qs);
        }
        for (r, &qr) in q.iter().enumerate().take(n).skip(start) {
            let w = weight(rule_sum_of_squares(&columns, query_ve, D, r).sqrt());
            zero |= !w.is_finite();
            num.add(r, w * qr);
            den.add(r, w);
        }
    });
    if zero {
        if let Some(r) = first_non_finite(space, &columns, query_ve, n) {
            return Conclusion {
                value: q.get(r).copied().unwrap_or(S::ZERO),
                hit: Some(r),
            };
        }
    }
    Conclusion {
        value: num.total() / den.total(),
        hit: None,
    }
}

/// [`shepard`] in two phases per block of [`BLOCK`] rules: all the block's weights, then all its
/// terms.
#[inline(always)]
fn shepard_blocked<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    query_ve: &[S; D],
) -> Conclusion<S> {
    let columns = rules.ve_columns();
    let q = rules.q();
    let n = rules.len();
    let mut num = LaneSum::default();
    let mut den = LaneSum::default();
    let mut block = [S::ZERO; BLOCK];
    let mut start = 0;
    while start < n {
        let len = (n - start).min(BLOCK);
        let (w, qs) = match (block.get_mut(..len), q.get(start..start + len)) {
            (Some(w), Some(qs)) => (w, qs),
            _ => break,
        };
        if let Some(r) = block_weights(space, &columns, query_ve, start, w) {
            return Conclusion {
                value: q.get(r).copied().unwrap_or(S::ZERO),
                hit: Some(r),
            };
        }
        LaneSum::add_weighted(&mut num, &mut den, start, w, qs);
        start += len;
    }
    Conclusion {
        value: num.total() / den.total(),
        hit: None,
    }
}

/// FIVE conclusion `Q(x)` at a full antecedent vector `x` (states then action value): the first
/// exactly hit rule's consequent, otherwise Shepard interpolation over every rule (eq. (2)).
///
/// Edge cases: an exact hit (every antecedent on the same universe point as a rule) returns that
/// rule's `q` exactly, the first such rule in rule order; a Shepard power of 0 gives the mean of
/// all consequents; values on a universe's border are ordinary values.
///
/// # Errors
/// [`Error::EmptyRuleBase`]; otherwise as [`Space::locate`] (NaN/∞ → `NotFinite`, outside a
/// universe → `OutsideUniverse`, wrong length → `WrongDimensionCount`).
pub fn conclusion<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    x: &[S],
) -> Result<Conclusion<S>> {
    let located = space.locate(x)?;
    conclusion_located(space, rules, &located)
}

/// [`conclusion`] for an already located query.
///
/// # Errors
/// [`Error::EmptyRuleBase`].
#[inline]
pub fn conclusion_located<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    located: &Located<S, D>,
) -> Result<Conclusion<S>> {
    if rules.is_empty() {
        return Err(Error::EmptyRuleBase);
    }
    if let Some(h) = rules.exact(&located.index) {
        let value = rules.q().get(h).copied().unwrap_or(S::ZERO);
        return Ok(Conclusion {
            value,
            hit: Some(h),
        });
    }
    Ok(shepard(space, rules, &located.ve))
}

/// Normalised Shepard weights `w_r / Σ w` at `x`, written to `out[r]` for every rule, or the
/// exactly hit rule.
///
/// # Errors
/// [`Error::CapacityExceeded`] if `out` is shorter than the rule base, [`Error::EmptyRuleBase`],
/// or a location error of [`Space::locate`].
pub fn weights<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    x: &[S],
    out: &mut [S],
) -> Result<Weighting> {
    if out.len() < rules.len() {
        return Err(Error::CapacityExceeded {
            capacity: out.len() as u32,
        });
    }
    let located = space.locate(x)?;
    if rules.is_empty() {
        return Err(Error::EmptyRuleBase);
    }
    if let Some(h) = rules.exact(&located.index) {
        return Ok(Weighting::Hit(h));
    }
    let n = rules.len();
    let out = out.get_mut(..n).unwrap_or(&mut []);
    let columns = rules.ve_columns();
    let mut sum = LaneSum::default();
    let mut start = 0;
    // Two phases per block here: the one chain (`Σ w`) is short, and a fused loop measured
    // slower in f32 (0.9 of the throughput at 4096 rules, criterion, side by side).
    for w in out.chunks_mut(BLOCK) {
        if let Some(r) = block_weights(space, &columns, &located.ve, start, w) {
            // See `shepard`: a non-finite weight (zero or underflowed distance) is a hit.
            return Ok(Weighting::Hit(r));
        }
        sum.add_all(start, w);
        start += w.len();
    }
    let den = sum.total();
    for slot in out.iter_mut() {
        *slot = *slot / den;
    }
    Ok(Weighting::Spread)
}

/// Memoised Shepard weights per state cell, for hosts that evaluate the same states again and
/// again (the greedy action of a training run). Weights depend only on the rules' and the query's
/// universe points, and rules are only ever appended (their antecedents never change) until the
/// rule base's [`RuleBase::epoch`] changes, so a cache extends each entry as rules are added and
/// never recomputes one. The results are bit-identical to the uncached computation.
pub trait WeightCache<S> {
    /// Makes the entry of state cell `key` cover rules `0..n` for all `actions`, computing the
    /// missing rules with `fill(r, out, memo)` (rule `r`'s weight for every action into `out`, of
    /// length `actions`, looking weights up in and adding them to `memo`, the cache's
    /// [`WeightMemo`] or [`WeightMemo::none`]). Returns a handle for [`WeightCache::column`], or
    /// `None` when nothing is cached (the caller then computes directly). A handle stays valid,
    /// and its entry unchanged, until `prepare` is called with its key again, or with another
    /// epoch or action count: callers that have not seen the rule base grow may keep using it.
    /// Like its weights, a cache and its memo belong to one space.
    fn prepare(
        &mut self,
        key: u128,
        epoch: u64,
        n: usize,
        actions: usize,
        fill: impl FillWeights<S>,
    ) -> Option<usize>;

    /// The weights of action `action` for rules `0..n` in rule order, and their sum (the
    /// [`LaneSum::total`] of the weights added in rule order), of a prepared entry.
    fn column(&self, handle: usize, action: usize) -> Option<(&[S], S)>;
}

/// How [`WeightCache::prepare`] has rule `r`'s weights computed: `fill(r, out, memo)`. A generic
/// (not a `dyn FnMut`), so that the fill is compiled into the cache's loop over the missing rules:
/// called through a pointer once a rule, it had to reload everything it reads at every call.
pub trait FillWeights<S>: FnMut(usize, &mut [S], &mut WeightMemo<'_, S>) {}

impl<S, F: FnMut(usize, &mut [S], &mut WeightMemo<'_, S>)> FillWeights<S> for F {}

/// Shepard weights by the squared distance they were computed from, kept by a [`WeightCache`]
/// across its entries. A weight is a function of the squared distance alone (given the space's
/// Shepard power), and the quantized states and the rules of a training run sit on grids, so few
/// distances recur: acrobot's 171,591 new weights have 268 distinct squared distances, cart-pole's
/// 236,397 have 12,306. A memoised weight skips the square root, the power and the division; it
/// is the same function of the same bits, so the same bits.
///
/// Direct-mapped over a power-of-two number of `(key, weight)` slots: a slot keeps the last
/// distance that hashed to it. A key is the distance's [`Scalar::memo_bits`] plus one, so that 0
/// marks an empty slot (the one pattern whose key would be 0 is never memoised).
#[derive(Debug)]
pub struct WeightMemo<'m, S> {
    slots: &'m mut [(u64, S)],
    /// `64 − log2(slots)`: a slot index is the top bits of the key's hash.
    shift: u32,
    /// Weights computed and kept, for the owner to size the slots by.
    misses: usize,
}

impl<'m, S: Scalar> WeightMemo<'m, S> {
    /// A memo in the largest power-of-two prefix of `slots` (none below two slots). Slots hold
    /// `(0, _)` when empty, or what an earlier memo over the same slots and space left there.
    pub fn new(slots: &'m mut [(u64, S)]) -> Self {
        let bits = slots.len().checked_ilog2().unwrap_or(0);
        let used = if bits == 0 { 0 } else { 1usize << bits };
        Self {
            slots: slots.get_mut(..used).unwrap_or_default(),
            shift: 64 - bits,
            misses: 0,
        }
    }

    /// A memo that keeps nothing: every weight is computed.
    pub fn none() -> Self {
        Self {
            slots: &mut [],
            shift: 64,
            misses: 0,
        }
    }

    /// How many weights this memo computed and kept (first sightings and collisions).
    pub fn misses(&self) -> usize {
        self.misses
    }

    /// `weight(d2)`, from the memo if `d2`'s bits are there, else computed and kept.
    #[inline(always)]
    fn weight(&mut self, d2: S, weight: impl FnOnce(S) -> S) -> S {
        let key = d2.memo_bits().map_or(0, |b| b.wrapping_add(1));
        if key == 0 || self.slots.is_empty() {
            return weight(d2);
        }
        // Fibonacci hashing: the top bits of the product mix all of the key's bits.
        let i = (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> self.shift) as usize;
        match self.slots.get_mut(i) {
            Some(slot) if slot.0 == key => slot.1,
            Some(slot) => {
                let w = weight(d2);
                *slot = (key, w);
                self.misses += 1;
                w
            }
            None => weight(d2),
        }
    }
}

/// A [`WeightCache`] that keeps nothing (the default; what a device uses).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoCache;

impl<S> WeightCache<S> for NoCache {
    #[inline(always)]
    fn prepare(
        &mut self,
        _key: u128,
        _epoch: u64,
        _n: usize,
        _actions: usize,
        _fill: impl FillWeights<S>,
    ) -> Option<usize> {
        None
    }

    #[inline(always)]
    fn column(&self, _handle: usize, _action: usize) -> Option<(&[S], S)> {
        None
    }
}

/// `Σ_r w_j[r]·q[r]` for each weight column `j` (a [`LaneSum`]). With one lane, up to three
/// columns at once: their independent chains keep the adder busy.
#[inline(always)]
fn weighted_sums<S: Scalar>(columns: &[&[S]], q: &[S], out: &mut [S]) {
    let n = q.len();
    if S::SUM_LANES > 1 {
        for (column, o) in columns.iter().zip(out.iter_mut()) {
            let mut acc = LaneSum::default();
            acc.add_products(0, column.get(..n).unwrap_or(&[]), q);
            *o = acc.total();
        }
        return;
    }
    match columns {
        [a] => {
            let (a, mut s0) = (a.get(..n).unwrap_or(&[]), S::ZERO);
            for (&w, &q) in a.iter().zip(q) {
                s0 = s0 + w * q;
            }
            if let [o0, ..] = out {
                *o0 = s0;
            }
        }
        [a, b] => {
            let (a, b) = (a.get(..n).unwrap_or(&[]), b.get(..n).unwrap_or(&[]));
            let (mut s0, mut s1) = (S::ZERO, S::ZERO);
            for ((&wa, &wb), &q) in a.iter().zip(b).zip(q) {
                s0 = s0 + wa * q;
                s1 = s1 + wb * q;
            }
            if let [o0, o1, ..] = out {
                (*o0, *o1) = (s0, s1);
            }
        }
        [a, b, c] => {
            let (a, b, c) = (
                a.get(..n).unwrap_or(&[]),
                b.get(..n).unwrap_or(&[]),
                c.get(..n).unwrap_or(&[]),
            );
            let (mut s0, mut s1, mut s2) = (S::ZERO, S::ZERO, S::ZERO);
            for (((&wa, &wb), &wc), &q) in a.iter().zip(b).zip(c).zip(q) {
                s0 = s0 + wa * q;
                s1 = s1 + wb * q;
                s2 = s2 + wc * q;
            }
            if let [o0, o1, o2, ..] = out {
                (*o0, *o1, *o2) = (s0, s1, s2);
            }
        }
        _ => {
            for (column, o) in columns.iter().zip(out.iter_mut()) {
                let mut acc = S::ZERO;
                for (&w, &q) in column.iter().zip(q) {
                    acc = acc + w * q;
                }
                *o = acc;
            }
        }
    }
}

/// The greedy choice at a state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Greedy<S> {
    /// Index of the best action (the lowest index among equal maxima).
    pub action: usize,
    /// Its Q value, `max_a Q(s, a)`.
    pub value: S,
}

/// `Q(s, a)` for every action `a` at state `s` (the first `D − 1` antecedents), written to
/// `out[a]`. One pass over the rules serves all actions that are not exact hits: the state part
/// of each rule's distance is computed once and the action term added per action, which gives
/// the same bits as [`conclusion`] at `(s, a)` (spec §4.9).
///
/// # Errors
/// [`Error::CapacityExceeded`] if `out` is shorter than the action set, [`Error::EmptyRuleBase`],
/// or a location error of [`Space::locate_state`].
pub fn action_values<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state: &[S],
    out: &mut [S],
) -> Result<()> {
    action_values_cached(space, rules, state, out, &mut NoCache)
}

/// [`action_values`] with memoised weights (see [`WeightCache`]); same results, bit for bit.
///
/// # Errors
/// As [`action_values`].
pub fn action_values_cached<
    S: Scalar,
    C: WeightCache<S>,
    const D: usize,
    const N: usize,
    const P: usize,
>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state: &[S],
    out: &mut [S],
    cache: &mut C,
) -> Result<()> {
    let located = space.locate_state(state)?;
    action_values_located(space, rules, &located, out, cache)
}

/// [`action_values_cached`] at a state already located by [`Space::locate_state`] (its action
/// slot is ignored).
///
/// # Errors
/// [`Error::CapacityExceeded`] if `out` is shorter than the action set, [`Error::EmptyRuleBase`].
pub fn action_values_located<
    S: Scalar,
    C: WeightCache<S>,
    const D: usize,
    const N: usize,
    const P: usize,
>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state: &Located<S, D>,
    out: &mut [S],
    cache: &mut C,
) -> Result<()> {
    action_values_hits::<S, C, D, N, P, P>(space, rules, state, out, cache, &mut [], &mut None)
        .map(|_| ())
}

/// [`action_values_located`], also writing each action's exact hit (the rule on its cell, plus
/// one; 0 for none) to `hits`, in action order, for as many actions as `hits` holds, and the
/// weight-cache handle of the state, if one was prepared, to `handle`. `true` if every value is
/// an exact hit's or came from the weight cache, as [`conclusion_cached_hit`] would compute it
/// (`false` after a direct computation, whose exact-hit reports can differ; see `shepard`).
fn action_values_hits<
    S: Scalar,
    C: WeightCache<S>,
    const D: usize,
    const N: usize,
    const P: usize,
    const PENDING: usize,
>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state: &Located<S, D>,
    out: &mut [S],
    cache: &mut C,
    hits: &mut [u32],
    handle: &mut Option<usize>,
) -> Result<bool> {
    let n_actions = space.actions().len();
    if out.len() < n_actions {
        return Err(Error::CapacityExceeded {
            capacity: out.len() as u32,
        });
    }
    if rules.is_empty() {
        return Err(Error::EmptyRuleBase);
    }
    let mut located = *state;
    // The callers size `pending` for their action sets: `P` in general, `MEMO_ACTIONS` on the
    // greedy step's path, whose frame then stays small (a `Vec<u16, P>` is 2 KiB of stack).
    let mut pending: Vec<u16, PENDING> = Vec::new();
    let action_slot = D - 1;
    for (a, (&ai, slot)) in space
        .action_indices()
        .iter()
        .zip(out.iter_mut())
        .enumerate()
    {
        if let Some(i) = located.index.get_mut(action_slot) {
            *i = ai;
        }
        let hit = rules.exact(&located.index);
        match hit {
            Some(h) => *slot = rules.q().get(h).copied().unwrap_or(S::ZERO),
            None => {
                // `pending` holds the action set (see above), so this cannot fail.
                let _ = pending.push(a as u16);
            }
        }
        if let Some(slot) = hits.get_mut(a) {
            *slot = hit.map_or(0, |h| h as u32 + 1);
        }
    }
    if pending.is_empty() {
        return Ok(true);
    }
    if S::RELATIVE_WEIGHTS {
        crate::relative::pending_values(space, rules, &located, &pending, out);
        return Ok(false);
    }
    if let Some(i) = located.index.get_mut(action_slot) {
        *i = 0;
    }
    *handle = prepare_state(space, rules, &located, cache);
    if let Some(h) = *handle {
        if cached_pending(cache, h, rules.q(), &pending, out) {
            return Ok(true);
        }
    }
    uncached_pending(space, rules, &located, &pending, out);
    Ok(false)
}

/// Prepares the cache entry of the state part of `located` (its action slot is ignored): the
/// weights of every rule for every action, computed exactly as the uncached loops do (state
/// terms first, then the action term).
fn prepare_state<S: Scalar, C: WeightCache<S>, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    located: &Located<S, D>,
    cache: &mut C,
) -> Option<usize> {
    let action_slot = D - 1;
    let mut state = located.index;
    if let Some(i) = state.get_mut(action_slot) {
        *i = 0;
    }
    let columns = rules.ve_columns();
    let action_column = columns.get(action_slot).copied().unwrap_or(&[]);
    let action_ve = space.action_ves();
    let shepard_cfg = space.shepard();
    let fill = |r: usize, w: &mut [S], memo: &mut WeightMemo<'_, S>| {
        let mut ss = S::ZERO;
        for (column, &qv) in columns.iter().zip(located.ve.iter()).take(action_slot) {
            let d = column.get(r).copied().unwrap_or(S::ZERO) - qv;
            ss = ss + d * d;
        }
        let rule_action = action_column.get(r).copied().unwrap_or(S::ZERO);
        with_weight!(shepard_cfg, |weight| {
            for (x, &va) in w.iter_mut().zip(action_ve.iter()) {
                let da = va - rule_action;
                *x = memo.weight(ss + da * da, |d2| weight(d2.sqrt()));
            }
        });
    };
    cache.prepare(
        cell_key(&state),
        rules.epoch(),
        rules.len(),
        space.actions().len(),
        fill,
    )
}

/// The memoised weights of every rule at `located` (states and an action on an action's universe
/// point) and their sequential sum; `None` when the cache keeps nothing, the action slot is not
/// an action's point, or a weight is infinite. Bit-identical to the direct computation.
pub fn cached_weights<
    'c,
    S: Scalar,
    C: WeightCache<S>,
    const D: usize,
    const N: usize,
    const P: usize,
>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    located: &Located<S, D>,
    cache: &'c mut C,
) -> Option<(&'c [S], S)> {
    let action_index = *located.index.last()?;
    let a = space
        .action_indices()
        .iter()
        .position(|&i| i == action_index)?;
    let handle = prepare_state(space, rules, located, cache)?;
    let (w, den) = cache.column(handle, a)?;
    (den.is_finite() && w.len() >= rules.len()).then_some((w, den))
}

/// [`conclusion_located`] with memoised weights (see [`WeightCache`]); the same bits.
///
/// # Errors
/// [`Error::EmptyRuleBase`].
pub fn conclusion_cached<
    S: Scalar,
    C: WeightCache<S>,
    const D: usize,
    const N: usize,
    const P: usize,
>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    located: &Located<S, D>,
    cache: &mut C,
) -> Result<Conclusion<S>> {
    conclusion_cached_hit(space, rules, located, None, cache)
}

/// [`conclusion_cached`] with the exact hit of `located`'s cell perhaps known: `Some(h)` from an
/// earlier [`RuleBase::exact`] of this cell (rules are only appended, so it stays the cell's first
/// rule; it is checked against the rule's cell all the same), `None` to look it up.
pub(crate) fn conclusion_cached_hit<
    S: Scalar,
    C: WeightCache<S>,
    const D: usize,
    const N: usize,
    const P: usize,
>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    located: &Located<S, D>,
    exact: Option<usize>,
    cache: &mut C,
) -> Result<Conclusion<S>> {
    if rules.is_empty() {
        return Err(Error::EmptyRuleBase);
    }
    let exact = rules
        .on_cell(exact, &located.index)
        .or_else(|| rules.exact(&located.index));
    if let Some(h) = exact {
        let value = rules.q().get(h).copied().unwrap_or(S::ZERO);
        return Ok(Conclusion {
            value,
            hit: Some(h),
        });
    }
    if let Some((w, den)) = cached_weights(space, rules, located, cache) {
        let mut sums = [S::ZERO; 1];
        weighted_sums(&[w], rules.q(), &mut sums);
        let [num] = sums;
        return Ok(Conclusion {
            value: num / den,
            hit: None,
        });
    }
    Ok(shepard(space, rules, &located.ve))
}

/// The pending actions' values from memoised weights, in groups of up to three. `false` if an
/// entry is missing or unusable (a zero distance gave an infinite weight), so the caller computes
/// directly.
fn cached_pending<S: Scalar, C: WeightCache<S>>(
    cache: &C,
    handle: usize,
    q: &[S],
    pending: &[u16],
    out: &mut [S],
) -> bool {
    for group in pending.chunks(3) {
        let mut columns: [&[S]; 3] = [&[]; 3];
        let mut dens = [S::ZERO; 3];
        for ((c, d), &a) in columns.iter_mut().zip(dens.iter_mut()).zip(group) {
            match cache.column(handle, usize::from(a)) {
                Some((w, den)) if w.len() >= q.len() && den.is_finite() => (*c, *d) = (w, den),
                _ => return false,
            }
        }
        let mut sums = [S::ZERO; 3];
        weighted_sums(columns.get(..group.len()).unwrap_or(&[]), q, &mut sums);
        for ((&a, &num), &den) in group.iter().zip(sums.iter()).zip(dens.iter()) {
            if let Some(o) = out.get_mut(usize::from(a)) {
                *o = num / den;
            }
        }
    }
    true
}

/// The direct one-pass computation of the pending actions' values.
#[inline(never)]
fn uncached_pending<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    located: &Located<S, D>,
    pending: &[u16],
    out: &mut [S],
) {
    let zero = if FUSED_CHUNKS {
        pending_fused(space, rules, located, pending, out)
    } else {
        pending_blocked(space, rules, located, pending, out)
    };
    let action_slot = D - 1;
    let action_ve = space.action_ves();
    if zero {
        // A non-finite weight (see `shepard`): one conclusion per pending action handles it.
        for &a in pending {
            let mut full = *located;
            if let Some(v) = full.ve.get_mut(action_slot) {
                *v = action_ve.get(usize::from(a)).copied().unwrap_or(S::ZERO);
            }
            if let Some(slot) = out.get_mut(usize::from(a)) {
                *slot = shepard(space, rules, &full.ve).value;
            }
        }
    }
}

/// [`uncached_pending`]'s sums in chunks of [`CHUNK`] rules; `true` if a weight was not finite
/// (the values written are then meaningless).
#[inline(always)]
fn pending_fused<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    located: &Located<S, D>,
    pending: &[u16],
    out: &mut [S],
) -> bool {
    let action_slot = D - 1;
    let columns = rules.ve_columns();
    let action_column = columns.get(action_slot).copied().unwrap_or(&[]);
    let action_ve = space.action_ves();
    let q = rules.q();
    let n = rules.len();
    let mut zero = false;
    // Groups of a few actions, each one pass over the rules, keep the sums on the stack small
    // whatever the size of the action set.
    for group in pending.chunks(PENDING_GROUP) {
        let mut num = [LaneSum::default(); PENDING_GROUP];
        let mut den = [LaneSum::default(); PENDING_GROUP];
        let mut va = [S::ZERO; PENDING_GROUP];
        for (v, &a) in va.iter_mut().zip(group) {
            *v = action_ve.get(usize::from(a)).copied().unwrap_or(S::ZERO);
        }
        let k = group.len();
        with_weight!(space.shepard(), |weight| {
            let mut start = 0;
            while let (Some(ss), Some(qs), Some(ra)) = (
                chunk_sum_of_squares::<S, D, CHUNK>(&columns, &located.ve, action_slot, start),
                q.get(start..start + CHUNK),
                action_column.get(start..start + CHUNK),
            ) {
                for ((acc_n, acc_d), &va) in num.iter_mut().zip(den.iter_mut()).zip(&va).take(k) {
                    let mut w = [S::ZERO; CHUNK];
                    for ((x, &s), &r) in w.iter_mut().zip(ss.iter()).zip(ra) {
                        let da = va - r;
                        *x = weight((s + da * da).sqrt());
                    }
                    zero |= w.iter().any(|x| !x.is_finite());
                    LaneSum::add_weighted(acc_n, acc_d, start, &w, qs);
                }
                start += CHUNK;
            }
            for r in start..n {
                let s = rule_sum_of_squares(&columns, &located.ve, action_slot, r);
                let rule_action = action_column.get(r).copied().unwrap_or(S::ZERO);
                let qr = q.get(r).copied().unwrap_or(S::ZERO);
                for ((acc_n, acc_d), &va) in num.iter_mut().zip(den.iter_mut()).zip(&va).take(k) {
                    let da = va - rule_action;
                    let w = weight((s + da * da).sqrt());
                    zero |= !w.is_finite();
                    acc_n.add(r, w * qr);
                    acc_d.add(r, w);
                }
            }
        });
        if zero {
            break;
        }
        write_quotients(&num, &den, group, out);
    }
    zero
}

/// [`uncached_pending`]'s sums in two phases per block of [`BLOCK`] rules; `true` if a weight was
/// not finite (the values written are then meaningless).
#[inline(always)]
fn pending_blocked<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    located: &Located<S, D>,
    pending: &[u16],
    out: &mut [S],
) -> bool {
    let action_slot = D - 1;
    let columns = rules.ve_columns();
    let action_column = columns.get(action_slot).copied().unwrap_or(&[]);
    let action_ve = space.action_ves();
    let q = rules.q();
    let n = rules.len();
    let mut ss = [S::ZERO; BLOCK];
    let mut w = [S::ZERO; BLOCK];
    let mut zero = false;
    // Groups of a few actions, each one pass over the rules, keep the sums on the stack small
    // whatever the size of the action set.
    'groups: for group in pending.chunks(PENDING_GROUP) {
        let mut num = [LaneSum::default(); PENDING_GROUP];
        let mut den = [LaneSum::default(); PENDING_GROUP];
        let mut start = 0;
        while start < n {
            let len = (n - start).min(BLOCK);
            let (ss, w, qs, ra) = match (
                ss.get_mut(..len),
                w.get_mut(..len),
                q.get(start..start + len),
                action_column.get(start..start + len),
            ) {
                (Some(ss), Some(w), Some(qs), Some(ra)) => (ss, w, qs, ra),
                _ => break,
            };
            block_sum_of_squares(&columns, &located.ve, action_slot, start, ss);
            for ((acc_n, acc_d), &a) in num.iter_mut().zip(den.iter_mut()).zip(group) {
                let va = action_ve.get(usize::from(a)).copied().unwrap_or(S::ZERO);
                with_weight!(space.shepard(), |weight| {
                    for ((x, &s), &r) in w.iter_mut().zip(ss.iter()).zip(ra.iter()) {
                        let da = va - r;
                        let d = (s + da * da).sqrt();
                        *x = weight(d);
                        zero |= !x.is_finite();
                    }
                });
                if zero {
                    break 'groups;
                }
                LaneSum::add_weighted(acc_n, acc_d, start, w, qs);
            }
            start += len;
        }
        write_quotients(&num, &den, group, out);
    }
    zero
}

/// `out[a] = num[i] / den[i]` for the `i`-th action `a` of `group`.
#[inline(always)]
fn write_quotients<S: Scalar>(
    num: &[LaneSum<S>],
    den: &[LaneSum<S>],
    group: &[u16],
    out: &mut [S],
) {
    for ((acc_n, acc_d), &a) in num.iter().zip(den.iter()).zip(group) {
        if let Some(o) = out.get_mut(usize::from(a)) {
            *o = acc_n.total() / acc_d.total();
        }
    }
}

/// The greedy action at state `s` (paper eq. (7)): argmax over the action set of `Q(s, a)`, ties
/// to the lowest action index.
///
/// # Errors
/// As [`action_values`].
pub fn best_action<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state: &[S],
) -> Result<Greedy<S>> {
    best_action_cached(space, rules, state, &mut NoCache)
}

/// [`best_action`] with memoised weights (see [`WeightCache`]).
///
/// # Errors
/// As [`action_values`].
pub fn best_action_cached<
    S: Scalar,
    C: WeightCache<S>,
    const D: usize,
    const N: usize,
    const P: usize,
>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state: &[S],
    cache: &mut C,
) -> Result<Greedy<S>> {
    let located = space.locate_state(state)?;
    best_action_located(space, rules, &located, cache)
}

/// [`best_action_cached`] at a state already located by [`Space::locate_state`].
///
/// # Errors
/// As [`action_values_located`].
pub fn best_action_located<
    S: Scalar,
    C: WeightCache<S>,
    const D: usize,
    const N: usize,
    const P: usize,
>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state: &Located<S, D>,
    cache: &mut C,
) -> Result<Greedy<S>> {
    // Without the memo and the hits of `best_action_hit`: a device's decision pays for neither.
    // The zeros are pushed here, not by a shared helper: a helper returning the vector moved all
    // `P` slots (an 8 KiB `memcpy` per greedy step on the host), and `clear` plus `resize` on a
    // borrowed one led the optimiser to `memset` them all. Pushes write only the used slots.
    let mut values: Vec<S, P> = Vec::new();
    for _ in 0..space.actions().len() {
        // At most `P` actions (checked by `Space::new`): the push cannot fail.
        let _ = values.push(S::ZERO);
    }
    action_values_located(space, rules, state, &mut values, cache)?;
    Ok(argmax(&values))
}

/// Whether a [`GreedyMemo`]'s bounds pay, judged as a run goes. Each bound costs its
/// bookkeeping, and pays only if it spares a value before an update it cannot follow (a weighted
/// one, or an appended rule) voids it: after every `BOUND_TRIAL` bounds set, they stop if they
/// spared fewer values than half their number, and are tried again after `BOUND_REST`
/// evaluations that could have used them. (In acrobot, whose updates are often weighted, of the
/// first 64 values its bounds could have spared they spared 7; in a reference run most bounds
/// pay, except while rules are appended often.) It outlives the memo, which starts afresh with
/// each episode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct BoundGate {
    open: bool,
    kept: u32,
    spared: u32,
    rested: u32,
    /// Values spared in all, for the tests.
    #[cfg(test)]
    spared_in_all: u32,
}

impl Default for BoundGate {
    /// Open, with nothing judged yet.
    fn default() -> Self {
        Self {
            open: true,
            kept: 0,
            spared: 0,
            rested: 0,
            #[cfg(test)]
            spared_in_all: 0,
        }
    }
}

impl BoundGate {
    /// Counts an evaluation that could have used bounds while they were stopped; `true` when
    /// they are to be tried again.
    fn rest(&mut self) -> bool {
        self.rested += 1;
        if self.rested >= BOUND_REST {
            (self.open, self.kept, self.spared, self.rested) = (true, 0, 0, 0);
        }
        self.open
    }

    /// Counts a bound set; `false` if bounds no longer pay.
    fn kept(&mut self) -> bool {
        self.kept += 1;
        if self.kept >= BOUND_TRIAL {
            self.open &= 2 * self.spared >= self.kept;
            (self.kept, self.spared) = (0, 0);
        }
        self.open
    }
}

/// Bounds a [`BoundGate`] sees set between its judgements.
const BOUND_TRIAL: u32 = 64;

/// Evaluations a [`BoundGate`] waits before it tries bounds again.
const BOUND_REST: u32 = 1024;

/// Most actions a [`GreedyMemo`] remembers; larger action sets are not memoised.
const MEMO_ACTIONS: usize = 8;

/// What the greedy step found at the state it last evaluated: each action's exact hit and the
/// state's weight-cache handle. A run's consecutive states often share their cell, and between
/// epochs the rule base only grows, so the hits stay valid, and the misses and the cache entry
/// stay valid while no rule is appended; the next evaluation at the same cell then skips the
/// lookups (and the cache's own lookup). The values are computed from the current consequents,
/// or not at all where bounds show that they cannot be the choice: the same choices and bits as
/// without the memo.
///
/// The bounds: for each action that is not an exact hit, an interval around
/// `T = Σ_r w[r]·q[r]` (in exact arithmetic), set whenever its value is computed and moved by
/// `w[h]·(q_new − q_old)` for each consequent `h` the learner writes ([`GreedyMemo::wrote`]),
/// and an upper bound on every `|q|`. From them [`ValueBound::range`] bounds the value the
/// action would get. A value whose upper bound lies below the value or the lower bound of
/// another action is not the greedy choice, and is left uncomputed: in a reference run, 98 % of
/// the interpolated values at a cell met again lie below the largest by more than a thousandth,
/// and each would have cost a chain of dependent additions, one per rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct GreedyMemo<S, const D: usize> {
    valid: bool,
    cell: [u16; D],
    epoch: u64,
    rules: usize,
    actions: usize,
    hits: [u32; MEMO_ACTIONS],
    handle: Option<usize>,
    /// The rule base's [`RuleBase::q_writes`] and length that `q_max` and `bounds` account
    /// for.
    writes: u64,
    q_len: usize,
    /// At least the magnitude of every consequent, where known.
    q_max: Option<S>,
    /// Bit `a` set: `bounds[a]` bounds action `a`'s value (a mask, so that forgetting them all
    /// writes one byte).
    bounded: u8,
    /// Whether bounds pay (see [`BoundGate`]).
    gate: BoundGate,
    /// The write the bounds have yet to move by, `(rule, q_new − q_old)`: moved when next
    /// needed, which after a move to another cell they are not.
    unmoved: Option<(usize, S)>,
    /// Bounds on the values of the actions that are not exact hits.
    bounds: [ValueBound<S>; MEMO_ACTIONS],
}

impl<S: Scalar, const D: usize> Default for GreedyMemo<S, D> {
    fn default() -> Self {
        Self {
            valid: false,
            cell: [0; D],
            epoch: 0,
            rules: 0,
            actions: 0,
            hits: [0; MEMO_ACTIONS],
            handle: None,
            writes: 0,
            q_len: 0,
            q_max: None,
            bounded: 0,
            gate: BoundGate::default(),
            unmoved: None,
            bounds: [ValueBound::NONE; MEMO_ACTIONS],
        }
    }
}

impl<S: Scalar, const D: usize> GreedyMemo<S, D> {
    /// Accounts for a write of consequent `rule`, which held `old` before it, through one call
    /// of [`RuleBase::q_mut`] since the memo last looked: the bounds are to move by the rule's
    /// weight times the change. Anything else (another count of writes, a rule appended, a
    /// second write before the bounds moved) makes the memo forget its bounds and `q_max`, as
    /// does a write it is not told of, which the next evaluation finds by the count.
    #[inline]
    pub(crate) fn wrote<const N: usize>(&mut self, rules: &RuleBase<S, D, N>, rule: usize, old: S) {
        let expected = self.writes.wrapping_add(1);
        let new = rules.q().get(rule).copied();
        let (Some(new), true) = (
            new,
            rules.q_writes() == expected && rules.len() == self.q_len && self.unmoved.is_none(),
        ) else {
            self.forget();
            return;
        };
        self.writes = expected;
        self.raise_q_max(new.abs());
        if self.bounded != 0 && rules.len() == self.rules {
            self.unmoved = Some((rule, new - old));
        } else {
            self.bounded = 0;
        }
    }

    /// Accounts for any writes and appends of consequents since the memo last looked, none of
    /// magnitude above `largest` (what the learner's update reports): `q_max` still holds once
    /// raised to `largest`, the bounds do not.
    pub(crate) fn rewritten<const N: usize>(&mut self, rules: &RuleBase<S, D, N>, largest: S) {
        self.writes = rules.q_writes();
        self.q_len = rules.len();
        self.raise_q_max(largest);
        self.bounded = 0;
        self.unmoved = None;
    }

    /// `q_max` raised to `magnitude`, or forgotten if that is not finite.
    fn raise_q_max(&mut self, magnitude: S) {
        self.q_max = self.q_max.filter(|_| magnitude.is_finite()).map(|m| {
            if m < magnitude {
                magnitude
            } else {
                m
            }
        });
        if self.q_max.is_none() {
            self.bounded = 0;
        }
    }

    /// Moves the bounds by the write [`GreedyMemo::wrote`] recorded, with the weights of the
    /// memo's cache entry.
    fn move_bounds<C: WeightCache<S>>(&mut self, cache: &C) {
        let Some((rule, change)) = self.unmoved.take() else {
            return;
        };
        let handle = self.handle;
        for (a, bound) in self.bounds.iter_mut().enumerate() {
            if self.bounded & (1 << a) != 0 {
                let moved = handle
                    .and_then(|h| cache.column(h, a))
                    .and_then(|(w, _)| w.get(rule).copied())
                    .and_then(|w| bound.shift(w * change));
                match moved {
                    Some(b) => *bound = b,
                    None => self.bounded &= !(1 << a),
                }
            }
        }
    }

    /// Action `a`'s bound, if it has one.
    fn bound(&self, a: usize) -> Option<ValueBound<S>> {
        self.bounds
            .get(a)
            .copied()
            .filter(|_| self.bounded & (1 << a) != 0)
    }

    /// Bounds action `a`'s `value`, just computed from the cache entry `handle` over `n` rules
    /// (clears its bound where there can be none, e.g. without `q_max`).
    fn bound_computed<C: WeightCache<S>>(
        &mut self,
        cache: &C,
        handle: usize,
        a: usize,
        value: S,
        n: usize,
        q_max: Option<S>,
    ) {
        let bound = q_max.and_then(|q_max| {
            let (_, den) = cache.column(handle, a)?;
            ValueBound::at(value, den, n, q_max)
        });
        self.set_bound(a, bound);
    }

    /// Sets (or, with `None`, clears) action `a`'s bound, and judges whether bounds pay (see
    /// [`BoundGate`]).
    fn set_bound(&mut self, a: usize, bound: Option<ValueBound<S>>) {
        match (self.bounds.get_mut(a), bound) {
            (Some(slot), Some(b)) => {
                *slot = b;
                self.bounded |= 1 << a;
                if !self.gate.kept() {
                    self.bounded = 0;
                }
            }
            _ => self.bounded &= !(1u8).checked_shl(a as u32).unwrap_or(0),
        }
    }

    /// A memo that knows nothing yet, with the gate of the run's earlier episodes.
    pub(crate) fn with_gate(gate: BoundGate) -> Self {
        Self {
            gate,
            ..Self::default()
        }
    }

    /// The gate, for the run's next episode.
    pub(crate) fn gate(&self) -> BoundGate {
        self.gate
    }

    /// Forgets the bounds and `q_max` (after a write [`GreedyMemo::wrote`] cannot account for).
    pub(crate) fn forget(&mut self) {
        self.q_max = None;
        self.bounded = 0;
        self.unmoved = None;
    }

    /// `q_max`, found by a pass over the consequents if not known or if they changed unseen
    /// (which also voids the bounds); `None` if not finite.
    fn q_max_of<const N: usize>(&mut self, rules: &RuleBase<S, D, N>) -> Option<S> {
        if self.writes != rules.q_writes() || self.q_len != rules.len() {
            self.forget();
        }
        if self.q_max.is_none() {
            self.q_max = Some(largest_magnitude(rules.q())).filter(|m| m.is_finite());
            self.writes = rules.q_writes();
            self.q_len = rules.len();
        }
        self.q_max
    }
}

/// The largest `|q[r]|`. NaN never wins a comparison here; a NaN consequent is caught where it
/// is read instead (a value, or a write, that is not finite sets no bound and voids `q_max`).
#[inline(always)]
fn largest_magnitude<S: Scalar>(q: &[S]) -> S {
    let mut lanes = [S::ZERO; 4];
    let mut chunks = q.chunks_exact(4);
    for chunk in &mut chunks {
        for (m, &x) in lanes.iter_mut().zip(chunk) {
            let x = x.abs();
            if *m < x {
                *m = x;
            }
        }
    }
    for &x in chunks.remainder() {
        let x = x.abs();
        if lanes[0] < x {
            lanes[0] = x;
        }
    }
    let [m0, m1, m2, m3] = lanes;
    let pick = |a: S, b: S| if a < b { b } else { a };
    pick(pick(m0, m2), pick(m1, m3))
}

/// An interval around `T = Σ_r w[r]·q[r]` of one action's weight column `w` (see
/// [`GreedyMemo`]): `T` lies within `radius` of `centre`. `den` is the column's weight sum.
///
/// Every bound below rests on the unit roundoff `u` ([`Scalar::ROUNDOFF`]): a sum of `n`
/// products computed in any order lies within `γ_n·Σ|w·q|` of the exact sum (`γ_n = n·u /
/// (1 − n·u)`; Higham, *Accuracy and Stability of Numerical Algorithms*, §4.2). Shepard weights
/// are not negative, so `Σ|w·q| ≤ q_max·Σw`, and `den` lies within `γ_n` of `Σw`. The margins
/// taken, `4·(n + 2)·u` times the magnitudes involved plus `n + 1` times the smallest normal
/// value, are at least twice what the roundings (the margins' own included) and underflow can
/// take away, for every `n` a rule base holds.
#[derive(Clone, Copy, Debug, PartialEq)]
struct ValueBound<S> {
    centre: S,
    radius: S,
    den: S,
}

impl<S: Scalar> ValueBound<S> {
    /// A placeholder for a slot without a bound.
    const NONE: Self = Self {
        centre: S::ZERO,
        radius: S::ZERO,
        den: S::ZERO,
    };

    /// `4·(n + 2)·u`.
    fn factor(n: usize) -> S {
        S::from_f64(4.0 * (n as f64 + 2.0) * S::ROUNDOFF)
    }

    /// `(n + 1)` times the smallest normal value: more than `n` underflows can lose.
    fn tiny(n: usize) -> S {
        S::from_f64((n as f64 + 1.0) * S::MIN_NORMAL)
    }

    /// The bound of `value`, computed now as [`cached_pending`] does (`fl(S / den)`, `S` the
    /// products of `n` rules added as [`LaneSum`] adds them), while every `|q| ≤ q_max`:
    /// `den·value` is within `2·u` of `S`, and `S` within `γ_n·q_max·den` of `T`.
    fn at(value: S, den: S, n: usize, q_max: S) -> Option<Self> {
        // A NaN `den` fails the second test.
        if S::ROUNDOFF == 0.0 || !den.is_finite() || den <= S::ZERO {
            return None;
        }
        let centre = den * value;
        let radius = (centre.abs() + q_max * den) * Self::factor(n) + Self::tiny(n);
        (centre.is_finite() && radius.is_finite()).then_some(Self {
            centre,
            radius,
            den,
        })
    }

    /// The bound after `T` changed by `change`, computed as `w·(q_new − q_old)` (within `2·u`
    /// of the exact change; adding it rounds by at most `u·|centre|`).
    fn shift(self, change: S) -> Option<Self> {
        let centre = self.centre + change;
        let four_u = S::from_f64(4.0 * S::ROUNDOFF);
        let radius = self.radius
            + (centre.abs() + change.abs() + self.radius) * four_u
            + S::from_f64(S::MIN_NORMAL);
        (centre.is_finite() && radius.is_finite()).then_some(Self {
            centre,
            radius,
            den: self.den,
        })
    }

    /// `(lo, hi)` around the value the action would be computed at now (`n` rules, every
    /// `|q| ≤ q_max`): `S` within `γ_n·q_max·den` of `T`, and rounding is monotonic, so dividing
    /// both ends by the same positive `den` bounds `fl(S / den)`.
    fn range(self, n: usize, q_max: S) -> Option<(S, S)> {
        let reach = self.radius
            + (self.centre.abs() + self.radius + q_max * self.den) * Self::factor(n)
            + Self::tiny(n);
        let (lo, hi) = (
            (self.centre - reach) / self.den,
            (self.centre + reach) / self.den,
        );
        (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
    }
}

/// What [`best_action_hit`] finds: the greedy choice, the rule its value was read from, and the
/// conclusion at the action asked for.
pub(crate) type GreedyStep<S> = (Greedy<S>, Option<usize>, Option<Conclusion<S>>);

/// [`best_action_located`] and the rule the chosen action's value was read from, if that
/// action's cell holds a rule (its exact hit, as [`RuleBase::exact`] gives it); `None` for no
/// rule, and for an action past the eighth, whose hit is not kept. `memo` is read and updated
/// (see [`GreedyMemo`]; pass a fresh one to use none).
///
/// Also the conclusion at action `also` of the same state, if asked for and if the pass
/// computed it as [`conclusion_cached_hit`] does: the same value and hit, bit for bit, while
/// neither the rule base nor the cache changes. (The learner's `Q(s, a)` is this, when the
/// greedy step's state shares its cell with the previous one.)
pub(crate) fn best_action_hit<
    S: Scalar,
    C: WeightCache<S>,
    const D: usize,
    const N: usize,
    const P: usize,
>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state: &Located<S, D>,
    cache: &mut C,
    memo: &mut GreedyMemo<S, D>,
    also: Option<usize>,
) -> Result<GreedyStep<S>> {
    let n_actions = space.actions().len();
    let mut small = [S::ZERO; MEMO_ACTIONS];
    let Some(values) = small.get_mut(..n_actions) else {
        return best_action_many(space, rules, state, cache, memo, also);
    };
    let mut cell = state.index;
    if let Some(i) = cell.last_mut() {
        *i = 0;
    }
    let hits = memo.hits.get(..n_actions).unwrap_or(&[]);
    let same_cell = memo.valid
        && memo.cell == cell
        && memo.epoch == rules.epoch()
        && memo.actions == n_actions
        && !rules.is_empty();
    let grown = memo.rules != rules.len();
    if same_cell && (!grown || hits.iter().all(|&h| h != 0)) {
        if let Some((g, hit)) = values_from_memo(rules, memo, grown, values, cache, also) {
            let also = also.and_then(|a| conclusion_at(values, &memo.hits, a));
            return Ok((g, hit, also));
        }
    }
    let (mut hits, mut handle) = ([0u32; MEMO_ACTIONS], None);
    let (step, as_concluded) = fresh_step::<S, C, D, N, P, MEMO_ACTIONS>(
        space,
        rules,
        state,
        values,
        cache,
        (&mut hits, &mut handle),
        also,
    )?;
    // `q_max` holds on while no consequent was written or appended unseen (`q_max_of` checks).
    let same_epoch = memo.valid && memo.epoch == rules.epoch();
    // Field by field, not a new memo: its bounds are a few hundred bytes, which only the mask
    // says are void.
    memo.valid = true;
    memo.cell = cell;
    memo.epoch = rules.epoch();
    memo.rules = rules.len();
    memo.actions = n_actions;
    memo.hits = hits;
    memo.handle = handle;
    if !same_epoch {
        memo.q_max = None;
    }
    memo.bounded = 0;
    memo.unmoved = None;
    if let (Some(h), true, true) = (handle, as_concluded, memo.gate.open) {
        for (a, (&hit, &value)) in hits.iter().zip(values.iter()).enumerate() {
            if hit == 0 {
                let q_max = memo.q_max_of(rules);
                memo.bound_computed(cache, h, a, value, rules.len(), q_max);
            }
        }
    }
    Ok(step)
}

/// [`best_action_hit`] for more than `MEMO_ACTIONS` actions: their values in a vector of the
/// universe capacity, which is kept out of the common path's stack frame, and no memo (hits are
/// kept for the first `MEMO_ACTIONS` actions only).
#[inline(never)]
fn best_action_many<
    S: Scalar,
    C: WeightCache<S>,
    const D: usize,
    const N: usize,
    const P: usize,
>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state: &Located<S, D>,
    cache: &mut C,
    memo: &mut GreedyMemo<S, D>,
    also: Option<usize>,
) -> Result<GreedyStep<S>> {
    // Pushed here rather than by a helper (see `best_action_located`).
    let mut values: Vec<S, P> = Vec::new();
    for _ in 0..space.actions().len() {
        // At most `P` actions (checked by `Space::new`): the push cannot fail.
        let _ = values.push(S::ZERO);
    }
    let (step, _) = fresh_step::<S, C, D, N, P, P>(
        space,
        rules,
        state,
        &mut values,
        cache,
        (&mut [0; MEMO_ACTIONS], &mut None),
        also,
    )?;
    *memo = GreedyMemo::default();
    Ok(step)
}

/// The greedy step computed afresh into `values` (a slot per action; `PENDING` at least the
/// actions that are not exact hits), writing the first `MEMO_ACTIONS` actions' hits to `hits`
/// and the state's weight-cache handle, if one was prepared, to `handle`; and whether the values
/// were computed as [`conclusion_cached_hit`] computes them (see [`action_values_hits`]).
#[inline(always)]
fn fresh_step<
    S: Scalar,
    C: WeightCache<S>,
    const D: usize,
    const N: usize,
    const P: usize,
    const PENDING: usize,
>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state: &Located<S, D>,
    values: &mut [S],
    cache: &mut C,
    (hits, handle): (&mut [u32; MEMO_ACTIONS], &mut Option<usize>),
    also: Option<usize>,
) -> Result<(GreedyStep<S>, bool)> {
    let as_concluded = action_values_hits::<S, C, D, N, P, PENDING>(
        space, rules, state, values, cache, hits, handle,
    )?;
    let g = argmax(values);
    let also = also
        .filter(|&a| as_concluded && a < MEMO_ACTIONS)
        .and_then(|a| conclusion_at(values, hits, a));
    Ok(((g, hit_of(hits, g.action), also), as_concluded))
}

/// The value of action `a` as a conclusion, from a pass that computed it as
/// [`conclusion_cached_hit`] does, with its exact hit from `hits`.
fn conclusion_at<S: Scalar>(values: &[S], hits: &[u32], a: usize) -> Option<Conclusion<S>> {
    Some(Conclusion {
        value: *values.get(a)?,
        hit: hit_of(hits, a),
    })
}

/// The greedy choice from a memo of the same cell: exact hits read from the current consequents,
/// the other actions from the remembered cache entry (only while no rule was appended, `grown`
/// false), except those whose bounds show they are not the choice (see [`GreedyMemo`]), which
/// are left at their lower bounds; action `also` is always computed. `None` if the entry is
/// missing or unusable.
fn values_from_memo<S: Scalar, C: WeightCache<S>, const D: usize, const N: usize>(
    rules: &RuleBase<S, D, N>,
    memo: &mut GreedyMemo<S, D>,
    grown: bool,
    values: &mut [S],
    cache: &mut C,
    also: Option<usize>,
) -> Option<(Greedy<S>, Option<usize>)> {
    let q = rules.q();
    let mut pending: Vec<u16, MEMO_ACTIONS> = Vec::new();
    for (a, (&h, v)) in memo.hits.iter().zip(values.iter_mut()).enumerate() {
        match h.checked_sub(1) {
            Some(r) => *v = q.get(r as usize).copied()?,
            // At most `MEMO_ACTIONS` actions: the push cannot fail.
            None => {
                let _ = pending.push(a as u16);
            }
        }
    }
    if !pending.is_empty() {
        let handle = memo.handle.filter(|_| !grown)?;
        if !(memo.gate.open || memo.gate.rest()) {
            // Bounds are stopped (see `BoundGate`): every value is computed, and nothing more.
            if !cached_pending(cache, handle, q, &pending, values) {
                return None;
            }
            let g = argmax(values);
            return Some((g, hit_of(&memo.hits, g.action)));
        }
        let n = q.len();
        let q_max = memo.q_max_of(rules);
        memo.move_bounds(cache);
        // The largest value known to be reached: an exact hit's, or a lower bound.
        let mut reached: Option<S> = None;
        let mut usable = q_max.is_some();
        let raise = |reached: &mut Option<S>, x: S| {
            if reached.is_none_or(|r| r < x) {
                *reached = Some(x);
            }
        };
        for (&h, &v) in memo.hits.iter().zip(values.iter()) {
            if h != 0 {
                // Bounds say nothing against a NaN or an infinity.
                usable &= v.is_finite();
                raise(&mut reached, v);
            }
        }
        let mut ranges = [None; MEMO_ACTIONS];
        if let (Some(q_max), true) = (q_max, usable) {
            for &a in &pending {
                let a = usize::from(a);
                let range = memo.bound(a).and_then(|b| b.range(n, q_max));
                if let (Some(slot), Some((lo, _))) = (ranges.get_mut(a), range) {
                    *slot = range;
                    raise(&mut reached, lo);
                }
            }
        }
        let mut needed: Vec<u16, MEMO_ACTIONS> = Vec::new();
        for &a in &pending {
            let range = ranges.get(usize::from(a)).copied().flatten();
            match (range, reached) {
                (Some((lo, hi)), Some(r)) if hi < r && also != Some(usize::from(a)) => {
                    if let Some(v) = values.get_mut(usize::from(a)) {
                        *v = lo;
                    }
                    memo.gate.spared += 1;
                    #[cfg(test)]
                    {
                        memo.gate.spared_in_all += 1;
                    }
                }
                // As many as `pending`: the push cannot fail.
                _ => {
                    let _ = needed.push(a);
                }
            }
        }
        if !needed.is_empty() {
            if !cached_pending(cache, handle, q, &needed, values) {
                return None;
            }
            for &a in &needed {
                let a = usize::from(a);
                if let Some(&value) = values.get(a) {
                    memo.bound_computed(cache, handle, a, value, n, q_max);
                }
            }
        }
    }
    let g = argmax(values);
    Some((g, hit_of(&memo.hits, g.action)))
}

/// The rule of action `a` in a hit list (rule plus one, 0 for none).
fn hit_of(hits: &[u32], a: usize) -> Option<usize> {
    hits.get(a)
        .and_then(|&h| h.checked_sub(1))
        .map(|h| h as usize)
}

/// Index and value of the first maximum (a strict `<` scan, so ties go to the lowest index).
pub fn argmax<S: Scalar>(values: &[S]) -> Greedy<S> {
    let mut best = Greedy {
        action: 0,
        value: values.first().copied().unwrap_or(S::ZERO),
    };
    for (a, &v) in values.iter().enumerate().skip(1) {
        if best.value < v {
            best = Greedy {
                action: a,
                value: v,
            };
        }
    }
    best
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::policy::with_action;
    use crate::rule::{Provenance, Rule};
    use crate::space::Shepard;
    use crate::testing::xorshift;
    use crate::universe::Universe;

    type Columns<S> = std::vec::Vec<std::vec::Vec<S>>;

    /// A weight memo like the host's: entries by key, extended as rules arrive; its four-slot
    /// [`WeightMemo`] collides all the time.
    struct ListCache<S> {
        entries: std::vec::Vec<(u128, Columns<S>, std::vec::Vec<LaneSum<S>>)>,
        memo: std::vec::Vec<(u64, S)>,
    }

    impl<S: Scalar> Default for ListCache<S> {
        fn default() -> Self {
            Self {
                entries: std::vec::Vec::new(),
                memo: std::vec![(0, S::ZERO); 4],
            }
        }
    }

    impl<S: Scalar> WeightCache<S> for ListCache<S> {
        fn prepare(
            &mut self,
            key: u128,
            _epoch: u64,
            n: usize,
            actions: usize,
            mut fill: impl FillWeights<S>,
        ) -> Option<usize> {
            let h = match self.entries.iter().position(|e| e.0 == key) {
                Some(h) => h,
                None => {
                    let columns = std::vec![std::vec::Vec::new(); actions];
                    let sums = std::vec![LaneSum::default(); actions];
                    self.entries.push((key, columns, sums));
                    self.entries.len() - 1
                }
            };
            let e = &mut self.entries[h];
            let mut row = std::vec![S::ZERO; actions];
            for r in e.1[0].len()..n {
                fill(r, &mut row, &mut WeightMemo::new(&mut self.memo));
                for ((column, sum), &w) in e.1.iter_mut().zip(e.2.iter_mut()).zip(&row) {
                    column.push(w);
                    sum.add(r, w);
                }
            }
            Some(h)
        }
        fn column(&self, h: usize, a: usize) -> Option<(&[S], S)> {
            let e = self.entries.get(h)?;
            Some((&e.1[a], e.2[a].total()))
        }
    }

    /// A memoised weight is the computed one bit for bit, whatever collides in the slots; keys are
    /// bit patterns (so the two zeros differ), and the one pattern without a key is computed
    /// every time.
    #[test]
    fn weight_memo_returns_the_computed_weight() {
        let weight = |d2: f64| 1.0 / (d2.sqrt() * d2.sqrt() * d2.sqrt());
        let mut slots = [(0u64, 0.0f64); 5];
        let mut memo = WeightMemo::new(&mut slots);
        assert_eq!(memo.slots.len(), 4, "the power-of-two prefix");
        let inputs = [
            0.25,
            0.5,
            0.25,
            3.0,
            1e-300,
            0.0,
            -0.0,
            0.0,
            f64::INFINITY,
            f64::NAN,
            f64::from_bits(u64::MAX),
            0.5,
        ];
        for round in 0..3 {
            for &d2 in &inputs {
                let mut calls = 0;
                let got = memo.weight(d2, |x| {
                    calls += 1;
                    weight(x)
                });
                let want = weight(d2);
                assert!(
                    got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
                    "round {round}: weight({d2:e}) = {got:e}, computed {want:e}"
                );
                if d2.to_bits() == u64::MAX {
                    assert_eq!(calls, 1, "the pattern without a key is never kept");
                }
            }
        }
        // The zeros' weights are +∞ and −∞: both kept apart.
        assert_eq!(memo.weight(0.0, weight), f64::INFINITY);
        assert_eq!(memo.weight(-0.0, weight), f64::NEG_INFINITY);
        assert!(memo.misses() > 0);
        // How often `times` lookups of one distance compute it, and the memo's misses.
        let computed = |slots: &mut [(u64, f64)], times: usize| {
            let mut memo = WeightMemo::new(slots);
            let mut calls = 0;
            for _ in 0..times {
                memo.weight(2.0, |x| {
                    calls += 1;
                    weight(x)
                });
            }
            (calls, memo.misses())
        };
        // Repeats of one distance compute it once.
        assert_eq!(computed(&mut [(0, 0.0); 64], 10), (1, 1));
        // Too few slots, or none: everything computed, nothing kept.
        assert_eq!(computed(&mut [], 3), (3, 0));
        assert_eq!(computed(&mut [(0, 0.0)], 3), (3, 0));
        let mut none = WeightMemo::<f64>::none();
        assert_eq!(none.weight(4.0, weight).to_bits(), weight(4.0).to_bits());
        assert_eq!(none.misses(), 0);
    }

    /// Split sums (`f32`'s four lanes, `FastF32`'s eight): the cached conclusions and action
    /// values are the direct ones bit for bit, across block boundaries and partial last lanes,
    /// while rules arrive one by one; and every value stays within the consequents' range.
    #[test]
    fn split_sums_agree_cached_and_direct() {
        split_sums_agree::<f32>(4);
        #[cfg(feature = "fast-math")]
        split_sums_agree::<crate::fast_math::FastF32>(8);
    }

    fn split_sums_agree<F: Scalar>(lanes: usize) {
        let u = || Universe::<F, 64>::generate(33, F::from_f64(0.0625), &[], 0).unwrap();
        let actions = [F::from_f64(-1.0), F::ZERO, F::ONE];
        let shepard = Shepard {
            power: 3,
            mode: PowerMode::Multiplied,
        };
        let space: Space<F, 3, 64> = Space::new([u(), u(), u()], &actions, shepard).unwrap();
        let mut rules: RuleBase<F, 3, 256> = RuleBase::default();
        let mut cache = ListCache::<F>::default();
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        let at = |i: u64| F::from_f64(-1.0 + 0.0625 * (i % 33) as f64);
        assert_eq!(<F as Scalar>::SUM_LANES, lanes);
        for n in 1..=150u64 {
            let rule = Rule {
                antecedents: [at(next()), at(next()), actions[next() as usize % 3]],
                q: F::from_f64((next() % 2000) as f64 - 1000.0),
                provenance: Provenance::Learned,
            };
            rules.push(&space, rule).unwrap();
            // Odd universe points: never a rule.
            let state = [at(2 * (next() % 16) + 1), at(2 * (next() % 16) + 1)];
            let (mut direct, mut cached) = ([F::ZERO; 3], [F::ZERO; 3]);
            action_values(&space, &rules, &state, &mut direct).unwrap();
            action_values_cached(&space, &rules, &state, &mut cached, &mut cache).unwrap();
            let lo = rules
                .q()
                .iter()
                .fold(F::ZERO, |m, &q| if q < m { q } else { m });
            let hi = rules
                .q()
                .iter()
                .fold(F::ZERO, |m, &q| if q > m { q } else { m });
            for a in 0..3 {
                let bits = |x: F| x.to_f64().to_bits();
                assert_eq!(bits(direct[a]), bits(cached[a]), "{n} rules, action {a}");
                let x = [state[0], state[1], actions[a]];
                let c = conclusion(&space, &rules, &x).unwrap().value;
                let located = space.locate(&x).unwrap();
                let cc = conclusion_cached(&space, &rules, &located, &mut cache).unwrap();
                assert_eq!((bits(c), bits(cc.value)), (bits(direct[a]), bits(c)));
                let slack = F::from_f64(1e-3);
                assert!(lo - slack <= c && c <= hi + slack, "{n} rules: {c:?}");
            }
        }
        assert!(rules.len() > 100);
    }

    /// `w[i]` to `den[(start + i) mod k]` and `w[i]·q[i]` to `num[(start + i) mod k]`, one rule
    /// at a time: what every way of adding split sums must give, bit for bit.
    fn lanes_one_by_one(k: usize, start: usize, w: &[f32], q: &[f32]) -> ([f32; 8], [f32; 8]) {
        let (mut num, mut den) = ([0.5f32; 8], [0.25f32; 8]);
        for (i, (&wi, &qi)) in w.iter().zip(q).enumerate() {
            num[(start + i) % k] += wi * qi;
            den[(start + i) % k] += wi;
        }
        (num, den)
    }

    /// 41 weights and consequents whose sums round differently in different orders.
    fn lane_terms(seed: u64) -> ([f32; 41], [f32; 41]) {
        let mut next = xorshift(seed);
        let mut term = || (next() % 100_000) as f32 / 7.0 + 1.0 / ((next() % 997) as f32 + 1.0);
        let w = core::array::from_fn(|_| term());
        let q = core::array::from_fn(|_| term() - 5000.0);
        (w, q)
    }

    /// The written-out lanes (used on 32-bit Arm) add whole groups as one rule at a time would,
    /// for two, four and eight lanes, in each of their three forms, and take nothing at an
    /// unaligned start.
    #[test]
    fn unrolled_lanes_add_as_one_by_one() {
        for k in [2, 4, 8] {
            for n in 0..=41 {
                let (w, q) = lane_terms(0x9e37_79b9 + n as u64);
                let (w, q) = (&w[..n], &q[..n]);
                for start in [0, k, 3 * k, 1, k + 1] {
                    let (num_ref, den_ref) = lanes_one_by_one(k, start, w, q);
                    let (only_num, _) = lanes_one_by_one(k, start, w, q);
                    let (mut num, mut den) = ([0.5f32; 8], [0.25f32; 8]);
                    let taken = groups_unrolled(Some(&mut num), Some(&mut den), k, start, w, q);
                    let (mut num1, mut den1) = ([0.5f32; 8], [0.25f32; 8]);
                    let taken1 = groups_unrolled(Some(&mut num1), None, k, start, w, q);
                    let taken2 = groups_unrolled(None, Some(&mut den1), k, start, w, q);
                    let whole = if start % k == 0 { n / k * k } else { 0 };
                    assert_eq!(
                        (taken, taken1, taken2),
                        (whole, whole, whole),
                        "{k} {n} {start}"
                    );
                    for (i, (&wi, &qi)) in w.iter().zip(q).enumerate().skip(taken) {
                        for (a, b) in [(&mut num, &mut den), (&mut num1, &mut den1)] {
                            a[(start + i) % k] += wi * qi;
                            b[(start + i) % k] += wi;
                        }
                    }
                    let bits = |x: [f32; 8]| x.map(f32::to_bits);
                    assert_eq!(
                        bits(num),
                        bits(num_ref),
                        "{k} lanes, {n} rules from {start}"
                    );
                    assert_eq!(
                        bits(den),
                        bits(den_ref),
                        "{k} lanes, {n} rules from {start}"
                    );
                    assert_eq!(
                        bits(num1),
                        bits(only_num),
                        "{k} lanes, {n} rules from {start}"
                    );
                    assert_eq!(
                        bits(den1),
                        bits(den_ref),
                        "{k} lanes, {n} rules from {start}"
                    );
                }
            }
        }
    }

    /// `LaneSum`'s own adding (loops over the lanes on hosts) is one rule at a time too, for
    /// `f32`'s four lanes, aligned or not, in every form.
    #[test]
    fn lane_sums_add_as_one_by_one() {
        assert_eq!(<f32 as Scalar>::SUM_LANES, 4);
        for n in 0..=41 {
            let (w, q) = lane_terms(0x51_7cc1 + n as u64);
            let (w, q) = (&w[..n], &q[..n]);
            for start in [0, 4, 12, 1, 6] {
                let (num_ref, den_ref) = lanes_one_by_one(4, start, w, q);
                let fresh = |init: f32| LaneSum {
                    lanes: [init; MAX_LANES],
                };
                let (mut num, mut den) = (fresh(0.5), fresh(0.25));
                LaneSum::add_weighted(&mut num, &mut den, start, w, q);
                let (mut num1, mut den1) = (fresh(0.5), fresh(0.25));
                num1.add_products(start, w, q);
                den1.add_all(start, w);
                let bits = |x: LaneSum<f32>| x.lanes.map(f32::to_bits);
                let want = |x: [f32; 8]| x.map(f32::to_bits);
                for (got, want_) in [
                    (num, num_ref),
                    (num1, num_ref),
                    (den, den_ref),
                    (den1, den_ref),
                ] {
                    assert_eq!(bits(got), want(want_), "{n} rules from {start}");
                }
                let total = ((num_ref[0] + num_ref[1]) + (num_ref[2] + num_ref[3])).to_bits();
                assert_eq!(num.total().to_bits(), total, "{n} rules from {start}");
            }
        }
    }

    /// The fused loops (chunks of `CHUNK` or `WIDE` rules, the host's, each chunk's terms added
    /// at once or after the next chunk's weights) and the blocked ones (blocks of `BLOCK`, the
    /// Cortex-M4F's) give the same bits for every rule count, in whole and partial chunks and
    /// blocks, for every power, and find the same first non-finite weight when the query sits on
    /// a rule's point.
    fn fused_and_blocked_agree<S: Scalar>() {
        let u = || Universe::<S, 64>::generate(33, S::from_f64(0.0625), &[], 0).unwrap();
        let actions = [S::from_f64(-1.0), S::ZERO, S::ONE];
        let shepards = [(3, PowerMode::Multiplied), (2, PowerMode::Multiplied)]
            .into_iter()
            .chain([(5, PowerMode::Multiplied), (4, PowerMode::Multiplied)])
            .chain([(3, PowerMode::Exact)]);
        for (power, mode) in shepards {
            let space: Space<S, 3, 64> =
                Space::new([u(), u(), u()], &actions, Shepard { power, mode }).unwrap();
            let mut rules: RuleBase<S, 3, 256> = RuleBase::default();
            let mut next = xorshift(0x2545_f491_4f6c_dd1d);
            let at = |i: u64| S::from_f64(-1.0 + 0.0625 * (i % 33) as f64);
            let bits = |x: S| x.to_f64().to_bits();
            for n in 1..=140u64 {
                let rule = Rule {
                    antecedents: [at(next()), at(next()), actions[next() as usize % 3]],
                    q: S::from_f64((next() % 2000) as f64 - 1000.0),
                    provenance: Provenance::Learned,
                };
                rules.push(&space, rule).unwrap();
                // Odd points are never a rule's; every seventh query sits on the last rule.
                let last = rules.rule(rules.len() - 1).unwrap().antecedents;
                let x = if n % 7 == 0 {
                    last
                } else {
                    let odd = |v: u64| at(2 * (v % 16) + 1);
                    [odd(next()), odd(next()), actions[next() as usize % 3]]
                };
                let located = space.locate(&x).unwrap();
                let blocked = shepard_blocked(&space, &rules, &located.ve);
                let what = (power, n, x.map(|v| v.to_f64()));
                for fused in [
                    shepard_fused::<S, 3, 256, 64, CHUNK, false>(&space, &rules, &located.ve),
                    shepard_fused::<S, 3, 256, 64, CHUNK, true>(&space, &rules, &located.ve),
                    shepard_fused::<S, 3, 256, 64, WIDE, false>(&space, &rules, &located.ve),
                    shepard_fused::<S, 3, 256, 64, WIDE, true>(&space, &rules, &located.ve),
                ] {
                    assert_eq!(fused.hit, blocked.hit, "{what:?}");
                    assert_eq!(bits(fused.value), bits(blocked.value), "{what:?}");
                }
                let (mut vf, mut vb) = ([S::ZERO; 3], [S::ZERO; 3]);
                let pending = [0u16, 1, 2];
                let zf = pending_fused(&space, &rules, &located, &pending, &mut vf);
                let zb = pending_blocked(&space, &rules, &located, &pending, &mut vb);
                assert_eq!(zf, zb, "{what:?}");
                if !zf {
                    assert_eq!(vf.map(bits), vb.map(bits), "{what:?}");
                }
            }
        }
    }

    #[test]
    fn fused_and_blocked_loops_agree_f64() {
        fused_and_blocked_agree::<f64>();
    }

    #[test]
    fn fused_and_blocked_loops_agree_f32() {
        fused_and_blocked_agree::<f32>();
    }

    #[cfg(feature = "fixed")]
    #[test]
    fn fused_and_blocked_loops_agree_fixed_point() {
        fused_and_blocked_agree::<crate::fixed_point::Fx32>();
    }

    #[cfg(feature = "fast-math")]
    #[test]
    fn fused_and_blocked_loops_agree_split_sums() {
        fused_and_blocked_agree::<crate::fast_math::FastF32>();
    }

    /// Point `i mod 9` of the nine-point universes of [`greedy_space`].
    fn grid_point(i: u64) -> f64 {
        -1.0 + 0.25 * (i % 9) as f64
    }

    /// Two nine-point state universes on [−1, 1], the action universe `ua` with `actions`.
    fn greedy_space(ua: Universe<f64, 64>, actions: &[f64]) -> Space<f64, 3, 64> {
        let u = || Universe::<f64, 64>::generate(9, 0.25, &[], 0).unwrap();
        Space::new(
            [u(), u(), ua],
            actions,
            Shepard {
                power: 3,
                mode: PowerMode::Multiplied,
            },
        )
        .unwrap()
    }

    /// The conclusion the greedy pass handed on for action `also` at `state` is the direct one,
    /// bit for bit.
    fn assert_direct(
        space: &Space<f64, 3, 64>,
        rules: &RuleBase<f64, 3, 256>,
        state: &Located<f64, 3>,
        also: usize,
        handed: Conclusion<f64>,
        step: usize,
    ) {
        let full = with_action(space, state, also).unwrap();
        let direct = conclusion_located(space, rules, &full).unwrap();
        assert_eq!(
            (handed.hit, handed.value.to_bits()),
            (direct.hit, direct.value.to_bits()),
            "step {step}"
        );
    }

    /// Appends a learned rule at `antecedents` with consequent `q`; its index.
    fn push_learned(
        space: &Space<f64, 3, 64>,
        rules: &mut RuleBase<f64, 3, 256>,
        antecedents: [f64; 3],
        q: f64,
    ) -> usize {
        let rule = Rule {
            antecedents,
            q,
            provenance: Provenance::Learned,
        };
        rules.push(space, rule).unwrap()
    }

    /// The greedy choice `g` and its hit are the memo-less ones at `state`, bit for bit.
    fn assert_memoless(
        space: &Space<f64, 3, 64>,
        rules: &RuleBase<f64, 3, 256>,
        state: &Located<f64, 3>,
        (g, hit): (Greedy<f64>, Option<usize>),
        step: usize,
    ) {
        let plain = best_action_located(space, rules, state, &mut NoCache).unwrap();
        assert_eq!(
            (g.action, g.value.to_bits()),
            (plain.action, plain.value.to_bits()),
            "step {step}"
        );
        let chosen = with_action(space, state, g.action).unwrap();
        assert_eq!(hit, rules.exact(&chosen.index), "step {step}");
    }

    /// The greedy memo, kept across evaluations at a few repeating cells while consequents
    /// change and rules arrive (misses turning into hits), gives the memo-less choice bit for bit
    /// and the chosen cell's exact hit.
    #[test]
    fn greedy_memo_is_the_memoless_choice() {
        let ua = Universe::<f64, 64>::generate(9, 0.25, &[], 0).unwrap();
        let space = greedy_space(ua, &[-1.0, 0.0, 1.0]);
        let point = grid_point;
        let mut rules: RuleBase<f64, 3, 256> = RuleBase::default();
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
        push_learned(&space, &mut rules, [-1.0, -1.0, -1.0], 0.0);
        push_learned(&space, &mut rules, [1.0, 1.0, 1.0], 5.0);
        let (mut memo, mut cache) = (GreedyMemo::default(), ListCache::default());
        let (mut from_memo, mut hits) = (0, 0);
        let (mut concluded_count, mut interpolated) = (0, 0);
        for step in 0..4000 {
            let cell = next() % 3;
            let state = space.locate_state(&[point(cell), point(cell * 2)]).unwrap();
            let before = memo;
            let also = step % 3;
            let (g, hit, concluded) =
                best_action_hit(&space, &rules, &state, &mut cache, &mut memo, Some(also)).unwrap();
            // The conclusion the pass hands on for `also` is the learner's, bit for bit.
            if let Some(c) = concluded {
                assert_direct(&space, &rules, &state, also, c, step);
                let full = with_action(&space, &state, also).unwrap();
                let learner = conclusion_cached_hit(&space, &rules, &full, None, &mut cache);
                assert_eq!(learner.unwrap(), c, "step {step}");
                concluded_count += 1;
                interpolated += usize::from(c.hit.is_none());
            }
            assert_memoless(&space, &rules, &state, (g, hit), step);
            from_memo += usize::from(before.valid && before.cell[..2] == state.index[..2]);
            hits += usize::from(hit.is_some());
            let r = next();
            if r.is_multiple_of(5) && rules.len() < 200 {
                let a = space.actions()[(r >> 8) as usize % 3];
                push_learned(
                    &space,
                    &mut rules,
                    [point(r >> 16), point(r >> 24), a],
                    (r >> 32) as f64 / 1e9,
                );
            } else if let Some(q) = rules.q_mut().get_mut((r >> 8) as usize % 2) {
                *q += 0.5;
            }
        }
        assert!(
            from_memo > 1000 && hits > 100,
            "{from_memo} from the memo, {hits} hits"
        );
        assert!(
            concluded_count > 3000 && interpolated > 1000,
            "{concluded_count} conclusions handed on, {interpolated} interpolated"
        );
    }

    /// The greedy memo's bounds, kept across evaluations at a few cells while single consequents
    /// change by steps of every size and sign (reported as the learner's are), rules arrive,
    /// and now and then consequents change unreported or many at once: every bound holds the
    /// value it bounds, every choice is the memo-less one bit for bit, and bounds spare values.
    #[test]
    fn greedy_memo_bounds_hold_their_values() {
        let ua = Universe::<f64, 64>::generate(9, 0.25, &[], 0).unwrap();
        let space = greedy_space(ua, &[-1.0, 0.0, 1.0]);
        let point = grid_point;
        let mut rules: RuleBase<f64, 3, 256> = RuleBase::default();
        let mut next = xorshift(0x51af_d7ed_558c_cd27);
        let push = |rules: &mut RuleBase<f64, 3, 256>, x: f64, y: f64, a: f64, q: f64| {
            push_learned(&space, rules, [x, y, a], q)
        };
        for (i, a) in [-1.0, 0.0, 1.0].into_iter().enumerate() {
            push(&mut rules, -1.0, -1.0, a, -(i as f64));
            push(&mut rules, 1.0, 1.0, a, i as f64);
            push(&mut rules, point(3), point(5), a, 0.5);
        }
        // One action's rule at each of the three cells the run keeps to: the other two actions
        // are interpolated there.
        for cell in 0..3u64 {
            push(&mut rules, point(cell + 1), point(cell * 2 + 1), -1.0, -1.0);
        }
        let states: std::vec::Vec<_> = (0..3u64)
            .map(|c| {
                space
                    .locate_state(&[point(c + 1), point(c * 2 + 1)])
                    .unwrap()
            })
            .collect();
        let (mut memo, mut cache) = (GreedyMemo::default(), ListCache::default());
        let (mut checked, mut below) = (0, 0);
        let mut cell = 0;
        for step in 0..6000 {
            let r = next();
            if r.is_multiple_of(8) {
                cell = (r >> 3) as usize % 3;
            }
            let state = states[cell];
            let also = Some((r >> 5) as usize % 3).filter(|_| r.is_multiple_of(5));
            let (g, hit, handed) =
                best_action_hit(&space, &rules, &state, &mut cache, &mut memo, also).unwrap();
            assert_memoless(&space, &rules, &state, (g, hit), step);
            if let (Some(a), Some(c)) = (also, handed) {
                assert_direct(&space, &rules, &state, a, c, step);
            }
            // The learner's kind of change: one consequent, most often the chosen one's rule,
            // by a step of any size and sign.
            let r = next();
            let rule = match hit {
                Some(h) if !r.is_multiple_of(3) => h,
                _ => (r >> 8) as usize % rules.len(),
            };
            let size = [1e-9, 1e-3, 0.1, 3.0, 1e4][(r >> 20) as usize % 5];
            let change = size * (((r >> 24) % 2001) as f64 / 1000.0 - 1.0);
            let old = rules.q()[rule];
            rules.q_mut()[rule] = old + change;
            memo.wrote(&rules, rule, old);
            match (r >> 40) % 64 {
                0 => {
                    // Unreported: the next evaluation must notice by the count.
                    let i = (r >> 48) as usize % rules.len();
                    rules.q_mut()[i] += 0.25;
                }
                1 if rules.len() < 200 => {
                    let a = space.actions()[(r >> 46) as usize % 3];
                    let id = push(&mut rules, point(r >> 50), point(r >> 54), a, -2.0);
                    memo.rewritten(&rules, rules.q()[id].abs());
                }
                2 => {
                    for q in rules.q_mut().iter_mut().step_by(3) {
                        *q *= -1.5;
                    }
                    memo.forget();
                }
                _ => {}
            }
            // Every bound the memo still trusts holds the value it bounds, at the consequents now.
            let trusted = memo.valid
                && memo.writes == rules.q_writes()
                && memo.q_len == rules.len()
                && memo.rules == rules.len();
            if let (Some(q_max), true) = (memo.q_max, trusted) {
                memo.move_bounds(&cache);
                let memo_state = states
                    .iter()
                    .find(|s| s.index[..2] == memo.cell[..2])
                    .copied()
                    .unwrap();
                let largest = rules.q().iter().fold(0.0f64, |m, q| m.max(q.abs()));
                assert!(
                    largest <= q_max,
                    "step {step}: |q| up to {largest}, q_max {q_max}"
                );
                let mut values = [0.0; 3];
                for (a, v) in values.iter_mut().enumerate() {
                    let full = with_action(&space, &memo_state, a).unwrap();
                    *v = conclusion_cached(&space, &rules, &full, &mut cache)
                        .unwrap()
                        .value;
                }
                for (a, &v) in values.iter().enumerate() {
                    if let Some((lo, hi)) = memo.bound(a).and_then(|b| b.range(rules.len(), q_max))
                    {
                        assert!(lo <= v && v <= hi, "step {step}: {v} outside [{lo}, {hi}]");
                        checked += 1;
                        below += usize::from(values.iter().any(|&o| hi < o));
                    }
                }
            }
        }
        let spared = memo.gate.spared_in_all;
        assert!(
            checked > 600 && below > 300 && spared > 250,
            "{checked} bounds checked, {below} below another value, {spared} values spared"
        );
    }

    /// More actions than the greedy memo keeps: every step is computed afresh, the choice and
    /// its hit are the memo-less ones, and a conclusion is handed on only for the first
    /// `MEMO_ACTIONS` actions, bit for bit the direct one.
    #[test]
    fn greedy_step_with_more_actions_than_the_memo_keeps() {
        let ua = Universe::<f64, 64>::generate(21, 0.1, &[], 2).unwrap();
        let actions: std::vec::Vec<f64> = (0..11).map(|i| -1.0 + 0.2 * f64::from(i)).collect();
        let space = greedy_space(ua, &actions);
        let point = grid_point;
        let mut rules: RuleBase<f64, 3, 256> = RuleBase::default();
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        let (mut memo, mut cache) = (GreedyMemo::default(), ListCache::default());
        let (mut concluded, mut hits) = (0, 0);
        for step in 0..600 {
            let r = next();
            if rules.len() < 120 {
                let rule = Rule {
                    antecedents: [point(r), point(r >> 8), actions[(r >> 16) as usize % 11]],
                    q: (r >> 32) as f64 / 1e9,
                    provenance: Provenance::Learned,
                };
                rules.push(&space, rule).unwrap();
            }
            let state = space
                .locate_state(&[point(r >> 40), point(r >> 48)])
                .unwrap();
            let also = step % 11;
            let (g, hit, handed) =
                best_action_hit(&space, &rules, &state, &mut cache, &mut memo, Some(also)).unwrap();
            assert!(!memo.valid, "step {step}");
            let plain = best_action_located(&space, &rules, &state, &mut NoCache).unwrap();
            assert_eq!(
                (g.action, g.value.to_bits()),
                (plain.action, plain.value.to_bits()),
                "step {step}"
            );
            let chosen = with_action(&space, &state, g.action).unwrap();
            // Hits are kept for the first `MEMO_ACTIONS` actions only.
            let kept = rules
                .exact(&chosen.index)
                .filter(|_| g.action < MEMO_ACTIONS);
            assert_eq!(hit, kept, "step {step}");
            hits += usize::from(hit.is_some());
            if also >= MEMO_ACTIONS {
                assert_eq!(handed, None, "step {step}");
            } else if let Some(c) = handed {
                assert_direct(&space, &rules, &state, also, c, step);
                concluded += 1;
            }
        }
        assert!(
            concluded > 200 && hits > 20,
            "{concluded} handed on, {hits} hits"
        );
    }
}
