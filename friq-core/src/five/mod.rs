//! Fuzzy Rule Interpolation in Vague Environment: scaled distances, Shepard conclusion, weights,
//! exact hits and the greedy action (paper eq. (2), (3), (7); spec §4.6–4.9).
//!
//! Every `f64` sum runs in the reference's order (dimensions in order from zero; rules in rule
//! order), so the `f64` results are bit-identical to FRIRL-C's; `f32` splits its Shepard sums
//! into four partial sums ([`LaneSum`]), the same on every target. Each loop separates the work
//! that is independent per rule (squares, square roots, powers and divisions, which the compiler
//! vectorizes) from the sums: on hosts in chunks of eight rules (32 with split sums), so that
//! the processor overlaps one chunk's chain of additions with the next chunk's divisions; on
//! 32-bit Arm in two phases per block of 64 rules, which suits an in-order core without SIMD.
//!
//! [`Five`] is the public face: a borrowed space and rule base, asked at a [`Query`] (a raw
//! vector, or one already located) for a [`Conclusion`], normalised weights, every action's value
//! or the greedy action. [`Five::with_cache`] asks the same through a host's [`WeightCache`], with
//! the same bits; without it nothing of the cache is on the path, which is what a device runs.
//!
//! | file | holds |
//! |---|---|
//! | `lanes.rs` | the summation order: [`LaneSum`] |
//! | `kernel.rs` | squared distances and the weight `1/d^λ` |
//! | `shepard.rs` | the Shepard loops, their shape chosen per target in one place |
//! | `relative.rs` | relative weights for fixed point |
//! | `fixed_kernel.rs` | their integer arithmetic: squares, reciprocal square root, sums |
//! | `values.rs` | exact hits, then cache, then loops, at a located query |
//! | `masked.rs` | the loops of a rule base with "don't care" antecedents (floats) |
//! | `cache.rs` | [`WeightCache`], [`WeightMemo`], [`NoCache`] |
//! | `greedy_memo.rs` | the training run's memo of the last greedy step (crate-private) |
//! | `bounds.rs` | that memo's bounds on values it need not compute |

mod bounds;
mod cache;
mod fixed_kernel;
pub(crate) mod greedy_memo;
mod kernel;
mod lanes;
mod masked;
mod outcome;
mod relative;
mod shepard;
#[cfg(test)]
mod tests;
mod values;

pub(crate) use bounds::BoundGate;
pub use cache::{FillWeights, NoCache, WeightCache, WeightMemo};
pub(crate) use greedy_memo::{best_action_hit, GreedyMemo};
pub(crate) use kernel::distance;
pub use lanes::LaneSum;
pub use outcome::{argmax, Conclusion, Greedy, Weighting};
pub(crate) use values::conclusion_cached;

use crate::error::{Error, Result};
use crate::rulebase::RuleBase;
use crate::scalar::Scalar;
use crate::space::{Located, Space};

/// Where to evaluate: a raw vector, located here, or one already located by
/// [`Space::locate`] / [`Space::locate_state`].
///
/// For a conclusion or weights a raw vector is the full antecedent vector (states, then the
/// action value); for action values and the greedy action it is the state alone (`D − 1`
/// values), and a located query's action slot is ignored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Query<'q, S, const D: usize> {
    /// Values to locate first.
    Raw(&'q [S]),
    /// Already located.
    Located(&'q Located<S, D>),
}

impl<'q, S, const D: usize> From<&'q [S]> for Query<'q, S, D> {
    fn from(x: &'q [S]) -> Self {
        Query::Raw(x)
    }
}

impl<'q, S, const K: usize, const D: usize> From<&'q [S; K]> for Query<'q, S, D> {
    fn from(x: &'q [S; K]) -> Self {
        Query::Raw(x)
    }
}

impl<'q, S, const D: usize> From<&'q Located<S, D>> for Query<'q, S, D> {
    fn from(x: &'q Located<S, D>) -> Self {
        Query::Located(x)
    }
}

/// `$query` located as a full vector (`locate`) or as a state (`locate_state`), bound to
/// `$located` as a reference, without copying a located query.
macro_rules! located {
    ($space:expr, $query:expr, $locate:ident, $located:ident) => {
        let owned;
        let $located = match $query {
            Query::Raw(x) => {
                owned = $space.$locate(x)?;
                &owned
            }
            Query::Located(l) => l,
        };
    };
}

/// FIVE over a space and a rule base, borrowed: the one way to evaluate the Q-function.
pub struct Five<'a, S, const D: usize, const N: usize, const P: usize> {
    /// Universes, actions and Shepard weighting.
    pub space: &'a Space<S, D, P>,
    /// The rules.
    pub rules: &'a RuleBase<S, D, N>,
}

impl<S, const D: usize, const N: usize, const P: usize> Clone for Five<'_, S, D, N, P> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S, const D: usize, const N: usize, const P: usize> Copy for Five<'_, S, D, N, P> {}

impl<'a, S: Scalar, const D: usize, const N: usize, const P: usize> Five<'a, S, D, N, P> {
    /// The view of `rules` over `space`.
    #[inline(always)]
    pub fn new(space: &'a Space<S, D, P>, rules: &'a RuleBase<S, D, N>) -> Self {
        Self { space, rules }
    }

