//! The decoder: a model file, read in place one postcard item at a time, straight into the parts
//! of a controller (its space, rule base and observation grids), one section per function.

use super::checks;
use super::error::ModelError;
use super::wire::{frame, ModelScalar, WireProvenance, FIXED_HEADER, TRAILER};
use crate::env::ObservationGrid;
use crate::error::Error;
use crate::rule::Rule;
use crate::rulebase::RuleBase;
use crate::scalar::ScalarKind;
use crate::space::{PowerMode, Shepard, Space};
use crate::universe::{ScalingPoint, Universe};
use heapless::Vec;
use serde::Deserialize;

/// Names and linguistic terms met while loading (borrowed from the file).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Text<'a> {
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
}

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
    /// Total file length.
    pub bytes: u32,
    /// Bytes before the rule section (fixed header and postcard header).
    pub header_bytes: u32,
    /// Bytes of the rule section (count and rules).
    pub rule_bytes: u32,
    /// The longest list of points in the file (a universe, its scaling points, a grid, the
    /// action set): the least `P` of a controller that loads it.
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
    /// assert_eq!(info.capacities(), [3, 128, 41]);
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
    pub space: &'c mut Space<S, D, P>,
    pub rules: &'c mut RuleBase<S, D, N>,
    pub grids: &'c mut Vec<ObservationGrid<P>, D>,
}

/// The payload header: what comes before the dimensions.
struct Header {
    states: u8,
    actions: u16,
    shepard: Shepard,
}

/// A cursor over the payload (the file without its CRC), for byte offsets in errors.
struct Reader<'a> {
    all: &'a [u8],
    rest: &'a [u8],
    /// The longest list of points read so far.
    points: u16,
}

/// Decodes `bytes` into `parts`, handing names and terms to `text`.
///
/// # Errors
/// As [`super::Controller::load`].
pub(super) fn decode<'a, S: ModelScalar, const D: usize, const N: usize, const P: usize>(
    bytes: &'a [u8],
    parts: Parts<'_, S, D, N, P>,
    text: &mut dyn FnMut(Text<'a>),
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
    let Parts {
        space,
        rules,
        grids,
    } = parts;
    // The space, the grids and the actions are read straight into the controller: built
    // elsewhere and moved in, each would put its whole capacity on the stack.
    let (universes, actions) = space.parts_mut();
    let mut names = [""; D];
    for ((k, universe), slot) in universes.iter_mut().enumerate().zip(names.iter_mut()) {
        let dim = k as u8;
        let name: &'a str = r.take("a dimension name")?;
        text(Text::Name { dim, name });
        *slot = name;
        r.universe(dim, universe)?;
        let terms = if k + 1 < D {
            let n = r.grid(dim, grids)?;
            if let Some(grid) = grids.last() {
                checks::grid(dim, grid, universe)?;
            }
            n
        } else {
            header.actions
        };
        r.terms(dim, terms, text)?;
    }
    checks::names(&names)?;
    r.actions(header.actions, actions)?;
    if let Some(universe) = universes.last() {
        checks::actions((D - 1) as u8, actions, universe)?;
    }
    space.finish(header.shepard)?;
    let header_bytes = r.offset();
    let count = r.rules(space, rules)?;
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
        bytes: frame.len,
        header_bytes,
        rule_bytes: r.offset() - header_bytes,
        points: r.points,
    })
}

fn too_many(dim: u8, what: &'static str, count: u16, capacity: usize) -> ModelError {
    ModelError::TooManyPoints {
        dim,
        what,
        count: u32::from(count),
        capacity: capacity as u32,
    }
}

impl<'a> Reader<'a> {
    /// Notes a list of `n` points.
    fn count(&mut self, n: u16) -> u16 {
        self.points = self.points.max(n);
        n
    }

    fn offset(&self) -> u32 {
        (self.all.len() - self.rest.len()) as u32
    }

