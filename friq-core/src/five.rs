//! Fuzzy Rule Interpolation in Vague Environment: scaled distances, Shepard conclusion, weights,
//! exact hits and the greedy action (paper eq. (2), (3), (7); spec §4.6–4.9).

use crate::error::{Error, Result};
use crate::rulebase::RuleBase;
use crate::scalar::Scalar;
use crate::space::{Located, Space};
use heapless::Vec;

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

/// Euclidean distance in VE units between a located query and a rule's cached VE values, summed
/// in dimension order from zero (the reference's order; the result's bits depend on it).
#[inline(always)]
pub(crate) fn distance<S: Scalar, const D: usize>(rule_ve: &[S; D], query_ve: &[S; D]) -> S {
    let mut s = S::ZERO;
    for (&r, &q) in rule_ve.iter().zip(query_ve.iter()) {
        let d = r - q;
        s = s + d * d;
    }
    s.sqrt()
}

/// Shepard interpolation over all rules: `Σ w_r q_r / Σ w_r` with `w_r = 1 / d_r^λ`.
///
/// Callers have already ruled out an exact hit via the cell index; a zero distance can still
/// arise if two universe points share a VE value in a low-precision type, and is then treated as
/// a hit on the first such rule, as the reference's scan would.
fn shepard<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    query_ve: &[S; D],
) -> Conclusion<S> {
    if S::RELATIVE_WEIGHTS {
        return crate::relative::shepard(space, rules, query_ve);
    }
    let mut num = S::ZERO;
    let mut den = S::ZERO;
    let mut zero_at = None;
    for (r, (ve, &q)) in rules.ve().iter().zip(rules.q()).enumerate() {
        let d = distance(ve, query_ve);
        if d == S::ZERO {
            zero_at = Some(r);
            break;
        }
        let w = space.weight(d);
        num = num + w * q;
        den = den + w;
    }
    if let Some(r) = zero_at {
        let value = rules.q().get(r).copied().unwrap_or(S::ZERO);
        return Conclusion {
            value,
            hit: Some(r),
        };
    }
    Conclusion {
        value: num / den,
        hit: None,
    }
}

/// FIVE conclusion `Q(x)` at a full antecedent vector `x` (states then action value): the first
/// exactly hit rule's consequent, otherwise Shepard interpolation over every rule (eq. (2)).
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
    let mut den = S::ZERO;
    for (ve, slot) in rules.ve().iter().zip(out.iter_mut()) {
        let d = distance(ve, &located.ve);
        if d == S::ZERO {
            // See `shepard`: only reachable in low-precision types.
            return Ok(Weighting::Hit(rule_at_zero(rules, &located.ve)));
        }
        let w = space.weight(d);
        *slot = w;
        den = den + w;
    }
    for slot in out.iter_mut().take(rules.len()) {
        *slot = *slot / den;
    }
    Ok(Weighting::Spread)
}

fn rule_at_zero<S: Scalar, const D: usize, const N: usize>(
    rules: &RuleBase<S, D, N>,
    query_ve: &[S; D],
) -> usize {
    rules
        .ve()
        .iter()
        .position(|ve| distance(ve, query_ve) == S::ZERO)
        .unwrap_or(0)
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
    let n_actions = space.actions().len();
    if out.len() < n_actions {
        return Err(Error::CapacityExceeded {
            capacity: out.len() as u32,
        });
    }
    if rules.is_empty() {
        return Err(Error::EmptyRuleBase);
    }
    let mut located = space.locate_state(state)?;
    let mut pending: Vec<u16, P> = Vec::new();
    let action_slot = D - 1;
    for (a, (&ai, slot)) in space.action_indices().iter().zip(out.iter_mut()).enumerate() {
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
    // heapless vectors sized to the pending actions: no zeroing of the whole capacity.
    let mut num: Vec<S, P> = Vec::new();
    let mut den: Vec<S, P> = Vec::new();
    for _ in 0..pending.len() {
        let _ = num.push(S::ZERO);
        let _ = den.push(S::ZERO);
    }
    let action_ve = space.action_ves();
    let mut zero_hit: Option<(usize, usize)> = None;
    'rules: for (r, (ve, &q)) in rules.ve().iter().zip(rules.q()).enumerate() {
        let mut ss = S::ZERO;
        for (&rv, &qv) in ve.iter().zip(located.ve.iter()).take(action_slot) {
            let d = rv - qv;
            ss = ss + d * d;
        }
        let rule_action_ve = ve.get(action_slot).copied().unwrap_or(S::ZERO);
        for (slot, &a) in pending.iter().enumerate() {
            let va = action_ve.get(usize::from(a)).copied().unwrap_or(S::ZERO);
            let da = va - rule_action_ve;
            let d = (ss + da * da).sqrt();
            if d == S::ZERO {
                zero_hit = Some((slot, r));
                break 'rules;
            }
            let w = space.weight(d);
            if let (Some(n), Some(m)) = (num.get_mut(slot), den.get_mut(slot)) {
                *n = *n + w * q;
                *m = *m + w;
            }
        }
    }
    if zero_hit.is_some() {
        // Only reachable when two universe points share a VE value (low-precision types): fall
        // back to one conclusion per pending action, which handles it.
        for &a in pending.iter() {
            let mut full = located;
            if let Some(i) = full.index.get_mut(action_slot) {
                *i = space.action_indices().get(usize::from(a)).copied().unwrap_or(0);
            }
            if let Some(v) = full.ve.get_mut(action_slot) {
                *v = action_ve.get(usize::from(a)).copied().unwrap_or(S::ZERO);
            }
            let c = shepard(space, rules, &full.ve);
            if let Some(slot) = out.get_mut(usize::from(a)) {
                *slot = c.value;
            }
        }
        return Ok(());
    }
    for (slot, &a) in pending.iter().enumerate() {
        if let (Some(o), Some(&n), Some(&m)) = (out.get_mut(usize::from(a)), num.get(slot), den.get(slot)) {
            *o = n / m;
        }
    }
    Ok(())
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
    let mut values: Vec<S, P> = Vec::new();
    for _ in 0..space.actions().len() {
        let _ = values.push(S::ZERO);
    }
    action_values(space, rules, state, &mut values)?;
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
            best = Greedy { action: a, value: v };
        }
    }
    best
}
