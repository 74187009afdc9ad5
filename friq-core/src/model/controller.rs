//! The fixed-capacity [`Controller`] that loads a model file and decides.

use super::decode::{decode, ModelInfo, Parts, Text};
use super::error::ModelError;
use super::wire::ModelScalar;
use crate::env::{Environment, ObservationGrid};
use crate::error::Error;
use crate::five::{self, Greedy};
use crate::rulebase::RuleBase;
use crate::space::Space;
use heapless::Vec;

/// The outcome of a greedy closed-loop episode of a [`Controller`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeOutcome {
    /// Decisions (plant steps) taken.
    pub steps: u32,
    /// The plant reported success (goal reached).
    pub success: bool,
    /// Sum of the rewards.
    pub total_reward: f64,
}

/// A deployed FRIQ controller: the space, the rule base and the observation grids of a model,
/// with capacities in the type (`D` antecedents, `N` rules — a power of two, `P` points per
/// universe, grid and action set). It never allocates; `const fn new` lets it live in a static.
#[derive(Clone)]
pub struct Controller<S, const D: usize, const N: usize, const P: usize> {
    // The loaded model's space, rebuilt in place by every load (built elsewhere and moved in,
    // it would put its whole capacity on the stack); meaningful only while `loaded`.
    space: Space<S, D, P>,
    loaded: bool,
    rules: RuleBase<S, D, N>,
    grids: Vec<ObservationGrid<P>, D>,
}

impl<S: ModelScalar, const D: usize, const N: usize, const P: usize> Default
    for Controller<S, D, N, P>
{
    /// The same empty controller as [`Controller::new`], built at run time writing only the
    /// lengths, so that `Box::default()` builds it in its allocation and touches none of the
    /// capacity (`new()`'s value is a constant that the compiler copies whole, through the
    /// stack). Prefer it over `new` outside `const` contexts.
    fn default() -> Self {
        Self {
            space: Space::unbuilt_at_run_time(),
            loaded: false,
            rules: RuleBase::default(),
            grids: crate::rulebase::empty(),
        }
    }
}

impl<S: ModelScalar, const D: usize, const N: usize, const P: usize> Controller<S, D, N, P> {
    /// An empty controller (every decision fails with [`Error::EmptyRuleBase`] until a model
    /// is loaded), `const` so that it can live in a static. At run time prefer
    /// [`Controller::default`], which writes only the lengths.
    pub const fn new() -> Self {
        Self {
            space: Space::unbuilt(),
            loaded: false,
            rules: RuleBase::new(),
            grids: Vec::new(),
        }
    }

    /// Loads a model file, replacing what the controller held. On error the controller is
    /// left empty.
    ///
    /// # Errors
    /// Every [`ModelError`] of [`frame`], then [`ModelError::WrongScalarKind`],
    /// [`ModelError::WrongDimensions`], [`ModelError::TooManyRules`],
    /// [`ModelError::TooManyPoints`], [`ModelError::Malformed`], [`ModelError::Invalid`].
    pub fn load(&mut self, bytes: &[u8]) -> Result<ModelInfo, ModelError> {
        self.load_with(bytes, &mut |_| {})
    }

    /// [`Controller::load`], handing every dimension name and linguistic term to `text`.
    ///
    /// # Errors
    /// As [`Controller::load`].
    pub fn load_with<'a>(
        &mut self,
        bytes: &'a [u8],
        text: &mut dyn FnMut(Text<'a>),
    ) -> Result<ModelInfo, ModelError> {
        self.loaded = false;
        self.rules.clear();
        self.grids.clear();
        let parts = Parts {
            space: &mut self.space,
            rules: &mut self.rules,
            grids: &mut self.grids,
        };
        let result = decode(bytes, parts, text);
        self.loaded = result.is_ok();
        if result.is_err() {
            self.rules.clear();
            self.grids.clear();
        }
        result
    }

    /// `true` once a model is loaded.
    pub fn is_loaded(&self) -> bool {
        self.loaded
    }

    /// The space of the loaded model.
    pub fn space(&self) -> Option<&Space<S, D, P>> {
        self.loaded.then_some(&self.space)
    }

