//! FIVE over a rule base with "don't care" antecedents ([`crate::rule::DontCare`]), for the
//! float types (fixed point masks inside `relative.rs`).
//!
//! A don't-care antecedent adds nothing to the rule's distance: the rule's VE value there is
//! taken to be the query's ([`RuleBase::ve_toward`]), so its term is `(x − x)² = +0` and the sum
//! of squares is the one over the cared-for dimensions, bit for bit. Sums run in dimension order
//! and, through [`LaneSum`], in rule order, as every other path: a rule with a don't care in
//! dimension `k` gives the same bits as that rule moved onto the query's point in `k`. One plain
//! loop per evaluation, no chunks and no cache: only a rule base that has a don't care comes
//! here (`RuleBase::has_dont_care`), so the other paths keep their loops unchanged.

use super::kernel::with_weight;
use super::lanes::LaneSum;
use super::outcome::{Conclusion, Weighting};
use crate::rulebase::RuleBase;
use crate::scalar::Scalar;
use crate::space::Space;

/// The squared distance of rule `r` to `query` over the cared-for antecedents, in dimension
/// order; `None` past the last rule.
#[inline(always)]
fn sum_of_squares<S: Scalar, const D: usize, const N: usize>(
    rules: &RuleBase<S, D, N>,
    query: &[S; D],
    r: usize,
) -> Option<S> {
    let ve = rules.ve_toward(r, query)?;
    let mut s = S::ZERO;
    for (&v, &x) in ve.iter().zip(query) {
        let d = v - x;
        s = s + d * d;
    }
    Some(s)
}

/// The Shepard weight of every rule at `query`, to `each(r, w)` in rule order; the first rule
/// whose weight is not finite (a zero or underflowed distance: a hit, as in `shepard`), if any.
#[inline(always)]
fn each_weight<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    query: &[S; D],
    mut each: impl FnMut(usize, S),
) -> Option<usize> {
    let mut first = None;
    with_weight!(space.shepard(), |weight| {
        for r in 0..rules.len() {
            let w = weight(sum_of_squares(rules, query, r).unwrap_or(S::ZERO).sqrt());
            if !w.is_finite() && first.is_none() {
                first = Some(r);
            }
            each(r, w);
        }
    });
    first
}

/// Shepard interpolation at the full VE query `query` (see `shepard::shepard`).
pub(super) fn shepard<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    query: &[S; D],
) -> Conclusion<S> {
    let q = rules.q();
    let mut num = LaneSum::default();
    let mut den = LaneSum::default();
    let hit = each_weight(space, rules, query, |r, w| {
        num.add(r, w * q.get(r).copied().unwrap_or(S::ZERO));
        den.add(r, w);
    });
    match hit {
        Some(r) => Conclusion {
            value: q.get(r).copied().unwrap_or(S::ZERO),
            hit: Some(r),
        },
        None => Conclusion {
            value: num.total() / den.total(),
            hit: None,
        },
    }
}

/// The values of the actions `pending` at the state `state_ve` (its action slot ignored), into
/// `out[a]`: one conclusion per action.
pub(super) fn pending<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state_ve: &[S; D],
    pending: &[u16],
    out: &mut [S],
) {
    let action_ve = space.action_ves();
    for &a in pending {
        let mut full = *state_ve;
        if let Some(v) = full.get_mut(D - 1) {
            *v = action_ve.get(usize::from(a)).copied().unwrap_or(S::ZERO);
        }
        if let Some(slot) = out.get_mut(usize::from(a)) {
            *slot = shepard(space, rules, &full).value;
        }
    }
}

/// Normalised weights at the full VE query `query` into `out` (as long as the rule base), or
/// the first rule with a non-finite weight (see `values::weights`).
pub(super) fn weights<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    query: &[S; D],
    out: &mut [S],
) -> Weighting {
    let mut sum = LaneSum::default();
    let hit = each_weight(space, rules, query, |r, w| {
        if let Some(o) = out.get_mut(r) {
            *o = w;
        }
        sum.add(r, w);
    });
    if let Some(r) = hit {
        return Weighting::Hit(r);
    }
    let den = sum.total();
    for slot in out.iter_mut().take(rules.len()) {
        *slot = *slot / den;
    }
    Weighting::Spread
}
