//! Quantization of observations given in the controller's scalar type, exactly as training
//! quantizes their `f64` values, without `f64` arithmetic at decision time.
//!
//! Training's quantizer ([`ObservationGrid::quantize`]) is monotone in the observation, so the
//! observations of type `S` it sends to grid point `w` or above are those from some least value
//! `b_w` on. The load finds every `b_w` exactly; a decision then counts the bounds at or below the
//! observation, by binary search in `S`.

use super::wire::ModelScalar;
use crate::env::ObservationGrid;
use crate::error::Error;
use heapless::Vec;

/// One observation grid in `S`: its points, and the least observation quantized to each point
/// after the first.
#[derive(Clone, Debug)]
pub(super) struct ScalarGrid<S, const P: usize> {
    bounds: Vec<S, P>,
    points: Vec<S, P>,
}

impl<S: ModelScalar, const P: usize> ScalarGrid<S, P> {
    /// An empty grid (quantizing everything to zero).
    pub const fn new() -> Self {
        Self {
            bounds: Vec::new(),
            points: Vec::new(),
        }
    }

    /// The grid of `grid` in `S`.
    ///
    /// # Errors
    /// [`Error::InvalidGrid`] naming the grid point whose bound lies beyond the range of `S`.
    pub fn rebuild(&mut self, grid: &ObservationGrid<P>, dim: u8) -> Result<(), Error> {
        self.bounds.clear();
        self.points.clear();
        let values = grid.values();
        let offset = values.first().map_or(0.0, |g| g.abs());
        for (w, &point) in values.iter().enumerate() {
            // At most `P` grid points: neither push can fail.
            let _ = self.points.push(S::from_f64(point));
            if w == 0 {
                continue;
            }
            // `x` reaches grid point `w` (or beyond) where `(x + |G₀|) / step` reaches `w − ½`.
            let reaches = |x: S| match grid.quantize(x.to_f64(), dim) {
                Ok(g) => g >= point,
                Err(_) => x.to_f64() > 0.0,
            };
            let estimate = S::from_f64((w as f64 - 0.5) * grid.step() - offset);
            let bound = least(estimate, reaches).ok_or(Error::InvalidGrid {
                dim,
                index: w as u16,
            })?;
            let _ = self.bounds.push(bound);
        }
        Ok(())
    }

    /// The grid point of `x` (finite): the point after as many bounds as lie at or below it.
    #[inline]
    pub fn quantize(&self, x: S) -> S {
        let w = self.bounds.partition_point(|&b| b <= x);
        self.points.get(w).copied().unwrap_or(S::ZERO)
    }
}

/// The least `x` with `reaches(x)` (monotone), or `None` if no value of `S` reaches: a search
/// over the keys of [`ModelScalar::to_key`], from the estimate out and then by halves.
fn least<S: ModelScalar>(estimate: S, reaches: impl Fn(S) -> bool) -> Option<S> {
    let at = |key: i64| reaches(S::from_key(key));
    let (min, max) = (
        S::from_f64(-f64::MAX).to_key(),
        S::from_f64(f64::MAX).to_key(),
    );
    if !at(max) {
        return None;
    }
    if at(min) {
        return Some(S::from_key(min));
    }
    // Gallop from the estimate until the bound is bracketed: `!at(lo)` and `at(hi)`.
    let e = estimate.to_key().clamp(min, max);
    let reached = at(e);
    let (mut lo, mut hi) = (e, e);
    let mut stride: i64 = 1;
    loop {
        if reached {
            lo = hi.saturating_sub(stride).max(min);
            if !at(lo) {
                break;
            }
            hi = lo;
        } else {
            hi = lo.saturating_add(stride).min(max);
            if at(hi) {
                break;
            }
            lo = hi;
        }
        stride = stride.saturating_mul(2);
    }
    // Halve until they are neighbours.
    while i128::from(hi) - i128::from(lo) > 1 {
        let mid = ((i128::from(lo) + i128::from(hi)) / 2) as i64;
        if at(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(S::from_key(hi))
}
