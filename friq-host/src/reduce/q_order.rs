//! Strategies 1 and 2, `min-q` and `max-q`: remove one rule at a time, the unmarked one of the
//! smallest (largest) |q|; keep the removal if accepted, else restore the rule and mark it;
//! until every remaining rule is marked.

use super::{extreme_by, without, Context, Judge};
use crate::error::HostError;
use crate::train::RuleRow;

/// Strategy 1.
pub(crate) fn min_q(
    rules: &[RuleRow],
    _: &Context,
    judge: &mut dyn Judge,
) -> Result<Vec<RuleRow>, HostError> {
    by_q(rules, judge, true)
}

/// Strategy 2.
pub(crate) fn max_q(
    rules: &[RuleRow],
    _: &Context,
    judge: &mut dyn Judge,
) -> Result<Vec<RuleRow>, HostError> {
    by_q(rules, judge, false)
}

/// One rule at a time, smallest |q| first if `smallest` (ties: the first in rule order).
pub(crate) fn by_q(
    rules: &[RuleRow],
    judge: &mut dyn Judge,
    smallest: bool,
) -> Result<Vec<RuleRow>, HostError> {
    let mut current = rules.to_vec();
    let mut marked = vec![false; current.len()];
    loop {
        let unmarked = current
            .iter()
            .zip(&marked)
            .enumerate()
            .filter(|(_, (_, &m))| !m)
            .map(|(i, (r, _))| (i, r.q.abs()));
        let Some(i) = extreme_by(unmarked, smallest) else {
            return Ok(current);
        };
        let candidate = without(&current, &[i]);
        if judge.accept(&candidate)? {
            current = candidate;
            marked.remove(i);
        } else if let Some(m) = marked.get_mut(i) {
            *m = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduce::test_judge::{judge, needs, qs, rule};

    fn base() -> Vec<RuleRow> {
        [-4.0, 1.0, -2.0, 8.0, 0.5]
            .iter()
            .enumerate()
            .map(|(i, &q)| rule(&[i as f64, 0.0], q))
            .collect()
    }

    #[test]
    fn a_base_that_needs_two_rules_keeps_exactly_those_trying_each_rule_once() {
        let rules = base();
        for smallest in [true, false] {
            let mut j = needs(vec![rules[0].clone(), rules[2].clone()]);
            let out = by_q(&rules, &mut j, smallest).unwrap();
            assert_eq!(qs(&out), [-4.0, -2.0]);
            assert_eq!(j.calls, 5);
        }
    }

    #[test]
    fn min_q_keeps_the_largest_and_max_q_the_smallest_when_any_two_rules_do() {
        let rules = base();
        let ctx = Context::default();
        let out = min_q(&rules, &ctx, &mut judge(|c| c.len() >= 2)).unwrap();
        assert_eq!(qs(&out), [-4.0, 8.0]);
        let out = max_q(&rules, &ctx, &mut judge(|c| c.len() >= 2)).unwrap();
        assert_eq!(qs(&out), [1.0, 0.5]);
        // Nothing accepted: the base as it was.
        let out = min_q(&rules, &ctx, &mut judge(|_| false)).unwrap();
        assert_eq!(out, rules);
    }
}
