//! Bounds of parameters, written as tables: each row names a key, reads its value from the
//! struct that holds it and states the rule the value must follow.
//!
//! One table per parameter struct is the single statement of its bounds, so a profile read on
//! the host and the same numbers elsewhere (a model, a device) are held to the same rules, and
//! every refusal names the key and the value. Relations between keys of one table (a threshold
//! below another) are rows too; lists (grids, actions, scaling points) have the checks of
//! [`list`].
//!
//! ```
//! use friq_core::check::{self, Check, Count, Interval, Problem, Real};
//!
//! struct Rates { low: f64, high: f64, steps: u32 }
//! const RATES: &[Check<Rates>] = &[
//!     Check::real("high", |r| r.high, Real::Within(Interval::closed(0.0, 1.0))),
//!     Check::real("low", |r| r.low, Real::NotAbove("high")),
//!     Check::count("steps", |r| r.steps.into(), Count::AtLeast(1)),
//! ];
//! assert!(check::run(RATES, &Rates { low: 0.1, high: 0.5, steps: 3 }).is_ok());
//! let e = check::run(RATES, &Rates { low: 0.7, high: 0.5, steps: 3 }).unwrap_err();
//! assert_eq!(e.key, "low");
//! assert_eq!(e.problem, Problem::Above { value: 0.7, key: "high", limit: 0.5 });
//! assert_eq!(e.to_string(), "`low`: 0.7 is above high = 0.5");
//! ```

use core::fmt;

pub mod bounds;
pub mod list;

/// An interval of reals, each end closed or open.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub min: f64,
    /// Upper end.
    pub max: f64,
    /// The lower end itself is outside.
    pub min_open: bool,
    /// The upper end itself is outside.
    pub max_open: bool,
}

impl Interval {
    /// `[min, max]`.
    pub const fn closed(min: f64, max: f64) -> Self {
        Self::new(min, false, max, false)
    }

    /// `(min, max]`.
    pub const fn left_open(min: f64, max: f64) -> Self {
        Self::new(min, true, max, false)
    }

    /// `[min, max)`.
    pub const fn right_open(min: f64, max: f64) -> Self {
        Self::new(min, false, max, true)
    }

    const fn new(min: f64, min_open: bool, max: f64, max_open: bool) -> Self {
        Self {
            min,
            max,
            min_open,
            max_open,
        }
    }

    /// Whether `v` lies in the interval (never for NaN).
    pub fn contains(&self, v: f64) -> bool {
        let above_min = if self.min_open {
            v > self.min
        } else {
            v >= self.min
        };
        let below_max = if self.max_open {
            v < self.max
        } else {
            v <= self.max
        };
        above_min && below_max
    }
}

impl fmt::Display for Interval {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let open = if self.min_open { '(' } else { '[' };
        let close = if self.max_open { ')' } else { ']' };
        write!(f, "{open}{}, {}{close}", Short(self.min), Short(self.max))
    }
}

/// A number as `Display` writes it, but with an exponent from a million up and below 1e-5, where
/// `Display` would spell out up to hundreds of digits (`1e100`, `1e-100`).
struct Short(f64);

impl fmt::Display for Short {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0.abs();
        if v != 0.0 && v.is_finite() && !(1e-5..1e6).contains(&v) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

/// What a real-valued key must be. Every rule implies a finite value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Real {
    /// Any finite value.
    Finite,
    /// Above zero.
    Positive,
    /// Above zero and a normal `f64`: a universe step, whose points would otherwise be spaced
    /// by subnormals that lose their relative precision.
    NormalPositive,
    /// Inside the interval.
    Within(Interval),
    /// Not above the value of the named key, a [`Field::Real`] row of the same table.
    NotAbove(&'static str),
}

/// What a count must be.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Count {
    /// At least this many.
    AtLeast(u64),
    /// In `min..=max`.
    Within {
        /// Fewest.
        min: u64,
        /// Most.
        max: u64,
    },
}

/// How a row reads its value from `T`, and the rule for it.
#[derive(Clone, Copy, Debug)]
pub enum Field<T> {
    /// A real value.
    Real(fn(&T) -> f64, Real),
    /// A count.
    Count(fn(&T) -> u64, Count),
    /// A count that may be omitted (`None` passes).
    OptionalCount(fn(&T) -> Option<u64>, Count),
}

/// One row of a table: a key of `T` and its rule.
#[derive(Clone, Copy, Debug)]
pub struct Check<T> {
    /// The key, as a profile spells it within its table (`tau`, `universe_step`).
    pub key: &'static str,
    /// Its value and rule.
    pub field: Field<T>,
}

impl<T> Check<T> {
    /// A row for a real value.
    pub const fn real(key: &'static str, value: fn(&T) -> f64, rule: Real) -> Self {
        Self {
            key,
            field: Field::Real(value, rule),
        }
    }

    /// A row for a count.
    pub const fn count(key: &'static str, value: fn(&T) -> u64, rule: Count) -> Self {
        Self {
            key,
            field: Field::Count(value, rule),
        }
    }

    /// A row for a count that may be omitted.
    pub const fn optional_count(
        key: &'static str,
        value: fn(&T) -> Option<u64>,
        rule: Count,
    ) -> Self {
        Self {
            key,
            field: Field::OptionalCount(value, rule),
        }
    }

    /// Checks this row of `table` against `item`.
    ///
    /// # Errors
    /// [`Invalid`] naming the row's key and what is wrong with its value.
    pub fn check(&self, table: &[Check<T>], item: &T) -> Result<(), Invalid> {
        let problem = match self.field {
            Field::Real(value, Real::NotAbove(other)) => {
                not_above(value(item), other, real_value(table, other, item))
            }
            Field::Real(value, rule) => real(value(item), rule),
            Field::Count(value, rule) => count(value(item), rule),
            Field::OptionalCount(value, rule) => value(item).map_or(Ok(()), |n| count(n, rule)),
        };
        problem.map_err(|problem| Invalid {
            key: self.key,
            problem,
        })
    }
}

