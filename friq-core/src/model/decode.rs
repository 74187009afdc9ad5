//! The decoder: a model file, read in place one postcard item at a time, straight into the parts
//! of a controller (its quantization levels, action set and rule base). Universes are streamed
//! ([`Streamed`]): only the VE values and indices at the levels, the actions and the rules are
//! kept.

use super::checks;
use super::error::ModelError;
use super::quantize::{LevelError, Levels};
use super::reader::{too_many, Reader};
use super::record::{QuantizerSpec, Recorded};
use super::stream::Streamed;
use super::wire::{frame, ModelScalar, WireProvenance, DONT_CARE_VERSION, FIXED_HEADER, TRAILER};
use crate::env::ObservationGrid;
use crate::error::Error;
use crate::rule::{DontCare, Rule};
use crate::rulebase::{RuleBase, DONT_CARE};
use crate::scalar::ScalarKind;
use crate::space::{Located, Shepard, Space};
use crate::universe::ScalingPoint;
use heapless::Vec;

/// What a load meets besides the controller's parts, in file order: names and terms (borrowed
/// from the file), and each dimension's universe, scaling points and observation grid (for a
/// host that rebuilds the training space or shows them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Item<'a> {
    /// The name of dimension `dim` (the action is the last).
    Name {
        /// Dimension.
        dim: u8,
        /// Its name.
        name: &'a str,
    },
    /// The linguistic term of grid point (or action) `index` of dimension `dim`.
    Term {
        /// Dimension.
        dim: u8,
        /// Grid point or action index.
        index: u16,
        /// The term.
        term: &'a str,
    },
    /// Dimension `dim`'s universe: `points` points `step` apart, centred on zero.
    Universe {
        /// Dimension.
        dim: u8,
        /// Number of points.
        points: u16,
        /// The step, in the model's scalar type, as `f64`.
        step: f64,
    },
    /// One scaling point of dimension `dim` (in the model's scalar type, as `f64`).
    Scaling {
        /// Dimension.
        dim: u8,
        /// The point.
        point: ScalingPoint<f64>,
    },
    /// Observation grid point `index` of state dimension `dim`.
    GridPoint {
        /// Dimension.
        dim: u8,
        /// Index.
        index: u16,
        /// Value.
        value: f64,
    },
    /// The grid step of state dimension `dim`, after its points.
    GridStep {
        /// Dimension.
        dim: u8,
        /// The step.
        step: f64,
    },
}

/// The names and terms of a load: [`Item`] (the former name).
pub type Text<'a> = Item<'a>;

/// What a successful load found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelInfo {
    /// Format version.
    pub version: u16,
    /// Scalar kind.
    pub kind: ScalarKind,
    /// State dimensions.
    pub states: u8,
    /// Actions.
    pub actions: u16,
    /// Rules.
    pub rules: u32,
    /// Shepard weighting.
    pub shepard: Shepard,
    /// The quantizer of the observations (a version-1 file's is the grid quantizer).
    pub quantizer: QuantizerSpec,
    /// The plant, start state and step limit (`None` for a version-1 file, which does not
    /// record them).
    pub recorded: Option<Recorded>,
    /// Total file length.
    pub bytes: u32,
    /// Bytes before the rule section (fixed header and postcard header).
    pub header_bytes: u32,
    /// Bytes of the rule section (count and rules).
    pub rule_bytes: u32,
    /// The longest list the controller holds or reads (a dimension's quantization levels, its
    /// scaling points or grid, the action set): the least `P` of a controller that loads it.
    pub points: u16,
}

impl ModelInfo {
    /// The least capacities `[D, N, P]` of a [`Controller`](super::Controller) that loads this
    /// model: its antecedents, its rules rounded up to a power of two (at least 2), and
    /// [`ModelInfo::points`].
    ///
    /// ```
    /// use friq_core::model::Controller;
    ///
    /// # fn main() -> Result<(), friq_core::Error> {
    /// let bytes = include_bytes!("../../../fixtures/models/reference-f32.friq");
    /// let mut c: Box<Controller<f32, 3, 1024, 64>> = Box::default();
    /// let info = c.load(bytes)?;
    /// assert_eq!(info.capacities(), [3, 128, 10]);
    /// # Ok(())
    /// # }
    /// ```
    pub fn capacities(&self) -> [usize; 3] {
        let rules = (self.rules as usize).max(2);
        [
            usize::from(self.states) + 1,
            rules.checked_next_power_of_two().unwrap_or(rules),
            usize::from(self.points),
        ]
    }
}

