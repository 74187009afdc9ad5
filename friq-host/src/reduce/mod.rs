//! `friq reduce`: rule-base reduction, the strategies of the public MATLAB framework
//! (FRI-ReinforcementLearning). A strategy proposes smaller candidate rule bases; a [`Judge`]
//! runs greedy episodes with each (no learning) and accepts it or not. A strategy keeps what was
//! accepted and reverts what was not.
//!
//! A strategy is one function of the type [`StrategyFn`] over the constructed rules, the
//! [`Context`] and a judge, registered in [`STRATEGIES`]; the judge of a model is
//! [`judge::ModelJudge`]; [`all::reduce_all`] runs several in parallel. The unit tests of each
//! family judge with hand-made rules of a known answer (`test_judge.rs`).

pub mod all;
mod antecedent;
mod build;
mod dedup;
mod half_group;
mod hierarchical;
pub mod judge;
mod kmeans;
mod kmeans_build;
mod kmeans_remove;
mod q_order;
#[cfg(test)]
pub(crate) mod test_judge;

use crate::error::HostError;
use crate::train::RuleRow;
use friq_core::rule::DontCare;

/// What a strategy asks about candidates.
pub trait Judge {
    /// Whether `candidate` passes. A passed candidate is the reference of the next reward
    /// difference.
    ///
    /// # Errors
    /// A candidate that cannot be written or run.
    fn accept(&mut self, candidate: &[RuleRow]) -> Result<bool, HostError>;

    /// The vague-environment positions of a rule's antecedents (states, then the action): the
    /// coordinates of FIVE's rule distance; NaN for a don't care (it has no position).
    fn ve(&self, rule: &RuleRow) -> Vec<f64>;
}

/// What a strategy is told besides the rules.
#[derive(Clone, Debug, PartialEq)]
pub struct Context {
    /// Rules nearer than this in state VE distance (and of the same action) are "similar"
    /// (the framework's `rule_distance`, 0.1).
    pub rule_distance: f64,
    /// Seed of the k-means initialisation.
    pub seed: u64,
    /// The model's action values (a centroid's action is snapped to the nearest).
    pub actions: Vec<f64>,
}

impl Default for Context {
    fn default() -> Self {
        Self {
            rule_distance: 0.1,
            seed: 0,
            actions: Vec::new(),
        }
    }
}

/// A strategy: the constructed rules in, the reduced rules out.
pub type StrategyFn = fn(&[RuleRow], &Context, &mut dyn Judge) -> Result<Vec<RuleRow>, HostError>;

/// A named strategy.
#[derive(Clone, Copy, Debug)]
pub struct Strategy {
    /// The name of `--strategy`.
    pub name: &'static str,
    /// Its number in the issue's list (the framework's order).
    pub number: u8,
    /// The strategy.
    pub run: StrategyFn,
}

/// Every strategy, in the issue's order.
pub const STRATEGIES: &[Strategy] = &[
    Strategy {
        name: "min-q",
        number: 1,
        run: q_order::min_q,
    },
    Strategy {
        name: "max-q",
        number: 2,
        run: q_order::max_q,
    },
    Strategy {
        name: "half-group",
        number: 3,
        run: half_group::half_group,
    },
    Strategy {
        name: "build-min-max-q",
        number: 4,
        run: build::build_min_max_q,
    },
    Strategy {
        name: "antecedent-redundancy",
        number: 5,
        run: antecedent::antecedent_redundancy,
    },
    Strategy {
        name: "dedup-first",
        number: 6,
        run: dedup::dedup_first,
    },
    Strategy {
        name: "dedup-min-q",
        number: 7,
        run: dedup::dedup_min_q,
    },
    Strategy {
        name: "dedup-max-q",
        number: 8,
        run: dedup::dedup_max_q,
    },
    Strategy {
        name: "dedup-mean",
        number: 9,
        run: dedup::dedup_mean,
    },
    Strategy {
        name: "similar-first",
        number: 10,
        run: dedup::similar_first,
    },
    Strategy {
        name: "similar-min-q",
        number: 11,
        run: dedup::similar_min_q,
    },
    Strategy {
        name: "similar-max-q",
        number: 12,
        run: dedup::similar_max_q,
    },
    Strategy {
        name: "similar-mean",
        number: 13,
        run: dedup::similar_mean,
    },
    Strategy {
        name: "kmeans-remove-one",
        number: 14,
        run: kmeans_remove::remove_one,
    },
    Strategy {
        name: "kmeans-remove-cumulative",
        number: 15,
        run: kmeans_remove::remove_cumulative,
    },
    Strategy {
        name: "kmeans-centroid-one",
        number: 16,
        run: kmeans_remove::centroid_one,
    },
    Strategy {
        name: "kmeans-centroid-several",
        number: 17,
        run: kmeans_remove::centroid_several,
    },
    Strategy {
        name: "kmeans-build",
        number: 18,
        run: kmeans_build::build,
    },
    Strategy {
        name: "kmeans-min-max-q",
        number: 19,
        run: kmeans_build::min_max_q,
    },
    Strategy {
        name: "kmeans-max-q",
        number: 20,
        run: kmeans_build::max_q,
    },
    Strategy {
        name: "kmeans-min-q",
        number: 21,
        run: kmeans_build::min_q,
    },
    Strategy {
        name: "cluster-hierarchical",
        number: 22,
        run: hierarchical::hierarchical,
    },
];

