//! Episodes and the construction loop (spec §4.12 and §4.16): the glue that drives a plant, the
//! policy and the learner. It lives in the core so that every user — the CLI, the benches, a
//! device — runs exactly the same loop.

use crate::env::{Environment, Quantizer};
use crate::error::{Error, Result};
use crate::five::{BoundGate, Five, GreedyMemo, NoCache, WeightCache};
use crate::learner::{Experience, Known, Learner, Update, UpdateKind};
use crate::policy::{choose_remembering, with_action, Policy};
use crate::rulebase::RuleBase;
use crate::scalar::Scalar;
use crate::space::Space;
use heapless::Vec;
use rand_core::RngCore;

/// Everything that learns: the space, the rule base, the learner, the policy, and (on hosts) a
/// cache of Shepard weights for the greedy action.
#[derive(Clone)]
pub struct Agent<S, const D: usize, const N: usize, const P: usize, C = NoCache> {
    /// Antecedent universes, actions and Shepard weighting.
    pub space: Space<S, D, P>,
    /// The Q-function rule base.
    pub rules: RuleBase<S, D, N>,
    /// Update and insertion.
    pub learner: Learner<S, D, P>,
    /// Action selection.
    pub policy: Policy,
    /// Memoised weights of the greedy action ([`NoCache`] keeps none).
    pub cache: C,
    /// Working memory of [`construct`].
    scratch: Scratch<S, N>,
}

impl<S: Scalar, const D: usize, const N: usize, const P: usize, C> Agent<S, D, N, P, C> {
    /// An agent of these parts with an empty rule base (push the initial rules into
    /// `rules`) and empty working memory. Inlined, and the rule base made here rather than
    /// passed in, so that an agent built straight into its heap allocation (`Box::write`) is
    /// built there, not moved: a moved rule base is copied whole, however few rules it holds.
    #[inline(always)]
    pub fn new(space: Space<S, D, P>, learner: Learner<S, D, P>, policy: Policy, cache: C) -> Self {
        Self {
            space,
            rules: RuleBase::default(),
            learner,
            policy,
            cache,
            scratch: Scratch::default(),
        }
    }
}

impl<S: Scalar, const D: usize, const N: usize, const P: usize, C> Agent<S, D, N, P, C> {
    /// Copies every consequent into the working memory, for [`Agent::q_moved_below`] after an
    /// episode (the stop criterion of the planned runs of [`crate::training`]).
    pub(crate) fn snapshot_q(&mut self) {
        self.scratch.q.clear();
        // The working memory has the rule base's capacity, so this cannot fail.
        let _ = self.scratch.q.extend_from_slice(self.rules.q());
    }

    /// Every consequent of the snapshot moved by less than `tolerance` since.
    pub(crate) fn q_moved_below(&self, tolerance: S) -> bool {
        self.rules
            .q()
            .iter()
            .zip(self.scratch.q.iter())
            .all(|(&q, &b)| (q - b).abs() < tolerance)
    }
}

/// [`construct`]'s working memory, private to the agent: the consequents at the start of the current episode, which
/// its convergence test compares with those at the end, and whether the greedy memo's bounds
/// pay, which each episode's memo takes over from the last.
///
/// It lives in the agent, not in `construct`'s stack frame, because it has the rule base's
/// capacity: a frame that large is probed page by page on every call, a page fault per page
/// however few rules there are. In an agent on the heap, only the part in use is ever touched.
#[derive(Clone, Debug)]
struct Scratch<S, const N: usize> {
    q: Vec<S, N>,
    gate: BoundGate,
}

impl<S, const N: usize> Default for Scratch<S, N> {
    /// Empty; building it writes only a length.
    fn default() -> Self {
        Self {
            q: crate::empty_vec::empty(),
            gate: BoundGate::default(),
        }
    }
}

/// One learning step, as seen by an [`Observer`].
#[derive(Clone, Copy, Debug)]
pub struct StepRecord<'a, S, const D: usize> {
    /// 1-based episode number.
    pub episode: u32,
    /// 1-based step within the episode.
    pub step: u32,
    /// The previous antecedent vector `(s, a)`.
    pub prev: &'a [S; D],
    /// The next antecedent vector `(s', a')`.
    pub next: &'a [S; D],
    /// The reward of the transition.
    pub reward: f64,
    /// Rules before the update.
    pub rules_before: usize,
    /// What the update did.
    pub update: &'a Update<S>,
    /// Every rule's consequent after the update, in rule order.
    pub q: &'a [S],
}

