//! Strategies 14–17: cluster the current rules by k-means, k = 2, 3, …, and try each cluster in
//! turn: remove it (`kmeans-remove-*`) or replace it by its centroid rule (`kmeans-centroid-*`;
//! a cluster of one rule is removed). `-one`: after an accepted change, cluster again from
//! k = 2. `-cumulative` / `-several`: go on through the clusters of the same k, changes adding
//! up, then cluster again from k = 2 if any was accepted, else with k + 1. Until k exceeds the
//! rules left.

use super::kmeans::{centroid, clusters, points};
use super::{Context, Judge};
use crate::error::HostError;
use crate::train::RuleRow;

/// Strategy 14.
pub(crate) fn remove_one(
    rules: &[RuleRow],
    ctx: &Context,
    judge: &mut dyn Judge,
) -> Result<Vec<RuleRow>, HostError> {
    by_clusters(rules, ctx, judge, false, false)
}

/// Strategy 15.
pub(crate) fn remove_cumulative(
    rules: &[RuleRow],
    ctx: &Context,
    judge: &mut dyn Judge,
) -> Result<Vec<RuleRow>, HostError> {
    by_clusters(rules, ctx, judge, true, false)
}

/// Strategy 16.
pub(crate) fn centroid_one(
    rules: &[RuleRow],
    ctx: &Context,
    judge: &mut dyn Judge,
) -> Result<Vec<RuleRow>, HostError> {
    by_clusters(rules, ctx, judge, false, true)
}

/// Strategy 17.
pub(crate) fn centroid_several(
    rules: &[RuleRow],
    ctx: &Context,
    judge: &mut dyn Judge,
) -> Result<Vec<RuleRow>, HostError> {
    by_clusters(rules, ctx, judge, true, true)
}

fn by_clusters(
    rules: &[RuleRow],
    ctx: &Context,
    judge: &mut dyn Judge,
    cumulative: bool,
    replace: bool,
) -> Result<Vec<RuleRow>, HostError> {
    let mut current = rules.to_vec();
    let mut k = 2;
    while k <= current.len() {
        let groups = clusters(&points(&current, judge), k, ctx.seed);
        // The clustered rules still in the base, and the centroids accepted in their place.
        let mut kept = vec![true; current.len()];
        let mut added: Vec<RuleRow> = Vec::new();
        let mut changed = false;
        for group in &groups {
            let members: Vec<&RuleRow> = group.iter().filter_map(|&i| current.get(i)).collect();
            let mut trial_added = added.clone();
            if replace && members.len() > 1 {
                trial_added.push(centroid(&members, ctx));
            }
            let candidate: Vec<RuleRow> = current
                .iter()
                .enumerate()
                .filter(|(i, _)| kept.get(*i) == Some(&true) && !group.contains(i))
                .map(|(_, r)| r.clone())
                .chain(trial_added.iter().cloned())
                .collect();
            if candidate.is_empty() || !judge.accept(&candidate)? {
                continue;
            }
            for &i in group {
                if let Some(kp) = kept.get_mut(i) {
                    *kp = false;
                }
            }
            added = trial_added;
            changed = true;
            if !cumulative {
                break;
            }
        }
        if changed {
            current = current
                .iter()
                .zip(&kept)
                .filter(|(_, &kp)| kp)
                .map(|(r, _)| r.clone())
                .chain(added)
                .collect();
            k = 2;
        } else {
            k += 1;
        }
    }
    Ok(current)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduce::test_judge::{judge, needs, qs, rule};

    /// Three far groups of three rules along one state.
    fn base() -> Vec<RuleRow> {
        [0.0, 0.1, 0.2, 10.0, 10.1, 10.2, 20.0, 20.1, 20.2]
            .iter()
            .enumerate()
            .map(|(i, &x)| rule(&[x, 0.0], -(i as f64) - 1.0))
            .collect()
    }

    #[test]
    fn removing_clusters_leaves_what_is_needed() {
        let rules = base();
        let ctx = Context::default();
        for f in [remove_one, remove_cumulative] {
            let mut j = needs(vec![rules[4].clone()]);
            assert_eq!(qs(&f(&rules, &ctx, &mut j).unwrap()), [-5.0]);
        }
    }

    #[test]
    fn replacing_clusters_by_centroids_ends_in_one_centroid_per_needed_group() {
        let rules = base();
        let ctx = Context::default();
        // Passes while a rule remains near each group's middle (x = 0.1, 10.1, 20.1).
        let pass = |c: &[RuleRow]| {
            [0.1, 10.1, 20.1].iter().all(|m| {
                c.iter()
                    .any(|r| (r.antecedents[0] - m).abs() < 1e-9 && r.antecedents[1] == 0.0)
            })
        };
        for f in [centroid_one, centroid_several] {
            let out = f(&rules, &ctx, &mut judge(pass)).unwrap();
            let mut xs: Vec<f64> = out.iter().map(|r| r.antecedents[0]).collect();
            xs.sort_by(f64::total_cmp);
            assert_eq!(xs.len(), 3, "{out:?}");
            for (x, m) in xs.iter().zip([0.1, 10.1, 20.1]) {
                assert!((x - m).abs() < 1e-9, "{xs:?}");
            }
        }
    }
}