    /// FIVE conclusion `Q(x)` at the full antecedent vector `x` (eq. (2)): the first exactly hit
    /// rule's consequent (every antecedent on the same universe point as the rule), otherwise
    /// Shepard interpolation over every rule. A Shepard power of 0 gives the mean of all
    /// consequents; values on a universe's border are ordinary values.
    ///
    /// # Errors
    /// [`Error::EmptyRuleBase`]; for a raw query as [`Space::locate`] (NaN/∞ → `NotFinite`,
    /// outside a universe → `OutsideUniverse`, wrong length → `WrongDimensionCount`).
    #[inline]
    pub fn conclusion<'q>(&self, x: impl Into<Query<'q, S, D>>) -> Result<Conclusion<S>>
    where
        S: 'q,
    {
        located!(self.space, x.into(), locate, located);
        values::conclusion(self.space, self.rules, located)
    }

    /// Normalised Shepard weights `w_r / Σ w` at the full antecedent vector `x`, written to
    /// `out[r]` for every rule, or the exactly hit rule.
    ///
    /// # Errors
    /// [`Error::CapacityExceeded`] if `out` is shorter than the rule base, a location error as in
    /// [`Five::conclusion`], [`Error::EmptyRuleBase`].
    pub fn weights<'q>(&self, x: impl Into<Query<'q, S, D>>, out: &mut [S]) -> Result<Weighting>
    where
        S: 'q,
    {
        if out.len() < self.rules.len() {
            return Err(Error::CapacityExceeded {
                capacity: out.len() as u32,
            });
        }
        located!(self.space, x.into(), locate, located);
        values::weights(self.space, self.rules, located, out)
    }

    /// `Q(s, a)` for every action `a` at the state `s`, written to `out[a]`. One pass over the
    /// rules serves all actions that are not exact hits: the state part of each rule's distance
    /// is computed once and the action term added per action, which gives the same bits as
    /// [`Five::conclusion`] at `(s, a)` (spec §4.9).
    ///
    /// # Errors
    /// [`Error::CapacityExceeded`] if `out` is shorter than the action set,
    /// [`Error::EmptyRuleBase`], for a raw query a location error of [`Space::locate_state`].
    pub fn action_values<'q>(&self, s: impl Into<Query<'q, S, D>>, out: &mut [S]) -> Result<()>
    where
        S: 'q,
    {
        located!(self.space, s.into(), locate_state, located);
        values::action_values::<S, D, N, P, P>(self.space, self.rules, located, out)
    }

    /// The greedy action at the state `s` (eq. (7)): argmax over the action set of `Q(s, a)`,
    /// ties to the lowest action index. A device's decision is this.
    ///
    /// # Errors
    /// As [`Five::action_values`].
    #[inline]
    pub fn best_action<'q>(&self, s: impl Into<Query<'q, S, D>>) -> Result<Greedy<S>>
    where
        S: 'q,
    {
        located!(self.space, s.into(), locate_state, located);
        values::best_action(self.space, self.rules, located)
    }

    /// The same evaluations through `cache` (see [`WeightCache`]), with the same bits.
    #[inline(always)]
    pub fn with_cache<'c, C: WeightCache<S>>(
        self,
        cache: &'c mut C,
    ) -> Cached<'a, 'c, S, C, D, N, P> {
        Cached { five: self, cache }
    }
}

/// [`Five`] with a host's memo of Shepard weights ([`Five::with_cache`]).
pub struct Cached<'a, 'c, S, C, const D: usize, const N: usize, const P: usize> {
    five: Five<'a, S, D, N, P>,
    cache: &'c mut C,
}

impl<'c, S: Scalar, C: WeightCache<S>, const D: usize, const N: usize, const P: usize>
    Cached<'_, 'c, S, C, D, N, P>
{
    /// [`Five::conclusion`], with memoised weights.
    ///
    /// # Errors
    /// As [`Five::conclusion`].
    pub fn conclusion<'q>(&mut self, x: impl Into<Query<'q, S, D>>) -> Result<Conclusion<S>>
    where
        S: 'q,
    {
        let Five { space, rules } = self.five;
        located!(space, x.into(), locate, located);
        values::conclusion_cached(space, rules, located, None, self.cache)
    }

    /// [`Five::action_values`], with memoised weights.
    ///
    /// # Errors
    /// As [`Five::action_values`].
    pub fn action_values<'q>(&mut self, s: impl Into<Query<'q, S, D>>, out: &mut [S]) -> Result<()>
    where
        S: 'q,
    {
        let Five { space, rules } = self.five;
        located!(space, s.into(), locate_state, located);
        values::action_values_cached::<S, C, D, N, P, P>(
            space,
            rules,
            located,
            out,
            self.cache,
            &mut [],
            &mut None,
        )
        .map(|_| ())
    }

    /// [`Five::best_action`], with memoised weights.
    ///
    /// # Errors
    /// As [`Five::action_values`].
    #[inline]
    pub fn best_action<'q>(&mut self, s: impl Into<Query<'q, S, D>>) -> Result<Greedy<S>>
    where
        S: 'q,
    {
        let Five { space, rules } = self.five;
        located!(space, s.into(), locate_state, located);
        values::best_action_cached(space, rules, located, self.cache)
    }

    /// The memoised weights of every rule at `x` (states and an action on an action's universe
    /// point; not normalised) and their sum, as [`Five::weights`] computes them before it
    /// divides; `None` when the cache keeps nothing, the action slot is not an action's point, or
    /// a weight is infinite. Consumes the view: the weights are borrowed from the cache.
    pub fn weight_column(self, x: &Located<S, D>) -> Option<(&'c [S], S)> {
        cache::cached_weights(self.five.space, self.five.rules, x, self.cache)
    }
}
