//! Checks of lists of values (grids, actions, scaling points), which a row of a table cannot
//! state: each element finite, the list strictly increasing, inside a universe; names distinct.

use super::bounds::{SLOPE, SLOPE_RANGE};
use crate::scalar::Scalar;
use core::fmt;

/// What is wrong with a list. The messages name the element, not the key.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ListProblem {
    /// The list has no element.
    Empty,
    /// An element is NaN or infinite.
    NotFinite {
        /// Its index.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// An element is not greater than the one before.
    NotIncreasing {
        /// Its index.
        index: usize,
        /// Its value.
        value: f64,
        /// The value before it.
        before: f64,
    },
    /// An element lies outside the universe.
    Outside {
        /// Its index.
        index: usize,
        /// Its value.
        value: f64,
        /// The universe's smallest point.
        min: f64,
        /// The universe's largest point.
        max: f64,
    },
    /// A scaling point has a non-finite position or slope.
    PointNotFinite(usize),
    /// A scaling point has a slope that is not positive.
    SlopeNotPositive(usize),
    /// A scaling point has a slope outside [`SLOPE`].
    SlopeOutside {
        /// Its index.
        index: usize,
        /// The slope.
        value: f64,
    },
    /// Two dimensions have one name.
    SameName {
        /// The second dimension with it.
        index: usize,
        /// The first.
        first: usize,
    },
    /// A scaling point's position is not greater than the one before.
    PointNotIncreasing {
        /// Its index.
        index: usize,
        /// Its position.
        point: f64,
    },
}

/// A non-empty list of finite values in strictly increasing order.
///
/// # Errors
/// The first element that breaks it.
pub fn increasing(values: &[f64]) -> Result<(), ListProblem> {
    increasing_in(values.iter().copied())
}

/// [`increasing`] over values read one by one, compared in their own type (a model's values in
/// its scalar type, without converting each to `f64`).
///
/// # Errors
/// As [`increasing`].
pub fn increasing_in<S: Scalar>(values: impl IntoIterator<Item = S>) -> Result<(), ListProblem> {
    let mut before: Option<S> = None;
    for (index, value) in values.into_iter().enumerate() {
        if !value.is_finite() {
            return Err(ListProblem::NotFinite {
                index,
                value: value.to_f64(),
            });
        }
        match before {
            Some(b) if b >= value => {
                return Err(ListProblem::NotIncreasing {
                    index,
                    value: value.to_f64(),
                    before: b.to_f64(),
                })
            }
            _ => before = Some(value),
        }
    }
    match before {
        None => Err(ListProblem::Empty),
        Some(_) => Ok(()),
    }
}

/// Every value lies in `[min, max]`.
///
/// # Errors
/// The first value outside.
pub fn inside(values: &[f64], min: f64, max: f64) -> Result<(), ListProblem> {
    inside_in(values.iter().copied(), min, max)
}

/// [`inside`] over values read one by one, compared in their own type.
///
/// # Errors
/// As [`inside`].
pub fn inside_in<S: Scalar>(
    values: impl IntoIterator<Item = S>,
    min: S,
    max: S,
) -> Result<(), ListProblem> {
    match values
        .into_iter()
        .enumerate()
        .find(|&(_, v)| !(v >= min && v <= max))
    {
        Some((index, value)) => Err(ListProblem::Outside {
            index,
            value: value.to_f64(),
            min: min.to_f64(),
            max: max.to_f64(),
        }),
        None => Ok(()),
    }
}

/// No two of `names` are the same (empty names, unnamed dimensions, aside).
///
/// # Errors
/// [`ListProblem::SameName`] for the first repeated one.
pub fn distinct(names: &[&str]) -> Result<(), ListProblem> {
    for (index, name) in names.iter().enumerate() {
        let first = names
            .get(..index)
            .and_then(|before| before.iter().position(|n| n == name));
        if let (false, Some(first)) = (name.is_empty(), first) {
            return Err(ListProblem::SameName { index, first });
        }
    }
    Ok(())
}

/// Scaling points `[position, left slope, right slope]`: a non-empty list, finite, slopes in
/// [`SLOPE`], strictly increasing positions.
///
/// # Errors
/// The first point that breaks it.
pub fn scaling(points: &[[f64; 3]]) -> Result<(), ListProblem> {
    if points.is_empty() {
        return Err(ListProblem::Empty);
    }
    scaling_in(points.iter().copied())
}

/// [`scaling`] over points read one by one, which may be none (a constant slope of one).
///
/// # Errors
/// As [`scaling`].
pub fn scaling_in(points: impl IntoIterator<Item = [f64; 3]>) -> Result<(), ListProblem> {
    let mut before = None;
    for (index, [point, left, right]) in points.into_iter().enumerate() {
        if !(point.is_finite() && left.is_finite() && right.is_finite()) {
            return Err(ListProblem::PointNotFinite(index));
        }
        if left <= 0.0 || right <= 0.0 {
            return Err(ListProblem::SlopeNotPositive(index));
        }
        for value in [left, right] {
            if super::real(value, SLOPE).is_err() {
                return Err(ListProblem::SlopeOutside { index, value });
            }
        }
        if before.is_some_and(|before| before >= point) {
            return Err(ListProblem::PointNotIncreasing { index, point });
        }
        before = Some(point);
    }
    Ok(())
}

impl fmt::Display for ListProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ListProblem::Empty => write!(f, "is empty"),
            ListProblem::NotFinite { index, value } => {
                write!(f, "value {index} ({value}) is not finite")
            }
            ListProblem::NotIncreasing {
                index,
                value,
                before,
            } => write!(
                f,
                "value {index} ({value}) is not greater than value {} ({before})",
                index.saturating_sub(1)
            ),
            ListProblem::Outside {
                index,
                value,
                min,
                max,
            } => write!(
                f,
                "value {index} ({value}) lies outside the universe [{min}, {max}]"
            ),
            ListProblem::PointNotFinite(index) => {
                write!(f, "point {index} has a non-finite entry")
            }
            ListProblem::SlopeNotPositive(index) => {
                write!(f, "point {index} has a slope that is not positive")
            }
            ListProblem::SlopeOutside { index, value } => {
                write!(
                    f,
                    "point {index} has a slope {value:e} outside {SLOPE_RANGE}"
                )
            }
            ListProblem::SameName { index, first } => {
                write!(f, "dimension {index} has the name of dimension {first}")
            }
            ListProblem::PointNotIncreasing { index, point } => {
                write!(
                    f,
                    "point {index} ({point}) is not greater than the one before"
                )
            }
        }
    }
}
