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

mod cache;
pub(crate) mod greedy_memo;
mod kernel;
mod lanes;
mod outcome;
mod relative;
mod shepard;
#[cfg(test)]
mod tests;
mod values;

pub use cache::{cached_weights, FillWeights, NoCache, WeightCache, WeightMemo};
pub(crate) use greedy_memo::{best_action_hit, BoundGate, GreedyMemo};
pub(crate) use kernel::distance;
pub use lanes::LaneSum;
pub use outcome::{argmax, Conclusion, Greedy, Weighting};
pub(crate) use values::conclusion_cached_hit;

use crate::error::{Error, Result};
use crate::rulebase::RuleBase;
use crate::scalar::Scalar;
use crate::space::{Located, Space};
use heapless::Vec;
use kernel::{block_weights, BLOCK};
use shepard::shepard;
use values::action_values_hits;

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
