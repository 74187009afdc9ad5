//! The benchmark plants, kept `no_std` so that the host's runs, the benches and the firmware all
//! step the very same dynamics, and the observation quantizers that feed them to FIVE.
//!
//! Plants always compute in `f64`; the controller's scalar type is independent of them.

pub mod acrobot;
pub mod cartpole;
pub mod gym_mountain_car;
pub mod mountain_car;

use crate::error::{Error, Result};
use heapless::Vec;

/// The trigonometric functions a plant uses. Results that must agree bit for bit between host
/// and device need the same implementation on both ([`LibmTrig`] is available everywhere; the
/// host also offers the platform's C library).
pub trait Trig {
    /// Sine.
    fn sin(x: f64) -> f64;
    /// Cosine.
    fn cos(x: f64) -> f64;
}

/// `sin`/`cos` from the pure-Rust `libm` crate (a port of musl's).
#[derive(Clone, Copy, Debug, Default)]
pub struct LibmTrig;

impl Trig for LibmTrig {
    #[inline]
    fn sin(x: f64) -> f64 {
        libm::sin(x)
    }
    #[inline]
    fn cos(x: f64) -> f64 {
        libm::cos(x)
    }
}

/// The result of one environment step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition {
    /// Reward of the new state.
    pub reward: f64,
    /// The episode ends here.
    pub done: bool,
    /// The episode ends because the task was solved (as opposed to failed).
    pub success: bool,
}

/// A plant stepped by the learner.
pub trait Environment {
    /// Number of state dimensions.
    fn state_dims(&self) -> usize;
    /// Puts the plant into state `start`.
    ///
    /// # Errors
    /// [`Error::WrongDimensionCount`] or [`Error::NotFinite`].
    fn reset(&mut self, start: &[f64]) -> Result<()>;
    /// The current raw state.
    fn state(&self) -> &[f64];
    /// Applies the action *value* for one step.
    fn step(&mut self, action: f64) -> Transition;
}

/// Maps a raw state to the state FIVE sees.
pub trait Quantizer {
    /// Writes the quantized form of `state` into `out` (same length).
    ///
    /// # Errors
    /// [`Error::WrongDimensionCount`] or [`Error::NotFinite`].
    fn quantize(&self, state: &[f64], out: &mut [f64]) -> Result<()>;
}

/// One dimension of the generic observation quantizer: the grid values and their step.
#[derive(Clone, Debug, PartialEq)]
pub struct ObservationGrid<const P: usize> {
    values: Vec<f64, P>,
    step: f64,
    // `|G[0]|`, FRIRL's offset of the grid index.
    offset: f64,
}

impl<const P: usize> ObservationGrid<P> {
    /// A grid of at least one value with a positive finite step.
    ///
    /// # Errors
    /// [`Error::InvalidGrid`] or [`Error::InvalidParameter`].
    pub fn new(values: &[f64], step: f64, dim: u8) -> Result<Self> {
        let mut grid = Self::empty();
        grid.assign(values, step, dim)?;
        Ok(grid)
    }

    /// A grid without values (not valid as it is), for [`ObservationGrid::assign`] to fill.
    pub(crate) fn empty() -> Self {
        Self {
            values: crate::rulebase::empty(),
            step: 1.0,
            offset: 0.0,
        }
    }

    /// Makes this grid the one [`ObservationGrid::new`] builds from the same arguments, in
    /// place: only `values` and the lengths are written, nothing of the unused capacity.
    ///
    /// # Errors
    /// As [`ObservationGrid::new`]; the grid is then unchanged.
    pub fn assign(&mut self, values: &[f64], step: f64, dim: u8) -> Result<()> {
        Self::check(values, step, dim)?;
        self.values.clear();
        // At most `P` values, checked above: this cannot fail.
        let _ = self.values.extend_from_slice(values);
        self.set_step(step);
        Ok(())
    }

