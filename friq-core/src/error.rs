//! Error values of the core. Small, `Copy`, and carrying the context needed to say what is wrong
//! and where (which dimension, which index, which value).

use crate::model::error::ModelError;
use core::fmt;

/// Everything that can go wrong in the core. No function of the crate panics; each failure is one
/// of these.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A value is NaN or infinite.
    NotFinite {
        /// Antecedent dimension (0-based; the action is the last one).
        dim: u8,
        /// The offending value, as `f64`.
        value: f64,
    },
    /// A value lies outside its dimension's universe.
    OutsideUniverse {
        /// Antecedent dimension.
        dim: u8,
        /// The offending value.
        value: f64,
        /// Smallest universe point.
        min: f64,
        /// Largest universe point.
        max: f64,
    },
    /// A slice has the wrong number of components.
    WrongDimensionCount {
        /// How many were expected.
        expected: u8,
        /// How many were given.
        found: u8,
    },
    /// A fixed-capacity container is full.
    CapacityExceeded {
        /// Its capacity.
        capacity: u32,
    },
    /// A universe description is unusable (fewer than two points, more than the compiled
    /// capacity, or a step that is not positive and finite).
    InvalidUniverse {
        /// Dimension.
        dim: u8,
        /// Requested number of points.
        points: u32,
        /// The compiled capacity.
        capacity: u32,
    },
    /// A universe step is positive but below the scalar type's smallest normal value
    /// ([`crate::Scalar::MIN_NORMAL`]): its points would be spaced by subnormals.
    SubnormalStep {
        /// Dimension.
        dim: u8,
        /// The step.
        value: f64,
    },
    /// The scaling points of a dimension are not strictly increasing.
    UnsortedScalingPoints {
        /// Dimension.
        dim: u8,
        /// Index of the first point that is not greater than its predecessor.
        index: u16,
    },
    /// A scaling slope is not finite and positive (a zero slope would make distinct points
    /// indistinguishable, which breaks the exact-hit rule).
    InvalidSlope {
        /// Dimension.
        dim: u8,
        /// Index of the scaling point.
        index: u16,
        /// The slope.
        value: f64,
    },
    /// A possible-rule-position grid is empty, unsorted or contains duplicates.
    InvalidGrid {
        /// Dimension.
        dim: u8,
        /// Index of the first bad entry.
        index: u16,
    },
    /// The action set is empty or larger than the universe capacity.
    InvalidActions {
        /// Number of actions given.
        count: u32,
    },
    /// An action index is out of range.
    NoSuchAction {
        /// The index.
        index: u32,
        /// Number of actions.
        count: u32,
    },
    /// A learning or run parameter is outside its valid range.
    InvalidParameter {
        /// The parameter's name as in the profile.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The rule base is empty where at least one rule is needed (FIVE cannot interpolate from
    /// nothing).
    EmptyRuleBase,
    /// An expert production rule (paper eq. (8)) cannot be merged or followed.
    InvalidExpertRule {
        /// 0-based index of the rule in the expert's list.
        rule: u16,
        /// What is wrong with it.
        problem: ExpertProblem,
    },
    /// A rule's don't-care set names the action antecedent (always cared for) or an antecedent
    /// the rule does not have.
    InvalidDontCare {
        /// The first such antecedent (0-based; the action is the last one).
        dim: u8,
    },
    /// A model file cannot be loaded, or a model cannot be written.
    Model(ModelError),
}

impl From<ModelError> for Error {
    fn from(e: ModelError) -> Self {
        Error::Model(e)
    }
}

