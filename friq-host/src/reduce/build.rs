//! Strategy 4, `build-min-max-q`: start from an empty base and add the remaining rules of the
//! largest and of the smallest q, a pair at a time, until the base is accepted. When the rules
//! left all have the same q (the framework stops there), they are added together. A base never
//! accepted leaves the rules as they were.

use super::{extreme_by, Context, Judge};
use crate::error::HostError;
use crate::train::RuleRow;

/// Strategy 4.
pub(crate) fn build_min_max_q(
    rules: &[RuleRow],
    _: &Context,
    judge: &mut dyn Judge,
) -> Result<Vec<RuleRow>, HostError> {
    let mut chosen = vec![false; rules.len()];
    loop {
        let left = || {
            rules
                .iter()
                .zip(&chosen)
                .enumerate()
                .filter(|(_, (_, &c))| !c)
                .map(|(i, (r, _))| (i, r.q))
        };
        let (Some(hi), Some(lo)) = (extreme_by(left(), false), extreme_by(left(), true)) else {
            return Ok(rules.to_vec());
        };
        let same = rules.get(hi).map(|r| r.q) == rules.get(lo).map(|r| r.q);
        let add: Vec<usize> = if same {
            left().map(|(i, _)| i).collect()
        } else {
            vec![hi, lo]
        };
        for i in add {
            if let Some(c) = chosen.get_mut(i) {
                *c = true;
            }
        }
        // The chosen rules in the base's order.
        let candidate: Vec<RuleRow> = rules
            .iter()
            .zip(&chosen)
            .filter(|(_, &c)| c)
            .map(|(r, _)| r.clone())
            .collect();
        if judge.accept(&candidate)? {
            return Ok(candidate);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduce::test_judge::{judge, needs, qs, rule};

    fn base() -> Vec<RuleRow> {
        [2.0, -3.0, 5.0, 0.0, 1.0]
            .iter()
            .enumerate()
            .map(|(i, &q)| rule(&[i as f64], q))
            .collect()
    }

    #[test]
    fn pairs_of_the_largest_and_smallest_q_are_added_until_the_base_passes() {
        let rules = base();
        let ctx = Context::default();
        let mut j = needs(vec![rules[2].clone(), rules[1].clone()]);
        assert_eq!(
            qs(&build_min_max_q(&rules, &ctx, &mut j).unwrap()),
            [-3.0, 5.0]
        );
        assert_eq!(j.calls, 1);
        let mut j = needs(vec![rules[3].clone()]);
        assert_eq!(
            qs(&build_min_max_q(&rules, &ctx, &mut j).unwrap()),
            [2.0, -3.0, 5.0, 0.0]
        );
        assert_eq!(j.calls, 2);
        // Never accepted: the base as it was, after the last rule was added alone.
        let mut j = judge(|_| false);
        assert_eq!(build_min_max_q(&rules, &ctx, &mut j).unwrap(), rules);
        assert_eq!(j.calls, 3);
    }
}