/// Where a load writes: the parts of a controller, emptied by the caller.
pub(super) struct Parts<'c, S, const D: usize, const N: usize, const P: usize> {
    /// The action set and Shepard weighting (its universes stay unbuilt).
    pub space: &'c mut Space<S, D, P>,
    pub rules: &'c mut RuleBase<S, D, N>,
    /// One per antecedent; the action's stays empty.
    pub levels: &'c mut [Levels<S, P>; D],
}

/// Decodes `bytes` into `parts`, handing names, terms, universes and grids to `item`.
///
/// # Errors
/// As [`super::Controller::load`].
pub(super) fn decode<'a, S: ModelScalar, const D: usize, const N: usize, const P: usize>(
    bytes: &'a [u8],
    parts: Parts<'_, S, D, N, P>,
    item: &mut dyn FnMut(Item<'a>),
) -> Result<ModelInfo, Error> {
    let frame = frame(bytes)?;
    if frame.kind != S::KIND {
        return Err(ModelError::WrongScalarKind {
            file: frame.kind,
            target: S::KIND,
        }
        .into());
    }
    let payload = bytes
        .get(..bytes.len() - TRAILER)
        .ok_or(ModelError::Truncated {
            expected: frame.len,
            found: bytes.len() as u32,
        })?;
    let mut r = Reader {
        all: payload,
        rest: payload.get(FIXED_HEADER..).unwrap_or(&[]),
        points: 0,
    };
    let header = r.header::<D, P>()?;
    let (recorded, quantizer) = if frame.version >= 2 {
        let (recorded, quantizer) = r.record(header.states)?;
        (Some(recorded), quantizer)
    } else {
        (None, QuantizerSpec::Grid)
    };
    let Parts {
        space,
        rules,
        levels,
    } = parts;
    let mut universes: [Streamed<S, P>; D] = core::array::from_fn(|_| Streamed::empty());
    let mut names = [""; D];
    for (k, (universe, slot)) in universes.iter_mut().zip(names.iter_mut()).enumerate() {
        let dim = k as u8;
        let name: &'a str = r.take("a dimension name")?;
        item(Item::Name { dim, name });
        *slot = name;
        universe_section(&mut r, dim, universe, item)?;
        let terms = match levels.get_mut(k).filter(|_| k + 1 < D) {
            Some(level) => {
                let grid = grid_section(&mut r, dim, universe, item)?;
                build_levels(dim, &grid, quantizer, universe, level)?;
                r.count(level.values().len() as u16);
                grid.values().len() as u16
            }
            None => header.actions,
        };
        r.terms(dim, terms, item)?;
    }
    checks::names(&names)?;
    let actions = actions_section(&mut r, header.actions, header.shepard, &universes, space)?;
    let header_bytes = r.offset();
    let masks = frame.version >= DONT_CARE_VERSION;
    let count = rules_section(&mut r, actions, &universes, levels, rules, masks)?;
    if !r.rest.is_empty() {
        return Err(ModelError::Malformed {
            offset: r.offset(),
            what: "the CRC (the rules end before it)",
        }
        .into());
    }
    Ok(ModelInfo {
        version: frame.version,
        kind: frame.kind,
        states: header.states,
        actions: header.actions,
        rules: count,
        shepard: header.shepard,
        quantizer,
        recorded,
        bytes: frame.len,
        header_bytes,
        rule_bytes: r.offset() - header_bytes,
        points: r.points,
    })
}

