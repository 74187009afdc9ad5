//! A construction run with a plan: the episodes of [`crate::run::construct`], plus an ε decay
//! schedule, exploring starts, learning past FRIRL's stop criterion, and a periodic greedy
//! evaluation on a fixed set of starts that keeps the best rule base seen and stops the run when
//! it has not improved for a while (keep-best and early stopping).
//!
//! FRIRL stops at the first repeated episode; the rule base it then holds is not the best it
//! passed through, so a controller worth deploying is chosen by evaluating, not by stopping.

use crate::env::{Environment, Quantizer, MAX_STATE_DIMS};
use crate::error::{Error, Result};
use crate::five::{Five, WeightCache};
use crate::policy::Policy;
use crate::replay::{replay_backward, Recorder, Transition};
use crate::rulebase::RuleBase;
use crate::run::{
    run_episode, Agent, ConstructConfig, ConstructOutcome, EpisodeReport, EpisodeResult, Observer,
    Plant, StopWatch,
};
use crate::scalar::Scalar;
use crate::schedule::{EpsilonSchedule, StartSampler};
use crate::space::Space;
use rand_core::RngCore;

/// The periodic greedy evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluation<'a> {
    /// Evaluate after every `every`-th episode (and after the last).
    pub every: u32,
    /// Stop when the score has not improved for this many episodes (0: never stop early).
    pub patience: u32,
    /// The starts, one after the other, each with the plant's state count of values.
    pub starts: &'a [f64],
    /// Steps per evaluation run.
    pub max_steps: u32,
}

/// What a run does beyond [`ConstructConfig`]. [`Plan::default`] does nothing more: the run is
/// then [`crate::run::construct`]'s, episode for episode.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Plan<'a> {
    /// ε per episode (the policy becomes ε-greedy with it); `None` keeps the agent's policy.
    pub epsilon: Option<EpsilonSchedule>,
    /// Where episodes start.
    pub starts: StartSampler,
    /// Learn past FRIRL's stop criterion (run to the episode cap or an early stop).
    pub ignore_convergence: bool,
    /// Keep-best and early stopping.
    pub evaluation: Option<Evaluation<'a>>,
    /// Backward sweeps over each episode's recorded transitions after it (0: none; see
    /// [`crate::replay`]); the recording holds as many steps as the replay buffer.
    pub replay_sweeps: u32,
}

/// A greedy controller's result over a set of starts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Score {
    /// Runs that reached the goal.
    pub successes: u32,
    /// Runs.
    pub runs: u32,
    /// Steps over all runs (a timeout counts its step limit).
    pub steps: u64,
    /// Sum of the runs' total rewards.
    pub total_reward: f64,
}

impl Score {
    /// More successes, or as many in fewer steps.
    ///
    /// ```
    /// use friq_core::training::Score;
    /// let a = Score { successes: 3, runs: 3, steps: 300, total_reward: 0.0 };
    /// let b = Score { successes: 3, runs: 3, steps: 330, total_reward: 0.0 };
    /// assert!(a.better_than(&b) && !b.better_than(&a) && !a.better_than(&a));
    /// ```
    pub fn better_than(&self, other: &Score) -> bool {
        self.successes > other.successes
            || (self.successes == other.successes && self.steps < other.steps)
    }

    /// Mean steps per run (0 for no runs).
    pub fn mean_steps(&self) -> f64 {
        if self.runs == 0 {
            0.0
        } else {
            self.steps as f64 / f64::from(self.runs)
        }
    }
}

/// The best evaluation of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Best {
    /// The episode after which the rule base was evaluated.
    pub episode: u32,
    /// Its score.
    pub score: Score,
}

/// Outcome of a planned run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlannedOutcome {
    /// As [`crate::run::construct`] reports it.
    pub run: ConstructOutcome,
    /// The best evaluation, if the plan evaluates.
    pub best: Option<Best>,
    /// The run ended because the evaluation stopped improving.
    pub stopped_early: bool,
}

