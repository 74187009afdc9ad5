//! The fixed-capacity [`Controller`] that loads a model file and decides.

use super::decode::{decode, Item, ModelInfo, Parts};
use super::quantize::Levels;
use super::wire::ModelScalar;
use crate::error::Error;
use crate::five::{Five, Query};
use crate::rulebase::RuleBase;
use crate::space::{Located, Space};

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

/// A deployed FRIQ controller, sized to its model: per state dimension the quantization levels
/// (each with its universe index and VE value), the actions with theirs, the Shepard weighting
/// and the rule base. Capacities are in the type: `D` antecedents, `N` rules (a power of two),
/// `P` quantization levels per dimension, actions and scaling points of a dimension. The
/// universes are not stored: the load streams them. It never allocates; `const fn new` lets it
/// live in a static.
#[derive(Clone)]
pub struct Controller<S, const D: usize, const N: usize, const P: usize> {
    // The actions, their indices and VE values and the Shepard weighting, which FIVE reads at a
    // located query; its universes stay unbuilt.
    space: Space<S, D, P>,
    loaded: bool,
    rules: RuleBase<S, D, N>,
    levels: [Levels<S, P>; D],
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
            levels: core::array::from_fn(|_| Levels::empty()),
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
            levels: [const { Levels::new() }; D],
        }
    }

    /// Loads a model file, replacing what the controller held. On error the controller is
    /// left empty.
    ///
    /// # Errors
    /// [`Error::Model`] with every [`ModelError`](super::ModelError) of
    /// [`frame`](super::frame), then `WrongScalarKind`, `WrongDimensions`, `TooManyRules`,
    /// `TooManyPoints` (scaling points, grid points, quantization levels or actions beyond `P`)
    /// and `Malformed`; for what a profile's checks ([`crate::check`]) would refuse, `Refused`
    /// (the Shepard power, a universe's size or width, a plant or quantizer constant) and `List`
    /// (scaling points, a grid, the actions, the names, the start state); for the format's own,
    /// `List` (a universe or vague environment not strictly increasing in `S`), `ValueOutOfRange`
    /// (a universe wider than `S` holds, a quantization level no value of `S` reaches),
    /// `NotAnAction` and `NoRules`; the core's own error for a value it refuses (a universe, a
    /// grid, an action, a rule, a level outside its universe), as building them directly would
    /// give.
    pub fn load(&mut self, bytes: &[u8]) -> Result<ModelInfo, Error> {
        self.load_with(bytes, &mut |_| {})
    }

    /// [`Controller::load`], handing every name, term, universe, scaling point and grid point
    /// to `item` (see [`Item`]).
    ///
    /// # Errors
    /// As [`Controller::load`].
    pub fn load_with<'a>(
        &mut self,
        bytes: &'a [u8],
        item: &mut dyn FnMut(Item<'a>),
    ) -> Result<ModelInfo, Error> {
        self.loaded = false;
        self.clear();
        let parts = Parts {
            space: &mut self.space,
            rules: &mut self.rules,
            levels: &mut self.levels,
        };
        let result = decode(bytes, parts, item);
        self.loaded = result.is_ok();
        if result.is_err() {
            self.clear();
        }
        result
    }

    fn clear(&mut self) {
        self.rules.clear();
        self.levels.iter_mut().for_each(Levels::clear);
    }

    /// `true` once a model is loaded.
    pub fn is_loaded(&self) -> bool {
        self.loaded
    }

    /// The rule base of the loaded model.
    pub fn rules(&self) -> &RuleBase<S, D, N> {
        &self.rules
    }

    /// FIVE over the loaded model, for queries located by [`Controller::locate`] with the action
    /// slot set (from [`Controller::action_indices`] and [`Controller::action_ves`]): the
    /// controller's space has no universes, so a raw query gives [`Error::OutsideUniverse`].
    ///
    /// ```
    /// use friq_core::five::{Query, Weighting};
    /// use friq_core::model::Controller;
    ///
    /// # fn main() -> Result<(), friq_core::Error> {
    /// let bytes = include_bytes!("../../../fixtures/models/reference-f32.friq");
    /// let mut controller: Controller<f32, 3, 128, 10> = Controller::new();
    /// controller.load(bytes)?;
    /// let mut query = controller.locate(&[-0.5, 0.0])?;
    /// query.index[2] = controller.action_indices()[0];
    /// query.ve[2] = controller.action_ves()[0];
    /// let mut w = [0.0f32; 128];
    /// match controller.five().weights(Query::Located(&query), &mut w)? {
    ///     Weighting::Hit(rule) => assert!(rule < controller.rules().len()),
    ///     Weighting::Spread => assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-4),
    /// }
    /// # Ok(())
    /// # }
    /// ```
    pub fn five(&self) -> Five<'_, S, D, N, P> {
        Five::new(&self.space, &self.rules)
    }

    /// The action values of the loaded model (empty before a load).
    pub fn actions(&self) -> &[S] {
        if self.loaded {
            self.space.actions()
        } else {
            &[]
        }
    }

    /// The universe index of each action.
    pub fn action_indices(&self) -> &[u16] {
        if self.loaded {
            self.space.action_indices()
        } else {
            &[]
        }
    }

    /// The VE value of each action in the action universe.
    pub fn action_ves(&self) -> &[S] {
        if self.loaded {
            self.space.action_ves()
        } else {
            &[]
        }
    }

    /// The quantization levels of state dimension `k` in `S`, ascending: every state an
    /// observation can be quantized to has its coordinates among them (empty for another `k`).
    pub fn levels(&self, k: usize) -> &[S] {
        match self.levels.get(k) {
            Some(l) if k + 1 < D => l.values(),
            _ => &[],
        }
    }

    /// Quantizes an observation given in `S` as training quantizes its `f64` value, in `S`
    /// alone: the state [`Controller::decide`] evaluates (its action slot zero).
    ///
    /// # Errors
    /// [`Error::EmptyRuleBase`] before a model is loaded, [`Error::WrongDimensionCount`],
    /// [`Error::NotFinite`].
    pub fn quantize(&self, observation: &[S]) -> Result<[S; D], Error> {
        let mut state = [S::ZERO; D];
        self.each_level(observation, |k, w, l| {
            if let Some(slot) = state.get_mut(k) {
                *slot = l.at(w).0;
            }
        })?;
        Ok(state)
    }

    /// The quantized observation located: each state dimension's universe index and VE value
    /// (the action slot left at index 0, VE 0), the query [`Controller::decide`] evaluates.
    ///
    /// # Errors
    /// As [`Controller::quantize`].
    pub fn locate(&self, observation: &[S]) -> Result<Located<S, D>, Error> {
        let mut located = Located {
            index: [0u16; D],
            ve: [S::ZERO; D],
        };
        self.each_level(observation, |k, w, l| {
            let (_, i, v) = l.at(w);
            if let (Some(slot), Some(e)) = (located.index.get_mut(k), located.ve.get_mut(k)) {
                (*slot, *e) = (i, v);
            }
        })?;
        Ok(located)
    }

    /// [`Controller::locate`] of an `f64` observation, quantized as training quantizes it.
    ///
    /// # Errors
    /// As [`Controller::quantize`].
    pub fn locate_f64(&self, observation: &[f64]) -> Result<Located<S, D>, Error> {
        self.check(observation.len())?;
        let mut located = Located {
            index: [0u16; D],
            ve: [S::ZERO; D],
        };
        for (k, ((&x, l), (slot, e))) in observation
            .iter()
            .zip(&self.levels)
            .zip(located.index.iter_mut().zip(located.ve.iter_mut()))
            .enumerate()
        {
            if !x.is_finite() {
                return Err(Error::NotFinite {
                    dim: k as u8,
                    value: x,
                });
            }
            let (_, i, v) = l.at(l.level_f64(x));
            (*slot, *e) = (i, v);
        }
        Ok(located)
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
    /// let mut controller: Controller<f32, 3, 128, 10> = Controller::new();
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
        let located = self.locate(observation)?;
        self.decide_at(&located)
    }

    /// [`Controller::decide`] at an `f64` observation, quantized as in training
    /// ([`crate::env::ObservationGrid::quantize`] or the cart-pole quantizer).
    ///
    /// # Errors
    /// As [`Controller::decide`].
    pub fn decide_f64(&self, observation: &[f64]) -> Result<Decision<S>, Error> {
        let located = self.locate_f64(observation)?;
        self.decide_at(&located)
    }

    /// A loaded model and an observation of `D − 1` values.
    fn check(&self, len: usize) -> Result<(), Error> {
        if !self.loaded {
            return Err(Error::EmptyRuleBase);
        }
        if len + 1 != D {
            return Err(Error::WrongDimensionCount {
                expected: (D - 1) as u8,
                found: len.min(255) as u8,
            });
        }
        Ok(())
    }

    /// `f(k, level, levels)` for each value of the observation, once checked.
    #[inline]
    fn each_level(
        &self,
        observation: &[S],
        mut f: impl FnMut(usize, usize, &Levels<S, P>),
    ) -> Result<(), Error> {
        self.check(observation.len())?;
        for (k, (&x, l)) in observation.iter().zip(&self.levels).enumerate() {
            if !x.is_finite() {
                return Err(Error::NotFinite {
                    dim: k as u8,
                    value: x.to_f64(),
                });
            }
            f(k, l.level(x), l);
        }
        Ok(())
    }

    /// FIVE's greedy action at a located state of the loaded model, with its action value.
    fn decide_at(&self, located: &Located<S, D>) -> Result<Decision<S>, Error> {
        let space = &self.space;
        let greedy = Five::new(space, &self.rules).best_action(Query::Located(located))?;
        // The argmax is an index into the (non-empty) action set: the fallback is never taken.
        let value = space.actions().get(greedy.action).copied();
        Ok(Decision {
            action: greedy.action,
            value: value.unwrap_or(S::ZERO),
            q: greedy.value,
        })
    }
}
