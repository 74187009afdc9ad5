//! A model's training space rebuilt on the host: its universes generated in full in the
//! model's scalar type, its actions and rules, as the controller's before the compact storage.
//! FIVE over it evaluates at any state of the universes, quantized or not (the device controller
//! only at quantized observations); its rule base locates each rule as the controller does.

use super::loaded::{universe_in, DimFile, HostController, MODEL_RULE_CAPACITY};
use super::model_error;
use crate::error::HostError;
use crate::UNIVERSE_CAPACITY;
use friq_core::five::Five;
use friq_core::model::{Item, ModelScalar};
use friq_core::rulebase::RuleBase;
use friq_core::space::Space;
use friq_core::Error;

/// A model's space and rule base at the host's capacities (boxed: they are large).
pub struct TrainingView<S, const D: usize> {
    /// The universes, actions and Shepard weighting.
    pub space: Box<Space<S, D, UNIVERSE_CAPACITY>>,
    /// The rules, located in `space`.
    pub rules: Box<RuleBase<S, D, MODEL_RULE_CAPACITY>>,
    /// The controller that loaded the file.
    pub controller: Box<HostController<S, D>>,
}

impl<S: ModelScalar, const D: usize> TrainingView<S, D> {
    /// `Q(s, a)` of every action at the state `state` (`D − 1` values, not quantized).
    ///
    /// # Errors
    /// As [`Five::action_values`].
    pub fn action_values(&self, state: &[S], out: &mut [S]) -> Result<(), Error> {
        Five::new(&self.space, &self.rules).action_values(state, out)
    }
}

/// Loads `bytes` as a `D`-antecedent model of scalar type `S` and rebuilds its training space.
///
/// # Errors
/// [`HostError::Model`] naming `origin` for a file that does not load, or a universe the host's
/// capacity does not hold.
pub fn training_view<S: ModelScalar, const D: usize>(
    bytes: &[u8],
    origin: &str,
) -> Result<TrainingView<S, D>, HostError> {
    let mut controller: Box<HostController<S, D>> = Box::default();
    let mut dims: Vec<DimFile> = Vec::new();
    let info = controller
        .load_with(bytes, &mut |item| {
            if let Item::Name { .. } = item {
                dims.push(DimFile::default());
            }
            if let (Some(d), Item::Universe { points, step, .. }) = (dims.last_mut(), item) {
                d.universe_points = points;
                d.universe_step = step;
            }
            if let (Some(d), Item::Scaling { point, .. }) = (dims.last_mut(), item) {
                d.scaling.push(point);
            }
        })
        .map_err(|e| model_error(origin, e))?;
    let mut space: Box<Space<S, D, UNIVERSE_CAPACITY>> = Box::new(Space::placeholder());
    let actions = controller.actions().to_vec();
    space
        .rebuild(
            |k, u| {
                let d = dims.get(k).ok_or(Error::WrongDimensionCount {
                    expected: D as u8,
                    found: dims.len().min(255) as u8,
                })?;
                *u = universe_in(d, k)?;
                Ok(())
            },
            &actions,
            info.shepard,
        )
        .map_err(|e| model_error(origin, e))?;
    let mut rules: Box<RuleBase<S, D, MODEL_RULE_CAPACITY>> = Box::default();
    for (i, rule) in controller.rules().iter().enumerate() {
        rules
            .push_dont_care(&space, rule, controller.rules().dont_care(i))
            .map_err(|e| model_error(origin, e))?;
    }
    Ok(TrainingView {
        space,
        rules,
        controller,
    })
}
