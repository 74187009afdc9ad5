//! A step-wise training session built from a profile: the caller owns the plant and the loop
//! (a Gymnasium environment driven from Python, say) and hands each observation and reward in;
//! the session quantizes, chooses the action (the profile's policy from its own seeded
//! generator) and learns, as [`friq_core::run::run_episode`] does for a plant of its own.
//!
//! Each observation is quantized, the first one included, as a deployed controller sees it. A
//! transition that ends in a terminal state learns without bootstrapping (`Q(s', a') = 0`);
//! one cut short by a time limit learns from `s'` as any other.

use crate::config::Profile;
use crate::error::HostError;
use crate::setup;
use crate::train::{initial_agent, RuleRow, TrainOptions};
use crate::{HostAgent, UNIVERSE_CAPACITY};
use friq_core::env::{GridQuantizer, Quantizer};
use friq_core::five::Five;
use friq_core::learner::{Experience, Known};
use friq_core::policy::{with_action, Policy};
use friq_core::schedule::EpsilonSchedule;
use friq_core::space::Located;
use rand_core::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// The transition being completed: `(s, a)`, located, the rule on its cell if any, and
/// `Q(s, a)` as the choice of `a` found it.
#[derive(Clone, Copy)]
struct Pending<const D: usize> {
    prev: [f64; D],
    located: Located<f64, D>,
    hit: Option<usize>,
    value: f64,
}

/// A session with `D` antecedents.
struct Typed<const D: usize> {
    agent: Box<HostAgent<D>>,
    quantizer: Box<GridQuantizer<UNIVERSE_CAPACITY>>,
    pending: Option<Pending<D>>,
}

/// A session of any antecedent count the host supports (1 to 6 states and the action).
enum AnyTyped {
    D2(Box<Typed<2>>),
    D3(Box<Typed<3>>),
    D4(Box<Typed<4>>),
    D5(Box<Typed<5>>),
    D6(Box<Typed<6>>),
    D7(Box<Typed<7>>),
}

/// `$body` with `$t` bound to the typed session of an [`AnyTyped`] (as `with_dims_of!` does for
/// loaded controllers).
macro_rules! with_typed {
    ($any:expr, $t:ident => $body:expr) => {
        match $any {
            AnyTyped::D2($t) => $body,
            AnyTyped::D3($t) => $body,
            AnyTyped::D4($t) => $body,
            AnyTyped::D5($t) => $body,
            AnyTyped::D6($t) => $body,
            AnyTyped::D7($t) => $body,
        }
    };
}

/// A step-wise FRIQ-learning session: a profile's agent and quantizer, the episode in progress
/// and the seeded generator of its policy.
pub struct Session {
    profile: Profile,
    typed: AnyTyped,
    rng: Pcg64Mcg,
    schedule: Option<EpsilonSchedule>,
    episode: u32,
}

impl Session {
    /// A session of `profile` seeded with `initial` rules (the corner rules if `None`), its
    /// generator seeded with `seed`.
    ///
    /// # Errors
    /// [`HostError::Config`] for a profile the core refuses, a quantizer other than `grid`, or a
    /// state count outside 1 to [`crate::deploy::HOST_MAX_STATES`].
    pub fn new(
        profile: &Profile,
        initial: Option<&[RuleRow]>,
        seed: u64,
    ) -> Result<Self, HostError> {
        let options = TrainOptions {
            initial: initial.map(<[RuleRow]>::to_vec),
            ..TrainOptions::default()
        };
        let quantizer = match setup::quantizer(profile)? {
            setup::HostQuantizer::Grid(q) => q,
            setup::HostQuantizer::CartPole(_) => {
                return Err(profile.invalid(
                    "quantizer",
                    "a step-wise session quantizes to the state grids (`grid`)",
                ))
            }
        };
        fn typed<const D: usize>(
            profile: &Profile,
            options: &TrainOptions,
            quantizer: Box<GridQuantizer<UNIVERSE_CAPACITY>>,
        ) -> Result<Box<Typed<D>>, HostError> {
            Ok(Box::new(Typed {
                agent: initial_agent::<D>(profile, options)?,
                quantizer,
                pending: None,
            }))
        }
        let (p, o, q) = (profile, &options, quantizer);
        let typed = match profile.state.len() {
            1 => AnyTyped::D2(typed::<2>(p, o, q)?),
            2 => AnyTyped::D3(typed::<3>(p, o, q)?),
            3 => AnyTyped::D4(typed::<4>(p, o, q)?),
            4 => AnyTyped::D5(typed::<5>(p, o, q)?),
            5 => AnyTyped::D6(typed::<6>(p, o, q)?),
            6 => AnyTyped::D7(typed::<7>(p, o, q)?),
            n => {
                return Err(profile.invalid(
                    "state",
                    format!(
                        "a session has 1 to {} state dimensions, not {n}",
                        crate::deploy::HOST_MAX_STATES
                    ),
                ))
            }
        };
        let l = &profile.learning;
        let schedule = matches!(setup::policy(profile), Policy::EpsilonGreedy { .. }).then_some(
            EpsilonSchedule {
                start: l.epsilon,
                decay: l.epsilon_decay,
                min: l.epsilon_min,
            },
        );
        Ok(Self {
            profile: profile.clone(),
            typed,
            rng: Pcg64Mcg::seed_from_u64(seed),
            schedule,
            episode: 0,
        })
    }

