//! A construction run of a profile: build the agent, run episodes until the stop criterion, and
//! hand back the episode log and the rule base.

use crate::config::{Profile, StopRule};
use crate::error::HostError;
use crate::setup;
use crate::HostAgent;
use friq_core::env::{Environment, Quantizer};
use friq_core::learner::Update;
use friq_core::rule::{DontCare, Provenance, Rule};
use friq_core::rulebase::RuleBase;
use friq_core::run::{
    construct, ConstructConfig, ConstructOutcome, EpisodeReport, Observer, Plant, StepRecord,
    StopCriterion,
};
use friq_core::training::{construct_planned, Best};
use rand_core::SeedableRng;
use std::time::{Duration, Instant};

pub mod plan;

/// Options of a run beyond the profile.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrainOptions {
    /// Seed of the random number generator (ε-greedy); `None` takes the profile's.
    pub seed: Option<u64>,
    /// Start state of every episode; `None` takes the profile's.
    pub start: Option<Vec<f64>>,
    /// Initial rule base instead of the corner rules (expert merges); `None` for the corners.
    pub initial: Option<Vec<RuleRow>>,
}

/// One line of the episode log.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeRow {
    /// 1-based episode.
    pub episode: u32,
    /// Steps.
    pub steps: u32,
    /// Total reward.
    pub total_reward: f64,
    /// Rules after the episode.
    pub rules: usize,
    /// Reached the goal.
    pub success: bool,
    /// The stop criterion fired after it.
    pub converged: bool,
}

/// A rule, independent of the antecedent count.
#[derive(Clone, Debug, PartialEq)]
pub struct RuleRow {
    /// States then action (a don't-care antecedent's value is not used; files show it as `*`).
    pub antecedents: Vec<f64>,
    /// The state antecedents the rule does not care about.
    pub dont_care: DontCare,
    /// Consequent.
    pub q: f64,
    /// Origin.
    pub provenance: Provenance,
}

/// One learning step, independent of the antecedent count (for traces and tests).
#[derive(Clone, Debug)]
pub struct StepInfo<'a> {
    /// 1-based episode.
    pub episode: u32,
    /// 1-based step.
    pub step: u32,
    /// `(s, a)`.
    pub prev: &'a [f64],
    /// `(s', a')`.
    pub next: &'a [f64],
    /// Reward.
    pub reward: f64,
    /// Rules before the update.
    pub rules_before: usize,
    /// What the update did.
    pub update: Update<f64>,
    /// Rules changed by a weighted update, in order.
    pub weighted: &'a [usize],
    /// Every rule's consequent after the update, in rule order.
    pub q: &'a [f64],
}

/// The result of a run.
#[derive(Clone, Debug)]
pub struct TrainOutcome {
    /// Per-episode log.
    pub episodes: Vec<EpisodeRow>,
    /// Final rule base in rule order.
    pub rules: Vec<RuleRow>,
    /// Summary from the core.
    pub outcome: ConstructOutcome,
    /// Wall time of the construction (setup excluded).
    pub wall: Duration,
    /// With an evaluating plan (`run.eval_every`): the best rule base evaluated and when.
    pub best: Option<BestRules>,
    /// The plan's evaluation stopped the run (`run.patience`).
    pub stopped_early: bool,
}

/// The best rule base of a run that evaluates, with its evaluation.
#[derive(Clone, Debug)]
pub struct BestRules {
    /// The episode after which it was evaluated, and its score.
    pub best: Best,
    /// The rules, in rule order.
    pub rules: Vec<RuleRow>,
}

impl TrainOutcome {
    /// The rule base to write out: the best evaluated if the run evaluated, else the final one.
    pub fn kept_rules(&self) -> &[RuleRow] {
        self.best.as_ref().map_or(&self.rules, |b| &b.rules)
    }
}