/// One greedy closed-loop episode without learning, every observation quantized (the first
/// included, as a deployed controller sees it).
///
/// # Errors
/// As [`Five::best_action`], the quantizer and the plant's reset.
pub fn greedy_episode<S, E, Q, const D: usize, const N: usize, const P: usize>(
    five: Five<'_, S, D, N, P>,
    env: &mut E,
    quantizer: &Q,
    start: &[f64],
    max_steps: u32,
) -> Result<EpisodeResult>
where
    S: Scalar,
    E: Environment,
    Q: Quantizer,
{
    let k = D - 1;
    env.reset(start)?;
    let mut quantized = [0.0f64; MAX_STATE_DIMS];
    let mut x = [S::ZERO; MAX_STATE_DIMS];
    let mut result = EpisodeResult {
        steps: 0,
        total_reward: 0.0,
        success: false,
        capacity_refusals: 0,
    };
    let (Some(q), Some(x)) = (quantized.get_mut(..k), x.get_mut(..k)) else {
        return Err(Error::WrongDimensionCount {
            expected: MAX_STATE_DIMS as u8,
            found: k.min(255) as u8,
        });
    };
    while result.steps < max_steps {
        quantizer.quantize(env.state(), q)?;
        for (s, &v) in x.iter_mut().zip(q.iter()) {
            *s = S::from_f64(v);
        }
        let greedy = five.best_action(&*x)?;
        let t = env.step(five.space.action(greedy.action)?.to_f64());
        result.steps += 1;
        result.total_reward += t.reward;
        if t.done {
            result.success = t.success;
            break;
        }
    }
    Ok(result)
}

/// The greedy controller of `space` and `rules` from every start of `starts` (`k` values each).
///
/// # Errors
/// As [`greedy_episode`].
pub fn evaluate<S, E, Q, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    env: &mut E,
    quantizer: &Q,
    starts: &[f64],
    max_steps: u32,
) -> Result<Score>
where
    S: Scalar,
    E: Environment,
    Q: Quantizer,
{
    let mut score = Score::default();
    for start in starts.chunks_exact(D - 1) {
        let r = greedy_episode(Five::new(space, rules), env, quantizer, start, max_steps)?;
        score.runs += 1;
        score.successes += u32::from(r.success);
        score.steps += u64::from(if r.success { r.steps } else { max_steps });
        score.total_reward += r.total_reward;
    }
    Ok(score)
}

