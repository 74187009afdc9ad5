//! Expert heuristic as a priori knowledge (paper §3–4): expert production rules
//! `state → action` (eq. (8)), their initial Q value (eq. (10)–(12)), the merge with the corner
//! rules (eq. (13), (14), Table 3), and the expert action of the heuristic policy (eq. (9)).
//!
//! Everything here works on slices and callbacks: no allocation, no panics.
//!
//! ```
//! use friq_core::expert::{self, ExpertRule, QInit};
//! use friq_core::prelude::*;
//!
//! # fn main() -> Result<(), friq_core::Error> {
//! let flat = |x: f64| ScalingPoint { point: x, left: 1.0, right: 1.0 };
//! let state = Universe::<f64, 64>::generate(41, 0.1, &[flat(0.0)], 0)?;
//! let action = Universe::<f64, 64>::generate(41, 0.1, &[flat(0.0)], 1)?;
//! let space = Space::new([state, action], &[-1.0, 1.0],
//!                        Shepard { power: 2, mode: PowerMode::Multiplied })?;
//! let corners = [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)]
//!     .map(|(s, a)| Rule { antecedents: [s, a], q: 0.0, provenance: Provenance::Corner });
//! // "If s is 0.5 then a = +1" and "if s is 1 then a = -1" (the second sits on a corner).
//! let experts = [
//!     ExpertRule { antecedents: [0.5, 1.0], q_init: None },
//!     ExpertRule { antecedents: [1.0, -1.0], q_init: Some(3.0) },
//! ];
//! let mut rules: RuleBase<f64, 2, 16> = RuleBase::new();
//! let q = QInit { eta: 0.75, g_max: 100.0, gamma: 0.99 };
//! let summary = expert::merge_into(&space, &experts, &corners, &q, false, &mut rules)?;
//! assert_eq!((summary.experts, summary.corners_kept, summary.corners_replaced), (2, 3, 1));
//! assert_eq!(rules.rule(0).unwrap().provenance, Provenance::Expert(0));
//! assert!((rules.q()[0] - 7500.0).abs() < 1e-9);
//! // The heuristic policy follows expert 0 at its state.
//! assert_eq!(expert::expert_action(&space, &rules, &[0.5])?.map(|h| h.action), Some(1));
//! # Ok(())
//! # }
//! ```

use crate::error::{Error, ExpertProblem, Result};
use crate::rule::{Provenance, Rule};
use crate::rulebase::RuleBase;
use crate::scalar::Scalar;
use crate::space::Space;

/// An expert production rule `If s₁ is Ŝ₁ And … Then a = Â` (eq. (8)), stored in the shape of a
/// Q-function rule: the state values followed by the expert's action *value*.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExpertRule<S, const D: usize> {
    /// States then the expert's action value (one of the action set's values).
    pub antecedents: [S; D],
    /// The expert's own initial Q value; wins over `Q_init` of eq. (12).
    pub q_init: Option<S>,
}

/// The parameters of `Q_init = η · g_max / (1 − γ)` (eq. (12)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QInit<S> {
    /// η ∈ [0, 1], the fraction of the largest achievable Q value.
    pub eta: S,
    /// g_max, the largest reward the environment gives.
    pub g_max: S,
    /// γ, the discount factor of the learning (must be below 1).
    pub gamma: S,
}

/// `Q_init = η · g_max / (1 − γ)` (eq. (12)), evaluated in that order: `(η·g_max) / (1 − γ)`.
///
/// # Errors
/// [`Error::NotFinite`] for a NaN or infinite parameter (`dim` 0 = η, 1 = g_max, 2 = γ);
/// [`Error::InvalidParameter`] named `eta` for η outside [0, 1], named `gamma` for γ ≥ 1 or γ < 0.
pub fn q_init<S: Scalar>(p: &QInit<S>) -> Result<S> {
    for (dim, v) in [p.eta, p.g_max, p.gamma].into_iter().enumerate() {
        if !v.is_finite() {
            return Err(Error::NotFinite {
                dim: dim as u8,
                value: v.to_f64(),
            });
        }
    }
    if p.eta < S::ZERO || p.eta > S::ONE {
        return Err(Error::InvalidParameter {
            name: "eta",
            value: p.eta.to_f64(),
        });
    }
    if p.gamma < S::ZERO || p.gamma >= S::ONE {
        return Err(Error::InvalidParameter {
            name: "gamma",
            value: p.gamma.to_f64(),
        });
    }
    Ok(p.eta * p.g_max / (S::ONE - p.gamma))
}

