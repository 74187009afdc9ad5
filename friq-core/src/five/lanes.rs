//! The summation order: Shepard sums in [`Scalar::SUM_LANES`] partial sums, rule `r` in
//! partial sum `r mod SUM_LANES`, the same on every target and every path.

use crate::scalar::Scalar;

/// Whether split Shepard sums add whole groups of [`Scalar::SUM_LANES`] rules with the lanes
/// written out (partial sums in locals) rather than as loops over the lanes: on 32-bit Arm at
/// `opt-level = "s"` the loops are not unrolled and keep the partial sums in memory; on hosts
/// the compiler vectorizes the loops, which is faster there. Both give the same bits.
pub(super) const UNROLLED_LANES: bool = cfg!(target_arch = "arm");

/// Most partial sums of a [`LaneSum`].
pub(super) const MAX_LANES: usize = 8;

/// `$body` once for each lane `L` of `0..$k`, with `L` a constant: partial sums indexed by it
/// stay in registers even where the compiler unrolls no loops (`opt-level = "s"` on the
/// Cortex-M4F).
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
/// reference's; `f32` has four. Every FIVE path and every [`WeightCache`](super::WeightCache) sums through it, so
/// cached and direct results are the same bits for every type, and a device's the host's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneSum<S> {
    pub(super) lanes: [S; MAX_LANES],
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
/// them, with the lanes written out (see `UNROLLED_LANES`): `w[i]·q[i]` to `num[i mod k]` and
/// `w[i]` to `den[i mod k]`, for whichever of the two is given. `start`, the first rule's
/// index, must be a multiple of `k` (otherwise nothing is added). Returns the number of rules
/// added; the caller adds the rest one by one.
#[inline(always)]
pub(super) fn groups_unrolled<S: Scalar>(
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
