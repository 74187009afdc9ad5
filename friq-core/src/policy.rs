//! Action selection: greedy (eq. (7)), ε-greedy with an injected random number generator, and
//! the heuristic policy that obeys the expert rules (eq. (9)).

use crate::error::{Error, Result};
use crate::expert::expert_action;
use crate::five::{best_action, conclusion};
use crate::rulebase::RuleBase;
use crate::scalar::Scalar;
use crate::space::Space;
use rand_core::RngCore;

/// An action selection policy.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Policy {
    /// Always the greedy action.
    #[default]
    Greedy,
    /// A uniformly random action with probability `epsilon`, otherwise greedy. With `epsilon = 0`
    /// no random number is drawn at all.
    EpsilonGreedy {
        /// Exploration probability in [0, 1].
        epsilon: f64,
    },
    /// The heuristic policy of eq. (9): at a state on which an expert rule of the rule base sits
    /// (same universe point in every state dimension; rules of provenance
    /// [`crate::rule::Provenance::Expert`]) the expert's action — the first such expert rule in
    /// the expert's order when several match —, otherwise greedy. See
    /// [`crate::expert::expert_action`].
    Heuristic,
}

impl Policy {
    /// Checks ε.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for ε outside [0, 1] or NaN.
    pub fn validate(&self) -> Result<()> {
        match *self {
            Policy::Greedy | Policy::Heuristic => Ok(()),
            Policy::EpsilonGreedy { epsilon } if (0.0..=1.0).contains(&epsilon) => Ok(()),
            Policy::EpsilonGreedy { epsilon } => Err(Error::InvalidParameter {
                name: "epsilon",
                value: epsilon,
            }),
        }
    }
}

/// The chosen action and its Q value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Choice<S> {
    /// Index into the action set.
    pub action: usize,
    /// `Q(s, action)`.
    pub value: S,
    /// `true` if it was a random exploration step.
    pub explored: bool,
}

/// A uniform draw in [0, 1) with 53 random bits.
fn unit_interval<R: RngCore>(rng: &mut R) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Chooses an action at `state` (the `D − 1` state antecedents). The returned value is
/// `Q(state, action)` of the chosen action (for the heuristic policy that of the expert's action,
/// which the learner then uses as `Q(s', a')`).
///
/// # Errors
/// As [`best_action`], [`conclusion`] and [`expert_action`].
pub fn choose<S: Scalar, R: RngCore, const D: usize, const N: usize, const P: usize>(
    policy: &Policy,
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state: &[S],
    rng: &mut R,
) -> Result<Choice<S>> {
    if let Policy::EpsilonGreedy { epsilon } = *policy {
        if epsilon > 0.0 && unit_interval(rng) < epsilon {
            let n = space.actions().len() as u64;
            // Lemire's multiply-shift: unbiased enough for any action count below 2^32 (the bias
            // is below n / 2^32).
            let action = ((u64::from(rng.next_u32()) * n) >> 32) as usize;
            let mut x = [S::ZERO; D];
            for (slot, &s) in x.iter_mut().zip(state.iter()) {
                *slot = s;
            }
            if let Some(slot) = x.last_mut() {
                *slot = space.action(action)?;
            }
            let c = conclusion(space, rules, &x)?;
            return Ok(Choice {
                action,
                value: c.value,
                explored: true,
            });
        }
    }
    if let Policy::Heuristic = *policy {
        if let Some(h) = expert_action(space, rules, state)? {
            let mut x = [S::ZERO; D];
            for (slot, &s) in x.iter_mut().zip(state.iter()) {
                *slot = s;
            }
            if let Some(slot) = x.last_mut() {
                *slot = space.action(h.action)?;
            }
            let c = conclusion(space, rules, &x)?;
            return Ok(Choice {
                action: h.action,
                value: c.value,
                explored: false,
            });
        }
    }
    let g = best_action(space, rules, state)?;
    Ok(Choice {
        action: g.action,
        value: g.value,
        explored: false,
    })
}
