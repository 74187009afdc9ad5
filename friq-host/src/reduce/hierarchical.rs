//! Strategy 22, `cluster-hierarchical` (Tompa and Kovács): split the rules recursively in two
//! around the two rules farthest apart in FIVE's rule distance (the VE distance of their
//! antecedents, the action included): a rule goes with the first pivot if it is within half
//! their distance of it. Each split gives the new base the rules of the largest and smallest q
//! of both halves; a cluster of fewer than four rules gives all of them. After each split the
//! base so far is tried, the second half first and depth first (as the framework recurses); the
//! first accepted ends it. A base never accepted leaves the rules as they were.

use super::{distance, extreme_by, Context, Judge};
use crate::error::HostError;
use crate::train::RuleRow;

/// Strategy 22.
pub(crate) fn hierarchical(
    rules: &[RuleRow],
    _: &Context,
    judge: &mut dyn Judge,
) -> Result<Vec<RuleRow>, HostError> {
    let ves: Vec<Vec<f64>> = rules.iter().map(|r| judge.ve(r)).collect();
    let dims = ves.first().map_or(0, Vec::len);
    let dist = |a: usize, b: usize| match (ves.get(a), ves.get(b)) {
        (Some(x), Some(y)) => distance(x, y, dims),
        _ => 0.0,
    };
    let mut chosen = vec![false; rules.len()];
    let mut stack: Vec<Vec<usize>> = vec![(0..rules.len()).collect()];
    while let Some(cluster) = stack.pop() {
        let halves = if cluster.len() >= 4 {
            split(&cluster, &dist)
        } else {
            None
        };
        let Some((first, second)) = halves else {
            choose(&mut chosen, &cluster);
            if try_base(rules, &chosen, judge)? {
                return Ok(picked(rules, &chosen));
            }
            continue;
        };
        let mut rest = Vec::new();
        for half in [first, second] {
            let q = || half.iter().filter_map(|&i| rules.get(i).map(|r| (i, r.q)));
            let ends: Vec<usize> = [extreme_by(q(), false), extreme_by(q(), true)]
                .into_iter()
                .flatten()
                .collect();
            choose(&mut chosen, &ends);
            rest.push(half.into_iter().filter(|i| !ends.contains(i)).collect());
        }
        // Popped last first: the second half is taken first.
        stack.extend(rest);
        if try_base(rules, &chosen, judge)? {
            return Ok(picked(rules, &chosen));
        }
    }
    Ok(rules.to_vec())
}

/// The two halves of `cluster` around its two rules farthest apart (first pair of equals), or
/// none if they coincide.
fn split(
    cluster: &[usize],
    dist: &dyn Fn(usize, usize) -> f64,
) -> Option<(Vec<usize>, Vec<usize>)> {
    let mut far = (0, 0, 0.0);
    for (n, &a) in cluster.iter().enumerate() {
        for &b in cluster.iter().skip(n + 1) {
            let d = dist(a, b);
            if d > far.2 {
                far = (a, b, d);
            }
        }
    }
    let (pivot, _, d) = far;
    if d <= 0.0 {
        return None;
    }
    let (first, second) = cluster.iter().partition(|&&i| dist(pivot, i) <= d / 2.0);
    Some((first, second))
}

fn choose(chosen: &mut [bool], rules: &[usize]) {
    for &i in rules {
        if let Some(c) = chosen.get_mut(i) {
            *c = true;
        }
    }
}

fn picked(rules: &[RuleRow], chosen: &[bool]) -> Vec<RuleRow> {
    rules
        .iter()
        .zip(chosen)
        .filter(|(_, &c)| c)
        .map(|(r, _)| r.clone())
        .collect()
}

fn try_base(rules: &[RuleRow], chosen: &[bool], judge: &mut dyn Judge) -> Result<bool, HostError> {
    let base = picked(rules, chosen);
    Ok(!base.is_empty() && judge.accept(&base)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduce::test_judge::{judge, needs, qs, rule};

    /// Two far groups of four rules.
    fn base() -> Vec<RuleRow> {
        [
            (0.0, -1.0),
            (0.1, -4.0),
            (0.2, -2.0),
            (0.3, -3.0),
            (9.0, -8.0),
            (9.1, -5.0),
            (9.2, -7.0),
            (9.3, -6.0),
        ]
        .iter()
        .map(|&(x, q)| rule(&[x, 0.0], q))
        .collect()
    }

    #[test]
    fn the_first_split_keeps_the_largest_and_smallest_q_of_each_half() {
        let rules = base();
        let mut j = needs(vec![rules[1].clone(), rules[5].clone()]);
        let out = hierarchical(&rules, &Context::default(), &mut j).unwrap();
        assert_eq!(qs(&out), [-1.0, -4.0, -8.0, -5.0]);
        assert_eq!(j.calls, 1);
    }

    #[test]
    fn deeper_splits_add_rules_until_the_base_passes_or_all_are_in() {
        let rules = base();
        // Rule 2 comes with the second split's leaves (the first half's rest, two rules).
        let mut j = needs(vec![rules[2].clone()]);
        let out = hierarchical(&rules, &Context::default(), &mut j).unwrap();
        assert_eq!(qs(&out), [-1.0, -4.0, -2.0, -3.0, -8.0, -5.0, -7.0, -6.0]);
        let mut j = judge(|_| false);
        assert_eq!(
            hierarchical(&rules, &Context::default(), &mut j).unwrap(),
            rules
        );
    }
}