    /// The rule base of the loaded model.
    pub fn rules(&self) -> &RuleBase<S, D, N> {
        &self.rules
    }

    /// The observation grids, one per state dimension.
    pub fn grids(&self) -> &[ObservationGrid<P>] {
        &self.grids
    }

    /// Quantizes a raw observation as training did (in `f64`, [`ObservationGrid::quantize`]) and
    /// converts it to `S`.
    ///
    /// # Errors
    /// [`Error::EmptyRuleBase`] before a model is loaded, [`Error::WrongDimensionCount`],
    /// [`Error::NotFinite`].
    pub fn quantize(&self, observation: &[f64]) -> Result<[S; D], Error> {
        if !self.loaded {
            return Err(Error::EmptyRuleBase);
        }
        if observation.len() + 1 != D || self.grids.len() + 1 != D {
            return Err(Error::WrongDimensionCount {
                expected: (D - 1) as u8,
                found: observation.len().min(255) as u8,
            });
        }
        let mut state = [S::ZERO; D];
        for (k, ((slot, g), &x)) in state
            .iter_mut()
            .zip(self.grids.iter())
            .zip(observation)
            .enumerate()
        {
            *slot = S::from_f64(g.quantize(x, k as u8)?);
        }
        Ok(state)
    }

    /// The greedy action for a raw observation: quantized as in training, then FIVE's argmax
    /// (ties to the lowest action index).
    ///
    /// # Errors
    /// As [`Controller::quantize`] and [`five::best_action`] (a quantized state outside a
    /// universe gives [`Error::OutsideUniverse`]).
    pub fn best_action(&self, observation: &[f64]) -> Result<Greedy<S>, Error> {
        let state = self.quantize(observation)?;
        self.best_action_state(state.get(..D - 1).unwrap_or(&[]))
    }

    /// The greedy action at an already quantized (or any in-universe) state, without
    /// quantization.
    ///
    /// # Errors
    /// As [`five::best_action`]; [`Error::EmptyRuleBase`] before a model is loaded.
    pub fn best_action_state(&self, state: &[S]) -> Result<Greedy<S>, Error> {
        let space = self.space().ok_or(Error::EmptyRuleBase)?;
        five::best_action(space, &self.rules, state)
    }

    /// `Q(s, a)` of every action at a state (no quantization), into `out`.
    ///
    /// # Errors
    /// As [`five::action_values`]; [`Error::EmptyRuleBase`] before a model is loaded.
    pub fn action_values_state(&self, state: &[S], out: &mut [S]) -> Result<(), Error> {
        let space = self.space().ok_or(Error::EmptyRuleBase)?;
        five::action_values(space, &self.rules, state, out)
    }

    /// The value of action `a` as the plant takes it.
    ///
    /// # Errors
    /// [`Error::NoSuchAction`]; [`Error::EmptyRuleBase`] before a model is loaded.
    pub fn action_value(&self, a: usize) -> Result<f64, Error> {
        let space = self.space().ok_or(Error::EmptyRuleBase)?;
        Ok(space.action(a)?.to_f64())
    }

    /// Runs the plant greedily from the raw state `start` for at most `max_steps` decisions:
    /// every decision is [`Controller::best_action`] of the plant's current state (the start
    /// included), and `on_decision` sees each chosen action index. No learning.
    ///
    /// # Errors
    /// Any error of the plant or of [`Controller::best_action`].
    pub fn run_episode<E: Environment>(
        &self,
        env: &mut E,
        start: &[f64],
        max_steps: u32,
        on_decision: &mut dyn FnMut(usize),
    ) -> Result<EpisodeOutcome, Error> {
        env.reset(start)?;
        let mut out = EpisodeOutcome {
            steps: 0,
            success: false,
            total_reward: 0.0,
        };
        while out.steps < max_steps {
            let g = self.best_action(env.state())?;
            on_decision(g.action);
            let t = env.step(self.action_value(g.action)?);
            out.steps += 1;
            out.total_reward += t.reward;
            if t.done {
                out.success = t.success;
                break;
            }
        }
        Ok(out)
    }
}