/// A universe and its scaling points, checked and streamed.
fn universe_section<'a, S: ModelScalar, const P: usize>(
    r: &mut Reader<'a>,
    dim: u8,
    universe: &mut Streamed<S, P>,
    item: &mut dyn FnMut(Item<'a>),
) -> Result<(), Error> {
    let points: u16 = r.take("the universe size")?;
    let step: S = r.scalar("the universe step")?;
    item(Item::Universe {
        dim,
        points,
        step: step.to_f64(),
    });
    let n_scaling = r.take("the number of scaling points")?;
    let n_scaling = r.count(n_scaling);
    let scaling = universe.scaling_mut();
    scaling.clear();
    for _ in 0..n_scaling {
        let point: ScalingPoint<S> = ScalingPoint {
            point: r.scalar("a scaling point")?,
            left: r.scalar("a scaling slope")?,
            right: r.scalar("a scaling slope")?,
        };
        item(Item::Scaling {
            dim,
            point: ScalingPoint {
                point: point.point.to_f64(),
                left: point.left.to_f64(),
                right: point.right.to_f64(),
            },
        });
        scaling
            .push(point)
            .map_err(|_| too_many(dim, "scaling points", n_scaling, P))?;
    }
    checks::universe(dim, points, step, scaling)?;
    universe.build(usize::from(points), step, dim)
}

/// A state dimension's observation grid, checked inside its universe.
fn grid_section<'a, S: ModelScalar, const P: usize>(
    r: &mut Reader<'a>,
    dim: u8,
    universe: &Streamed<S, P>,
    item: &mut dyn FnMut(Item<'a>),
) -> Result<ObservationGrid<P>, Error> {
    let n_grid = r.take("the number of grid points")?;
    let n_grid = r.count(n_grid);
    let mut grid = ObservationGrid::empty();
    for index in 0..n_grid {
        let value: f64 = r.take("a grid point")?;
        item(Item::GridPoint { dim, index, value });
        grid.values_mut()
            .push(value)
            .map_err(|_| too_many(dim, "grid points", n_grid, P))?;
    }
    let step: f64 = r.take("the grid step")?;
    item(Item::GridStep { dim, step });
    grid.finish(step, dim)?;
    checks::grid(dim, grid.values(), universe.min(), universe.max())?;
    Ok(grid)
}

/// Dimension `dim`'s quantization levels under `quantizer`, located in its universe.
fn build_levels<S: ModelScalar, const P: usize>(
    dim: u8,
    grid: &ObservationGrid<P>,
    quantizer: QuantizerSpec,
    universe: &Streamed<S, P>,
    levels: &mut Levels<S, P>,
) -> Result<(), Error> {
    let built = match quantizer {
        QuantizerSpec::Grid => {
            // Grid point `w` is reached where `(x + |G₀|) / step` reaches `w − ½`.
            let offset = grid.values().first().map_or(0.0, |g| g.abs());
            let estimate = |w: usize| (w as f64 - 0.5) * grid.step() - offset;
            levels.rebuild(|x| grid.quantize(x, dim).unwrap_or(x), estimate)
        }
        QuantizerSpec::CartPole(q) => {
            levels.rebuild(|x| q.quantize_dim(usize::from(dim), x), |_| f64::NAN)
        }
    };
    built.map_err(|e| match e {
        LevelError::TooMany(count) => too_many(dim, "quantization levels (at least)", count, P),
        LevelError::Unreachable { value } => ModelError::ValueOutOfRange {
            what: "quantization level of dimension",
            index: u32::from(dim),
            value,
        },
    })?;
    levels.locate(|v| universe.index(v, dim))?;
    let indices: Vec<u16, P> = levels.indices().iter().copied().collect();
    universe.ve_at_sorted(&indices, levels.ve_mut())?;
    Ok(())
}

/// The action values, located in the action universe (the last), into `space`.
fn actions_section<'s, S: ModelScalar, const D: usize, const P: usize>(
    r: &mut Reader<'_>,
    count: u16,
    shepard: Shepard,
    universes: &[Streamed<S, P>; D],
    space: &'s mut Space<S, D, P>,
) -> Result<&'s Space<S, D, P>, Error> {
    let dim = (D - 1) as u8;
    let universe = universes.last().ok_or(Error::InvalidActions { count: 0 })?;
    let (actions, index, ve) = space.located_actions_mut(shepard);
    for _ in 0..count {
        let a = r.scalar("an action value")?;
        // At most `P` actions, checked with the header.
        let _ = actions.push(a);
    }
    checks::actions(dim, actions, universe.min(), universe.max())?;
    if actions.is_empty() {
        return Err(Error::InvalidActions { count: 0 });
    }
    for &a in actions.iter() {
        let _ = index.push(universe.index(a, dim)?);
    }
    universe.ve_at_sorted(index, ve)?;
    Ok(space)
}

