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
        let mut space = Self {
            universes,
            actions: Vec::new(),
            action_index: Vec::new(),
            action_ve: Vec::new(),
            shepard,
        };
        space.set_actions(actions)?;
        Ok(space)
    }

    /// The smallest valid space, to be [rebuilt](Space::rebuild) in place: every universe the
    /// two points ±½ of `Universe::generate(2, 1, &[], k)`, the one action −½, Shepard power `D`.
    ///
    /// Building it writes two points per universe and the vectors' lengths, nothing of their
    /// capacity, so it can be built right where it is to stay (in a heap allocation, say) and
    /// rebuilt there, where [`Space::new`] builds its universes elsewhere and moves them in.
    pub fn placeholder() -> Self {
        let mut space = Self::unbuilt_at_run_time();
        space.reset_to_placeholder();
        space
    }

    /// A space of [unbuilt](Universe::unbuilt) universes and no actions, not valid as it is:
    /// storage that the model decoder rebuilds in place ([`Space::parts_mut`], then
    /// [`Space::finish`]). `const`, so that a controller holding one can live in a `static`, and
    /// a load need not build a placeholder space to rebuild (on a device, that temporary was
    /// most of the load's stack).
    pub(crate) const fn unbuilt() -> Self {
        Self {
            universes: [const { Universe::unbuilt() }; D],
            actions: Vec::new(),
            action_index: Vec::new(),
            action_ve: Vec::new(),
            shepard: Self::UNBUILT_SHEPARD,
        }
    }

    /// [`Space::unbuilt`] built at run time, writing only the lengths
    /// ([`crate::empty_vec::empty`] says why): `unbuilt`'s value is a constant that the compiler
    /// copies whole, through the stack.
    pub(crate) fn unbuilt_at_run_time() -> Self {
        Self {
            universes: core::array::from_fn(|_| Universe::unbuilt_at_run_time()),
            actions: crate::empty_vec::empty(),
            action_index: crate::empty_vec::empty(),
            action_ve: crate::empty_vec::empty(),
            shepard: Self::UNBUILT_SHEPARD,
        }
    }

    // All zero bits, so that a static controller (`Controller::new`) lies in `.bss` and costs no
    // flash for an initial image; an unbuilt space is never evaluated.
    const UNBUILT_SHEPARD: Shepard = Shepard {
        power: 0,
        mode: PowerMode::Multiplied,
    };

    const PLACEHOLDER_SHEPARD: Shepard = Shepard {
        power: D as u32,
        mode: PowerMode::Multiplied,
    };

    /// Makes `self` the [placeholder](Space::placeholder) where it is: two points per universe,
    /// the one action −½ at index 0 of the two-point action universe, Shepard power `D`.
    fn reset_to_placeholder(&mut self) {
        self.universes.iter_mut().for_each(Universe::set_two_points);
        self.actions.clear();
        self.action_index.clear();
        self.action_ve.clear();
        // One element each: any `P` that can hold a universe (two points) holds them.
        let _ = self.action_index.push(0);
        let _ = self.action_ve.push(S::ZERO);
        let _ = self.actions.push(S::from_f64(-0.5));
        self.shepard = Self::PLACEHOLDER_SHEPARD;
    }

    /// Rebuilds the space in place with the universes that `universe(k, u)` builds into each
    /// `u` (states first, the action last; [`Universe::regenerate`] does it without moving one),
    /// then the actions and the Shepard weighting as [`Space::new`] takes them.
    ///
    /// # Errors
    /// The first error of `universe`, or as [`Space::new`]. On error the space is the
    /// [placeholder](Space::placeholder), never a mixture of the old and the new.
    pub fn rebuild(
        &mut self,
        mut universe: impl FnMut(usize, &mut Universe<S, P>) -> Result<()>,
        actions: &[S],
        shepard: Shepard,
    ) -> Result<()> {
        let built = self
            .universes
            .iter_mut()
            .enumerate()
            .try_for_each(|(k, u)| universe(k, u))
            .and_then(|()| self.set_actions(actions));
        match built {
            Ok(()) => {
                self.shepard = shepard;
                Ok(())
            }
            Err(e) => {
                // In place, not `*self = Self::placeholder()`: that temporary would put every
                // universe's capacity in this function's stack frame.
                self.reset_to_placeholder();
                Err(e)
            }
        }
    }

    /// Sets the action values, each a point of the action universe (the last one). On error the
    /// action set is partly written: callers discard or reset the space.
    fn set_actions(&mut self, actions: &[S]) -> Result<()> {
        self.actions.clear();
        if self.actions.extend_from_slice(actions).is_err() {
            return Err(Error::InvalidActions {
                count: actions.len() as u32,
            });
        }
        self.index_actions()
    }

    /// Locates the action values in the action universe (the last one).
    fn index_actions(&mut self) -> Result<()> {
        if self.actions.is_empty() || D == 0 {
            return Err(Error::InvalidActions {
                count: self.actions.len() as u32,
            });
        }
        let action_dim = (D - 1) as u8;
        self.action_index.clear();
        self.action_ve.clear();
        let action_universe = self
            .universes
            .last()
            .ok_or(Error::InvalidActions { count: 0 })?;
        for &a in &self.actions {
            let i = action_universe.index(a, action_dim)?;
            // As many as the actions, at most `P`: the pushes cannot fail.
            let _ = self.action_index.push(i);
            let _ = self.action_ve.push(action_universe.ve_at(i));
        }
        Ok(())
    }

    /// The action set of a space whose universes are left [unbuilt](Space::unbuilt): the model
    /// controller keeps no universes, only what FIVE reads at a located query (the actions with
    /// their universe indices and VE values, and the Shepard weighting). The vectors are cleared
    /// for the caller to fill in action order; such a space is never asked to locate.
    pub(crate) fn located_actions_mut(
        &mut self,
        shepard: Shepard,
    ) -> (&mut Vec<S, P>, &mut Vec<u16, P>, &mut Vec<S, P>) {
        self.shepard = shepard;
        self.actions.clear();
        self.action_index.clear();
        self.action_ve.clear();
        (
            &mut self.actions,
            &mut self.action_index,
            &mut self.action_ve,
        )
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
            (*i, *e) = u.locate(v, k as u8)?;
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
            (*i, *e) = u.locate(v, k as u8)?;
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
    // Always inlined: as a call, it returned its `Located` through memory, stored field by field
    // and read straight back with a wider load, which the processor cannot forward from the
    // pending stores, in the run loop's hottest path.
    #[inline(always)]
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
                (*i, *e) = u.locate(v, k as u8)?;
            }
        }
        Ok(located)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::universe::ScalingPoint;

    type S3 = Space<f64, 3, 64>;

    /// Everything a space holds, as bits.
    fn bits(s: &S3) -> Vec<u64, 512> {
        let mut out = Vec::new();
        for u in s.universes() {
            for &x in u.points().iter().chain(u.ve()) {
                let _ = out.push(x.to_bits());
            }
            let _ = out.push(u.resolution().to_bits());
        }
        for &a in s.actions().iter().chain(s.action_ves()) {
            let _ = out.push(a.to_bits());
        }
        for &i in s.action_indices() {
            let _ = out.push(u64::from(i));
        }
        let _ = out.push(u64::from(s.shepard().power));
        let _ = out.push(u64::from(s.shepard().mode == PowerMode::Exact));
        out
    }

    fn specs(k: usize) -> (usize, f64, Vec<ScalingPoint<f64>, 4>) {
        let mut sp = Vec::new();
        let _ = sp.push(ScalingPoint {
            point: 0.0,
            left: 1.0 + k as f64,
            right: 2.0,
        });
        (11 + 2 * k, 0.25, sp)
    }

    const SHEPARD: Shepard = Shepard {
        power: 4,
        mode: PowerMode::Exact,
    };

    #[test]
    fn rebuild_builds_what_new_builds() {
        let universes = core::array::from_fn(|k| {
            let (n, step, sp) = specs(k);
            Universe::generate(n, step, &sp, k as u8).unwrap()
        });
        let new = S3::new(universes, &[-1.0, 0.0, 1.0], SHEPARD).unwrap();
        let mut rebuilt = S3::placeholder();
        rebuilt
            .rebuild(
                |k, u| {
                    let (n, step, sp) = specs(k);
                    u.regenerate(n, step, &sp, k as u8)
                },
                &[-1.0, 0.0, 1.0],
                SHEPARD,
            )
            .unwrap();
        assert_eq!(bits(&rebuilt), bits(&new));
    }

    #[test]
    fn placeholder_is_a_valid_space_built_by_new() {
        let two = core::array::from_fn(|k| Universe::generate(2, 1.0, &[], k as u8).unwrap());
        let shepard = Shepard {
            power: 3,
            mode: PowerMode::Multiplied,
        };
        let new = S3::new(two, &[-0.5], shepard).unwrap();
        assert_eq!(bits(&S3::placeholder()), bits(&new));
    }

    #[test]
    fn a_failed_rebuild_leaves_the_placeholder() {
        let build = |k: usize, u: &mut Universe<f64, 64>| {
            let (n, step, sp) = specs(k);
            u.regenerate(n, step, &sp, k as u8)
        };
        let placeholder = bits(&S3::placeholder());
        // A universe fails half-way (the first was already rebuilt).
        let mut space = S3::placeholder();
        space.rebuild(build, &[0.0], SHEPARD).unwrap();
        let e = space.rebuild(
            |k, u| {
                if k == 1 {
                    u.regenerate(1, 0.25, &[], 1)
                } else {
                    build(k, u)
                }
            },
            &[0.0],
            SHEPARD,
        );
        assert!(
            matches!(e, Err(Error::InvalidUniverse { dim: 1, .. })),
            "{e:?}"
        );
        assert_eq!(bits(&space), placeholder);
        // The actions fail after every universe was rebuilt.
        let mut space = S3::placeholder();
        let e = space.rebuild(build, &[0.0, 99.0], SHEPARD);
        assert!(
            matches!(e, Err(Error::OutsideUniverse { dim: 2, .. })),
            "{e:?}"
        );
        assert_eq!(bits(&space), placeholder);
        let e = space.rebuild(build, &[], SHEPARD);
        assert!(
            matches!(e, Err(Error::InvalidActions { count: 0 })),
            "{e:?}"
        );
        assert_eq!(bits(&space), placeholder);
    }
}
