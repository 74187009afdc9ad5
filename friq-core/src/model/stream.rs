//! A model's universe as its generating parameters (points, step, scaling points), streamed
//! rather than stored: any point, and the universe index of any value, in constant time; the
//! vague-environment values by one walk of the trapezoid recurrence. The arithmetic is
//! [`Universe`](crate::universe::Universe)'s own, so every index and VE value has its bits.

use super::checks;
use super::error::ModelError;
use crate::error::{Error, Result};
use crate::scalar::Scalar;
use crate::universe::{
    check_points_within, check_scaling, nearest_index, point_at, ScalingPoint, VeWalk,
};
use heapless::Vec;

/// One dimension's universe, by its parameters; `P` bounds its scaling points.
#[derive(Clone, Debug)]
pub(super) struct Streamed<S, const P: usize> {
    n: usize,
    step: S,
    scaling: Vec<ScalingPoint<S>, P>,
    min: S,
    max: S,
    resolution: S,
}

impl<S: Scalar, const P: usize> Streamed<S, P> {
    /// No universe yet.
    pub fn empty() -> Self {
        Self {
            n: 0,
            step: S::ZERO,
            scaling: Vec::new(),
            min: S::ZERO,
            max: S::ZERO,
            resolution: S::ONE,
        }
    }

    /// The scaling points, to be filled before [`Streamed::build`].
    pub fn scaling_mut(&mut self) -> &mut Vec<ScalingPoint<S>, P> {
        &mut self.scaling
    }

    /// The universe of `n` points with step `step` and the scaling points written, refused as
    /// [`Universe::regenerate`](crate::universe::Universe::regenerate) refuses it, then as a
    /// model's universe is checked (points and vague environment strictly increasing in `S`).
    ///
    /// # Errors
    /// As `Universe::regenerate` (with no capacity but the format's `u16`), then
    /// [`ModelError::List`].
    pub fn build(&mut self, n: usize, step: S, dim: u8) -> Result<()> {
        let most = usize::from(u16::MAX);
        if n < 2 || n > most {
            return Err(Error::InvalidUniverse {
                dim,
                points: n as u32,
                capacity: most as u32,
            });
        }
        check_points_within(n, step, dim, most)?;
        check_scaling(&self.scaling, dim)?;
        self.n = n;
        self.step = step;
        self.min = point_at(n, step, 0);
        self.max = point_at(n, step, n - 1);
        self.resolution = (self.max - self.min) / S::from_f64((n - 1) as f64);
        let points = self.walk().map(|(x, _)| x);
        let ves = self.walk().map(|(_, v)| v);
        checks::walked(dim, points, ves).map_err(Error::from)
    }

    /// Smallest point.
    pub fn min(&self) -> S {
        self.min
    }

    /// Largest point.
    pub fn max(&self) -> S {
        self.max
    }

    /// The points and VE values, in order.
    pub fn walk(&self) -> VeWalk<'_, S> {
        VeWalk::new(self.n, self.step, &self.scaling)
    }

    /// [`Universe::index`](crate::universe::Universe::index) of `x`, with its errors.
    ///
    /// # Errors
    /// [`Error::NotFinite`], [`Error::OutsideUniverse`].
    pub fn index(&self, x: S, dim: u8) -> Result<u16> {
        if !x.is_finite() {
            return Err(Error::NotFinite {
                dim,
                value: x.to_f64(),
            });
        }
        if x < self.min || x > self.max {
            return Err(Error::OutsideUniverse {
                dim,
                value: x.to_f64(),
                min: self.min.to_f64(),
                max: self.max.to_f64(),
            });
        }
        let (n, step) = (self.n, self.step);
        Ok(nearest_index(x, self.min, self.resolution, n, |i| {
            (i < n).then(|| point_at(n, step, i))
        }))
    }

    /// The VE values at `indices` (non-decreasing, each below the size), in their order, into
    /// `out`: one walk.
    pub fn ve_at_sorted<const Q: usize>(
        &self,
        indices: &[u16],
        out: &mut Vec<S, Q>,
    ) -> core::result::Result<(), ModelError> {
        out.clear();
        let mut wanted = indices.iter().peekable();
        for (j, (_, ve)) in self.walk().enumerate() {
            while wanted.next_if(|&&i| usize::from(i) == j).is_some() {
                out.push(ve).map_err(|_| ModelError::Malformed {
                    offset: 0,
                    what: "more located values than the capacity",
                })?;
            }
            if wanted.peek().is_none() {
                break;
            }
        }
        Ok(())
    }

    /// The VE value at universe index `i`: a walk up to it.
    pub fn ve_at(&self, i: u16) -> S {
        self.walk()
            .nth(usize::from(i))
            .map_or(S::ZERO, |(_, ve)| ve)
    }
}