/// What a merge did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MergeSummary {
    /// Expert rules emitted (all of them).
    pub experts: usize,
    /// Corner rules emitted.
    pub corners_kept: usize,
    /// Corner rules dropped because an expert rule sits on their universe point.
    pub corners_replaced: usize,
}

impl MergeSummary {
    /// Rules of the merged rule base.
    pub fn total(&self) -> usize {
        self.experts + self.corners_kept
    }
}

fn problem(rule: usize, problem: ExpertProblem) -> Error {
    Error::InvalidExpertRule {
        rule: rule.min(usize::from(u16::MAX)) as u16,
        problem,
    }
}

fn located<S: Scalar, const D: usize, const P: usize>(
    space: &Space<S, D, P>,
    k: usize,
    r: &ExpertRule<S, D>,
) -> Result<[u16; D]> {
    let action = r.antecedents.last().copied().unwrap_or(S::ZERO);
    for (dim, &v) in r.antecedents.iter().enumerate() {
        if !v.is_finite() {
            return Err(problem(
                k,
                ExpertProblem::NotFinite {
                    dim: dim as u8,
                    value: v.to_f64(),
                },
            ));
        }
    }
    if !space.actions().contains(&action) {
        return Err(problem(
            k,
            ExpertProblem::NotAnAction {
                value: action.to_f64(),
            },
        ));
    }
    if let Some(q) = r.q_init {
        if !q.is_finite() {
            return Err(problem(
                k,
                ExpertProblem::NotFinite {
                    dim: D as u8,
                    value: q.to_f64(),
                },
            ));
        }
    }
    match space.locate(&r.antecedents) {
        Ok(l) => Ok(l.index),
        Err(Error::OutsideUniverse {
            dim,
            value,
            min,
            max,
        }) => Err(problem(
            k,
            ExpertProblem::OutsideUniverse {
                dim,
                value,
                min,
                max,
            },
        )),
        Err(e) => Err(e),
    }
}

/// Checks a list of expert rules against the space: finite values, actions from the action set,
/// states inside the universes, a finite explicit `q_init`, and — unless `allow_duplicates` —
/// no two rules on the same universe point in every antecedent (state *and* action; rules at the
/// same state with different actions are different rules).
///
/// # Errors
/// [`Error::InvalidExpertRule`] naming the first bad rule.
pub fn check<S: Scalar, const D: usize, const P: usize>(
    space: &Space<S, D, P>,
    experts: &[ExpertRule<S, D>],
    allow_duplicates: bool,
) -> Result<()> {
    if experts.len() > usize::from(u16::MAX) + 1 {
        return Err(problem(
            usize::from(u16::MAX),
            ExpertProblem::TooMany {
                count: experts.len().min(u32::MAX as usize) as u32,
            },
        ));
    }
    for (k, r) in experts.iter().enumerate() {
        let here = located(space, k, r)?;
        if allow_duplicates {
            continue;
        }
        for (j, earlier) in experts.iter().take(k).enumerate() {
            if located(space, j, earlier)? == here {
                return Err(problem(k, ExpertProblem::Duplicate { of: j as u16 }));
            }
        }
    }
    Ok(())
}

