//! The training run's greedy step: what it found at the last state's cell, and bounds that
//! spare values which cannot be the choice. Crate-private.

use super::bounds::{largest_magnitude, BoundGate, ValueBound};
use super::cache::{cached_pending, WeightCache};
use super::outcome::{argmax, Conclusion, Greedy};
use super::values::action_values_cached;
use crate::error::Result;
use crate::rulebase::RuleBase;
use crate::scalar::Scalar;
use crate::space::{Located, Space};
use heapless::Vec;

/// Most actions a [`GreedyMemo`] remembers; larger action sets are not memoised.
pub(super) const MEMO_ACTIONS: usize = 8;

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
/// another action is not the greedy choice, and is left uncomputed: most interpolated values at a
/// cell met again lie well below the largest, and each would cost a chain of dependent additions,
/// one per rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct GreedyMemo<S, const D: usize> {
    pub(super) valid: bool,
    pub(super) cell: [u16; D],
    pub(super) epoch: u64,
    pub(super) rules: usize,
    pub(super) actions: usize,
    pub(super) hits: [Option<u32>; MEMO_ACTIONS],
    pub(super) handle: Option<usize>,
    /// The rule base's [`RuleBase::q_writes`] and length that `q_max` and `bounds` account
    /// for.
    pub(super) writes: u64,
    pub(super) q_len: usize,
    /// At least the magnitude of every consequent, where known.
    pub(super) q_max: Option<S>,
    /// Bit `a` set: `bounds[a]` bounds action `a`'s value (a mask, so that forgetting them all
    /// writes one byte).
    pub(super) bounded: u8,
    /// Whether bounds pay (see [`BoundGate`]).
    pub(super) gate: BoundGate,
    /// The write the bounds have yet to move by, `(rule, q_new − q_old)`: moved when next
    /// needed, which after a move to another cell they are not.
    pub(super) unmoved: Option<(usize, S)>,
    /// Bounds on the values of the actions that are not exact hits.
    pub(super) bounds: [ValueBound<S>; MEMO_ACTIONS],
}

impl<S: Scalar, const D: usize> Default for GreedyMemo<S, D> {
    fn default() -> Self {
        Self {
            valid: false,
            cell: [0; D],
            epoch: 0,
            rules: 0,
            actions: 0,
            hits: [None; MEMO_ACTIONS],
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
    pub(super) fn raise_q_max(&mut self, magnitude: S) {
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
    pub(super) fn move_bounds<C: WeightCache<S>>(&mut self, cache: &C) {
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
    pub(super) fn bound(&self, a: usize) -> Option<ValueBound<S>> {
        self.bounds
            .get(a)
            .copied()
            .filter(|_| self.bounded & (1 << a) != 0)
    }

    /// Bounds action `a`'s `value`, just computed from the cache entry `handle` over `n` rules
    /// (clears its bound where there can be none, e.g. without `q_max`).
    pub(super) fn bound_computed<C: WeightCache<S>>(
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
    pub(super) fn set_bound(&mut self, a: usize, bound: Option<ValueBound<S>>) {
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
    pub(super) fn q_max_of<const N: usize>(&mut self, rules: &RuleBase<S, D, N>) -> Option<S> {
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

/// What [`best_action_hit`] finds: the greedy choice, the rule its value was read from, and the
/// conclusion at the action asked for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct GreedyStep<S> {
    /// The greedy choice.
    pub(crate) greedy: Greedy<S>,
    /// The rule on the chosen action's cell, if known.
    pub(crate) hit: Option<usize>,
    /// The conclusion at the action asked for, where the pass computed it.
    pub(crate) also: Option<Conclusion<S>>,
}

/// [`super::Five::best_action`] with memoised weights, and the rule the chosen action's value was read from, if that
/// action's cell holds a rule (its exact hit, as [`RuleBase::exact`] gives it); `None` for no
/// rule, and for an action past the eighth, whose hit is not kept. `memo` is read and updated
/// (see [`GreedyMemo`]; pass a fresh one to use none).
///
/// Also the conclusion at action `also` of the same state, if asked for and if the pass
/// computed it as [`super::conclusion_cached`] does: the same value and hit, bit for bit, while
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
    if same_cell && (!grown || hits.iter().all(Option::is_some)) {
        if let Some((g, hit)) = values_from_memo(rules, memo, grown, values, cache, also) {
            let also = also.and_then(|a| conclusion_at(values, &memo.hits, a));
            return Ok(GreedyStep {
                greedy: g,
                hit,
                also,
            });
        }
    }
    let (mut hits, mut handle) = ([None; MEMO_ACTIONS], None);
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
            if hit.is_none() {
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
pub(super) fn best_action_many<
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
    // Pushed here rather than by a helper (see `values::best_action`).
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
        (&mut [None; MEMO_ACTIONS], &mut None),
        also,
    )?;
    *memo = GreedyMemo::default();
    Ok(step)
}

/// The greedy step computed afresh into `values` (a slot per action; `PENDING` at least the
/// actions that are not exact hits), writing the first `MEMO_ACTIONS` actions' hits to `hits`
/// and the state's weight-cache handle, if one was prepared, to `handle`; and whether the values
/// were computed as [`super::conclusion_cached`] computes them (see `values::action_values_cached`).
#[inline(always)]
pub(super) fn fresh_step<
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
    (hits, handle): (&mut [Option<u32>; MEMO_ACTIONS], &mut Option<usize>),
    also: Option<usize>,
) -> Result<(GreedyStep<S>, bool)> {
    let as_concluded = action_values_cached::<S, C, D, N, P, PENDING>(
        space, rules, state, values, cache, hits, handle,
    )?;
    let g = argmax(values);
    let also = also
        .filter(|&a| as_concluded && a < MEMO_ACTIONS)
        .and_then(|a| conclusion_at(values, hits, a));
    let step = GreedyStep {
        greedy: g,
        hit: hit_of(hits, g.action),
        also,
    };
    Ok((step, as_concluded))
}

/// The value of action `a` as a conclusion, from a pass that computed it as
/// [`super::conclusion_cached`] does, with its exact hit from `hits`.
pub(super) fn conclusion_at<S: Scalar>(
    values: &[S],
    hits: &[Option<u32>],
    a: usize,
) -> Option<Conclusion<S>> {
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
pub(super) fn values_from_memo<S: Scalar, C: WeightCache<S>, const D: usize, const N: usize>(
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
        match h {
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
            if h.is_some() {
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

/// The rule on action `a`'s cell in a hit list.
pub(super) fn hit_of(hits: &[Option<u32>], a: usize) -> Option<usize> {
    hits.get(a).copied().flatten().map(|h| h as usize)
}
