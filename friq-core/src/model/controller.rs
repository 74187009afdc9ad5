//! The fixed-capacity [`Controller`] that loads a model file and decides.

use super::decode::{decode, ModelInfo, Parts, Text};
use super::quantize::ScalarGrid;
use super::wire::ModelScalar;
use crate::env::ObservationGrid;
use crate::error::Error;
use crate::five::Five;
use crate::rulebase::RuleBase;
use crate::scalar::ScalarKind;
use crate::space::Space;
use heapless::Vec;

/// A greedy decision (paper eq. (7)): the best action at the quantized observation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decision<S> {
    /// Index of the action (the lowest index among equal maxima).
    pub action: usize,
    /// Its value as the plant takes it (the model's action value).
    pub value: S,
    /// Its Q value, `max_a Q(s, a)`.
    pub q: S,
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
    // The grids in `S`, for observations in `S`.
    scalar_grids: Vec<ScalarGrid<S, P>, D>,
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
            scalar_grids: crate::rulebase::empty(),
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
            scalar_grids: Vec::new(),
        }
    }

    /// Loads a model file, replacing what the controller held. On error the controller is
    /// left empty.
    ///
    /// # Errors
    /// [`Error::Model`] with every [`ModelError`](super::ModelError) of
    /// [`frame`](super::frame), then `WrongScalarKind`, `WrongDimensions`, `TooManyRules`,
    /// `TooManyPoints` and `Malformed`; for what a profile's checks ([`crate::check`]) would
    /// refuse, `Refused` (the Shepard power, a universe's size or width) and `List` (scaling
    /// points, a grid, the actions, the names); for the format's own, `List` (a universe or vague
    /// environment not strictly increasing in `S`), `ValueOutOfRange` (a universe wider than `S`
    /// holds), `NotAnAction` and `NoRules`; the core's own error for a value it refuses (a
    /// universe, a grid, an action, a rule), as building them directly would give.
    pub fn load(&mut self, bytes: &[u8]) -> Result<ModelInfo, Error> {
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
    ) -> Result<ModelInfo, Error> {
        self.loaded = false;
        self.rules.clear();
        self.grids.clear();
        self.scalar_grids.clear();
        let parts = Parts {
            space: &mut self.space,
            rules: &mut self.rules,
            grids: &mut self.grids,
        };
        let result = decode(bytes, parts, text).and_then(|info| {
            self.build_scalar_grids()?;
            Ok(info)
        });
        self.loaded = result.is_ok();
        if result.is_err() {
            self.rules.clear();
            self.grids.clear();
            self.scalar_grids.clear();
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

    /// Quantizes an observation given in `S` as training quantizes its `f64` value, in `S`
    /// alone: the state [`Controller::decide`] evaluates (its action slot zero).
    ///
    /// # Errors
    /// [`Error::EmptyRuleBase`] before a model is loaded, [`Error::WrongDimensionCount`],
    /// [`Error::NotFinite`].
    pub fn quantize(&self, observation: &[S]) -> Result<[S; D], Error> {
        let mut state = [S::ZERO; D];
        let slots = self.state_slots(&mut state, observation.len())?;
        for (k, ((slot, &x), grid)) in slots
            .iter_mut()
            .zip(observation)
            .zip(self.scalar_grids.iter())
            .enumerate()
        {
            if !x.is_finite() {
                return Err(Error::NotFinite {
                    dim: k as u8,
                    value: x.to_f64(),
                });
            }
            *slot = grid.quantize(x);
        }
        Ok(state)
    }

    /// The greedy decision at an observation given in `S`: quantized in `S` exactly as training
    /// quantizes its `f64` value (so `decide(x)` is `decide_f64(x.to_f64())`), then FIVE's
    /// `argmax_a Q(s, a)`.
    ///
    /// ```
    /// use friq_core::model::Controller;
    ///
    /// # fn main() -> Result<(), friq_core::Error> {
    /// // The reference run's rule base, exported for f32 (`friq train --model-out --scalar f32`).
    /// let bytes = include_bytes!("../../../fixtures/models/reference-f32.friq");
    /// let mut controller: Controller<f32, 3, 128, 48> = Controller::new();
    /// controller.load(bytes)?;
    /// let decision = controller.decide(&[-0.5, 0.0])?;
    /// assert!(decision.action < 3);
    /// assert_eq!(decision, controller.decide_f64(&[-0.5, 0.0])?);
    /// # Ok(())
    /// # }
    /// ```
    ///
    /// # Errors
    /// As [`Controller::quantize`] and [`Five::best_action`].
    pub fn decide(&self, observation: &[S]) -> Result<Decision<S>, Error> {
        let state = self.quantize(observation)?;
        self.decide_at(&state)
    }

    /// [`Controller::decide`] at an `f64` observation, quantized in `f64` as in training
    /// ([`ObservationGrid::quantize`]).
    ///
    /// # Errors
    /// As [`Controller::decide`].
    pub fn decide_f64(&self, observation: &[f64]) -> Result<Decision<S>, Error> {
        if S::KIND == ScalarKind::F64 {
            // `S` is `f64`: its bounds quantize every `f64` exactly as training does, without
            // the division.
            let mut same = [S::ZERO; D];
            for (slot, &x) in self
                .state_slots(&mut same, observation.len())?
                .iter_mut()
                .zip(observation)
            {
                *slot = S::from_f64(x);
            }
            return self.decide(same.get(..observation.len()).unwrap_or(&[]));
        }
        let mut state = [S::ZERO; D];
        let slots = self.state_slots(&mut state, observation.len())?;
        for (k, ((slot, &x), grid)) in slots
            .iter_mut()
            .zip(observation)
            .zip(self.grids.iter())
            .enumerate()
        {
            *slot = S::from_f64(grid.quantize(x, k as u8)?);
        }
        self.decide_at(&state)
    }

    /// `Q(s, a)` of every action at a state (`D − 1` values, not quantized), into `out`.
    ///
    /// # Errors
    /// As [`Five::action_values`]; [`Error::EmptyRuleBase`] before a model is loaded.
    pub fn action_values(&self, state: &[S], out: &mut [S]) -> Result<(), Error> {
        let space = self.space().ok_or(Error::EmptyRuleBase)?;
        Five::new(space, &self.rules).action_values(state, out)
    }

    /// The state slots of `state` for an observation of `len` values, once a model is loaded.
    fn state_slots<'s>(&self, state: &'s mut [S; D], len: usize) -> Result<&'s mut [S], Error> {
        if !self.loaded {
            return Err(Error::EmptyRuleBase);
        }
        if len + 1 != D {
            return Err(Error::WrongDimensionCount {
                expected: (D - 1) as u8,
                found: len.min(255) as u8,
            });
        }
        Ok(state.get_mut(..len).unwrap_or(&mut []))
    }

    /// FIVE's greedy action at a quantized state (of a loaded model: `state_slots` checked),
    /// with its action value.
    fn decide_at(&self, state: &[S; D]) -> Result<Decision<S>, Error> {
        let space = &self.space;
        let greedy =
            Five::new(space, &self.rules).best_action(state.get(..D - 1).unwrap_or(&[]))?;
        // The argmax is an index into the (non-empty) action set: the fallback is never taken.
        let value = space.actions().get(greedy.action).copied();
        Ok(Decision {
            action: greedy.action,
            value: value.unwrap_or(S::ZERO),
            q: greedy.value,
        })
    }

    /// The grids in `S`, after a successful decode.
    fn build_scalar_grids(&mut self) -> Result<(), Error> {
        for (k, grid) in self.grids.iter().enumerate() {
            self.scalar_grids
                .push(ScalarGrid::new())
                .map_err(|_| Error::CapacityExceeded { capacity: D as u32 })?;
            if let Some(g) = self.scalar_grids.last_mut() {
                g.rebuild(grid, k as u8)?;
            }
        }
        Ok(())
    }
}