/// Receives every step of a run (for traces and tests). `()` ignores everything.
pub trait Observer<S, const D: usize> {
    /// Called after each learning step.
    fn step(&mut self, _record: &StepRecord<'_, S, D>) {}
    /// Called for every rule changed by a weighted update, before [`Observer::step`].
    fn weighted(&mut self, _rule: usize) {}
}

impl<S, const D: usize> Observer<S, D> for () {}

/// Outcome of one episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeResult {
    /// Environment transitions, the final one included.
    pub steps: u32,
    /// Sum of rewards, accumulated left to right from 0.
    pub total_reward: f64,
    /// The episode ended in success.
    pub success: bool,
    /// Large-ΔQ events that found the rule base full.
    pub capacity_refusals: u32,
}

/// What a run drives: the plant, the quantizer of its observations, and the raw start state
/// (not quantized, as in FRIRL).
#[derive(Debug)]
pub struct Plant<'a, E, Q> {
    /// The environment.
    pub env: &'a mut E,
    /// Its observations to the agent's states.
    pub quantizer: &'a Q,
    /// The state every episode starts from.
    pub start: &'a [f64],
}

impl<E, Q> Plant<'_, E, Q> {
    /// The same plant, borrowed again (for one episode of a run).
    pub fn reborrow(&mut self) -> Plant<'_, E, Q> {
        Plant {
            env: &mut *self.env,
            quantizer: self.quantizer,
            start: self.start,
        }
    }
}

/// Runs episode number `episode` (1-based) of at most `max_steps` steps from the plant's start
/// state, learning on every step.
///
/// # Errors
/// Any error of the plant, the quantizer, the policy or the learner; the episode stops there.
pub fn run_episode<S, E, Q, R, O, C, const D: usize, const N: usize, const P: usize>(
    agent: &mut Agent<S, D, N, P, C>,
    plant: Plant<'_, E, Q>,
    max_steps: u32,
    episode: u32,
    rng: &mut R,
    observer: &mut O,
) -> Result<EpisodeResult>
where
    S: Scalar,
    E: Environment,
    Q: Quantizer,
    R: RngCore,
    O: Observer<S, D>,
    C: WeightCache<S>,
{
    let Plant {
        env,
        quantizer,
        start,
    } = plant;
    let k = D - 1;
    if start.len() != k || env.state_dims() != k {
        return Err(Error::WrongDimensionCount {
            expected: k as u8,
            found: start.len().min(255) as u8,
        });
    }
    env.reset(start)?;
    let mut prev = [S::ZERO; D];
    for (p, &s) in prev.iter_mut().zip(start) {
        *p = S::from_f64(s);
    }
    let here = agent.space.locate_state(&prev[..k])?;
    let mut memo = GreedyMemo::with_gate(agent.scratch.gate);
    let (first, _) = choose_remembering(
        &agent.policy,
        Five::new(&agent.space, &agent.rules),
        &here,
        rng,
        &mut agent.cache,
        &mut memo,
        None,
    )?;
    if let Some(a) = prev.last_mut() {
        *a = agent.space.action(first.action)?;
    }
    let mut prev_located = with_action(&agent.space, &here, first.action)?;
    // The rule on `prev_located`'s cell, if the choice found one: rules are only appended, so it
    // is still the cell's first rule when the learner needs it.
    let mut prev_hit = first.hit;
    let mut prev_action = first.action;
    let mut total = 0.0;
    let mut steps = 0;
    let mut success = false;
    let mut refusals = 0;
    // Arrays of the antecedent count, so that every copy below has a length known at compile
    // time (a heapless vector's runtime length made the f64 copy a `memcpy` call per step).
    let mut quantized = [0.0f64; D];
    while steps < max_steps {
        let action = prev.last().copied().unwrap_or(S::ZERO).to_f64();
        let t = env.step(action);
        total += t.reward;
        quantizer.quantize(env.state(), quantized.get_mut(..k).unwrap_or(&mut []))?;
        let mut next = [S::ZERO; D];
        for (n, &q) in next.iter_mut().zip(quantized.iter()).take(k) {
            *n = S::from_f64(q);
        }
        let there = agent
            .space
            .relocate_state(&next[..k], &prev[..k], &prev_located)?;
        // At the previous state's cell, the greedy pass also computes the learner's Q(s, a).
        let same_cell = there.index.get(..k) == prev_located.index.get(..k);
        let (choice, now) = choose_remembering(
            &agent.policy,
            Five::new(&agent.space, &agent.rules),
            &there,
            rng,
            &mut agent.cache,
            &mut memo,
            same_cell.then_some(prev_action),
        )?;
        if let Some(a) = next.last_mut() {
            *a = agent.space.action(choice.action)?;
        }
        let next_located = with_action(&agent.space, &there, choice.action)?;
        let rules_before = agent.rules.len();
        let written_before = prev_hit.and_then(|h| agent.rules.q().get(h).copied());
        let experience = Experience {
            prev: &prev,
            reward: S::from_f64(t.reward),
            next: &next,
        };
        let known = Known::default()
            .q_next(choice.value)
            .prev_located(&prev_located, prev_hit)
            .q_now(now);
        let update = agent.learner.update_with(
            &agent.space,
            &mut agent.rules,
            experience,
            known,
            &mut agent.cache,
            |r| observer.weighted(r),
        )?;
        // The greedy memo's bounds follow the one consequent an exact hit writes; after any
        // other update they start over. Its bound on every consequent's magnitude takes in an
        // appended rule's; after a weighted update it is found again when next needed.
        match (update.kind, written_before) {
            (UpdateKind::Exact(h), Some(old)) if Some(h) == prev_hit => {
                memo.wrote(&agent.rules, h, old);
            }
            (UpdateKind::SkippedNewest(_), _) => {}
            (UpdateKind::Inserted(id), _) => {
                let q = agent.rules.q().get(id).copied().unwrap_or(S::ZERO);
                memo.rewritten(&agent.rules, q.abs());
            }
            _ => memo.forget(),
        }
        if update.large == Some(crate::learner::Large::CapacityExceeded) {
            refusals += 1;
        }
        steps += 1;
        observer.step(&StepRecord {
            episode,
            step: steps,
            prev: &prev,
            next: &next,
            reward: t.reward,
            rules_before,
            update: &update,
            q: agent.rules.q(),
        });
        prev = next;
        prev_located = next_located;
        prev_hit = choice.hit;
        prev_action = choice.action;
        if t.done {
            success = t.success;
            break;
        }
    }
    agent.scratch.gate = memo.gate();
    Ok(EpisodeResult {
        steps,
        total_reward: total,
        success,
        capacity_refusals: refusals,
    })
}