/// The rule section, located through the levels and actions (a walk of the universe for a
/// value on neither), into `rules`; returns the number of rules. With `masks` (version 3) each
/// rule ends in its don't-care set.
fn rules_section<S: ModelScalar, const D: usize, const N: usize, const P: usize>(
    r: &mut Reader<'_>,
    space: &Space<S, D, P>,
    universes: &[Streamed<S, P>; D],
    levels: &[Levels<S, P>; D],
    rules: &mut RuleBase<S, D, N>,
    masks: bool,
) -> Result<u32, Error> {
    let count: u32 = r.take("the number of rules")?;
    if count as usize > N {
        return Err(ModelError::TooManyRules {
            count,
            capacity: N as u32,
        }
        .into());
    }
    if count == 0 {
        return Err(ModelError::NoRules.into());
    }
    for i in 0..count {
        let mut antecedents = [S::ZERO; D];
        for a in antecedents.iter_mut() {
            *a = r.scalar("a rule antecedent")?;
        }
        if let Some(&action) = antecedents.last() {
            checks::rule_action(i, action, space.actions())?;
        }
        let q = r.scalar("a rule consequent")?;
        let provenance: WireProvenance = r.take("a rule provenance")?;
        let dont_care = if masks {
            dont_care_set(r, &antecedents)?
        } else {
            DontCare::NONE
        };
        let rule = Rule {
            antecedents,
            q,
            provenance: provenance.into(),
        };
        if rules.len() >= N {
            return Err(Error::CapacityExceeded { capacity: N as u32 });
        }
        if !q.is_finite() {
            return Err(Error::NotFinite {
                dim: D as u8,
                value: q.to_f64(),
            });
        }
        let located = locate_rule(&rule.antecedents, dont_care, space, universes, levels)?;
        rules.push_located(rule, &located)?;
    }
    Ok(count)
}

/// A rule's don't-care set (version 3): state antecedents only, each written as 0.
fn dont_care_set<S: ModelScalar, const D: usize>(
    r: &mut Reader<'_>,
    antecedents: &[S; D],
) -> Result<DontCare, Error> {
    let bits: u8 = r.take("a rule's don't-care set")?;
    let state_bits = ((1u16 << (D - 1).min(8)) - 1) as u8;
    if bits & !state_bits != 0 {
        return Err(Error::InvalidDontCare {
            dim: (bits & !state_bits).trailing_zeros() as u8,
        });
    }
    let dont_care = DontCare::from_bits(bits);
    let written = antecedents.iter().enumerate();
    if written
        .filter(|&(k, _)| dont_care.contains(k))
        .any(|(_, &x)| x != S::ZERO)
    {
        return Err(ModelError::Malformed {
            offset: r.offset(),
            what: "a don't-care antecedent that is not 0",
        }
        .into());
    }
    Ok(dont_care)
}

/// A rule's universe indices and VE values, as [`Space::locate`] of the full space gives them.
fn locate_rule<S: ModelScalar, const D: usize, const P: usize>(
    antecedents: &[S; D],
    dont_care: DontCare,
    space: &Space<S, D, P>,
    universes: &[Streamed<S, P>; D],
    levels: &[Levels<S, P>; D],
) -> Result<Located<S, D>, Error> {
    let mut located = Located {
        index: [0u16; D],
        ve: [S::ZERO; D],
    };
    for (k, ((&x, universe), level)) in antecedents.iter().zip(universes).zip(levels).enumerate() {
        if dont_care.contains(k) {
            if let Some(slot) = located.index.get_mut(k) {
                *slot = DONT_CARE;
            }
            continue;
        }
        let i = universe.index(x, k as u8)?;
        let known = if k + 1 == D {
            let at = space.action_indices().iter().position(|&j| j == i);
            at.and_then(|a| space.action_ves().get(a).copied())
        } else {
            level.ve_of_index(i)
        };
        if let (Some(slot), Some(v)) = (located.index.get_mut(k), located.ve.get_mut(k)) {
            *slot = i;
            *v = known.unwrap_or_else(|| universe.ve_at(i));
        }
    }
    Ok(located)
}
