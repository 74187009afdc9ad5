//! Greedy closed-loop episodes of a loaded model on the plant it records (or one given), with
//! the observations handed to the controller in its scalar type, as a device's sensor gives them.

use super::loaded::{with_controller, HostController, LoadedModel};
use super::usage::Usage;
use crate::config::TrigSource;
use crate::error::HostError;
use crate::setup::Plant;
use friq_core::env::acrobot::Acrobot;
use friq_core::env::cartpole::CartPole;
use friq_core::env::gym_mountain_car::GymMountainCar;
use friq_core::env::mountain_car::MountainCar;
use friq_core::env::{Environment, LibmTrig};
use friq_core::model::{Decision, ModelScalar, PlantSpec};
use friq_core::Error;
use std::collections::HashMap;

/// A greedy closed-loop episode of a model.
#[derive(Clone, Debug, PartialEq)]
pub struct GreedyRun {
    /// Decisions taken.
    pub steps: u32,
    /// Goal reached.
    pub success: bool,
    /// The plant ended the episode (at the goal, or failing), before the step limit.
    pub ended: bool,
    /// Total reward.
    pub total_reward: f64,
    /// The chosen action indices, in order.
    pub actions: Vec<u16>,
}

impl GreedyRun {
    /// `goal`, `failure` (the plant ended the episode otherwise) or `timeout` (the step limit).
    pub fn outcome(&self) -> &'static str {
        match (self.success, self.ended) {
            (true, _) => "goal",
            (false, true) => "failure",
            (false, false) => "timeout",
        }
    }
}

/// FNV-1a (32 bit) of the action sequence, one byte per action index: the checksum the firmware
/// prints.
pub fn action_checksum(actions: &[u16]) -> u32 {
    let mut h: u32 = 0x811c_9dc5;
    for &a in actions {
        h ^= u32::from(a as u8);
        h = h.wrapping_mul(0x0100_0193);
    }
    h
}

/// The plant of a model's record with the given `sin`/`cos`.
///
/// # Errors
/// [`HostError::Usage`] for an external plant (the host cannot simulate it) and
/// [`HostError::Core`] for constants the plant refuses.
pub fn plant(spec: &PlantSpec, trig: TrigSource) -> Result<Plant, HostError> {
    let std = trig == TrigSource::Std;
    let refused = |e: Error| HostError::core(format!("building the model's {}", spec.name()), e);
    Ok(match *spec {
        PlantSpec::External => {
            return Err(HostError::Usage(
                "the model's plant is external: friq cannot simulate it".into(),
            ))
        }
        PlantSpec::MountainCar(p) if std => Plant::MountainCarStd(MountainCar::new(p)),
        PlantSpec::MountainCar(p) => Plant::MountainCarLibm(MountainCar::<LibmTrig>::new(p)),
        PlantSpec::CartPole(p) if std => Plant::CartPoleStd(CartPole::new(p).map_err(refused)?),
        PlantSpec::CartPole(p) => Plant::CartPoleLibm(CartPole::new(p).map_err(refused)?),
        PlantSpec::Acrobot(p) if std => Plant::AcrobotStd(Acrobot::new(p).map_err(refused)?),
        PlantSpec::Acrobot(p) => Plant::AcrobotLibm(Acrobot::new(p).map_err(refused)?),
        PlantSpec::GymMountainCar(p) if std => Plant::GymMountainCarStd(GymMountainCar::new(p)),
        PlantSpec::GymMountainCar(p) => Plant::GymMountainCarLibm(GymMountainCar::new(p)),
    })
}

/// One greedy episode of `c` on `env`, each decision also tallied into `usage` if given.
fn run_with<S: ModelScalar, const D: usize>(
    c: &HostController<S, D>,
    env: &mut Plant,
    start: &[f64],
    max_steps: u32,
    mut usage: Option<&mut Usage>,
) -> Result<GreedyRun, Error> {
    env.reset(start)?;
    let mut run = GreedyRun {
        steps: 0,
        success: false,
        ended: false,
        total_reward: 0.0,
        actions: Vec::new(),
    };
    // A decision depends on the quantized state alone, and an episode visits few of them.
    let mut decided: HashMap<[u16; D], Decision<S>> = HashMap::new();
    while run.steps < max_steps {
        // The observation as a device's sensor gives it, in the controller's scalar type.
        let observation: Vec<S> = env.state().iter().map(|&x| S::from_f64(x)).collect();
        let cell = c.locate(&observation)?.index;
        let decision = match decided.get(&cell) {
            Some(&known) => known,
            None => {
                let decision = c.decide(&observation)?;
                decided.insert(cell, decision);
                decision
            }
        };
        run.actions.push(decision.action as u16);
        if let Some(u) = usage.as_deref_mut() {
            u.tally(c, &observation, decision.action)?;
        }
        let t = env.step(decision.value.to_f64());
        run.steps += 1;
        run.total_reward += t.reward;
        if t.done {
            run.success = t.success;
            run.ended = true;
            break;
        }
    }
    Ok(run)
}

impl LoadedModel {
    /// Runs one greedy episode of `plant` (converted to a [`PlantSpec`]: mountain-car, cart-pole
    /// or acrobot constants) from the raw state `start` with the given `sin`/`cos`.
    ///
    /// # Errors
    /// As [`plant`]; [`HostError::Core`] if the start or a decision fails.
    pub fn run(
        &self,
        plant_spec: impl Into<PlantSpec>,
        trig: TrigSource,
        start: &[f64],
        max_steps: u32,
    ) -> Result<GreedyRun, HostError> {
        self.run_tallied(plant_spec, trig, start, max_steps, None)
    }

    /// [`LoadedModel::run`], each decision also tallied into `usage` (sized to the rule base by
    /// [`Usage::new`]) if given.
    ///
    /// # Errors
    /// As [`LoadedModel::run`].
    pub fn run_tallied(
        &self,
        plant_spec: impl Into<PlantSpec>,
        trig: TrigSource,
        start: &[f64],
        max_steps: u32,
        usage: Option<&mut Usage>,
    ) -> Result<GreedyRun, HostError> {
        let mut env = plant(&plant_spec.into(), trig)?;
        let r =
            with_controller!(&self.controller, c => run_with(c, &mut env, start, max_steps, usage));
        r.map_err(|e| HostError::core(format!("running the model from {start:?}"), e))
    }

    /// [`LoadedModel::run`] of the plant, start and step limit the model records.
    ///
    /// # Errors
    /// [`HostError::Usage`] for a version-1 model (which records none), else as
    /// [`LoadedModel::run`].
    pub fn run_recorded(
        &self,
        trig: TrigSource,
        start: Option<&[f64]>,
    ) -> Result<GreedyRun, HostError> {
        let r = self.info.recorded.ok_or_else(|| {
            HostError::Usage("the model (format version 1) records no plant".into())
        })?;
        self.run(r.plant, trig, start.unwrap_or(r.start()), r.max_steps)
    }
}