/// The merged initial rule base of §4.2 in the order of the paper's Table 3: every expert rule
/// first, in list order, with `q = q_init` if the rule gives one and `Q_init` of eq. (12)
/// otherwise, provenance [`Provenance::Expert`]`(k)`; then the corner rules in their order, except
/// those on whose universe point (every antecedent, the action included) an expert rule sits —
/// that expert rule replaces them. The order decides exact-hit ties and the summation order of
/// FIVE, so it is part of the result. Each rule is handed to `sink`.
///
/// `Q_init` is computed only if some rule lacks `q_init`.
///
/// # Errors
/// As [`check`]; [`Error::InvalidExpertRule`] with [`ExpertProblem::MissingQInit`] for a rule
/// without `q_init` when γ ≥ 1; [`q_init`]'s errors for bad η or g_max; corner rules are located
/// as [`Space::locate`] does; any error of `sink` stops the merge.
pub fn merge<S, F, const D: usize, const P: usize>(
    space: &Space<S, D, P>,
    experts: &[ExpertRule<S, D>],
    corners: &[Rule<S, D>],
    q: &QInit<S>,
    allow_duplicates: bool,
    mut sink: F,
) -> Result<MergeSummary>
where
    S: Scalar,
    F: FnMut(Rule<S, D>) -> Result<()>,
{
    check(space, experts, allow_duplicates)?;
    let mut default_q: Option<S> = None;
    for (k, r) in experts.iter().enumerate() {
        let value = match r.q_init {
            Some(v) => v,
            None => match default_q {
                Some(v) => v,
                None => {
                    if q.gamma.is_finite() && q.gamma >= S::ONE {
                        return Err(problem(
                            k,
                            ExpertProblem::MissingQInit {
                                gamma: q.gamma.to_f64(),
                            },
                        ));
                    }
                    let v = q_init(q)?;
                    default_q = Some(v);
                    v
                }
            },
        };
        sink(Rule {
            antecedents: r.antecedents,
            q: value,
            provenance: Provenance::Expert(k as u16),
        })?;
    }
    let mut summary = MergeSummary {
        experts: experts.len(),
        corners_kept: 0,
        corners_replaced: 0,
    };
    for c in corners {
        let at = space.locate(&c.antecedents)?.index;
        let mut replaced = false;
        for (k, r) in experts.iter().enumerate() {
            if located(space, k, r)? == at {
                replaced = true;
                break;
            }
        }
        if replaced {
            summary.corners_replaced += 1;
        } else {
            sink(*c)?;
            summary.corners_kept += 1;
        }
    }
    Ok(summary)
}

/// [`merge`] appended to a rule base (normally an empty one).
///
/// # Errors
/// As [`merge`] and [`RuleBase::push`].
pub fn merge_into<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    experts: &[ExpertRule<S, D>],
    corners: &[Rule<S, D>],
    q: &QInit<S>,
    allow_duplicates: bool,
    rules: &mut RuleBase<S, D, N>,
) -> Result<MergeSummary> {
    merge(space, experts, corners, q, allow_duplicates, |r| {
        rules.push(space, r).map(|_| ())
    })
}

/// The expert's choice at a state, if an expert rule covers it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExpertChoice {
    /// Index into the action set.
    pub action: usize,
    /// The expert rule's 0-based index `k` ([`Provenance::Expert`]`(k)`).
    pub expert: u16,
    /// Its position in the rule base.
    pub rule: usize,
}

/// The expert action of the heuristic policy (eq. (9)): among the rules of `rules` whose
/// provenance is [`Provenance::Expert`] and whose state antecedents lie on the same universe
/// points as `state` in every state dimension, the one with the smallest expert index `k` (the
/// first in the expert's file) decides. `None` when no expert rule covers the state.
///
/// The expert rules are read back from the rule base by their provenance, so they keep steering
/// for as long as they are in it.
///
/// # Errors
/// As [`Space::locate_state`]; [`Error::InvalidExpertRule`] with [`ExpertProblem::NotAnAction`]
/// if the deciding rule's action is not on an action's universe point.
pub fn expert_action<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state: &[S],
) -> Result<Option<ExpertChoice>> {
    let here = space.locate_state(state)?;
    expert_action_located(space, rules, &here)
}