/// Checks every row of `table` against `item`, in order.
///
/// # Errors
/// The first row's [`Invalid`].
pub fn run<T>(table: &[Check<T>], item: &T) -> Result<(), Invalid> {
    table.iter().try_for_each(|row| row.check(table, item))
}

/// Checks one real value against a rule without a relation (for the elements of a list).
///
/// # Errors
/// What is wrong with it; [`Problem::UnknownKey`] for [`Real::NotAbove`], which needs a table.
pub fn real(value: f64, rule: Real) -> Result<(), Problem> {
    if !value.is_finite() {
        return Err(Problem::NotFinite(value));
    }
    match rule {
        Real::Finite => Ok(()),
        Real::Positive | Real::NormalPositive if value <= 0.0 => Err(Problem::NotPositive(value)),
        Real::NormalPositive if value < f64::MIN_POSITIVE => Err(Problem::Subnormal(value)),
        Real::Positive | Real::NormalPositive => Ok(()),
        Real::Within(range) if range.contains(value) => Ok(()),
        Real::Within(range) => Err(Problem::Outside { value, range }),
        Real::NotAbove(key) => Err(Problem::UnknownKey(key)),
    }
}

/// Checks one count against a rule.
///
/// # Errors
/// What is wrong with it.
pub fn count(value: u64, rule: Count) -> Result<(), Problem> {
    match rule {
        Count::AtLeast(min) if value < min => Err(Problem::TooFew { value, min }),
        Count::Within { min, max } if value < min || value > max => {
            Err(Problem::CountOutside { value, min, max })
        }
        Count::AtLeast(_) | Count::Within { .. } => Ok(()),
    }
}

/// The value of the real row `key` of `table`, if there is one.
fn real_value<T>(table: &[Check<T>], key: &str, item: &T) -> Option<f64> {
    table.iter().find_map(|row| match row.field {
        Field::Real(value, _) if row.key == key => Some(value(item)),
        _ => None,
    })
}

fn not_above(value: f64, key: &'static str, limit: Option<f64>) -> Result<(), Problem> {
    real(value, Real::Finite)?;
    match limit {
        None => Err(Problem::UnknownKey(key)),
        Some(limit) if value > limit => Err(Problem::Above { value, key, limit }),
        Some(_) => Ok(()),
    }
}

/// A value that breaks its row's rule: the key and what is wrong.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Invalid {
    /// The row's key.
    pub key: &'static str,
    /// What is wrong with its value.
    pub problem: Problem,
}

/// What is wrong with a value. The messages name the value, not the key.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Problem {
    /// NaN or infinite.
    NotFinite(f64),
    /// Zero or negative.
    NotPositive(f64),
    /// Positive but below the smallest normal `f64`.
    Subnormal(f64),
    /// Outside its interval.
    Outside {
        /// The value.
        value: f64,
        /// Where it must lie.
        range: Interval,
    },
    /// Above the value of another key.
    Above {
        /// The value.
        value: f64,
        /// The other key.
        key: &'static str,
        /// The other key's value.
        limit: f64,
    },
    /// A count below its minimum.
    TooFew {
        /// The count.
        value: u64,
        /// The minimum.
        min: u64,
    },
    /// A count outside its range.
    CountOutside {
        /// The count.
        value: u64,
        /// The minimum.
        min: u64,
        /// The maximum.
        max: u64,
    },
    /// A universe step whose universe is too wide or too narrow.
    WidthOutside {
        /// The step.
        step: f64,
        /// The universe's width, `(points − 1) · step`.
        width: f64,
        /// Where the width must lie.
        range: Interval,
    },
    /// A relation names a key its table has no real row for: a mistake in the table.
    UnknownKey(&'static str),
}

impl Problem {
    /// The offending value (counts as `f64`; NaN for [`Problem::UnknownKey`]).
    pub fn value(&self) -> f64 {
        match *self {
            Problem::NotFinite(v) | Problem::NotPositive(v) | Problem::Subnormal(v) => v,
            Problem::Outside { value, .. } | Problem::Above { value, .. } => value,
            Problem::TooFew { value, .. } | Problem::CountOutside { value, .. } => value as f64,
            Problem::WidthOutside { step, .. } => step,
            Problem::UnknownKey(_) => f64::NAN,
        }
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Problem::NotFinite(v) => write!(f, "{v} is not a finite number"),
            Problem::NotPositive(v) => write!(f, "{v} is not positive"),
            Problem::Subnormal(v) => {
                write!(f, "{v:e} is subnormal (below {:e})", f64::MIN_POSITIVE)
            }
            Problem::Outside { value, range } => {
                write!(f, "{} is outside {range}", Short(value))
            }
            Problem::Above { value, key, limit } => write!(f, "{value} is above {key} = {limit}"),
            Problem::TooFew { min, .. } => write!(f, "must be at least {min}"),
            Problem::CountOutside { value, min, max } => {
                write!(f, "{value} is outside {min}..={max}")
            }
            Problem::WidthOutside { step, width, range } => write!(
                f,
                "{step:e} makes the universe {width:e} wide, outside {range}"
            ),
            Problem::UnknownKey(key) => write!(f, "is checked against `{key}`, which has no check"),
        }
    }
}

impl fmt::Display for Invalid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}`: {}", self.key, self.problem)
    }
}

impl From<Invalid> for crate::Error {
    fn from(e: Invalid) -> Self {
        crate::Error::InvalidParameter {
            name: e.key,
            value: e.problem.value(),
        }
    }
}

#[cfg(test)]
mod tests;
