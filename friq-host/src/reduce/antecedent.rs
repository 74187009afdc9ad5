//! Reduction strategy 5, `antecedent-redundancy` (Vincze, Tóth & Niitsuma, AIM 2020): for each
//! rule and state antecedent in turn, that antecedent becomes a "don't care" in the rule and in
//! every rule within the rule distance of it; the candidate is kept if the judge accepts it,
//! else reverted. A don't care adds nothing to FIVE's distance (`friq_core::rule::DontCare`), so
//! a group of near rules that no longer care about a dimension answers for all of it. The rules
//! stay; a secondary strategy (dedup or similar merging) then removes the ones that became alike.

use super::{Context, Judge};
use crate::error::HostError;
use crate::train::RuleRow;

/// The state distance of two rules in VE units over the state dimensions both care about (a
/// don't care adds nothing, as in FIVE); `ve_a`, `ve_b` are their VE positions.
pub(crate) fn state_distance(a: &RuleRow, ve_a: &[f64], b: &RuleRow, ve_b: &[f64]) -> f64 {
    let states = a.antecedents.len().saturating_sub(1);
    ve_a.iter()
        .zip(ve_b)
        .take(states)
        .enumerate()
        .filter(|&(k, _)| !a.dont_care.contains(k) && !b.dont_care.contains(k))
        .map(|(_, (x, y))| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// Strategy 5 over `rules`: rules within the context's rule distance (strictly) of the tested
/// rule in state distance, whatever their action, that still care about the tested antecedent
/// lose it with the tested rule. Rules are tested in order, antecedents in dimension order; a
/// don't care has the value 0 in the rows, as a rules file or a model reads it back.
///
/// # Errors
/// The judge's.
pub(crate) fn antecedent_redundancy(
    rules: &[RuleRow],
    ctx: &Context,
    judge: &mut dyn Judge,
) -> Result<Vec<RuleRow>, HostError> {
    let mut current = rules.to_vec();
    let states = rules
        .first()
        .map_or(0, |r| r.antecedents.len().saturating_sub(1));
    for tested in 0..current.len() {
        for k in 0..states {
            if current.get(tested).is_none_or(|r| r.dont_care.contains(k)) {
                continue;
            }
            let ves: Vec<Vec<f64>> = current.iter().map(|r| judge.ve(r)).collect();
            let candidate = without_antecedent(&current, &ves, tested, k, ctx.rule_distance);
            if judge.accept(&candidate)? {
                current = candidate;
            }
        }
    }
    Ok(current)
}

/// `rules` with antecedent `k` a don't care in rule `tested` and in every rule within
/// `rule_distance` of it that still cares about `k`.
fn without_antecedent(
    rules: &[RuleRow],
    ves: &[Vec<f64>],
    tested: usize,
    k: usize,
    rule_distance: f64,
) -> Vec<RuleRow> {
    let (Some(center), Some(center_ve)) = (rules.get(tested), ves.get(tested)) else {
        return rules.to_vec();
    };
    rules
        .iter()
        .zip(ves)
        .enumerate()
        .map(|(i, (r, ve))| {
            let near = i == tested
                || (!r.dont_care.contains(k)
                    && state_distance(center, center_ve, r, ve) < rule_distance);
            let mut r = r.clone();
            if near {
                r.dont_care = r.dont_care.with(k);
                if let Some(a) = r.antecedents.get_mut(k) {
                    *a = 0.0;
                }
            }
            r
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduce::test_judge::{judge, rule};
    use friq_core::rule::DontCare;

    fn masks(rules: &[RuleRow]) -> Vec<u8> {
        rules.iter().map(|r| r.dont_care.bits()).collect()
    }

    /// A judge that needs every rule's x and none's y: every y goes (rule 1's with rule 0's,
    /// its neighbour), every x stays.
    #[test]
    fn a_redundant_antecedent_goes_and_a_needed_one_stays() {
        let rules = vec![
            rule(&[-1.0, 0.5, -1.0], 1.0),
            rule(&[-1.0, 0.55, 1.0], 2.0),
            rule(&[1.0, 0.5, -1.0], 3.0),
            rule(&[1.0, -0.5, 1.0], 4.0),
        ];
        let mut j = judge(|c: &[RuleRow]| c.iter().all(|r| !r.dont_care.contains(0)));
        let out = antecedent_redundancy(&rules, &Context::default(), &mut j).unwrap();
        // Rule 0's y takes rule 1's along (0.05 apart in y, same x); rule 2's y goes alone,
        // rule 3's too; every x stays.
        assert_eq!(masks(&out), vec![0b10, 0b10, 0b10, 0b10]);
        assert!(out.iter().all(|r| r.antecedents[1] == 0.0));
        assert_eq!(
            out.iter().map(|r| r.antecedents[0]).collect::<Vec<_>>(),
            [-1.0, -1.0, 1.0, 1.0]
        );
        // x of each of 4 rules, y of rules 0, 2, 3 (rule 1's went with rule 0's).
        assert_eq!(j.calls, 7);
    }

    #[test]
    fn a_refused_candidate_changes_nothing() {
        let rules = vec![rule(&[0.0, 0.0, 1.0], 1.0), rule(&[0.05, 0.0, -1.0], 2.0)];
        let mut seen = Vec::new();
        let mut j = judge(|c: &[RuleRow]| {
            seen.push(masks(c));
            false
        });
        let out = antecedent_redundancy(&rules, &Context::default(), &mut j).unwrap();
        drop(j);
        assert_eq!(out, rules);
        // Each candidate takes both rules (0.05 apart, whatever their actions); rule 1's
        // antecedents are then tried again on their own group, which is the same.
        assert_eq!(seen, vec![vec![1, 1], vec![2, 2], vec![1, 1], vec![2, 2]]);
    }

    #[test]
    fn the_distance_leaves_out_dont_cares() {
        let mut a = rule(&[0.0, 3.0, 1.0], 0.0);
        let b = rule(&[0.0, 0.0, -1.0], 0.0);
        assert_eq!(
            state_distance(&a, &[0.0, 3.0, 1.0], &b, &[0.0, 0.0, -1.0]),
            3.0
        );
        a.dont_care = DontCare::NONE.with(1);
        assert_eq!(
            state_distance(&a, &[0.0, 3.0, 1.0], &b, &[0.0, 0.0, -1.0]),
            0.0
        );
    }
}
