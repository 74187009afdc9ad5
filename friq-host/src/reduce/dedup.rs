//! Strategies 6–13: among rules of identical antecedents (`dedup-*`), or of the same action
//! and a state VE distance below `rule_distance` (`similar-*`), keep the first, the min-|q| or
//! the max-|q| one, or merge them into one rule of the mean q (and mean states). Each rule in
//! turn (in rule order; for min-|q| / max-|q|, in that order of |q|) proposes removing the rules
//! like it; the proposal is kept if accepted.
//!
//! The framework's `similar` compares the states alone, so a rule's neighbours of other
//! actions would go too; here they must share the action, so that a merged rule has one.

use super::{caring_mean, distance, merged_dont_care, Context, Judge};
use crate::error::HostError;
use crate::train::RuleRow;
use friq_core::rule::DontCare;

/// Which rule of a group stays.
#[derive(Clone, Copy, PartialEq)]
enum Keep {
    First,
    MinQ,
    MaxQ,
    Mean,
}

/// Which rules are alike.
#[derive(Clone, Copy, PartialEq)]
enum Alike {
    Identical,
    Similar,
}

macro_rules! strategy {
    ($name:ident, $alike:expr, $keep:expr, $doc:literal) => {
        #[doc = $doc]
        pub(crate) fn $name(
            rules: &[RuleRow],
            ctx: &Context,
            judge: &mut dyn Judge,
        ) -> Result<Vec<RuleRow>, HostError> {
            groups(rules, ctx, judge, $alike, $keep)
        }
    };
}

strategy!(dedup_first, Alike::Identical, Keep::First, "Strategy 6.");
strategy!(dedup_min_q, Alike::Identical, Keep::MinQ, "Strategy 7.");
strategy!(dedup_max_q, Alike::Identical, Keep::MaxQ, "Strategy 8.");
strategy!(dedup_mean, Alike::Identical, Keep::Mean, "Strategy 9.");
strategy!(similar_first, Alike::Similar, Keep::First, "Strategy 10.");
strategy!(similar_min_q, Alike::Similar, Keep::MinQ, "Strategy 11.");
strategy!(similar_max_q, Alike::Similar, Keep::MaxQ, "Strategy 12.");
strategy!(similar_mean, Alike::Similar, Keep::Mean, "Strategy 13.");

fn groups(
    rules: &[RuleRow],
    ctx: &Context,
    judge: &mut dyn Judge,
    alike: Alike,
    keep: Keep,
) -> Result<Vec<RuleRow>, HostError> {
    // Each rule with the id of its place in `rules`; a merged rule keeps its proposer's id.
    let mut current: Vec<(usize, RuleRow)> = rules.iter().cloned().enumerate().collect();
    let mut order: Vec<usize> = (0..rules.len()).collect();
    let abs_q = |i: &usize| rules.get(*i).map_or(0.0, |r| r.q.abs());
    match keep {
        Keep::MinQ => order.sort_by(|a, b| abs_q(a).total_cmp(&abs_q(b))),
        Keep::MaxQ => order.sort_by(|a, b| abs_q(b).total_cmp(&abs_q(a))),
        Keep::First | Keep::Mean => {}
    }
    let states = rules
        .first()
        .map_or(0, |r| r.antecedents.len().saturating_sub(1));
    for id in order {
        let Some(pos) = current.iter().position(|(i, _)| *i == id) else {
            continue;
        };
        let ves: Vec<Vec<f64>> = current.iter().map(|(_, r)| judge.ve(r)).collect();
        let (Some((_, me)), Some(my_ve)) = (current.get(pos), ves.get(pos)) else {
            continue;
        };
        let like = |j: usize, r: &RuleRow| {
            j != pos
                && match alike {
                    Alike::Identical => {
                        r.antecedents == me.antecedents && r.dont_care == me.dont_care
                    }
                    Alike::Similar => {
                        r.antecedents.last() == me.antecedents.last()
                            && ves
                                .get(j)
                                .is_some_and(|v| distance(v, my_ve, states) < ctx.rule_distance)
                    }
                }
        };
        let group: Vec<usize> = current
            .iter()
            .enumerate()
            .filter(|(j, (_, r))| like(*j, r))
            .map(|(j, _)| j)
            .collect();
        if group.is_empty() {
            continue;
        }
        let merged = (keep == Keep::Mean).then(|| {
            let members: Vec<&RuleRow> = std::iter::once(me)
                .chain(group.iter().filter_map(|&j| current.get(j).map(|(_, r)| r)))
                .collect();
            mean_rule(&members)
        });
        let candidate: Vec<(usize, RuleRow)> = current
            .iter()
            .enumerate()
            .filter(|(j, _)| !group.contains(j))
            .map(|(j, (i, r))| match (&merged, j == pos) {
                (Some(m), true) => (*i, m.clone()),
                _ => (*i, r.clone()),
            })
            .collect();
        let rows: Vec<RuleRow> = candidate.iter().map(|(_, r)| r.clone()).collect();
        if judge.accept(&rows)? {
            current = candidate;
        }
    }
    Ok(current.into_iter().map(|(_, r)| r).collect())
}

