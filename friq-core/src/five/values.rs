//! Evaluation at a located query: exact hits first, then (on hosts that keep one) the weight
//! cache, then the Shepard loops. The direct functions are what a device runs; the cached ones
//! add the cache in front of the same loops and give the same bits.

use super::cache::{cached_pending, cached_weights, prepare_state, weighted_sums, WeightCache};
use super::kernel::{block_weights, BLOCK};
use super::lanes::LaneSum;
use super::outcome::{argmax, Conclusion, Greedy, Weighting};
use super::shepard::{shepard, uncached_pending};
use crate::error::{Error, Result};
use crate::rulebase::RuleBase;
use crate::scalar::Scalar;
use crate::space::{Located, Space};
use heapless::Vec;

/// The consequent of rule `h` as the conclusion of its exact hit.
#[inline(always)]
fn hit<S: Scalar, const D: usize, const N: usize>(
    rules: &RuleBase<S, D, N>,
    h: usize,
) -> Conclusion<S> {
    Conclusion {
        value: rules.q().get(h).copied().unwrap_or(S::ZERO),
        hit: Some(h),
    }
}

/// The conclusion at a full located query: the first exact hit, else Shepard over every rule.
///
/// # Errors
/// [`Error::EmptyRuleBase`].
#[inline]
pub(super) fn conclusion<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    located: &Located<S, D>,
) -> Result<Conclusion<S>> {
    if rules.is_empty() {
        return Err(Error::EmptyRuleBase);
    }
    if let Some(h) = rules.exact(&located.index) {
        return Ok(hit(rules, h));
    }
    Ok(shepard(space, rules, &located.ve))
}

/// Writes the value of every action whose cell holds a rule (its first rule's consequent) to
/// `out`, and that rule to `hits` for as many actions as `hits` holds; pushes the actions left to
/// interpolate to `pending`, which holds the action set (callers size it: `P` in general, a few
/// on the greedy step's path, whose frame then stays small). `located` is the state; its action
/// slot is left at the last action's point. Out-parameters rather than a returned pair: on a
/// device, returning them copied the whole vector.
///
/// # Errors
/// [`Error::CapacityExceeded`] if `out` is shorter than the action set, [`Error::EmptyRuleBase`].
#[inline(always)]
fn exact_actions<
    S: Scalar,
    const D: usize,
    const N: usize,
    const P: usize,
    const PENDING: usize,
>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    located: &mut Located<S, D>,
    out: &mut [S],
    hits: &mut [Option<u32>],
    pending: &mut Vec<u16, PENDING>,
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
    let action_slot = D - 1;
    // Tested once, not once per action: a base without a don't care looks up the table alone.
    let partial = rules.has_dont_care();
    for (a, (&ai, slot)) in space
        .action_indices()
        .iter()
        .zip(out.iter_mut())
        .enumerate()
    {
        if let Some(i) = located.index.get_mut(action_slot) {
            *i = ai;
        }
        let hit = if partial {
            rules.exact(&located.index)
        } else {
            rules.exact_in_table(&located.index)
        };
        match hit {
            Some(h) => *slot = rules.q().get(h).copied().unwrap_or(S::ZERO),
            None => {
                // `pending` holds the action set (see above), so this cannot fail.
                let _ = pending.push(a as u16);
            }
        }
        if let Some(slot) = hits.get_mut(a) {
            *slot = hit.map(|h| h as u32);
        }
    }
    Ok(())
}

/// `Q(s, a)` for every action at the located state `state` (its action slot is ignored), into
/// `out`: the exact hits, then one pass over the rules for the others.
///
/// # Errors
/// As [`exact_actions`].
#[inline(always)]
pub(super) fn action_values<
    S: Scalar,
    const D: usize,
    const N: usize,
    const P: usize,
    const PENDING: usize,
>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state: &Located<S, D>,
    out: &mut [S],
) -> Result<()> {
    let mut located = *state;
    let mut pending: Vec<u16, PENDING> = Vec::new();
    exact_actions(space, rules, &mut located, out, &mut [], &mut pending)?;
    if pending.is_empty() {
        return Ok(());
    }
    if S::RELATIVE_WEIGHTS {
        super::relative::pending_values(space, rules, &located, &pending, out);
        return Ok(());
    }
    uncached_pending(space, rules, &located.ve, &pending, out);
    Ok(())
}