    fn take<T: Deserialize<'a>>(&mut self, what: &'static str) -> Result<T, ModelError> {
        let offset = self.offset();
        let (v, rest) = postcard::take_from_bytes::<T>(self.rest)
            .map_err(|_| ModelError::Malformed { offset, what })?;
        self.rest = rest;
        Ok(v)
    }

    fn scalar<S: ModelScalar>(&mut self, what: &'static str) -> Result<S, ModelError> {
        let offset = self.offset();
        let (raw, rest) = postcard::take_from_bytes::<S::Raw>(self.rest)
            .map_err(|_| ModelError::Malformed { offset, what })?;
        self.rest = rest;
        Ok(S::from_raw(raw))
    }

    /// State dimensions, actions and the Shepard weighting, checked against `D` and `P`.
    fn header<const D: usize, const P: usize>(&mut self) -> Result<Header, ModelError> {
        let states: u8 = self.take("the number of state dimensions")?;
        if usize::from(states) + 1 != D {
            return Err(ModelError::WrongDimensions {
                file: states,
                target: (D - 1) as u8,
            });
        }
        let actions: u16 = self.take("the number of actions")?;
        self.count(actions);
        if usize::from(actions) > P {
            return Err(too_many(states, "actions", actions, P));
        }
        let power: u32 = self.take("the Shepard power")?;
        let mode = match self.take::<u8>("the power mode")? {
            0 => PowerMode::Multiplied,
            1 => PowerMode::Exact,
            _ => {
                return Err(ModelError::Malformed {
                    offset: self.offset().saturating_sub(1),
                    what: "the power mode (0 or 1)",
                })
            }
        };
        let shepard = Shepard { power, mode };
        checks::shepard(shepard)?;
        Ok(Header {
            states,
            actions,
            shepard,
        })
    }

    /// A universe and its scaling points, regenerated in place.
    fn universe<S: ModelScalar, const P: usize>(
        &mut self,
        dim: u8,
        universe: &mut Universe<S, P>,
    ) -> Result<(), Error> {
        let points = self.take("the universe size")?;
        let points = self.count(points);
        if usize::from(points) > P {
            return Err(too_many(dim, "universe points", points, P).into());
        }
        let step: S = self.scalar("the universe step")?;
        let n_scaling = self.take("the number of scaling points")?;
        let n_scaling = self.count(n_scaling);
        // The one buffer of the capacity left: `Universe::regenerate` reads its scaling points
        // as a slice.
        let mut scaling: Vec<ScalingPoint<S>, P> = Vec::new();
        for _ in 0..n_scaling {
            let point = self.scalar("a scaling point")?;
            let left = self.scalar("a scaling slope")?;
            let right = self.scalar("a scaling slope")?;
            scaling
                .push(ScalingPoint { point, left, right })
                .map_err(|_| too_many(dim, "scaling points", n_scaling, P))?;
        }
        checks::universe(dim, points, step, &scaling)?;
        universe.regenerate(usize::from(points), step, &scaling, dim)?;
        checks::built(dim, universe).map_err(Error::from)
    }

    /// A state dimension's observation grid, appended to `grids`; returns its number of points.
    fn grid<const D: usize, const P: usize>(
        &mut self,
        dim: u8,
        grids: &mut Vec<ObservationGrid<P>, D>,
    ) -> Result<u16, Error> {
        let n_grid = self.take("the number of grid points")?;
        let n_grid = self.count(n_grid);
        // `D − 1` grids in a vector of capacity `D`: neither error can occur.
        let no_grid = ModelError::Malformed {
            offset: self.offset(),
            what: "a grid",
        };
        grids.push(ObservationGrid::empty()).map_err(|_| no_grid)?;
        let grid = grids.last_mut().ok_or(no_grid)?;
        for _ in 0..n_grid {
            let g: f64 = self.take("a grid point")?;
            grid.values_mut()
                .push(g)
                .map_err(|_| too_many(dim, "grid points", n_grid, P))?;
        }
        let grid_step: f64 = self.take("the grid step")?;
        grid.finish(grid_step, dim)?;
        Ok(n_grid)
    }

    /// A dimension's linguistic terms: none, or `expected` of them.
    fn terms(
        &mut self,
        dim: u8,
        expected: u16,
        text: &mut dyn FnMut(Text<'a>),
    ) -> Result<(), ModelError> {
        let n_terms: u16 = self.take("the number of terms")?;
        if n_terms != 0 && n_terms != expected {
            return Err(ModelError::Malformed {
                offset: self.offset(),
                what: "terms: their number differs from the grid's",
            });
        }
        for index in 0..n_terms {
            let term: &'a str = self.take("a term")?;
            text(Text::Term { dim, index, term });
        }
        Ok(())
    }

    /// The action values, into the space's action set.
    fn actions<S: ModelScalar, const P: usize>(
        &mut self,
        count: u16,
        actions: &mut Vec<S, P>,
    ) -> Result<(), ModelError> {
        actions.clear();
        for _ in 0..count {
            let a = self.scalar("an action value")?;
            // At most `P` actions, checked with the header.
            let _ = actions.push(a);
        }
        Ok(())
    }

    /// The rule section, into `rules`; returns the number of rules.
    fn rules<S: ModelScalar, const D: usize, const N: usize, const P: usize>(
        &mut self,
        space: &Space<S, D, P>,
        rules: &mut RuleBase<S, D, N>,
    ) -> Result<u32, Error> {
        let count: u32 = self.take("the number of rules")?;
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
                *a = self.scalar("a rule antecedent")?;
            }
            if let Some(&action) = antecedents.last() {
                checks::rule_action(i, action, space.actions())?;
            }
            let q = self.scalar("a rule consequent")?;
            let provenance: WireProvenance = self.take("a rule provenance")?;
            rules.push(
                space,
                Rule {
                    antecedents,
                    q,
                    provenance: provenance.into(),
                },
            )?;
        }
        Ok(count)
    }
}