    /// The errors of [`ObservationGrid::new`].
    fn check(values: &[f64], step: f64, dim: u8) -> Result<()> {
        if !(step.is_finite() && step > 0.0) {
            return Err(Error::InvalidParameter {
                name: "grid step",
                value: step,
            });
        }
        if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
            return Err(Error::InvalidGrid { dim, index: 0 });
        }
        if values.len() > P {
            return Err(Error::InvalidGrid {
                dim,
                index: P as u16,
            });
        }
        Ok(())
    }

    fn set_step(&mut self, step: f64) {
        self.step = step;
        self.offset = self.values.first().map_or(0.0, |&g| libm::fabs(g));
    }

    /// The values of a grid being built in place (the model decoder reads them straight into
    /// it); [`ObservationGrid::finish`] must follow.
    pub(crate) fn values_mut(&mut self) -> &mut Vec<f64, P> {
        &mut self.values
    }

    /// Completes a grid whose values were written through [`ObservationGrid::values_mut`]: the
    /// grid [`ObservationGrid::new`] builds from those values and `step`.
    ///
    /// # Errors
    /// As [`ObservationGrid::new`]; the grid is then not to be used.
    pub(crate) fn finish(&mut self, step: f64, dim: u8) -> Result<()> {
        Self::check(&self.values, step, dim)?;
        self.set_step(step);
        Ok(())
    }

    /// The grid values.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The step.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// FRIRL's `quantize_observations` (spec §4.11): `w = round((x + |G[0]|) / step)` (half away
    /// from zero), clamped to the grid — the method's own clamp at the grid ends — and `G[w]`.
    ///
    /// # Errors
    /// [`Error::NotFinite`] for NaN or ±∞.
    #[inline]
    pub fn quantize(&self, x: f64, dim: u8) -> Result<f64> {
        if !x.is_finite() {
            return Err(Error::NotFinite { dim, value: x });
        }
        let y = (x + self.offset) / self.step;
        // The grid has at most `P` values, far below 2^53; i64, unlike usize, converts to and
        // from f64 in one instruction.
        let last = self.values.len().saturating_sub(1) as i64;
        // `round(y)` clamped to `0..=last`: below ½ it rounds to at most 0, from `last` on to at
        // least `last` (±∞ included), and in between `y` is a small positive number whose
        // truncation and fraction are exact.
        let w = if y < 0.5 {
            0
        } else if y >= last as f64 {
            last
        } else {
            let t = y as i64;
            t + i64::from(y - t as f64 >= 0.5)
        };
        Ok(self.values.get(w as usize).copied().unwrap_or(0.0))
    }
}

/// Most state dimensions a quantizer (or a rule, with its action) supports.
pub const MAX_STATE_DIMS: usize = 7;

/// The generic round-to-grid quantizer of mountain car and acrobot: one [`ObservationGrid`] per
/// state dimension.
#[derive(Clone, Debug, PartialEq)]
pub struct GridQuantizer<const P: usize> {
    grids: Vec<ObservationGrid<P>, MAX_STATE_DIMS>,
}

impl<const P: usize> GridQuantizer<P> {
    /// One grid per state dimension.
    ///
    /// # Errors
    /// [`Error::WrongDimensionCount`] for more than [`MAX_STATE_DIMS`] grids.
    pub fn new(grids: &[ObservationGrid<P>]) -> Result<Self> {
        let grids = Vec::from_slice(grids).map_err(|_| Error::WrongDimensionCount {
            expected: MAX_STATE_DIMS as u8,
            found: grids.len().min(255) as u8,
        })?;
        Ok(Self { grids })
    }

    /// A quantizer of no dimensions, to be [rebuilt](GridQuantizer::rebuild) in place. Building
    /// it writes only a length, so it can be built right where it is to stay (in a heap
    /// allocation, say), where [`GridQuantizer::new`] takes grids built elsewhere and copies
    /// them in.
    pub fn placeholder() -> Self {
        Self {
            grids: crate::rulebase::empty(),
        }
    }

    /// Rebuilds the quantizer in place with `dims` grids, each built by `grid(k, g)` into its `g`
    /// ([`ObservationGrid::assign`] does it without moving one).
    ///
    /// # Errors
    /// [`Error::WrongDimensionCount`] for more than [`MAX_STATE_DIMS`] grids, or the first error
    /// of `grid`. On error the quantizer is the [placeholder](GridQuantizer::placeholder).
    pub fn rebuild(
        &mut self,
        dims: usize,
        mut grid: impl FnMut(usize, &mut ObservationGrid<P>) -> Result<()>,
    ) -> Result<()> {
        self.grids.clear();
        if dims > MAX_STATE_DIMS {
            return Err(Error::WrongDimensionCount {
                expected: MAX_STATE_DIMS as u8,
                found: dims.min(255) as u8,
            });
        }
        for k in 0..dims {
            // At most `MAX_STATE_DIMS` grids, checked above: the push cannot fail.
            let _ = self.grids.push(ObservationGrid::empty());
            let built = match self.grids.last_mut() {
                Some(g) => grid(k, g),
                None => Ok(()),
            };
            if let Err(e) = built {
                self.grids.clear();
                return Err(e);
            }
        }
        Ok(())
    }

    /// The grids.
    pub fn grids(&self) -> &[ObservationGrid<P>] {
        &self.grids
    }
}

impl<const P: usize> Quantizer for GridQuantizer<P> {
    fn quantize(&self, state: &[f64], out: &mut [f64]) -> Result<()> {
        let k = self.grids.len();
        if state.len() != k || out.len() != k {
            return Err(Error::WrongDimensionCount {
                expected: k as u8,
                found: state.len().min(255) as u8,
            });
        }
        for (d, ((g, &x), o)) in self.grids.iter().zip(state).zip(out.iter_mut()).enumerate() {
            *o = g.quantize(x, d as u8)?;
        }
        Ok(())
    }
}