/// What is wrong with an expert rule ([`Error::InvalidExpertRule`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum ExpertProblem {
    /// The rule's action is not one of the action set's values.
    NotAnAction {
        /// The rule's action value.
        value: f64,
    },
    /// The rule gives no `q_init` and `Q_init = η·g_max/(1−γ)` (eq. (12)) is undefined because
    /// γ ≥ 1.
    MissingQInit {
        /// The discount factor.
        gamma: f64,
    },
    /// The rule lies on the same universe point in every antecedent as an earlier rule, and
    /// duplicates were not allowed.
    Duplicate {
        /// 0-based index of the earlier rule.
        of: u16,
    },
    /// An antecedent (or, with `dim` = the antecedent count, the explicit `q_init`) is NaN or ±∞.
    NotFinite {
        /// Antecedent dimension.
        dim: u8,
        /// The value.
        value: f64,
    },
    /// An antecedent lies outside its universe.
    OutsideUniverse {
        /// Antecedent dimension.
        dim: u8,
        /// The value.
        value: f64,
        /// Smallest universe point.
        min: f64,
        /// Largest universe point.
        max: f64,
    },
    /// More expert rules than provenance indices (65536).
    TooMany {
        /// Number of rules given.
        count: u32,
    },
}

impl fmt::Display for ExpertProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ExpertProblem::NotAnAction { value } => {
                write!(f, "action {value:?} is not one of the action set's values")
            }
            ExpertProblem::MissingQInit { gamma } => write!(
                f,
                "no q_init given, and Q_init = eta*g_max/(1-gamma) is undefined for gamma = {gamma:?} >= 1"
            ),
            ExpertProblem::Duplicate { of } => write!(
                f,
                "lies on the same universe point in every antecedent as rule {} (duplicates not allowed)",
                u32::from(of) + 1
            ),
            ExpertProblem::NotFinite { dim, value } => {
                write!(f, "dimension {dim}: value {value} is not finite")
            }
            ExpertProblem::OutsideUniverse { dim, value, min, max } => write!(
                f,
                "dimension {dim}: value {value:?} lies outside the universe [{min:?}, {max:?}]"
            ),
            ExpertProblem::TooMany { count } => {
                write!(f, "{count} expert rules; at most 65536 can be told apart")
            }
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::NotFinite { dim, value } => {
                write!(f, "dimension {dim}: value {value} is not finite")
            }
            Error::OutsideUniverse {
                dim,
                value,
                min,
                max,
            } => write!(
                f,
                "dimension {dim}: value {value:?} lies outside the universe [{min:?}, {max:?}]"
            ),
            Error::WrongDimensionCount { expected, found } => {
                write!(f, "expected {expected} components, found {found}")
            }
            Error::CapacityExceeded { capacity } => {
                write!(f, "capacity of {capacity} exceeded")
            }
            Error::InvalidUniverse {
                dim,
                points,
                capacity,
            } => write!(
                f,
                "dimension {dim}: a universe needs 2..={capacity} points and a positive finite step (got {points} points)"
            ),
            Error::SubnormalStep { dim, value } => write!(
                f,
                "dimension {dim}: the step {value:e} is subnormal (below the smallest normal value of the scalar type)"
            ),
            Error::UnsortedScalingPoints { dim, index } => write!(
                f,
                "dimension {dim}: scaling point {index} is not greater than the one before it"
            ),
            Error::InvalidSlope { dim, index, value } => write!(
                f,
                "dimension {dim}: scaling point {index} has slope {value}, which is not finite and positive"
            ),
            Error::InvalidGrid { dim, index } => write!(
                f,
                "dimension {dim}: grid entry {index} is missing, unsorted or a duplicate"
            ),
            Error::InvalidActions { count } => {
                write!(f, "an action set needs at least one action and at most the universe capacity (got {count})")
            }
            Error::NoSuchAction { index, count } => {
                write!(f, "action index {index} out of range (there are {count} actions)")
            }
            Error::InvalidParameter { name, value } => {
                write!(f, "parameter `{name}` has the invalid value {value}")
            }
            Error::EmptyRuleBase => write!(f, "the rule base is empty"),
            Error::InvalidExpertRule { rule, problem } => {
                write!(f, "expert rule {}: {problem}", u32::from(rule) + 1)
            }
            Error::InvalidDontCare { dim } => write!(
                f,
                "dimension {dim}: only a state antecedent of the rule can be a don't care"
            ),
            Error::Model(e) => e.fmt(f),
        }
    }
}

#[cfg(feature = "std")]
extern crate std;

#[cfg(feature = "std")]
impl std::error::Error for Error {}

/// Shorthand for results of the core.
pub type Result<T> = core::result::Result<T, Error>;
