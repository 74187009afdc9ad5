//! Strategies 18–21: a new base from the k-means clusters of the constructed one, k = 2, 3, …
//! until it is accepted: the clusters' centroid rules (`kmeans-build`), or per cluster the
//! rules of the largest and smallest q (`kmeans-min-max-q`; clusters under three rules whole),
//! the max-|q| rule (`kmeans-max-q`) or the min-|q| rule (`kmeans-min-q`; clusters of one rule
//! whole). Picked rules keep the base's order. A base never accepted leaves the rules as they
//! were.

use super::kmeans::{centroid, clusters, points};
use super::{extreme_by, Context, Judge};
use crate::error::HostError;
use crate::train::RuleRow;

/// Strategy 18.
pub(crate) fn build(
    rules: &[RuleRow],
    ctx: &Context,
    judge: &mut dyn Judge,
) -> Result<Vec<RuleRow>, HostError> {
    by_k(rules, ctx, judge, |group| {
        let members: Vec<&RuleRow> = group.iter().filter_map(|&i| rules.get(i)).collect();
        match members.as_slice() {
            [one] => Picked::Rule((*one).clone()),
            _ => Picked::Rule(centroid(&members, ctx)),
        }
    })
}

/// Strategy 19.
pub(crate) fn min_max_q(
    rules: &[RuleRow],
    ctx: &Context,
    judge: &mut dyn Judge,
) -> Result<Vec<RuleRow>, HostError> {
    by_k(rules, ctx, judge, |group| {
        if group.len() < 3 {
            return Picked::Positions(group.to_vec());
        }
        let q = || group.iter().filter_map(|&i| rules.get(i).map(|r| (i, r.q)));
        Picked::Positions(
            [extreme_by(q(), false), extreme_by(q(), true)]
                .into_iter()
                .flatten()
                .collect(),
        )
    })
}

/// Strategy 20.
pub(crate) fn max_q(
    rules: &[RuleRow],
    ctx: &Context,
    judge: &mut dyn Judge,
) -> Result<Vec<RuleRow>, HostError> {
    by_k(rules, ctx, judge, |group| one_by_abs_q(rules, group, false))
}

/// Strategy 21.
pub(crate) fn min_q(
    rules: &[RuleRow],
    ctx: &Context,
    judge: &mut dyn Judge,
) -> Result<Vec<RuleRow>, HostError> {
    by_k(rules, ctx, judge, |group| one_by_abs_q(rules, group, true))
}

/// What a cluster gives the new base.
enum Picked {
    /// Rules of the base, by position.
    Positions(Vec<usize>),
    /// A new rule.
    Rule(RuleRow),
}

fn one_by_abs_q(rules: &[RuleRow], group: &[usize], smallest: bool) -> Picked {
    let q = group
        .iter()
        .filter_map(|&i| rules.get(i).map(|r| (i, r.q.abs())));
    Picked::Positions(extreme_by(q, smallest).into_iter().collect())
}

fn by_k(
    rules: &[RuleRow],
    ctx: &Context,
    judge: &mut dyn Judge,
    pick: impl Fn(&[usize]) -> Picked,
) -> Result<Vec<RuleRow>, HostError> {
    let p = points(rules, judge);
    for k in 2..=rules.len() {
        let mut positions = Vec::new();
        let mut new = Vec::new();
        for group in clusters(&p, k, ctx.seed) {
            match pick(&group) {
                Picked::Positions(ps) => positions.extend(ps),
                Picked::Rule(r) => new.push(r),
            }
        }
        positions.sort_unstable();
        let candidate: Vec<RuleRow> = positions
            .iter()
            .filter_map(|&i| rules.get(i).cloned())
            .chain(new)
            .collect();
        if judge.accept(&candidate)? {
            return Ok(candidate);
        }
    }
    Ok(rules.to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduce::test_judge::{judge, qs, rule};

    /// Two far groups of three rules along one state.
    fn base() -> Vec<RuleRow> {
        [
            (0.0, -1.0),
            (0.1, -5.0),
            (0.2, 2.0),
            (10.0, -3.0),
            (10.1, 4.0),
            (10.2, -6.0),
        ]
        .iter()
        .map(|&(x, q)| rule(&[x, 0.0], q))
        .collect()
    }

    /// Passes a base of one rule or more in each group.
    fn both(c: &[RuleRow]) -> bool {
        c.iter().any(|r| r.antecedents[0] < 5.0) && c.iter().any(|r| r.antecedents[0] > 5.0)
    }

    #[test]
    fn with_two_clusters_each_picks_its_rules_of_the_group() {
        let rules = base();
        let ctx = Context::default();
        let run = |f: super::super::StrategyFn| {
            let mut j = judge(both);
            let out = f(&rules, &ctx, &mut j).unwrap();
            assert_eq!(j.calls, 1);
            out
        };
        assert_eq!(qs(&run(max_q)), [-5.0, -6.0]);
        assert_eq!(qs(&run(min_q)), [-1.0, -3.0]);
        assert_eq!(qs(&run(min_max_q)), [-5.0, 2.0, 4.0, -6.0]);
        let centroids = run(build);
        let mut xs: Vec<f64> = centroids.iter().map(|r| r.antecedents[0]).collect();
        xs.sort_by(f64::total_cmp);
        assert!(
            (xs[0] - 0.1).abs() < 1e-12 && (xs[1] - 10.1).abs() < 1e-12,
            "{xs:?}"
        );
    }

    #[test]
    fn a_base_never_accepted_is_left_as_it_was_after_trying_every_k() {
        let rules = base();
        let mut j = judge(|_| false);
        assert_eq!(min_q(&rules, &Context::default(), &mut j).unwrap(), rules);
        assert_eq!(j.calls, 5);
    }
}
