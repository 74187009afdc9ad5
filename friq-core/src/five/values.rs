//! Evaluation at a located query: exact hits first, then the weight cache, then the Shepard
//! loops.

use super::cache::{cached_pending, cached_weights, prepare_state, weighted_sums, WeightCache};
use super::outcome::Conclusion;
use super::shepard::{shepard, uncached_pending};
use crate::error::{Error, Result};
use crate::rulebase::RuleBase;
use crate::scalar::Scalar;
use crate::space::{Located, Space};
use heapless::Vec;

/// [`action_values_located`], also writing each action's exact hit (the rule on its cell, plus
/// one; 0 for none) to `hits`, in action order, for as many actions as `hits` holds, and the
/// weight-cache handle of the state, if one was prepared, to `handle`. `true` if every value is
/// an exact hit's or came from the weight cache, as [`conclusion_cached_hit`] would compute it
/// (`false` after a direct computation, whose exact-hit reports can differ; see `shepard`).
pub(super) fn action_values_hits<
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
        super::relative::pending_values(space, rules, &located, &pending, out);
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
