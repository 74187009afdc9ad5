//! How much of an episode the heuristic policy (paper eq. (9)) leaves to learning: the episode
//! that follows the expert rules as long as the state lies on one, and which rules decided it.
//! When they decide every step up to the step limit without reaching the goal, no learning can
//! change the episode: its Q values are never consulted.

use crate::config::Profile;
use crate::error::HostError;
use crate::setup::{plant, quantizer};
use crate::train::{initial_agent, RuleRow, TrainOptions};
use friq_core::env::{Environment, Quantizer};
use friq_core::expert::expert_action;

/// The expert-decided opening of an episode.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Obedience {
    /// Steps the expert rules decided, from the start.
    pub decided: u32,
    /// Whether the episode ended at the goal within them.
    pub success: bool,
    /// Whether they decided the whole episode (to the step limit, `run.max_steps`, or a
    /// failure) without the goal: learning never gets a say in it.
    pub trapped: bool,
    /// Steps decided per expert rule: its 0-based index in the expert file, and the count,
    /// by index.
    pub by_rule: Vec<(u16, u32)>,
}

/// Follows the expert rules of `rules` (their [`friq_core::rule::Provenance::Expert`] rules)
/// from `start` with the profile's plant and quantizer, as eq. (9) does, until a state lies on
/// no expert rule, the goal or the step limit.
///
/// # Errors
/// As [`initial_agent`], [`plant`] and [`quantizer`]; [`HostError::Core`] for a start the
/// plant refuses.
pub fn obedience(
    profile: &Profile,
    rules: &[RuleRow],
    start: &[f64],
) -> Result<Obedience, HostError> {
    match profile.antecedents() {
        3 => obedience_d::<3>(profile, rules, start),
        5 => obedience_d::<5>(profile, rules, start),
        n => Err(profile.invalid(
            "state",
            format!("{} state dimensions are not supported by this build", n - 1),
        )),
    }
}

fn obedience_d<const D: usize>(
    profile: &Profile,
    rules: &[RuleRow],
    start: &[f64],
) -> Result<Obedience, HostError> {
    let options = TrainOptions {
        initial: Some(rules.to_vec()),
        ..TrainOptions::default()
    };
    let agent = initial_agent::<D>(profile, &options)?;
    let quantizer = quantizer(profile)?;
    let mut plant = plant(profile)?;
    let core = |what: &str, e| HostError::core(what.to_string(), e);
    plant.reset(start).map_err(|e| core("start state", e))?;
    let mut seen = Obedience {
        decided: 0,
        success: false,
        trapped: false,
        by_rule: Vec::new(),
    };
    let mut state = vec![0.0; D - 1];
    while seen.decided < profile.run.max_steps {
        quantizer
            .quantize(plant.state(), &mut state)
            .map_err(|e| core("quantizing", e))?;
        let Some(choice) = expert_action(&agent.space, &agent.rules, &state)
            .map_err(|e| core("expert action", e))?
        else {
            return Ok(seen);
        };
        seen.decided += 1;
        match seen.by_rule.iter_mut().find(|(k, _)| *k == choice.expert) {
            Some((_, n)) => *n += 1,
            None => seen.by_rule.push((choice.expert, 1)),
        }
        let action = agent
            .space
            .action(choice.action)
            .map_err(|e| core("action", e))?;
        let t = plant.step(action);
        if t.done {
            seen.success = t.success;
            break;
        }
    }
    seen.by_rule.sort_unstable();
    seen.trapped = !seen.success;
    Ok(seen)
}
