//! The relative-weight Shepard path for scalars with a small range (fixed point; see
//! [`Scalar::RELATIVE_WEIGHTS`]).
//!
//! `Σ w_r q_r / Σ w_r` is unchanged when every weight is multiplied by `d_min^λ`, so this path
//! uses `w_r = (d_min / d_r)^λ = (ss_min / ss_r)^(λ/2) ∈ (0, 1]` with `ss` the squared VE distance:
//! `Σ w ≤ rules` and `|Σ w·q| ≤ rules · max|q|`. Squared distances and sums are computed in
//! [`Scalar::Wide`]. Two passes over the rules per conclusion (the first finds `ss_min`). The
//! float types never take this path, so their arithmetic is that of [`crate::five`].

use super::outcome::Conclusion;
use crate::rulebase::RuleBase;
use crate::scalar::Scalar;
use crate::space::{Located, Space};

/// Squared VE distance of a rule to a query, in the wide type, summed in dimension order.
#[inline]
fn wide_ss<S: Scalar, const D: usize>(rule_ve: &[S; D], query_ve: &[S; D]) -> S::Wide {
    let mut s = <S::Wide as Scalar>::ZERO;
    for (&r, &q) in rule_ve.iter().zip(query_ve.iter()) {
        let d = r.widen() - q.widen();
        s = s + d * d;
    }
    s
}

/// Shepard conclusion at a full VE query by relative weights. A zero distance is a hit on the
/// first such rule, as in [`crate::five`].
pub(crate) fn shepard<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    query_ve: &[S; D],
) -> Conclusion<S> {
    let mut min: Option<(S::Wide, usize)> = None;
    for (r, ve) in rules.ve_rows().enumerate() {
        let ss = wide_ss(&ve, query_ve);
        if min.is_none_or(|(m, _)| ss < m) {
            min = Some((ss, r));
        }
    }
    let Some((ss_min, first)) = min else {
        return Conclusion {
            value: S::ZERO,
            hit: None,
        };
    };
    if ss_min == <S::Wide as Scalar>::ZERO {
        return Conclusion {
            value: rules.q().get(first).copied().unwrap_or(S::ZERO),
            hit: Some(first),
        };
    }
    let power = space.shepard().power;
    let mut num = <S::Wide as Scalar>::ZERO;
    let mut den = <S::Wide as Scalar>::ZERO;
    for (ve, &q) in rules.ve_rows().zip(rules.q()) {
        let ss = wide_ss(&ve, query_ve);
        let w = (ss_min / ss).sqrt().powi_chain(power);
        num = num + w * q.widen();
        den = den + w;
    }
    Conclusion {
        value: S::narrow(num / den),
        hit: None,
    }
}

/// `Q(s, a)` for the actions in `pending` (those without an exact hit) at the located state,
/// written to `out[a]`.
pub(crate) fn pending_values<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    located: &Located<S, D>,
    pending: &[u16],
    out: &mut [S],
) {
    let action_slot = D - 1;
    for &a in pending {
        let mut query = located.ve;
        if let Some(v) = query.get_mut(action_slot) {
            *v = space
                .action_ves()
                .get(usize::from(a))
                .copied()
                .unwrap_or(S::ZERO);
        }
        let c = shepard(space, rules, &query);
        if let Some(slot) = out.get_mut(usize::from(a)) {
            *slot = c.value;
        }
    }
}
