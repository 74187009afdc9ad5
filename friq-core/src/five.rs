//! Fuzzy Rule Interpolation in Vague Environment: scaled distances, Shepard conclusion, weights,
//! exact hits and the greedy action (paper eq. (2), (3), (7); spec §4.6–4.9).
//!
//! Every sum runs in the reference's order (dimensions in order from zero; rules in rule order),
//! so the `f64` results are bit-identical to FRIRL-C's. The loops are split in two phases per
//! block of rules: the weights (squares, square roots, powers and divisions, independent per
//! rule, so the compiler vectorizes them), then the sequential sums.

use crate::error::{Error, Result};
use crate::rulebase::{cell_key, RuleBase};
use crate::scalar::Scalar;
use crate::space::{Located, PowerMode, Space};
use heapless::Vec;

/// Rules per block of the two-phase loops.
const BLOCK: usize = 64;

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
    let columns = rules.ve_columns();
    let q = rules.q();
    let n = rules.len();
    let mut num = S::ZERO;
    let mut den = S::ZERO;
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
        for (&wi, &qi) in w.iter().zip(qs) {
            num = num + wi * qi;
            den = den + wi;
        }
        start += len;
    }
    Conclusion {
        value: num / den,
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
    let mut den = S::ZERO;
    let mut start = 0;
    for w in out.chunks_mut(BLOCK) {
        if let Some(r) = block_weights(space, &columns, &located.ve, start, w) {
            // See `shepard`: a non-finite weight (zero or underflowed distance) is a hit.
            return Ok(Weighting::Hit(r));
        }
        for &wi in w.iter() {
            den = den + wi;
        }
        start += w.len();
    }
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
    /// missing rules with `fill(r, out)` (rule `r`'s weight for every action into `out`, of length
    /// `actions`). Returns a handle for [`WeightCache::column`], or `None` when nothing is cached
    /// (the caller then computes directly).
    fn prepare(
        &mut self,
        key: u128,
        epoch: u64,
        n: usize,
        actions: usize,
        fill: &mut dyn FnMut(usize, &mut [S]),
    ) -> Option<usize>;

    /// The weights of action `action` for rules `0..n` in rule order, and their sequential sum
    /// (from zero, in rule order), of a prepared entry.
    fn column(&self, handle: usize, action: usize) -> Option<(&[S], S)>;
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
        _fill: &mut dyn FnMut(usize, &mut [S]),
    ) -> Option<usize> {
        None
    }

    #[inline(always)]
    fn column(&self, _handle: usize, _action: usize) -> Option<(&[S], S)> {
        None
    }
}

/// `Σ_r w_j[r]·q[r]` for up to four weight columns at once, each sum sequential in rule order;
/// the four independent chains keep the adder busy.
#[inline(always)]
fn weighted_sums<S: Scalar>(columns: &[&[S]], q: &[S], out: &mut [S]) {
    let n = q.len();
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
    let mut pending: Vec<u16, P> = Vec::new();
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
        match rules.exact(&located.index) {
            Some(h) => *slot = rules.q().get(h).copied().unwrap_or(S::ZERO),
            None => {
                // `pending` has the capacity of the action set, so this cannot fail.
                let _ = pending.push(a as u16);
            }
        }
    }
    if pending.is_empty() {
        return Ok(());
    }
    if S::RELATIVE_WEIGHTS {
        crate::relative::pending_values(space, rules, &located, &pending, out);
        return Ok(());
    }
    if let Some(i) = located.index.get_mut(action_slot) {
        *i = 0;
    }
    if let Some(handle) = prepare_state(space, rules, &located, cache) {
        if cached_pending(cache, handle, rules.q(), &pending, out) {
            return Ok(());
        }
    }
    uncached_pending(space, rules, &located, &pending, out);
    Ok(())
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
    let mut fill = |r: usize, w: &mut [S]| {
        let mut ss = S::ZERO;
        for (column, &qv) in columns.iter().zip(located.ve.iter()).take(action_slot) {
            let d = column.get(r).copied().unwrap_or(S::ZERO) - qv;
            ss = ss + d * d;
        }
        let rule_action = action_column.get(r).copied().unwrap_or(S::ZERO);
        with_weight!(shepard_cfg, |weight| {
            for (x, &va) in w.iter_mut().zip(action_ve.iter()) {
                let da = va - rule_action;
                *x = weight((ss + da * da).sqrt());
            }
        });
    };
    cache.prepare(
        cell_key(&state),
        rules.epoch(),
        rules.len(),
        space.actions().len(),
        &mut fill,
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
    let action_slot = D - 1;
    let columns = rules.ve_columns();
    let action_column = columns.get(action_slot).copied().unwrap_or(&[]);
    let action_ve = space.action_ves();
    let q = rules.q();
    let n = rules.len();
    // heapless vectors sized to the pending actions: no zeroing of the whole capacity.
    let mut num: Vec<S, P> = Vec::new();
    let mut den: Vec<S, P> = Vec::new();
    for _ in 0..pending.len() {
        let _ = num.push(S::ZERO);
        let _ = den.push(S::ZERO);
    }
    let mut ss = [S::ZERO; BLOCK];
    let mut w = [S::ZERO; BLOCK];
    let mut zero = false;
    let mut start = 0;
    'blocks: while start < n {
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
        for ((acc_n, acc_d), &a) in num.iter_mut().zip(den.iter_mut()).zip(pending.iter()) {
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
                break 'blocks;
            }
            for (&wi, &qi) in w.iter().zip(qs.iter()) {
                *acc_n = *acc_n + wi * qi;
                *acc_d = *acc_d + wi;
            }
        }
        start += len;
    }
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
        return;
    }
    for ((&acc_n, &acc_d), &a) in num.iter().zip(den.iter()).zip(pending.iter()) {
        if let Some(o) = out.get_mut(usize::from(a)) {
            *o = acc_n / acc_d;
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
    let mut values: Vec<S, P> = Vec::new();
    for _ in 0..space.actions().len() {
        let _ = values.push(S::ZERO);
    }
    action_values_located(space, rules, state, &mut values, cache)?;
    Ok(argmax(&values))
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