/// The rows of a rule base, in rule order, with their don't cares.
pub fn rows<const D: usize, const N: usize>(rules: &RuleBase<f64, D, N>) -> Vec<RuleRow> {
    rules
        .iter()
        .enumerate()
        .map(|(i, r)| RuleRow {
            antecedents: r.antecedents.to_vec(),
            dont_care: rules.dont_care(i),
            q: r.q,
            provenance: r.provenance,
        })
        .collect()
}

struct DynObserver<'a, 'b> {
    f: &'a mut (dyn FnMut(&StepInfo<'_>) + Send),
    weighted: Vec<usize>,
    _b: std::marker::PhantomData<&'b ()>,
}

impl<const D: usize> Observer<f64, D> for DynObserver<'_, '_> {
    fn weighted(&mut self, rule: usize) {
        self.weighted.push(rule);
    }
    fn step(&mut self, r: &StepRecord<'_, f64, D>) {
        (self.f)(&StepInfo {
            episode: r.episode,
            step: r.step,
            prev: r.prev,
            next: r.next,
            reward: r.reward,
            rules_before: r.rules_before,
            update: *r.update,
            weighted: &self.weighted,
            q: r.q,
        });
        self.weighted.clear();
    }
}

/// Runs the construction of `profile`, calling `on_episode` after every episode and `observer`
/// (if any) after every step.
///
/// # Errors
/// [`HostError::Config`] for a profile the core refuses; [`HostError::Core`] if the run fails.
///
/// An optimised build runs on the calling thread, which needs little stack
/// (`tests/tests/stack_need.rs`). A debug build gives every temporary a stack slot of its own and
/// needs several MiB, more than a main thread has, so there the run gets a thread of its own with
/// a [`RUN_STACK`] stack.
pub fn train(
    profile: &Profile,
    options: &TrainOptions,
    on_episode: &mut (dyn FnMut(&EpisodeRow) + Send),
    observer: Option<&mut (dyn FnMut(&StepInfo<'_>) + Send)>,
) -> Result<TrainOutcome, HostError> {
    if !cfg!(debug_assertions) {
        return train_here(profile, options, on_episode, observer);
    }
    on_run_stack(|| train_here(profile, options, on_episode, observer))
}

/// `run()` on a thread with a [`RUN_STACK`] stack.
fn on_run_stack<T: Send>(
    run: impl FnOnce() -> Result<T, HostError> + Send,
) -> Result<T, HostError> {
    std::thread::scope(|scope| {
        std::thread::Builder::new()
            .name("friq-train".into())
            .stack_size(RUN_STACK)
            .spawn_scoped(scope, run)
            .map_err(|e| HostError::Usage(format!("cannot start the training thread: {e}")))?
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
    })
}

/// Runs the construction of `profile` on `plant`, a plant of the program's own: the profile
/// gives the universes, the quantizer, the learning and the plan (`environment = "external"`, or
/// any plant's, whose table is then not used); `on_episode` is called after every episode. As
/// [`train`] otherwise, on a plant of 2 or 4 state dimensions. It runs on a thread with a
/// [`RUN_STACK`] stack whatever the build: it is instantiated in the caller's crate, with the
/// caller's optimisation settings, which may build the agent on the stack rather than in place.
///
/// # Errors
/// [`HostError::Config`] for a profile the core refuses or whose state dimensions are not the
/// plant's; [`HostError::Core`] if the run fails.
pub fn train_plant<E: Environment + Send>(
    profile: &Profile,
    options: &TrainOptions,
    plant: &mut E,
    on_episode: &mut (dyn FnMut(&EpisodeRow) + Send),
) -> Result<TrainOutcome, HostError> {
    let states = plant.state_dims();
    if states != profile.state.len() {
        return Err(profile.invalid(
            "state",
            format!(
                "the plant has {states} state dimensions, the profile {}",
                profile.state.len()
            ),
        ));
    }
    on_run_stack(|| {
        let quantizer = setup::quantizer(profile)?;
        match profile.antecedents() {
            3 => {
                let mut agent = initial_agent::<3>(profile, options)?;
                drive(
                    profile, options, &mut agent, plant, &quantizer, on_episode, None,
                )
            }
            5 => {
                let mut agent = initial_agent::<5>(profile, options)?;
                drive(
                    profile, options, &mut agent, plant, &quantizer, on_episode, None,
                )
            }
            n => Err(unsupported(profile, n)),
        }
    })
}

/// The error of a profile whose number of antecedents this build has no agent for.
fn unsupported(profile: &Profile, antecedents: usize) -> HostError {
    profile.invalid(
        "state",
        format!(
            "{} state dimensions are not supported by this build (supported: 2, 4)",
            antecedents - 1
        ),
    )
}

/// Stack of the thread a run of a debug build executes on.
pub const RUN_STACK: usize = 64 << 20;

/// [`train`] on the calling thread: little stack in a release build (`tests/tests/stack_need.rs`),
/// several MiB in a debug build.
///
/// # Errors
/// As [`train`].
pub fn train_here(
    profile: &Profile,
    options: &TrainOptions,
    on_episode: &mut (dyn FnMut(&EpisodeRow) + Send),
    observer: Option<&mut (dyn FnMut(&StepInfo<'_>) + Send)>,
) -> Result<TrainOutcome, HostError> {
    match profile.antecedents() {
        3 => train_d::<3>(profile, options, on_episode, observer),
        5 => train_d::<5>(profile, options, on_episode, observer),
        n => Err(unsupported(profile, n)),
    }
}

/// The agent a profile starts from, with the options' initial rules or the corner rules.
///
/// # Errors
/// As [`setup::agent`].
pub fn initial_agent<const D: usize>(
    profile: &Profile,
    options: &TrainOptions,
) -> Result<Box<HostAgent<D>>, HostError> {
    let dont_care: Vec<DontCare> = options
        .initial
        .iter()
        .flatten()
        .map(|r| r.dont_care)
        .collect();
    let initial: Vec<Rule<f64, D>> = match &options.initial {
        Some(rows) => rows
            .iter()
            .map(|r| {
                let antecedents: [f64; D] = r.antecedents.as_slice().try_into().map_err(|_| {
                    profile.invalid(
                        "state",
                        format!(
                            "an initial rule has {} antecedents, not {D}",
                            r.antecedents.len()
                        ),
                    )
                })?;
                Ok(Rule {
                    antecedents,
                    q: r.q,
                    provenance: r.provenance,
                })
            })
            .collect::<Result<_, HostError>>()?,
        None => setup::corner_rules::<D>(profile),
    };
    setup::agent_dont_care::<D>(profile, &initial, &dont_care)
}

fn train_d<const D: usize>(
    profile: &Profile,
    options: &TrainOptions,
    on_episode: &mut (dyn FnMut(&EpisodeRow) + Send),
    observer: Option<&mut (dyn FnMut(&StepInfo<'_>) + Send)>,
) -> Result<TrainOutcome, HostError> {
    let mut agent = initial_agent::<D>(profile, options)?;
    let quantizer = setup::quantizer(profile)?;
    let mut plant = setup::plant(profile)?;
    if observer.is_none() {
        // The three benchmarks' own pairs of plant and quantizer get a loop of their own, which
        // calls them directly instead of matching on both enums at every step.
        use setup::{HostQuantizer as Q, Plant};
        let none = None;
        match (&mut plant, &quantizer) {
            (Plant::MountainCarStd(env), Q::Grid(q)) => {
                return drive(profile, options, &mut agent, env, &**q, on_episode, none)
            }
            (Plant::AcrobotStd(env), Q::Grid(q)) => {
                return drive(profile, options, &mut agent, env, &**q, on_episode, none)
            }
            (Plant::CartPoleStd(env), Q::CartPole(q)) => {
                return drive(profile, options, &mut agent, env, q, on_episode, none)
            }
            _ => {}
        }
    }
    drive(
        profile, options, &mut agent, &mut plant, &quantizer, on_episode, observer,
    )
}

/// Runs the construction loop of `profile` on an already built agent and plant.
///
/// # Errors
/// [`HostError::Core`] if the core fails.
pub fn drive<E: Environment, Q: Quantizer, const D: usize>(
    profile: &Profile,
    options: &TrainOptions,
    agent: &mut HostAgent<D>,
    env: &mut E,
    quantizer: &Q,
    on_episode: &mut (dyn FnMut(&EpisodeRow) + Send),
    observer: Option<&mut (dyn FnMut(&StepInfo<'_>) + Send)>,
) -> Result<TrainOutcome, HostError> {
    let config = ConstructConfig {
        max_steps: profile.run.max_steps,
        max_episodes: profile.run.max_episodes,
        stop: StopCriterion {
            repeat: profile.run.stop != StopRule::Paper,
            episodes: profile.run.stop_episodes,
            ..StopCriterion::frirl(profile.run.stop_reward_above, profile.run.stop_q_tolerance)
        },
    };
    let start = options
        .start
        .clone()
        .unwrap_or_else(|| profile.run.start.clone());
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(options.seed.unwrap_or(profile.run.seed));
    let mut episodes = Vec::new();
    let mut record = |r: &EpisodeReport| {
        let row = EpisodeRow {
            episode: r.episode,
            steps: r.result.steps,
            total_reward: r.result.total_reward,
            rules: r.rules,
            success: r.result.success,
            converged: r.converged,
        };
        on_episode(&row);
        episodes.push(row);
    };
    let seed = options.seed.unwrap_or(profile.run.seed);
    let parts = plan::plan_parts(profile, &start, seed)?;
    let began = Instant::now();
    let plant = Plant {
        env,
        quantizer,
        start: &start,
    };
    let parts = parts.as_ref();
    let looped = match observer {
        Some(f) => {
            let mut obs = DynObserver {
                f,
                weighted: Vec::new(),
                _b: std::marker::PhantomData,
            };
            run_loop(
                agent,
                plant,
                &config,
                parts,
                &mut rng,
                &mut obs,
                &mut record,
            )
        }
        None => run_loop(agent, plant, &config, parts, &mut rng, &mut (), &mut record),
    }
    .map_err(|e| HostError::core(format!("training profile `{}`", profile.name), e))?;
    let wall = began.elapsed();
    let rules = rows(&agent.rules);
    Ok(TrainOutcome {
        episodes,
        rules,
        outcome: looped.outcome,
        wall,
        best: looped.best,
        stopped_early: looped.stopped_early,
    })
}

/// What [`run_loop`] hands back.
struct Looped {
    outcome: ConstructOutcome,
    best: Option<BestRules>,
    stopped_early: bool,
}

/// FRIRL's construction without a plan, `construct_planned` with one (keeping the best rule
/// base it reports).
fn run_loop<E: Environment, Q: Quantizer, O: Observer<f64, D>, const D: usize>(
    agent: &mut HostAgent<D>,
    plant: Plant<'_, E, Q>,
    config: &ConstructConfig,
    parts: Option<&plan::PlanParts>,
    rng: &mut rand_pcg::Pcg64Mcg,
    observer: &mut O,
    record: &mut impl FnMut(&EpisodeReport),
) -> friq_core::Result<Looped> {
    let Some(parts) = parts else {
        return construct(agent, plant, config, rng, observer, record).map(|outcome| Looped {
            outcome,
            best: None,
            stopped_early: false,
        });
    };
    let mut best = None;
    let keep = |rules: &friq_core::rulebase::RuleBase<f64, D, { crate::RULE_CAPACITY }>,
                b: &Best| {
        best = Some(BestRules {
            best: *b,
            rules: rows(rules),
        });
    };
    let plan = parts.plan();
    let mut replay = parts.replay_buffer::<D>();
    let planned = construct_planned(
        agent,
        plant,
        config,
        &plan,
        rng,
        observer,
        &mut replay,
        record,
        keep,
    )?;
    Ok(Looped {
        outcome: planned.run,
        best,
        stopped_early: planned.stopped_early,
    })
}