/// [`action_values`] with memoised weights, also writing each action's exact hit to `hits` (as
/// many as it holds) and the state's weight-cache handle, if one was prepared, to `handle`.
/// `true` if every value is an exact hit's or came from the weight cache, as
/// [`conclusion_cached`] would compute it (`false` after a direct computation, whose exact-hit
/// reports can differ; see `shepard`).
///
/// # Errors
/// As [`exact_actions`].
pub(super) fn action_values_cached<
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
    hits: &mut [Option<u32>],
    handle: &mut Option<usize>,
) -> Result<bool> {
    let mut located = *state;
    let mut pending: Vec<u16, PENDING> = Vec::new();
    exact_actions(space, rules, &mut located, out, hits, &mut pending)?;
    if pending.is_empty() {
        return Ok(true);
    }
    if S::RELATIVE_WEIGHTS {
        super::relative::pending_values(space, rules, &located, &pending, out);
        return Ok(false);
    }
    if let Some(i) = located.index.get_mut(D - 1) {
        *i = 0;
    }
    *handle = prepare_state(space, rules, &located, cache);
    if let Some(h) = *handle {
        if cached_pending(cache, h, rules.q(), &pending, out) {
            return Ok(true);
        }
    }
    uncached_pending(space, rules, &located.ve, &pending, out);
    Ok(false)
}

/// [`conclusion`] with memoised weights, and the exact hit of `located`'s cell perhaps known: `Some(h)` from an
/// earlier [`RuleBase::exact`] of this cell (rules are only appended, so it stays the cell's first
/// rule; it is checked against the rule's cell all the same), `None` to look it up. The same bits
/// as [`conclusion`].
///
/// # Errors
/// [`Error::EmptyRuleBase`].
pub(crate) fn conclusion_cached<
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
        return Ok(hit(rules, h));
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

/// Normalised Shepard weights at the full located query `located`, into `out[r]` for every rule
/// (`out` at least as long as the rule base), or the exactly hit rule.
///
/// # Errors
/// [`Error::EmptyRuleBase`].
pub(super) fn weights<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    located: &Located<S, D>,
    out: &mut [S],
) -> Result<Weighting> {
    if rules.is_empty() {
        return Err(Error::EmptyRuleBase);
    }
    if let Some(h) = rules.exact(&located.index) {
        return Ok(Weighting::Hit(h));
    }
    let n = rules.len();
    let out = out.get_mut(..n).unwrap_or(&mut []);
    if rules.has_dont_care() {
        return Ok(super::masked::weights(space, rules, &located.ve, out));
    }
    let columns = rules.ve_columns();
    let mut sum = LaneSum::default();
    let mut start = 0;
    // Two phases per block on every target: the one chain (`Σ w`) is short, and the fused shape
    // measured slower here.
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

/// The greedy action at the located state `state` without a cache: argmax of
/// [`action_values`], ties to the lowest action index.
///
/// # Errors
/// As [`exact_actions`].
#[inline]
pub(super) fn best_action<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state: &Located<S, D>,
) -> Result<Greedy<S>> {
    // The zeros are pushed here, not by a shared helper: a helper returning the vector moved all
    // `P` slots, and `clear` plus `resize` on a borrowed one led the optimiser to fill them all.
    // Pushes write only the used slots.
    let mut values: Vec<S, P> = Vec::new();
    for _ in 0..space.actions().len() {
        // At most `P` actions (checked by `Space::new`): the push cannot fail.
        let _ = values.push(S::ZERO);
    }
    action_values::<S, D, N, P, P>(space, rules, state, &mut values)?;
    Ok(argmax(&values))
}

/// [`best_action`] with memoised weights.
///
/// # Errors
/// As [`exact_actions`].
pub(super) fn best_action_cached<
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
    // Pushed here rather than by a helper (see `best_action`).
    let mut values: Vec<S, P> = Vec::new();
    for _ in 0..space.actions().len() {
        let _ = values.push(S::ZERO);
    }
    action_values_cached::<S, C, D, N, P, P>(
        space,
        rules,
        state,
        &mut values,
        cache,
        &mut [],
        &mut None,
    )?;
    Ok(argmax(&values))
}