/// [`expert_action`] at a state already located by [`Space::locate_state`].
///
/// # Errors
/// As [`expert_action`], less the location errors.
pub fn expert_action_located<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    here: &crate::space::Located<S, D>,
) -> Result<Option<ExpertChoice>> {
    let k_states = D - 1;
    let mut best: Option<(u16, usize)> = None;
    for (i, (index, p)) in rules.indices().iter().zip(rules.provenance()).enumerate() {
        let Provenance::Expert(k) = *p else {
            continue;
        };
        if best.is_some_and(|(b, _)| b <= k) {
            continue;
        }
        if index
            .iter()
            .zip(here.index.iter())
            .take(k_states)
            .all(|(a, b)| a == b)
        {
            best = Some((k, i));
        }
    }
    let Some((expert, rule)) = best else {
        return Ok(None);
    };
    let action_index = rules
        .indices()
        .get(rule)
        .and_then(|ix| ix.last())
        .copied()
        .unwrap_or(0);
    match space
        .action_indices()
        .iter()
        .position(|&a| a == action_index)
    {
        Some(action) => Ok(Some(ExpertChoice {
            action,
            expert,
            rule,
        })),
        None => {
            let value = rules
                .rule(rule)
                .and_then(|r| r.antecedents.last().copied())
                .unwrap_or(S::ZERO)
                .to_f64();
            Err(problem(
                usize::from(expert),
                ExpertProblem::NotAnAction { value },
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::five::{Five, NoCache};
    use crate::policy::Policy;
    use crate::space::{PowerMode, Shepard};
    use crate::universe::Universe;
    use proptest::prelude::*;

    fn space() -> Space<f64, 3, 64> {
        let x = Universe::generate(41, 0.1, &[], 0).unwrap();
        let v = Universe::generate(41, 0.005, &[], 1).unwrap();
        let a = Universe::generate(41, 0.1, &[], 2).unwrap();
        Space::new(
            [x, v, a],
            &[-1.0, 0.0, 1.0],
            Shepard {
                power: 3,
                mode: PowerMode::Multiplied,
            },
        )
        .unwrap()
    }

    fn corners() -> [Rule<f64, 3>; 8] {
        let mut out = [Rule {
            antecedents: [0.0; 3],
            q: 0.0,
            provenance: Provenance::Corner,
        }; 8];
        let ranges = [(-1.5, 0.345), (-0.07, 0.07), (-1.0, 1.0)];
        for (j, r) in out.iter_mut().enumerate() {
            for (i, slot) in r.antecedents.iter_mut().enumerate() {
                *slot = if (j >> (2 - i)) & 1 == 1 {
                    ranges[i].1
                } else {
                    ranges[i].0
                };
            }
        }
        out
    }

    const PAPER: QInit<f64> = QInit {
        eta: 0.75,
        g_max: 100.0,
        gamma: 0.99,
    };

    fn e(x: f64, v: f64, a: f64) -> ExpertRule<f64, 3> {
        ExpertRule {
            antecedents: [x, v, a],
            q_init: None,
        }
    }

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn q_init_of_table_4() {
        for (eta, want) in [
            (1.0, 10000.0),
            (0.75, 7500.0),
            (0.6, 6000.0),
            (0.37, 3700.0),
            (0.075, 750.0),
            (0.00015, 1.5),
        ] {
            let q = q_init(&QInit { eta, ..PAPER }).unwrap();
            assert!(rel(q, want) < 1e-9, "eta {eta}: {q} vs {want}");
        }
        // The exact f64 value the paper's 7500 rounds to.
        assert_eq!(q_init(&PAPER).unwrap(), 7499.999999999994);
    }

    #[test]
    fn q_init_refuses_bad_parameters() {
        let bad = |p: QInit<f64>| q_init(&p).unwrap_err();
        assert!(matches!(
            bad(QInit {
                gamma: 1.0,
                ..PAPER
            }),
            Error::InvalidParameter { name: "gamma", .. }
        ));
        assert!(matches!(
            bad(QInit { eta: 1.5, ..PAPER }),
            Error::InvalidParameter { name: "eta", .. }
        ));
        assert!(matches!(
            bad(QInit {
                g_max: f64::NAN,
                ..PAPER
            }),
            Error::NotFinite { dim: 1, .. }
        ));
    }

    #[test]
    fn merge_order_is_table_3() {
        let s = space();
        let experts = [
            e(-0.5, 0.0, -1.0),
            e(-0.475, -0.014, 1.0),
            ExpertRule {
                q_init: Some(5.0),
                ..e(0.14, -0.014, 0.0)
            },
        ];
        let mut rules: RuleBase<f64, 3, 64> = RuleBase::new();
        let sum = merge_into(&s, &experts, &corners(), &PAPER, false, &mut rules).unwrap();
        assert_eq!(
            sum,
            MergeSummary {
                experts: 3,
                corners_kept: 8,
                corners_replaced: 0
            }
        );
        assert_eq!(rules.len(), 11);
        let q0 = q_init(&PAPER).unwrap();
        for (k, x) in experts.iter().enumerate() {
            let r = rules.rule(k).unwrap();
            assert_eq!(r.provenance, Provenance::Expert(k as u16));
            assert_eq!(r.antecedents, x.antecedents);
        }
        assert_eq!(rules.q()[..3], [q0, q0, 5.0]);
        for (j, c) in corners().iter().enumerate() {
            assert_eq!(rules.rule(3 + j).unwrap(), *c);
        }
    }

    #[test]
    fn an_expert_on_a_corner_replaces_it() {
        let s = space();
        // Corner 5 is (0.345, -0.07, 1); 0.34 and -0.069 lie on the same universe points.
        let experts = [e(-0.5, 0.0, -1.0), e(0.34, -0.069, 1.0)];
        let mut rules: RuleBase<f64, 3, 64> = RuleBase::new();
        let sum = merge_into(&s, &experts, &corners(), &PAPER, false, &mut rules).unwrap();
        assert_eq!(
            sum,
            MergeSummary {
                experts: 2,
                corners_kept: 7,
                corners_replaced: 1
            }
        );
        assert_eq!(sum.total(), 9);
        assert_eq!(rules.rule(1).unwrap().provenance, Provenance::Expert(1));
        assert!(rules.iter().all(|r| r.antecedents != [0.345, -0.07, 1.0]));
        // The corner's neighbour with the other action survives.
        assert!(rules.iter().any(|r| r.antecedents == [0.345, -0.07, -1.0]));
        // Same state, other action: not the corner's point, nothing replaced.
        let mut rules: RuleBase<f64, 3, 64> = RuleBase::new();
        let sum = merge_into(
            &s,
            &[e(0.345, -0.07, 0.0)],
            &corners(),
            &PAPER,
            false,
            &mut rules,
        )
        .unwrap();
        assert_eq!(sum.corners_replaced, 0);
    }

    #[test]
    fn merge_errors_name_the_rule() {
        let s = space();
        let run = |ex: &[ExpertRule<f64, 3>], dup: bool, q: QInit<f64>| {
            let mut rules: RuleBase<f64, 3, 64> = RuleBase::new();
            merge_into(&s, ex, &corners(), &q, dup, &mut rules).unwrap_err()
        };
        let ok = e(-0.5, 0.0, -1.0);
        assert_eq!(
            run(&[ok, e(-0.5, 0.0, 0.5)], false, PAPER),
            Error::InvalidExpertRule {
                rule: 1,
                problem: ExpertProblem::NotAnAction { value: 0.5 }
            }
        );
        assert!(matches!(
            run(&[ok, e(9.0, 0.0, 1.0)], false, PAPER),
            Error::InvalidExpertRule {
                rule: 1,
                problem: ExpertProblem::OutsideUniverse { dim: 0, .. }
            }
        ));
        assert!(matches!(
            run(&[e(0.0, f64::INFINITY, 1.0)], false, PAPER),
            Error::InvalidExpertRule {
                rule: 0,
                problem: ExpertProblem::NotFinite { dim: 1, .. }
            }
        ));
        assert!(matches!(
            run(
                &[ExpertRule {
                    q_init: Some(f64::NAN),
                    ..ok
                }],
                false,
                PAPER
            ),
            Error::InvalidExpertRule {
                rule: 0,
                problem: ExpertProblem::NotFinite { dim: 3, .. }
            }
        ));
        // -0.475 lies on the universe point of -0.5: a duplicate of rule 0.
        assert_eq!(
            run(&[ok, e(-0.475, 0.001, -1.0)], false, PAPER),
            Error::InvalidExpertRule {
                rule: 1,
                problem: ExpertProblem::Duplicate { of: 0 }
            }
        );
        assert_eq!(
            run(
                &[ok],
                false,
                QInit {
                    gamma: 1.0,
                    ..PAPER
                }
            ),
            Error::InvalidExpertRule {
                rule: 0,
                problem: ExpertProblem::MissingQInit { gamma: 1.0 }
            }
        );
        // Allowed duplicates are kept; an explicit q_init needs no gamma < 1.
        let mut rules: RuleBase<f64, 3, 64> = RuleBase::new();
        let given = ExpertRule {
            q_init: Some(1.0),
            ..ok
        };
        let sum = merge_into(
            &s,
            &[given, given],
            &corners(),
            &QInit {
                gamma: 1.0,
                ..PAPER
            },
            true,
            &mut rules,
        )
        .unwrap();
        assert_eq!(sum.total(), 10);
    }

    #[test]
    fn heuristic_falls_back_to_greedy() {
        let s = space();
        let mut rules: RuleBase<f64, 3, 64> = RuleBase::new();
        merge_into(
            &s,
            &[e(-0.5, 0.0, 0.0)],
            &corners(),
            &PAPER,
            false,
            &mut rules,
        )
        .unwrap();
        let mut rng = rand_pcg::Pcg64Mcg::new(1);
        let off = [0.1, 0.03];
        let h = Policy::Heuristic
            .choose(Five::new(&s, &rules), &off, &mut NoCache, &mut rng)
            .unwrap();
        let g = Policy::Greedy
            .choose(Five::new(&s, &rules), &off, &mut NoCache, &mut rng)
            .unwrap();
        assert_eq!(h, g);
        let on = Policy::Heuristic
            .choose(
                Five::new(&s, &rules),
                &[-0.49, 0.001],
                &mut NoCache,
                &mut rng,
            )
            .unwrap();
        assert_eq!(on.action, 1);
        assert!(rel(on.value, 7500.0) < 1e-9);
    }

    #[test]
    fn a_biased_heuristic_takes_the_expert_only_within_its_bias() {
        let s = space();
        let mut rules: RuleBase<f64, 3, 64> = RuleBase::new();
        // The expert says "stop" (action 1) at (−0.5, 0), valued 100 below the corners' 0.
        let expert = ExpertRule {
            antecedents: [-0.5, 0.0, 0.0],
            q_init: Some(-100.0),
        };
        merge_into(&s, &[expert], &corners(), &PAPER, false, &mut rules).unwrap();
        let mut rng = rand_pcg::Pcg64Mcg::new(1);
        let mut choose = |policy: Policy| {
            policy
                .choose(
                    Five::new(&s, &rules),
                    &[-0.49, 0.001],
                    &mut NoCache,
                    &mut rng,
                )
                .unwrap()
        };
        let greedy = choose(Policy::Greedy);
        assert_ne!(greedy.action, 1);
        let mut q = [0.0; 3];
        Five::new(&s, &rules)
            .action_values(&[-0.49, 0.001], &mut q)
            .unwrap();
        let gap = greedy.value - q[1];
        assert!(gap > 1.0, "{q:?}");
        assert_eq!(choose(Policy::BiasedHeuristic { bias: 0.0 }), greedy);
        let short = choose(Policy::BiasedHeuristic { bias: gap - 0.5 });
        assert_eq!(short.action, greedy.action);
        let obeyed = choose(Policy::BiasedHeuristic { bias: gap + 0.5 });
        // The expert's action, valued without the bias, as eq. (9) values it.
        assert_eq!(obeyed, choose(Policy::Heuristic));
        assert_eq!((obeyed.action, obeyed.value), (1, -100.0));
        for bias in [-1.0, f64::INFINITY, f64::NAN] {
            assert!(Policy::BiasedHeuristic { bias }.validate().is_err());
        }
    }

    proptest! {
        /// Under the heuristic policy the action at every expert state is that of the first expert
        /// rule (in list order) on that state's universe point.
        #[test]
        fn heuristic_obeys_the_first_expert(
            picks in proptest::collection::vec((0usize..6, 0usize..4, 0usize..3), 1..24),
            q in proptest::collection::vec(-1000.0f64..1000.0, 24),
        ) {
            let s = space();
            let xs = [-1.2, -0.5, -0.475, 0.0, 0.14, 0.3];
            let vs = [-0.042, -0.014, 0.014, 0.042];
            let acts = [-1.0, 0.0, 1.0];
            let experts: std::vec::Vec<ExpertRule<f64, 3>> = picks
                .iter()
                .zip(q.iter())
                .map(|(&(i, j, a), &q)| ExpertRule { antecedents: [xs[i], vs[j], acts[a]], q_init: Some(q) })
                .collect();
            let mut rules: RuleBase<f64, 3, 64> = RuleBase::new();
            merge_into(&s, &experts, &corners(), &PAPER, true, &mut rules).unwrap();
            let mut rng = rand_pcg::Pcg64Mcg::new(7);
            for r in &experts {
                let state = [r.antecedents[0], r.antecedents[1]];
                let here = s.locate_state(&state).unwrap().index;
                let first = experts
                    .iter()
                    .find(|f| s.locate_state(&f.antecedents[..2]).unwrap().index[..2] == here[..2])
                    .unwrap();
                let c = Policy::Heuristic.choose(Five::new(&s, &rules), &state, &mut NoCache, &mut rng).unwrap();
                prop_assert_eq!(s.actions()[c.action], first.antecedents[2]);
                prop_assert!(!c.explored);
            }
        }
    }
}