/// One rule of the members' mean antecedents and q, with the first member's provenance; an
/// antecedent the members share is kept exactly; a don't care only where none cares.
fn mean_rule(members: &[&RuleRow]) -> RuleRow {
    let n = members.len().max(1) as f64;
    let first = members.first().map(|r| (*r).clone()).unwrap_or(RuleRow {
        antecedents: Vec::new(),
        dont_care: DontCare::NONE,
        q: 0.0,
        provenance: friq_core::rule::Provenance::Learned,
    });
    let dont_care = merged_dont_care(members);
    let mean = |f: &dyn Fn(&RuleRow) -> f64, own: f64| {
        if members.iter().all(|r| f(r) == own) {
            own
        } else {
            members.iter().map(|r| f(r)).sum::<f64>() / n
        }
    };
    let antecedents = first
        .antecedents
        .iter()
        .enumerate()
        .map(|(k, &a)| {
            if dont_care.contains(k) {
                0.0
            } else {
                caring_mean(members, k).unwrap_or(a)
            }
        })
        .collect();
    RuleRow {
        antecedents,
        dont_care,
        q: mean(&|r: &RuleRow| r.q, first.q),
        provenance: first.provenance,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduce::test_judge::{judge, qs, rule};

    /// A1, A2 identical; B alone; C1, C2 similar (0.05 apart), D at C1's state with another
    /// action.
    fn base() -> Vec<RuleRow> {
        vec![
            rule(&[0.0, 0.0, 1.0], -1.0),
            rule(&[5.0, 0.0, -1.0], -2.0),
            rule(&[0.0, 0.0, 1.0], -3.0),
            rule(&[2.0, 2.0, 1.0], -4.0),
            rule(&[2.0, 2.05, 1.0], -6.0),
            rule(&[2.0, 2.0, -1.0], -7.0),
        ]
    }

    fn run(f: super::super::StrategyFn) -> Vec<RuleRow> {
        f(&base(), &Context::default(), &mut judge(|_| true)).unwrap()
    }

    #[test]
    fn identical_rules_leave_one_the_first_the_min_q_the_max_q_or_their_mean() {
        assert_eq!(qs(&run(dedup_first)), [-1.0, -2.0, -4.0, -6.0, -7.0]);
        assert_eq!(qs(&run(dedup_min_q)), [-1.0, -2.0, -4.0, -6.0, -7.0]);
        assert_eq!(qs(&run(dedup_max_q)), [-2.0, -3.0, -4.0, -6.0, -7.0]);
        let mean = run(dedup_mean);
        assert_eq!(qs(&mean), [-2.0, -2.0, -4.0, -6.0, -7.0]);
        assert_eq!(mean[0].antecedents, [0.0, 0.0, 1.0]);
    }

    #[test]
    fn similar_rules_of_one_action_leave_one_and_other_actions_stay() {
        assert_eq!(qs(&run(similar_first)), [-1.0, -2.0, -4.0, -7.0]);
        assert_eq!(qs(&run(similar_min_q)), [-1.0, -2.0, -4.0, -7.0]);
        assert_eq!(qs(&run(similar_max_q)), [-2.0, -3.0, -6.0, -7.0]);
        let mean = run(similar_mean);
        assert_eq!(qs(&mean), [-2.0, -2.0, -5.0, -7.0]);
        assert_eq!(mean[2].antecedents, [2.0, (2.0 + 2.05) / 2.0, 1.0]);
    }

    #[test]
    fn a_rejected_removal_is_reverted() {
        let rules = base();
        let out = dedup_first(&rules, &Context::default(), &mut judge(|c| c.len() > 5)).unwrap();
        assert_eq!(out, rules);
    }
}