    /// The profile the session was built from.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// Episodes begun so far.
    pub fn episodes(&self) -> u32 {
        self.episode
    }

    /// Reseeds the policy's generator.
    pub fn reseed(&mut self, seed: u64) {
        self.rng = Pcg64Mcg::seed_from_u64(seed);
    }

    /// Number of rules.
    pub fn rule_count(&self) -> usize {
        with_typed!(&self.typed, t => t.agent.rules.len())
    }

    /// The rules, in rule order.
    pub fn rules(&self) -> Vec<RuleRow> {
        with_typed!(&self.typed, t => crate::train::rows(&t.agent.rules))
    }

    /// Starts an episode at observation `obs` and returns the action index to apply: ε of the
    /// episode from the profile's schedule, the choice from the session's generator.
    ///
    /// # Errors
    /// [`HostError::Core`] for an observation of the wrong length or not finite.
    pub fn begin(&mut self, obs: &[f64]) -> Result<usize, HostError> {
        self.episode = self.episode.saturating_add(1);
        let policy = match self.schedule {
            Some(s) => Policy::EpsilonGreedy {
                epsilon: s.at(self.episode),
            },
            None => setup::policy(&self.profile),
        };
        let rng = &mut self.rng;
        with_typed!(&mut self.typed, t => {
            t.agent.policy = policy;
            t.pending = None;
            let (action, pending) = t.choose(obs, rng)?;
            t.pending = Some(pending);
            Ok(action)
        })
    }

    /// Learns from the reward and next observation of the last action. For a transition into
    /// a terminal state (`terminated`) it learns without bootstrapping and returns `None`;
    /// otherwise it returns the next action index (after a time limit's truncation, the caller
    /// simply begins the next episode).
    ///
    /// # Errors
    /// [`HostError::Usage`] outside an episode; [`HostError::Core`] for a bad observation or
    /// reward.
    pub fn step(
        &mut self,
        reward: f64,
        obs: &[f64],
        terminated: bool,
    ) -> Result<Option<usize>, HostError> {
        let rng = &mut self.rng;
        with_typed!(&mut self.typed, t => t.step(reward, obs, terminated, rng))
    }

    /// The greedy action index at observation `obs`, quantized as in training (no learning,
    /// no random draw).
    ///
    /// # Errors
    /// [`HostError::Core`] for an observation of the wrong length or not finite.
    pub fn act(&mut self, obs: &[f64]) -> Result<usize, HostError> {
        with_typed!(&mut self.typed, t => t.greedy(obs))
    }
}

/// The error of a core call on observation `obs`.
fn at(obs: &[f64], e: friq_core::Error) -> HostError {
    HostError::core(format!("observation {obs:?}"), e)
}

impl<const D: usize> Typed<D> {
    /// `obs` quantized into a state vector (the action slot left 0).
    fn quantized(&self, obs: &[f64]) -> Result<[f64; D], HostError> {
        let mut x = [0.0; D];
        let k = D - 1;
        if obs.len() != k {
            return Err(at(
                obs,
                friq_core::Error::WrongDimensionCount {
                    expected: k as u8,
                    found: obs.len().min(255) as u8,
                },
            ));
        }
        self.quantizer
            .quantize(obs, &mut x[..k])
            .map_err(|e| at(obs, e))?;
        Ok(x)
    }

    /// The policy's choice at `obs`: its action index and the transition it begins.
    fn choose(
        &mut self,
        obs: &[f64],
        rng: &mut Pcg64Mcg,
    ) -> Result<(usize, Pending<D>), HostError> {
        let mut x = self.quantized(obs)?;
        let a = &mut *self.agent;
        let here = a.space.locate_state(&x[..D - 1]).map_err(|e| at(obs, e))?;
        let choice = a
            .policy
            .choose(Five::new(&a.space, &a.rules), &here, &mut a.cache, rng)
            .map_err(|e| at(obs, e))?;
        x[D - 1] = a.space.action(choice.action).map_err(|e| at(obs, e))?;
        let located = with_action(&a.space, &here, choice.action).map_err(|e| at(obs, e))?;
        Ok((
            choice.action,
            Pending {
                prev: x,
                located,
                hit: choice.hit,
                value: choice.value,
            },
        ))
    }