/// When a construction run stops: after `episodes` quiet episodes in a row, an episode being
/// quiet when it adds no rule, its total reward exceeds `reward_above`, every rule's Q moved by
/// less than `q_tolerance` during it and, with `repeat`, it has the previous episode's steps
/// and total reward. FRIRL's criterion (spec §4.16) is [`StopCriterion::frirl`]; the paper's
/// ("Q-update values smaller than a limit (e.g. 0.05) through some episodes and the rule-base
/// size not changed") is `repeat: false` with its limit and `episodes` > 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StopCriterion {
    /// The episode's total reward must exceed this.
    pub reward_above: f64,
    /// Every rule's Q must have moved by less than this during the episode.
    pub q_tolerance: f64,
    /// The episode must repeat the previous one's steps and total reward.
    pub repeat: bool,
    /// Quiet episodes in a row (0 counts as 1).
    pub episodes: u32,
}

impl StopCriterion {
    /// FRIRL's criterion: one quiet episode that repeats the previous one.
    pub const fn frirl(reward_above: f64, q_tolerance: f64) -> Self {
        Self {
            reward_above,
            q_tolerance,
            repeat: true,
            episodes: 1,
        }
    }
}

/// A run's progress toward its [`StopCriterion`]: the previous episode and the quiet
/// episodes in a row up to the last one.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct StopWatch {
    prev: Option<EpisodeResult>,
    quiet: u32,
}

impl StopWatch {
    /// After `result`, which added no rule if `no_new_rule`: whether the criterion holds now.
    /// `q_still` (every Q moved less than the tolerance) is asked last: it reads every rule.
    pub(crate) fn after(
        &mut self,
        stop: &StopCriterion,
        result: EpisodeResult,
        no_new_rule: bool,
        q_still: impl FnOnce() -> bool,
    ) -> bool {
        let repeat = !stop.repeat
            || self
                .prev
                .is_some_and(|p| p.steps == result.steps && p.total_reward == result.total_reward);
        let quiet = no_new_rule && repeat && result.total_reward > stop.reward_above && q_still();
        self.prev = Some(result);
        self.quiet = if quiet {
            self.quiet.saturating_add(1)
        } else {
            0
        };
        self.quiet >= stop.episodes.max(1)
    }
}

/// Settings of a construction run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstructConfig {
    /// Steps per episode.
    pub max_steps: u32,
    /// Episodes at most (FRIRL's `max_episodes = 1000` allows 999).
    pub max_episodes: u32,
    /// When to stop.
    pub stop: StopCriterion,
}

