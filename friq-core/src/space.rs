//! The antecedent space: one universe per state dimension plus the action universe, the action
//! set, and the Shepard weighting that turns scaled distances into weights.

use crate::error::{Error, Result};
use crate::scalar::Scalar;
use crate::universe::Universe;
use heapless::Vec;

/// How the Shepard power `d^λ` is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PowerMode {
    /// Left-to-right product `d·d·…·d`. Same episodes and rules as the reference; Q values within
    /// a few 1e-13 relative.
    #[default]
    Multiplied,
    /// Bit-exact emulation of the reference's x87 extended-precision power for `f64`
    /// ([`crate::scalar::pow_x87`]); the plain product for other types.
    Exact,
}

/// Shepard interpolation parameters: weights are `1 / d^power`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shepard {
    /// λ, the Shepard power. The paper and FRIRL use the number of antecedents. `0` gives equal
    /// weights (the arithmetic mean of all consequents off exact hits).
    pub power: u32,
    /// How `d^λ` is evaluated.
    pub mode: PowerMode,
}

/// A query located in the space: universe index and VE value per antecedent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Located<S, const D: usize> {
    /// Universe index per dimension.
    pub index: [u16; D],
    /// `VE[index]` per dimension.
    pub ve: [S; D],
}

/// `D` antecedent universes (states first, action last), the action values and the Shepard weighting.
///
/// `P` is the capacity of a universe (and so of the action set, whose values must be distinct
/// universe points to be told apart).
#[derive(Clone, Debug)]
pub struct Space<S, const D: usize, const P: usize> {
    universes: [Universe<S, P>; D],
    actions: Vec<S, P>,
    action_index: Vec<u16, P>,
    action_ve: Vec<S, P>,
    shepard: Shepard,
}

impl<S: Scalar, const D: usize, const P: usize> Space<S, D, P> {
    /// Builds the space. `D` counts the action, so there are `D − 1` state dimensions.
    ///
    /// # Errors
    /// [`Error::InvalidActions`] for an empty action set or `D < 1`; an action value outside the
    /// action universe gives [`Error::OutsideUniverse`] or [`Error::NotFinite`].
    pub fn new(universes: [Universe<S, P>; D], actions: &[S], shepard: Shepard) -> Result<Self> {
        if actions.is_empty() || actions.len() > P || D == 0 {
            return Err(Error::InvalidActions {
                count: actions.len() as u32,
            });
        }
        let action_dim = (D - 1) as u8;
        let mut action_index = Vec::new();
        let mut action_ve = Vec::new();
        let mut values = Vec::new();
        let action_universe = universes.last().ok_or(Error::InvalidActions { count: 0 })?;
        for &a in actions {
            let i = action_universe.index(a, action_dim)?;
            let overflow = Error::InvalidActions {
                count: actions.len() as u32,
            };
            action_index.push(i).map_err(|_| overflow)?;
            action_ve
                .push(action_universe.ve_at(i))
                .map_err(|_| overflow)?;
            values.push(a).map_err(|_| overflow)?;
        }
        Ok(Self {
            universes,
            actions: values,
            action_index,
            action_ve,
            shepard,
        })
    }

    /// Number of antecedents (state dimensions plus the action).
    pub const fn dims(&self) -> usize {
        D
    }

    /// Number of state dimensions.
    pub const fn state_dims(&self) -> usize {
        D - 1
    }

    /// The universe of antecedent `k`.
    pub fn universe(&self, k: usize) -> Option<&Universe<S, P>> {
        self.universes.get(k)
    }

    /// All universes, states first.
    pub fn universes(&self) -> &[Universe<S, P>; D] {
        &self.universes
    }

    /// The action values, in action-index order.
    pub fn actions(&self) -> &[S] {
        &self.actions
    }

    /// Action value of index `a`.
    ///
    /// # Errors
    /// [`Error::NoSuchAction`].
    pub fn action(&self, a: usize) -> Result<S> {
        self.actions.get(a).copied().ok_or(Error::NoSuchAction {
            index: a as u32,
            count: self.actions.len() as u32,
        })
    }

