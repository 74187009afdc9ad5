//! The checks a model gets at load: a profile's own ([`crate::check`], the same functions), on the
//! values as the model holds them, and the format's (the universe and the vague environment as
//! regenerated in the model's scalar type, rules on action values, a rule base at all).

use super::error::ModelError;
use super::wire::ModelScalar;
use crate::check::bounds;
use crate::check::list::{self, ListProblem};
use crate::space::Shepard;
use crate::universe::ScalingPoint;

/// The Shepard power, as a profile's `shepard_power`.
pub(super) fn shepard(shepard: Shepard) -> Result<(), ModelError> {
    bounds::shepard_power(shepard.power)
        .map_err(|invalid| ModelError::Refused { dim: None, invalid })
}

/// A universe before it is built: its size, step and width as a profile's, its scaling points as
/// a profile's list, and its width representable in `S` (else fixed point would saturate it).
pub(super) fn universe<S: ModelScalar>(
    dim: u8,
    points: u16,
    step: S,
    scaling: &[ScalingPoint<S>],
) -> Result<(), ModelError> {
    let step = step.to_f64();
    bounds::universe(u64::from(points), step).map_err(|invalid| ModelError::Refused {
        dim: Some(dim),
        invalid,
    })?;
    let as_f64 = |p: &ScalingPoint<S>| [p.point.to_f64(), p.left.to_f64(), p.right.to_f64()];
    list::scaling_in(scaling.iter().map(as_f64)).map_err(in_list(dim, "scaling"))?;
    width_fits::<S>(dim, points, step)
}

/// The width `(points − 1) · step` of a universe is representable in `S` (the encoder refuses to
/// write, and the loader to load, a universe that fixed point would saturate).
pub(super) fn width_fits<S: ModelScalar>(
    dim: u8,
    points: u16,
    step: f64,
) -> Result<(), ModelError> {
    let width = f64::from(points.saturating_sub(1)) * step;
    match S::checked_from_f64(width) {
        Some(_) => Ok(()),
        None => Err(ModelError::ValueOutOfRange {
            what: "universe width of dimension",
            index: u32::from(dim),
            value: width,
        }),
    }
}

/// A universe as generated in `S`, its points and its vague environment walked: both strictly
/// increasing and finite (a saturated, overflowed or zero-width one is not).
pub(super) fn walked<S: crate::scalar::Scalar>(
    dim: u8,
    points: impl Iterator<Item = S>,
    ve: impl Iterator<Item = S>,
) -> Result<(), ModelError> {
    list::increasing_in(points).map_err(in_list(dim, "universe points"))?;
    list::increasing_in(ve).map_err(in_list(dim, "vague environment"))
}

/// An observation grid: strictly increasing and inside its universe `[min, max]`, as a
/// profile's `grid`.
pub(super) fn grid<S: ModelScalar>(
    dim: u8,
    grid: &[f64],
    min: S,
    max: S,
) -> Result<(), ModelError> {
    list::increasing(grid).map_err(in_list(dim, "grid"))?;
    list::inside(grid, min.to_f64(), max.to_f64()).map_err(in_list(dim, "grid"))
}

/// The action values: strictly increasing and inside the action universe `[min, max]`, as a
/// profile's.
pub(super) fn actions<S: ModelScalar>(
    dim: u8,
    actions: &[S],
    min: S,
    max: S,
) -> Result<(), ModelError> {
    let values = || actions.iter().copied();
    list::increasing_in(values()).map_err(in_list(dim, "actions"))?;
    list::inside_in(values(), min, max).map_err(in_list(dim, "actions"))
}

/// The dimension names, distinct as a profile's.
pub(super) fn names(names: &[&str]) -> Result<(), ModelError> {
    list::distinct(names).map_err(|problem| {
        let dim = match problem {
            ListProblem::SameName { index, .. } => index as u8,
            _ => 0,
        };
        ModelError::List {
            dim,
            what: "names",
            problem,
        }
    })
}

/// Rule `rule`'s action coordinate is one of the action values.
pub(super) fn rule_action<S: ModelScalar>(
    rule: u32,
    action: S,
    actions: &[S],
) -> Result<(), ModelError> {
    if actions.contains(&action) {
        Ok(())
    } else {
        Err(ModelError::NotAnAction {
            rule,
            value: action.to_f64(),
        })
    }
}

fn in_list(dim: u8, what: &'static str) -> impl Fn(ListProblem) -> ModelError {
    move |problem| ModelError::List { dim, what, problem }
}