/// Runs episodes as [`crate::run::construct`] does, with `plan`: `plant.start` is the fixed
/// start. After each evaluation that improves on the best so far, `on_best` gets the rule base
/// and its evaluation (to copy it: the caller keeps the best, so the core never holds two rule
/// bases). With `plan.replay_sweeps`, each episode's first `replay.len()` steps are recorded
/// into `replay` and learned from again after it.
///
/// # Errors
/// As [`run_episode`], [`evaluate`], and [`Error::InvalidParameter`] for a bad ε schedule or an
/// evaluation every 0 episodes.
#[allow(clippy::too_many_arguments)]
pub fn construct_planned<S, E, Q, R, O, F, B, C, const D: usize, const N: usize, const P: usize>(
    agent: &mut Agent<S, D, N, P, C>,
    plant: Plant<'_, E, Q>,
    config: &ConstructConfig,
    plan: &Plan<'_>,
    rng: &mut R,
    observer: &mut O,
    replay: &mut [Transition<S, D>],
    mut on_episode: F,
    mut on_best: B,
) -> Result<PlannedOutcome>
where
    S: Scalar,
    E: Environment,
    Q: Quantizer,
    R: RngCore,
    O: Observer<S, D>,
    F: FnMut(&EpisodeReport),
    B: FnMut(&RuleBase<S, D, N>, &Best),
    C: WeightCache<S>,
{
    if let Some(s) = &plan.epsilon {
        s.validate()?;
    }
    if plan.evaluation.is_some_and(|e| e.every == 0) {
        return Err(Error::InvalidParameter {
            name: "eval_every",
            value: 0.0,
        });
    }
    let Plant {
        env,
        quantizer,
        start: fixed,
    } = plant;
    let k = D - 1;
    let mut out = PlannedOutcome {
        run: ConstructOutcome {
            episodes: 0,
            steps: 0,
            converged: false,
            first_success: None,
            last: None,
        },
        best: None,
        stopped_early: false,
    };
    let mut watch = StopWatch::default();
    let mut start = [0.0f64; MAX_STATE_DIMS];
    let start = start.get_mut(..k).ok_or(Error::WrongDimensionCount {
        expected: MAX_STATE_DIMS as u8,
        found: k.min(255) as u8,
    })?;
    for episode in 1..=config.max_episodes {
        if let Some(s) = &plan.epsilon {
            agent.policy = Policy::EpsilonGreedy {
                epsilon: s.at(episode),
            };
        }
        plan.starts.next(fixed, rng, start);
        let (result, converged) = if plan.replay_sweeps > 0 && !replay.is_empty() {
            let mut recorder = Recorder::new(observer, replay);
            let learned = learn_one(
                agent,
                env,
                quantizer,
                start,
                config,
                episode,
                rng,
                &mut recorder,
                &mut watch,
            )?;
            let n = recorder.len();
            replay_backward(agent, replay.get(..n).unwrap_or(&[]), plan.replay_sweeps)?;
            learned
        } else {
            learn_one(
                agent, env, quantizer, start, config, episode, rng, observer, &mut watch,
            )?
        };
        out.run.episodes = episode;
        out.run.steps += u64::from(result.steps);
        out.run.last = Some(result);
        if result.success && out.run.first_success.is_none() {
            out.run.first_success = Some(episode);
        }
        on_episode(&EpisodeReport {
            episode,
            result,
            rules: agent.rules.len(),
            converged,
        });
        if let Some(e) = &plan.evaluation {
            let last = episode == config.max_episodes || (converged && !plan.ignore_convergence);
            if episode % e.every == 0 || last {
                let score = evaluate(
                    &agent.space,
                    &agent.rules,
                    env,
                    quantizer,
                    e.starts,
                    e.max_steps,
                )?;
                if out.best.is_none_or(|b| score.better_than(&b.score)) {
                    let best = Best { episode, score };
                    on_best(&agent.rules, &best);
                    out.best = Some(best);
                }
                let since = episode - out.best.map_or(0, |b| b.episode);
                if e.patience > 0 && since >= e.patience && !last {
                    out.stopped_early = true;
                    break;
                }
            }
        }
        if converged {
            out.run.converged = true;
            if !plan.ignore_convergence {
                break;
            }
        }
    }
    Ok(out)
}

/// One learning episode from `start` and the stop criterion after it (see
/// [`crate::run::construct`]).
#[allow(clippy::too_many_arguments)]
fn learn_one<S, E, Q, R, O, C, const D: usize, const N: usize, const P: usize>(
    agent: &mut Agent<S, D, N, P, C>,
    env: &mut E,
    quantizer: &Q,
    start: &[f64],
    config: &ConstructConfig,
    episode: u32,
    rng: &mut R,
    observer: &mut O,
    watch: &mut StopWatch,
) -> Result<(EpisodeResult, bool)>
where
    S: Scalar,
    E: Environment,
    Q: Quantizer,
    R: RngCore,
    O: Observer<S, D>,
    C: WeightCache<S>,
{
    let n_before = agent.rules.len();
    let plant = Plant {
        env,
        quantizer,
        start,
    };
    agent.snapshot_q();
    let result = run_episode(agent, plant, config.max_steps, episode, rng, observer)?;
    let tolerance = S::from_f64(config.stop.q_tolerance);
    let converged = watch.after(&config.stop, result, agent.rules.len() == n_before, || {
        agent.q_moved_below(tolerance)
    });
    Ok((result, converged))
}