/// Checks a state vector's length and finiteness.
pub(crate) fn check_state(state: &[f64], dims: usize) -> Result<()> {
    if state.len() != dims {
        return Err(Error::WrongDimensionCount {
            expected: dims as u8,
            found: state.len().min(255) as u8,
        });
    }
    for (k, &x) in state.iter().enumerate() {
        if !x.is_finite() {
            return Err(Error::NotFinite {
                dim: k as u8,
                value: x,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::xorshift;

    #[test]
    fn rebuild_builds_what_new_builds_and_a_failure_leaves_the_placeholder() {
        let specs: [(&[f64], f64); 2] = [(&[-1.5, -0.475, 0.345], 0.205), (&[-0.07, 0.07], 0.035)];
        let grids = specs.map(|(v, s)| ObservationGrid::<16>::new(v, s, 0).unwrap());
        let new = GridQuantizer::new(&grids).unwrap();
        let mut q = GridQuantizer::<16>::placeholder();
        q.rebuild(2, |k, g| g.assign(specs[k].0, specs[k].1, 0))
            .unwrap();
        assert_eq!(q, new);
        let e = q.rebuild(2, |k, g| g.assign(specs[k].0, -specs[k].1, k as u8));
        assert_eq!(
            e,
            Err(Error::InvalidParameter {
                name: "grid step",
                value: -0.205
            })
        );
        assert_eq!(q, GridQuantizer::placeholder());
        assert!(q.grids().is_empty());
        let e = q.rebuild(MAX_STATE_DIMS + 1, |_, g| g.assign(&[0.0], 1.0, 0));
        assert_eq!(
            e,
            Err(Error::WrongDimensionCount {
                expected: MAX_STATE_DIMS as u8,
                found: MAX_STATE_DIMS as u8 + 1
            })
        );
        assert_eq!(q, GridQuantizer::placeholder());
    }

    #[test]
    fn assign_refuses_what_new_refuses_and_keeps_the_grid() {
        let too_many = [0.0; 17];
        let bad: [(&[f64], f64); 5] = [
            (&[], 1.0),
            (&[0.0, f64::INFINITY], 1.0),
            (&[0.0], 0.0),
            (&[0.0], f64::NEG_INFINITY),
            (&too_many, 1.0),
        ];
        for (values, step) in bad {
            let mut g = ObservationGrid::<16>::new(&[-1.0, 1.0], 0.5, 1).unwrap();
            let before = g.clone();
            let e = ObservationGrid::<16>::new(values, step, 1).unwrap_err();
            assert_eq!(g.assign(values, step, 1), Err(e), "{values:?} {step}");
            assert_eq!(g, before);
        }
    }

    #[test]
    fn quantizer_rounds_and_clamps_to_the_grid() {
        let p = [
            -1.5, -1.295, -1.09, -0.885, -0.68, -0.475, -0.27, -0.065, 0.14, 0.345,
        ];
        let g: ObservationGrid<16> = ObservationGrid::new(&p, 0.205, 0).unwrap();
        assert_eq!(g.quantize(0.45, 0).unwrap(), 0.345);
        assert_eq!(g.quantize(-0.5, 0).unwrap(), -0.475);
        assert_eq!(g.quantize(-9.0, 0).unwrap(), -1.5);
        assert!(g.quantize(f64::NAN, 0).is_err());
    }

    /// The quantizer's branch-wise rounding against FRIRL's formula written out: C's `round`,
    /// then the clamp to the grid.
    #[test]
    fn quantizer_is_round_then_clamp_bit_for_bit() {
        let formula = |g: &ObservationGrid<64>, x: f64| {
            let first = g.values()[0];
            let w = crate::scalar::round_f64((x + libm::fabs(first)) / g.step()) as i64;
            let w = w.clamp(0, g.values().len() as i64 - 1) as usize;
            g.values()[w]
        };
        let grids: [ObservationGrid<64>; 3] = [
            ObservationGrid::new(&[-1.5, -1.295, -1.09, -0.885, -0.68, 0.345], 0.205, 0).unwrap(),
            ObservationGrid::new(&[-0.07, -0.035, 0.0, 0.035, 0.07], 0.035, 1).unwrap(),
            ObservationGrid::new(&[2.0], 0.5, 2).unwrap(),
        ];
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        for g in &grids {
            let (lo, hi) = (g.values()[0], *g.values().last().unwrap());
            let check = |x: f64| {
                assert_eq!(
                    g.quantize(x, 0).unwrap().to_bits(),
                    formula(g, x).to_bits(),
                    "x = {x:e}"
                );
            };
            for x in [0.0, -0.0, f64::MAX, f64::MIN, 1e300, -1e300, lo, hi] {
                check(x);
            }
            // Every half-step boundary and its neighbours, then random points around the grid.
            for i in -4..(2 * g.values().len() as i64 + 4) {
                let x = lo + (i as f64) * g.step() / 2.0;
                for x in [x, x.next_up(), x.next_down()] {
                    check(x);
                }
            }
            for _ in 0..100_000 {
                let u = (next() >> 11) as f64 / (1u64 << 53) as f64;
                check(lo - 2.0 * g.step() + u * (hi - lo + 4.0 * g.step()));
            }
        }
    }
}