/// One finished episode of a construction run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeReport {
    /// 1-based episode number.
    pub episode: u32,
    /// The episode itself.
    pub result: EpisodeResult,
    /// Rules after the episode.
    pub rules: usize,
    /// The stop criterion fired after this episode.
    pub converged: bool,
}

/// Outcome of a construction run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstructOutcome {
    /// Episodes run.
    pub episodes: u32,
    /// Environment steps over all episodes.
    pub steps: u64,
    /// The stop criterion fired (otherwise the episode cap was reached).
    pub converged: bool,
    /// 1-based episode of the first success, if any.
    pub first_success: Option<u32>,
    /// The last episode.
    pub last: Option<EpisodeResult>,
}

/// Runs episodes from the plant's start state until FRIRL's stop criterion fires or `max_episodes` have run: the
/// criterion holds after an episode with the same steps and total reward as the previous one, no
/// new rule, total reward above the threshold, and every consequent moved by less than the
/// tolerance during it.
///
/// # Errors
/// As [`run_episode`].
pub fn construct<S, E, Q, R, O, F, C, const D: usize, const N: usize, const P: usize>(
    agent: &mut Agent<S, D, N, P, C>,
    mut plant: Plant<'_, E, Q>,
    config: &ConstructConfig,
    rng: &mut R,
    observer: &mut O,
    mut on_episode: F,
) -> Result<ConstructOutcome>
where
    S: Scalar,
    E: Environment,
    Q: Quantizer,
    R: RngCore,
    O: Observer<S, D>,
    F: FnMut(&EpisodeReport),
    C: WeightCache<S>,
{
    let mut outcome = ConstructOutcome {
        episodes: 0,
        steps: 0,
        converged: false,
        first_success: None,
        last: None,
    };
    let mut watch = StopWatch::default();
    let tolerance = S::from_f64(config.stop.q_tolerance);
    for episode in 1..=config.max_episodes {
        let n_before = agent.rules.len();
        agent.snapshot_q();
        let result = run_episode(
            agent,
            plant.reborrow(),
            config.max_steps,
            episode,
            rng,
            observer,
        )?;
        outcome.episodes = episode;
        outcome.steps += u64::from(result.steps);
        outcome.last = Some(result);
        if result.success && outcome.first_success.is_none() {
            outcome.first_success = Some(episode);
        }
        let converged = watch.after(&config.stop, result, agent.rules.len() == n_before, || {
            agent.q_moved_below(tolerance)
        });
        on_episode(&EpisodeReport {
            episode,
            result,
            rules: agent.rules.len(),
            converged,
        });
        if converged {
            outcome.converged = true;
            break;
        }
    }
    Ok(outcome)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    fn episode(steps: u32, total_reward: f64) -> EpisodeResult {
        EpisodeResult {
            steps,
            total_reward,
            success: true,
            capacity_refusals: 0,
        }
    }

    /// The episodes after which `stop` holds, over (result, no new rule, Q still) in order.
    fn fired(stop: StopCriterion, run: &[(EpisodeResult, bool, bool)]) -> std::vec::Vec<usize> {
        let mut watch = StopWatch::default();
        let mut out = std::vec::Vec::new();
        for (i, &(r, no_new, still)) in run.iter().enumerate() {
            if watch.after(&stop, r, no_new, || still) {
                out.push(i + 1);
            }
        }
        out
    }

    #[test]
    fn frirl_needs_one_repeated_quiet_episode_and_the_paper_k_quiet_ones() {
        let same = episode(100, -500.0);
        let other = episode(120, -600.0);
        let run = [
            (same, true, true),
            (same, true, true),
            (other, true, true),
            (same, false, true),
            (same, true, false),
            (same, true, true),
            (same, true, true),
        ];
        let frirl = StopCriterion::frirl(-5000.0, 1.0);
        // Episode 1 has no previous one; 3 differs; 4 adds a rule; 5 moves a Q.
        assert_eq!(fired(frirl, &run), [2, 6, 7]);
        let paper = StopCriterion {
            repeat: false,
            episodes: 3,
            ..frirl
        };
        // Quiet: 1, 2, 3 (no repeat needed), then 6, 7 only after the breaks at 4 and 5.
        assert_eq!(fired(paper, &run), [3]);
        let low = StopCriterion {
            reward_above: -550.0,
            ..paper
        };
        assert_eq!(
            fired(StopCriterion { episodes: 1, ..low }, &run),
            [1, 2, 6, 7]
        );
    }
}
