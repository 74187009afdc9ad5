//! A profile's training plan ([`friq_core::training::Plan`]): the ε decay, exploring starts,
//! learning past the stop criterion, and the evaluation that keeps the best rule base. A
//! profile that asks for none of them has no plan, and its run is FRIRL's construction.

use crate::config::{EpisodeStarts, PolicyKind, Profile, StopRule};
use crate::error::HostError;
use crate::starts::{StartSet, StartSpace};
use friq_core::schedule::{EpsilonSchedule, StartSampler};
use friq_core::training::{Evaluation, Plan};

/// The parts of a plan the host owns: the evaluation's starts, flattened.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanParts {
    epsilon: Option<EpsilonSchedule>,
    starts: StartSampler,
    ignore_convergence: bool,
    eval_every: u32,
    patience: u32,
    eval_starts: Vec<f64>,
    max_steps: u32,
    replay_sweeps: u32,
}

impl PlanParts {
    /// The plan, borrowing the evaluation's starts.
    pub fn plan(&self) -> Plan<'_> {
        Plan {
            epsilon: self.epsilon,
            starts: self.starts,
            ignore_convergence: self.ignore_convergence,
            evaluation: (self.eval_every > 0).then_some(Evaluation {
                every: self.eval_every,
                patience: self.patience,
                starts: &self.eval_starts,
                max_steps: self.max_steps,
            }),
            replay_sweeps: self.replay_sweeps,
        }
    }

    /// A buffer for the replay's recording: an episode's steps, or none without replay.
    pub fn replay_buffer<const D: usize>(&self) -> Vec<friq_core::replay::Transition<f64, D>> {
        let n = if self.replay_sweeps > 0 {
            self.max_steps as usize
        } else {
            0
        };
        vec![Default::default(); n]
    }
}

/// The starts a profile's plant is evaluated and explored over, `start` its default.
pub fn start_space(profile: &Profile, start: &[f64]) -> StartSpace {
    StartSpace {
        names: profile.state.iter().map(|d| d.name.clone()).collect(),
        state_box: profile.state_box(),
        gym_box: profile.gym_box(),
        start: start.to_vec(),
    }
}

/// The plan of `profile` with the fixed start `start` and `seed`, or `None` when it asks for
/// nothing beyond FRIRL's construction.
///
/// # Errors
/// [`HostError::Config`] at `run.eval_starts` for a set that cannot be generated, or at
/// `learning` for a schedule or box the core refuses.
pub fn plan_parts(
    profile: &Profile,
    start: &[f64],
    seed: u64,
) -> Result<Option<PlanParts>, HostError> {
    let l = &profile.learning;
    let r = &profile.run;
    let epsilon = (l.policy == PolicyKind::EpsilonGreedy && l.epsilon_decay < 1.0).then_some(
        EpsilonSchedule {
            start: l.epsilon,
            decay: l.epsilon_decay,
            min: l.epsilon_min,
        },
    );
    let space = start_space(profile, start);
    let sampled = |b: &[(f64, f64)]| {
        let (low, high): (Vec<f64>, Vec<f64>) = b.iter().copied().unzip();
        StartSampler::uniform(&low, &high, r.start_share)
            .map_err(|e| profile.invalid("run.episode_starts", e.to_string()))
    };
    let starts = match r.episode_starts {
        EpisodeStarts::Fixed => StartSampler::fixed(),
        EpisodeStarts::Box => sampled(&space.state_box)?,
        EpisodeStarts::Gym => sampled(&space.gym_box)?,
    };
    let ignore_convergence = r.stop == StopRule::None;
    if epsilon.is_none()
        && !starts.explores()
        && !ignore_convergence
        && r.eval_every == 0
        && l.replay_sweeps == 0
    {
        return Ok(None);
    }
    let mut eval_starts = Vec::new();
    if r.eval_every > 0 {
        let key = "run.eval_starts";
        let set = StartSet::parse(&r.eval_starts, key)
            .map_err(|e| profile.invalid(key, e.to_string()))?;
        let generated = space
            .generate(&set, seed, key)
            .map_err(|e| profile.invalid(key, e.to_string()))?;
        for s in &generated {
            if let Some(problem) = profile.start_problem(s) {
                return Err(profile.invalid(key, format!("start {s:?} {problem}")));
            }
            eval_starts.extend_from_slice(s);
        }
    }
    Ok(Some(PlanParts {
        epsilon,
        starts,
        ignore_convergence,
        eval_every: r.eval_every,
        patience: r.patience,
        eval_starts,
        max_steps: r.max_steps,
        replay_sweeps: l.replay_sweeps,
    }))
}
