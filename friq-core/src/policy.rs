//! Action selection: greedy (eq. (7)), ε-greedy with an injected random number generator, and
//! the heuristic policy that obeys the expert rules (eq. (9)).

use crate::error::{Error, Result};
use crate::expert::expert_action_located;
#[cfg(doc)]
use crate::five::NoCache;
use crate::five::{best_action_hit, Conclusion, Five, GreedyMemo, Query, WeightCache};
use crate::rulebase::RuleBase;
use crate::scalar::Scalar;
use crate::space::Located;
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
    /// The heuristic as a bounded bias (heuristically accelerated Q-learning, the paper's
    /// reference 5): at a state on which an expert rule sits, `argmax_a Q(s, a) + bias·[a = Â]`,
    /// otherwise greedy. Unlike eq. (9), learning overrides an expert action once its
    /// value has fallen `bias` below another's, so rules that hold the plant back stop doing so.
    BiasedHeuristic {
        /// The bias ξ ≥ 0 added to the expert's action.
        bias: f64,
    },
}

impl Policy {
    /// Checks ε and the bias.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for ε outside [0, 1], a bias below 0 or infinite, or NaN.
    pub fn validate(&self) -> Result<()> {
        match *self {
            Policy::Greedy | Policy::Heuristic => Ok(()),
            Policy::EpsilonGreedy { epsilon } if (0.0..=1.0).contains(&epsilon) => Ok(()),
            Policy::EpsilonGreedy { epsilon } => Err(Error::InvalidParameter {
                name: "epsilon",
                value: epsilon,
            }),
            Policy::BiasedHeuristic { bias } if bias.is_finite() && bias >= 0.0 => Ok(()),
            Policy::BiasedHeuristic { bias } => Err(Error::InvalidParameter {
                name: "heuristic_bias",
                value: bias,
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
    /// The rule on the chosen `(state, action)` cell, if known (the value is then its
    /// consequent): [`crate::rulebase::RuleBase::exact`] of that cell at the time of the choice.
    /// `None` says nothing: the cell may still hold a rule.
    pub hit: Option<usize>,
}

/// A uniform draw in [0, 1) with 53 random bits.
fn unit_interval<R: RngCore>(rng: &mut R) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

impl Policy {
    /// Chooses an action at the state `state` (the `D − 1` state antecedents, or the state
    /// located by [`Space::locate_state`]; the chosen action's universe point can then be
    /// filled into the same [`Located`] for the learner), its greedy values through `cache`
    /// ([`NoCache`] for none; the same choices either way). The returned value is
    /// `Q(state, action)` of the chosen action (for the heuristic policy that of the expert's
    /// action, which the learner then uses as `Q(s', a')`).
    ///
    /// # Errors
    /// As [`Five::best_action`], [`Five::conclusion`] and [`crate::expert::expert_action`].
    pub fn choose<'q, S, R, C, const D: usize, const N: usize, const P: usize>(
        &self,
        five: Five<'_, S, D, N, P>,
        state: impl Into<Query<'q, S, D>>,
        cache: &mut C,
        rng: &mut R,
    ) -> Result<Choice<S>>
    where
        S: Scalar + 'q,
        R: RngCore,
        C: WeightCache<S>,
    {
        let owned;
        let state = match state.into() {
            Query::Raw(x) => {
                owned = five.space.locate_state(x)?;
                &owned
            }
            Query::Located(l) => l,
        };
        choose_remembering(
            self,
            five,
            state,
            rng,
            cache,
            &mut GreedyMemo::default(),
            None,
        )
        .map(|(choice, _)| choice)
    }
}

/// [`Policy::choose`] at a located state with the greedy step's memo of the last state it
/// evaluated (see [`GreedyMemo`]), kept by the caller across the steps of one space and rule
/// base; and, for action `also`, its conclusion at `state` where the greedy pass computed it as
/// the learner would (see `greedy_memo::best_action_hit`; never after an exploration or an expert's
/// action).
pub(crate) fn choose_remembering<
    S: Scalar,
    R: RngCore,
    C: WeightCache<S>,
    const D: usize,
    const N: usize,
    const P: usize,
>(
    policy: &Policy,
    five: Five<'_, S, D, N, P>,
    state: &Located<S, D>,
    rng: &mut R,
    cache: &mut C,
    memo: &mut GreedyMemo<S, D>,
    also: Option<usize>,
) -> Result<(Choice<S>, Option<Conclusion<S>>)> {
    let Five { space, rules } = five;
    if let Policy::EpsilonGreedy { epsilon } = *policy {
        if epsilon > 0.0 && unit_interval(rng) < epsilon {
            let n = space.actions().len() as u64;
            // Lemire's multiply-shift: the bias is below n / 2^32.
            let action = ((u64::from(rng.next_u32()) * n) >> 32) as usize;
            return Ok((conclude_at(space, rules, state, action, true)?, None));
        }
    }
    match *policy {
        Policy::Heuristic => {
            if let Some(choice) = expert_choice(space, rules, state)? {
                return Ok((choice, None));
            }
        }
        Policy::BiasedHeuristic { bias } => {
            if let Some(choice) = biased_choice(space, rules, state, S::from_f64(bias))? {
                return Ok((choice, None));
            }
        }
        Policy::Greedy | Policy::EpsilonGreedy { .. } => {}
    }
    let step = best_action_hit(space, rules, state, cache, memo, also)?;
    let choice = Choice {
        action: step.greedy.action,
        value: step.greedy.value,
        explored: false,
        hit: step.hit,
    };
    Ok((choice, step.also))
}

/// The choice of `action` at `state`, with its conclusion computed directly. Out of line, so
/// that the greedy path's stack frame does not hold the direct computation's.
#[inline(never)]
fn conclude_at<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state: &Located<S, D>,
    action: usize,
    explored: bool,
) -> Result<Choice<S>> {
    let full = with_action(space, state, action)?;
    let c = Five::new(space, rules).conclusion(&full)?;
    Ok(Choice {
        action,
        value: c.value,
        explored,
        // A conclusion's hit can also be a rule elsewhere whose weight overflowed (see
        // `Five::conclusion`); only a rule of this cell is its exact hit, and then its first,
        // since `RuleBase::exact` would have found it first.
        hit: rules.on_cell(c.hit, &full.index),
    })
}

/// The heuristic policy's choice at `state`, if an expert rule sits there (eq. (9)).
#[inline(never)]
fn expert_choice<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state: &Located<S, D>,
) -> Result<Option<Choice<S>>> {
    match expert_action_located(space, rules, state)? {
        Some(h) => conclude_at(space, rules, state, h.action, false).map(Some),
        None => Ok(None),
    }
}

/// The biased heuristic's choice at `state`, if an expert rule sits there: the best of
/// `Q(s, a) + bias·[a = Â]`, ties to the lowest index, with its unbiased value.
#[inline(never)]
fn biased_choice<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state: &Located<S, D>,
    bias: S,
) -> Result<Option<Choice<S>>> {
    let Some(h) = expert_action_located(space, rules, state)? else {
        return Ok(None);
    };
    let mut values: heapless::Vec<S, P> = heapless::Vec::new();
    for _ in 0..space.actions().len() {
        values
            .push(S::ZERO)
            .map_err(|_| Error::CapacityExceeded { capacity: P as u32 })?;
    }
    Five::new(space, rules).action_values(state, &mut values)?;
    let q = values.clone();
    if let Some(v) = values.get_mut(h.action) {
        *v = *v + bias;
    }
    let action = crate::five::argmax(&values).action;
    Ok(Some(Choice {
        action,
        value: q.get(action).copied().unwrap_or(S::ZERO),
        explored: false,
        hit: rules.exact(&with_action(space, state, action)?.index),
    }))
}

/// `state` with its action slot set to action `action`'s universe point.
///
/// # Errors
/// [`crate::Error::NoSuchAction`].
pub fn with_action<S: Scalar, const D: usize, const P: usize>(
    space: &Space<S, D, P>,
    state: &Located<S, D>,
    action: usize,
) -> Result<Located<S, D>> {
    let missing = crate::Error::NoSuchAction {
        index: action as u32,
        count: space.actions().len() as u32,
    };
    let mut full = *state;
    if let (Some(i), Some(v)) = (full.index.last_mut(), full.ve.last_mut()) {
        *i = *space.action_indices().get(action).ok_or(missing)?;
        *v = *space.action_ves().get(action).ok_or(missing)?;
    }
    Ok(full)
}
