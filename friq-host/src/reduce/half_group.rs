//! Strategy 3, `half-group`: remove as one group every unmarked rule with
//! |q| ≤ min|q| + (max|q| − min|q|)/div, div = 2 at first; on failure double div (and once the
//! group is the smallest |q| alone, mark it); on success start again at div = 2. The public
//! framework's last trial is always a failed one, so it always ends with `min-q` from the last
//! accepted base; so does this.

use super::q_order::by_q;
use super::{without, Context, Judge};
use crate::error::HostError;
use crate::train::RuleRow;

/// Strategy 3.
pub(crate) fn half_group(
    rules: &[RuleRow],
    _: &Context,
    judge: &mut dyn Judge,
) -> Result<Vec<RuleRow>, HostError> {
    let mut current = rules.to_vec();
    let mut marked = vec![false; current.len()];
    let mut div = 2.0;
    loop {
        let open: Vec<(usize, f64)> = current
            .iter()
            .zip(&marked)
            .enumerate()
            .filter(|(_, (_, &m))| !m)
            .map(|(i, (r, _))| (i, r.q.abs()))
            .collect();
        let Some(min) = open.iter().map(|x| x.1).reduce(f64::min) else {
            break;
        };
        let max = open.iter().map(|x| x.1).fold(min, f64::max);
        let second = open
            .iter()
            .map(|x| x.1)
            .filter(|&a| a > min)
            .reduce(f64::min);
        let mut limit = min + (max - min) / div;
        // The group is down to the smallest |q|: a failure now is final for its rules.
        let mut last = open.len() == 1;
        if second.is_none_or(|s| limit < s) {
            limit = min;
            last = true;
        }
        let group: Vec<usize> = open
            .iter()
            .filter(|(_, a)| *a <= limit)
            .map(|(i, _)| *i)
            .collect();
        let candidate = without(&current, &group);
        if judge.accept(&candidate)? {
            current = candidate;
            marked = without_flags(&marked, &group);
            div = 2.0;
        } else {
            if last {
                for &i in &group {
                    if let Some(m) = marked.get_mut(i) {
                        *m = true;
                    }
                }
            }
            div *= 2.0;
        }
    }
    by_q(&current, judge, true)
}

fn without_flags(flags: &[bool], drop: &[usize]) -> Vec<bool> {
    flags
        .iter()
        .enumerate()
        .filter(|(i, _)| !drop.contains(i))
        .map(|(_, &f)| f)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduce::test_judge::{judge, needs, qs, rule};

    fn base() -> Vec<RuleRow> {
        [1.0, -2.0, 3.0, 4.0, -5.0, 6.0, 7.0, 9.0]
            .iter()
            .enumerate()
            .map(|(i, &q)| rule(&[i as f64], q))
            .collect()
    }

    #[test]
    fn the_first_group_is_the_lower_half_of_the_q_range_and_a_needed_rule_survives() {
        let rules = base();
        let mut j = needs(vec![rules[1].clone(), rules[6].clone()]);
        let out = half_group(&rules, &Context::default(), &mut j).unwrap();
        assert_eq!(qs(&out), [-2.0, 7.0]);
        // |q| ≤ 5, ≤ 3 and ≤ 2 fail (they hold −2); then |q| = 1 alone passes.
        assert_eq!(qs(&j.accepted[0]), [-2.0, 3.0, 4.0, -5.0, 6.0, 7.0, 9.0]);
    }

    #[test]
    fn a_base_that_any_three_rules_solve_keeps_the_three_largest() {
        let rules = base();
        let out = half_group(&rules, &Context::default(), &mut judge(|c| c.len() >= 3)).unwrap();
        assert_eq!(qs(&out), [6.0, 7.0, 9.0]);
    }
}
