//! Memoised Shepard weights per state cell, for hosts: the [`WeightCache`] trait, the
//! per-distance [`WeightMemo`], and [`NoCache`].

use super::kernel::with_weight;
use super::lanes::LaneSum;
use crate::rulebase::{cell_key, RuleBase};
use crate::scalar::Scalar;
use crate::space::{Located, Space};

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
/// Shepard power), and the quantized states and the rules of a training run sit on grids, so
/// the same few distances recur. A memoised weight skips the square root, the power and the
/// division; it is the same function of the same bits, so the same bits.
///
/// Direct-mapped over a power-of-two number of `(key, weight)` slots: a slot keeps the last
/// distance that hashed to it. A key is the distance's [`Scalar::memo_bits`] plus one, so that 0
/// marks an empty slot (the one pattern whose key would be 0 is never memoised).
#[derive(Debug)]
pub struct WeightMemo<'m, S> {
    pub(super) slots: &'m mut [(u64, S)],
    /// `64 − log2(slots)`: a slot index is the top bits of the key's hash.
    pub(super) shift: u32,
    /// Weights computed and kept, for the owner to size the slots by.
    pub(super) misses: usize,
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
    pub(super) fn weight(&mut self, d2: S, weight: impl FnOnce(S) -> S) -> S {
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
pub(super) fn weighted_sums<S: Scalar>(columns: &[&[S]], q: &[S], out: &mut [S]) {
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

/// Prepares the cache entry of the state part of `located` (its action slot is ignored): the
/// weights of every rule for every action, computed exactly as the uncached loops do (state
/// terms first, then the action term).
pub(super) fn prepare_state<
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
) -> Option<usize> {
    if rules.has_dont_care() {
        // The direct paths mask the don't cares; the cache keeps weights of full rules only.
        return None;
    }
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

/// The pending actions' values from memoised weights, in groups of up to three. `false` if an
/// entry is missing or unusable (a zero distance gave an infinite weight), so the caller computes
/// directly.
pub(super) fn cached_pending<S: Scalar, C: WeightCache<S>>(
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