    /// Universe index of each action.
    pub fn action_indices(&self) -> &[u16] {
        &self.action_index
    }

    /// VE value of each action.
    pub fn action_ves(&self) -> &[S] {
        &self.action_ve
    }

    /// The Shepard parameters.
    pub fn shepard(&self) -> Shepard {
        self.shepard
    }

    /// Shepard weight `1 / d^λ` of a (non-zero) scaled distance.
    #[inline(always)]
    pub fn weight(&self, distance: S) -> S {
        let p = match self.shepard.mode {
            PowerMode::Multiplied => distance.powi_chain(self.shepard.power),
            PowerMode::Exact => distance.powi_exact(self.shepard.power),
        };
        S::ONE / p
    }

    /// Locates a full antecedent vector (states and action value).
    ///
    /// # Errors
    /// [`Error::WrongDimensionCount`] unless `x.len() == D`; otherwise as [`Universe::index`].
    #[inline]
    pub fn locate(&self, x: &[S]) -> Result<Located<S, D>> {
        if x.len() != D {
            return Err(Error::WrongDimensionCount {
                expected: D as u8,
                found: x.len().min(255) as u8,
            });
        }
        let mut index = [0u16; D];
        let mut ve = [S::ZERO; D];
        for (k, ((u, &v), (i, e))) in self
            .universes
            .iter()
            .zip(x)
            .zip(index.iter_mut().zip(ve.iter_mut()))
            .enumerate()
        {
            *i = u.index(v, k as u8)?;
            *e = u.ve_at(*i);
        }
        Ok(Located { index, ve })
    }

    /// Locates a state (the first `D − 1` antecedents); the action slot of the result is left at
    /// index 0 / VE 0 for the caller to fill.
    ///
    /// # Errors
    /// [`Error::WrongDimensionCount`] unless `state.len() == D − 1`; otherwise as
    /// [`Universe::index`].
    #[inline]
    pub fn locate_state(&self, state: &[S]) -> Result<Located<S, D>> {
        if state.len() + 1 != D {
            return Err(Error::WrongDimensionCount {
                expected: (D - 1) as u8,
                found: state.len().min(255) as u8,
            });
        }
        let mut index = [0u16; D];
        let mut ve = [S::ZERO; D];
        for (k, ((u, &v), (i, e))) in self
            .universes
            .iter()
            .zip(state)
            .zip(index.iter_mut().zip(ve.iter_mut()))
            .enumerate()
        {
            *i = u.index(v, k as u8)?;
            *e = u.ve_at(*i);
        }
        Ok(Located { index, ve })
    }

    /// [`Space::locate_state`] of `state`, given the location `known` of an earlier state
    /// `known_state`: dimensions where the two states are equal keep `known`'s index and VE value
    /// (consecutive quantized states of a run often share some), the others are located. The
    /// action slot is left at index 0 / VE 0, as `locate_state` leaves it.
    ///
    /// # Errors
    /// As [`Space::locate_state`].
    #[inline]
    pub fn relocate_state(
        &self,
        state: &[S],
        known_state: &[S],
        known: &Located<S, D>,
    ) -> Result<Located<S, D>> {
        if state.len() + 1 != D || known_state.len() != state.len() {
            return self.locate_state(state);
        }
        let mut located = Located {
            index: [0u16; D],
            ve: [S::ZERO; D],
        };
        for (k, (((u, &v), &was), (i, e))) in self
            .universes
            .iter()
            .zip(state)
            .zip(known_state)
            .zip(located.index.iter_mut().zip(located.ve.iter_mut()))
            .enumerate()
        {
            if v == was {
                *i = known.index.get(k).copied().unwrap_or(0);
                *e = known.ve.get(k).copied().unwrap_or(S::ZERO);
            } else {
                *i = u.index(v, k as u8)?;
                *e = u.ve_at(*i);
            }
        }
        Ok(located)
    }
}
