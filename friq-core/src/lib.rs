//! # friq-core
//!
//! FRIQ-learning — Q-learning whose Q-function is a sparse fuzzy rule base evaluated by Fuzzy
//! Rule Interpolation in Vague Environment (FIVE) — for hosts and microcontrollers alike:
//! `#![no_std]`, no `alloc`, no panics, capacities in the types.
//!
//! | module | holds | paper |
//! |---|---|---|
//! | [`scalar`] | the [`Scalar`] trait (f64, f32), the bit-exact reference power | – |
//! | [`universe`] | universes, scaling functions, vague environments, index lookup | eq. (3) |
//! | [`space`] | the antecedent space: universes, actions, Shepard weighting | eq. (2) |
//! | [`rule`], [`rulebase`] | rules with provenance; the fixed-capacity rule base | eq. (1) |
//! | [`five`] | [`five::Five`]: conclusion, weights, action values, greedy action | eq. (2), (7) |
//! | [`policy`] | greedy, ε-greedy with an injected RNG, heuristic | eq. (7), (9) |
//! | [`expert`] | expert production rules, `Q_init`, the merge, the heuristic's expert action | eq. (8)–(14) |
//! | [`learner`] | ΔQ, consequent updates, rule insertion, possible-rule grids | eq. (4)–(6) |
//! | [`env`](mod@env) | the plants and observation quantizers | §5 |
//! | [`check`] | parameter bounds as tables of (key, rule) rows | – |
//! | [`run`] | episodes and the construction loop | – |
//!
//! ## Example
//!
//! A one-state problem with two actions: build the space, seed the corner rules, and ask FIVE.
//!
//! ```
//! use friq_core::prelude::*;
//!
//! # fn main() -> Result<(), friq_core::Error> {
//! let flat = |x: f64| ScalingPoint { point: x, left: 1.0, right: 1.0 };
//! let state = Universe::<f64, 64>::generate(41, 0.1, &[flat(0.0)], 0)?;
//! let action = Universe::<f64, 64>::generate(41, 0.1, &[flat(0.0)], 1)?;
//! let space = Space::new([state, action], &[-1.0, 1.0],
//!                        Shepard { power: 2, mode: PowerMode::Multiplied })?;
//!
//! let mut rules: RuleBase<f64, 2, 16> = RuleBase::new();
//! for (s, a, q) in [(-1.0, -1.0, 0.0), (-1.0, 1.0, 1.0), (1.0, -1.0, 2.0), (1.0, 1.0, 4.0)] {
//!     rules.push(&space, Rule { antecedents: [s, a], q, provenance: Provenance::Corner })?;
//! }
//! let five = Five::new(&space, &rules);
//! // An exact hit returns the rule's consequent ...
//! assert_eq!(five.conclusion(&[1.0, 1.0])?.value, 4.0);
//! // ... elsewhere Shepard interpolation lies between the consequents.
//! let q = five.conclusion(&[0.0, 1.0])?.value;
//! assert!(q > 1.0 && q < 4.0);
//! // The greedy action at s = 0.5 is +1 (index 1).
//! assert_eq!(five.best_action(&[0.5])?.action, 1);
//! # Ok(())
//! # }
//! ```
//!
//! ## Features
//! * `std` — implements `std::error::Error` for [`Error`] and [`model::ModelError`].
//! * `fixed` — fixed-point controller scalars `fixed_point::Fx16` (I16F16) and `Fx32` (I32F32).
//! * `fast-math` — `fast_math::FastF32`, f32 with micromath's approximate `sqrt` (opt-in).
//! * `serde` — `serde::Deserialize` for the plants' and quantizers' parameter structs, field names as
//!   in a profile.
//!
//! ## Deployment
//! [`model`] defines the versioned `.friq` model file (see `FORMAT.md`) and the fixed-capacity
//! [`model::Controller`] that loads it from a byte slice and makes greedy decisions, on a host or
//! on a microcontroller.

#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// No panics in the core, checked by the compiler (unit tests may unwrap). Not enforced:
// `clippy::arithmetic_side_effects`, which flags every operation on the generic `Scalar` (whose
// float implementations cannot panic); integer arithmetic in the core is on indices bounded by
// the capacities.
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented
    )
)]

pub mod check;
mod empty_vec;
pub mod env;
pub mod error;
pub mod expert;
#[cfg(feature = "fast-math")]
pub mod fast_math;
pub mod five;
#[cfg(feature = "fixed")]
pub mod fixed_point;
pub mod learner;
pub mod model;
pub mod policy;
pub mod replay;
pub mod rule;
pub mod rulebase;
pub mod run;
pub mod scalar;
pub mod schedule;
pub mod space;
#[cfg(test)]
mod testing;
pub mod training;
pub mod universe;

pub use error::{Error, ExpertProblem, Result};
pub use scalar::{Scalar, ScalarKind};

/// The types most programs need.
pub mod prelude {
    pub use crate::env::{Environment, GridQuantizer, ObservationGrid, Quantizer, Trig};
    pub use crate::expert::{ExpertRule, QInit};
    pub use crate::five::{self, Five};
    pub use crate::learner::{Grid, Learner, LearnerConfig, UpdateMode};
    pub use crate::policy::Policy;
    pub use crate::rule::{DontCare, Provenance, Rule};
    pub use crate::rulebase::RuleBase;
    pub use crate::run::{Agent, ConstructConfig, StopCriterion};
    pub use crate::scalar::Scalar;
    pub use crate::space::{PowerMode, Shepard, Space};
    pub use crate::universe::{ScalingPoint, Universe};
}