/// The strategy called `name`.
///
/// # Errors
/// [`HostError::Usage`] naming the known strategies.
///
/// ```
/// assert_eq!(friq_host::reduce::strategy("min-q").unwrap().number, 1);
/// assert!(friq_host::reduce::strategy("min_q").is_err());
/// ```
pub fn strategy(name: &str) -> Result<&'static Strategy, HostError> {
    STRATEGIES.iter().find(|s| s.name == name).ok_or_else(|| {
        let known: Vec<&str> = STRATEGIES.iter().map(|s| s.name).collect();
        HostError::Usage(format!(
            "--strategy `{name}`: not a strategy (known: {}, all)",
            known.join(", ")
        ))
    })
}

/// The secondary strategy called `name` for the primary `primary`: only after
/// `antecedent-redundancy`, and one of strategies 6–13 (`dedup-*`, `similar-*`).
///
/// # Errors
/// [`HostError::Usage`] naming what is wrong.
///
/// ```
/// use friq_host::reduce::{secondary, strategy};
/// let primary = strategy("antecedent-redundancy").ok();
/// assert_eq!(secondary("dedup-mean", primary).unwrap().number, 9);
/// assert!(secondary("min-q", primary).is_err());
/// assert!(secondary("dedup-mean", strategy("min-q").ok()).is_err());
/// ```
pub fn secondary(name: &str, primary: Option<&Strategy>) -> Result<&'static Strategy, HostError> {
    if primary.is_none_or(|p| p.number != 5) {
        return Err(HostError::Usage(format!(
            "--secondary `{name}`: only with --strategy antecedent-redundancy"
        )));
    }
    let s = strategy(name)?;
    if !(6..=13).contains(&s.number) {
        return Err(HostError::Usage(format!(
            "--secondary `{name}`: expected a dedup-* or similar-* strategy (6-13)"
        )));
    }
    Ok(s)
}

/// `rules` without the rules at the positions `drop` (sorted or not).
pub(crate) fn without(rules: &[RuleRow], drop: &[usize]) -> Vec<RuleRow> {
    rules
        .iter()
        .enumerate()
        .filter(|(i, _)| !drop.contains(i))
        .map(|(_, r)| r.clone())
        .collect()
}

/// The don't cares of a rule merged from `members`: the antecedents none of them cares about.
pub(crate) fn merged_dont_care(members: &[&RuleRow]) -> DontCare {
    if members.is_empty() {
        return DontCare::NONE;
    }
    DontCare::from_bits(
        members
            .iter()
            .fold(u8::MAX, |bits, r| bits & r.dont_care.bits()),
    )
}

/// The mean of antecedent `k` over the members that care about it (their value exactly when
/// they share it); `None` when none does.
pub(crate) fn caring_mean(members: &[&RuleRow], k: usize) -> Option<f64> {
    let values: Vec<f64> = members
        .iter()
        .filter(|r| !r.dont_care.contains(k))
        .filter_map(|r| r.antecedents.get(k).copied())
        .collect();
    let first = *values.first()?;
    if values.iter().all(|&v| v == first) {
        return Some(first);
    }
    Some(values.iter().sum::<f64>() / values.len() as f64)
}

/// Euclidean distance of two VE positions over their first `dims` coordinates; a coordinate that
/// either leaves out (a don't care, NaN in [`Judge::ve`]) adds nothing, as in FIVE.
pub(crate) fn distance(a: &[f64], b: &[f64], dims: usize) -> f64 {
    a.iter()
        .zip(b)
        .take(dims)
        .filter(|(x, y)| !x.is_nan() && !y.is_nan())
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// The position of the first smallest (`smallest`) or largest key, ties to the first.
pub(crate) fn extreme_by(
    items: impl Iterator<Item = (usize, f64)>,
    smallest: bool,
) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, key) in items {
        let better = match best {
            None => true,
            Some((_, b)) if smallest => key < b,
            Some((_, b)) => key > b,
        };
        if better {
            best = Some((i, key));
        }
    }
    best.map(|(i, _)| i)
}