    fn step(
        &mut self,
        reward: f64,
        obs: &[f64],
        terminated: bool,
        rng: &mut Pcg64Mcg,
    ) -> Result<Option<usize>, HostError> {
        let Some(p) = self.pending.take() else {
            return Err(HostError::Usage(
                "a step outside an episode: begin one first (reset)".into(),
            ));
        };
        let (next, q_next, action) = if terminated {
            // Nothing follows a terminal state: learn toward the reward alone.
            let x = self.quantized(obs)?;
            (x, 0.0, None)
        } else {
            // FRIQ's target, as in `run_episode`: the value of the action chosen at `s'`.
            let (action, pending) = self.choose(obs, rng)?;
            self.pending = Some(pending);
            (pending.prev, pending.value, Some(action))
        };
        let a = &mut *self.agent;
        let experience = Experience {
            prev: &p.prev,
            reward,
            next: &next,
        };
        let known = Known::default()
            .q_next(q_next)
            .prev_located(&p.located, p.hit);
        let updated = a.learner.update_with(
            &a.space,
            &mut a.rules,
            experience,
            known,
            &mut a.cache,
            |_| {},
        );
        if let Err(e) = updated {
            self.pending = None;
            return Err(HostError::core(format!("learning from reward {reward}"), e));
        }
        Ok(action)
    }

    fn greedy(&mut self, obs: &[f64]) -> Result<usize, HostError> {
        let x = self.quantized(obs)?;
        let a = &mut *self.agent;
        Five::new(&a.space, &a.rules)
            .with_cache(&mut a.cache)
            .best_action(&x[..D - 1])
            .map(|g| g.action)
            .map_err(|e| at(obs, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A one-state external profile: grid [-1, 0, 1], actions -1 and +1, no exploration.
    fn profile(extra: &str) -> Profile {
        let text = format!(
            r#"
name = "one"
environment = "external"
[learning]
alpha = 0.5
gamma = 1.0
insert_above = 0.0
insert_below = 0.0
weight_threshold = 0.05
update = "paper"
initial_q = 10.0
{extra}
[run]
max_steps = 10
max_episodes = 1
capacity = 64
stop_reward_above = 0.0
stop_q_tolerance = 1.0
start = [0.0]
[[state]]
name = "x"
grid = [-1.0, 0.0, 1.0]
step = 1.0
steepness = 1.0
universe_points = 21
universe_step = 0.1
[action]
name = "a"
values = [-1.0, 1.0]
step = 2.0
scaling = [[-1.0, 0.5, 0.5], [1.0, 0.5, 0.5]]
universe_points = 21
universe_step = 0.1
"#
        );
        Profile::parse(&text, "one").unwrap()
    }

    /// Runs `f` on a thread with a training run's stack (a debug build's agent is built on it).
    fn big_stack(f: impl FnOnce() + Send) {
        std::thread::scope(|s| {
            std::thread::Builder::new()
                .stack_size(crate::train::RUN_STACK)
                .spawn_scoped(s, f)
                .unwrap()
                .join()
                .unwrap()
        });
    }

    #[test]
    fn a_terminal_step_learns_the_reward_alone_and_ends_the_episode() {
        big_stack(|| {
            let mut s = Session::new(&profile(""), None, 1).unwrap();
            assert_eq!(s.rule_count(), 4);
            let a = s.begin(&[0.2]).unwrap();
            assert!(a < 2);
            assert_eq!(s.step(1.0, &[0.1], true).unwrap(), None);
            // The rule learned at (0, a): halfway from the interpolated Q toward the reward 1.
            let learned: Vec<f64> = s.rules().iter().skip(4).map(|r| r.q).collect();
            assert_eq!(learned, [10.0 + 0.5 * (1.0 - 10.0)]);
            let err = s.step(1.0, &[0.1], false).unwrap_err().to_string();
            assert!(err.contains("a step outside an episode"), "{err}");
        });
    }

    #[test]
    fn a_step_that_does_not_terminate_bootstraps_from_the_next_action() {
        big_stack(|| {
            let mut s = Session::new(&profile(""), None, 1).unwrap();
            s.begin(&[0.0]).unwrap();
            assert!(s.step(2.0, &[0.0], false).unwrap().is_some());
            // gamma 1, reward 2, and the next state valued 10 as this one: halfway to 12.
            let learned: Vec<f64> = s.rules().iter().skip(4).map(|r| r.q).collect();
            assert_eq!(learned, [11.0]);
        });
    }

    #[test]
    fn a_seed_fixes_the_exploration_and_bad_observations_are_errors() {
        big_stack(|| {
            let p = profile("policy = \"epsilon_greedy\"\nepsilon = 0.5");
            let run = |seed| {
                let mut s = Session::new(&p, None, seed).unwrap();
                (0..40)
                    .map(|_| s.begin(&[0.0]).unwrap())
                    .collect::<Vec<_>>()
            };
            assert_eq!(run(3), run(3));
            assert_ne!(run(3), run(4));
            let mut s = Session::new(&p, None, 3).unwrap();
            assert!(s.act(&[f64::NAN]).is_err());
            assert!(s.act(&[0.0, 0.0]).is_err());
            assert_eq!(s.act(&[5.0]).unwrap(), s.act(&[1.0]).unwrap());
        });
    }
}
