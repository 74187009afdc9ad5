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
use crate::scalar::Scalar;
use heapless::Vec;

/// Writes to `bounds` the least value of `S` that `grid` quantizes to each grid point after the
/// first.
///
/// # Errors
/// [`Error::InvalidGrid`] naming the grid point whose bound lies beyond the range of `S`.
pub(super) fn bounds<S: ModelScalar, const P: usize>(
    grid: &ObservationGrid<P>,
    dim: u8,
    bounds: &mut Vec<S, P>,
) -> Result<(), Error> {
    bounds.clear();
    let values = grid.values();
    let offset = values.first().map_or(0.0, |g| g.abs());
    for (w, &point) in values.iter().enumerate().skip(1) {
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
        // At most `P` grid points, so at most `P − 1` bounds: the push cannot fail.
        let _ = bounds.push(bound);
    }
    Ok(())
}

/// The least `x` with `reaches(x)` (monotone), or `None` if no value of `S` reaches. Bisects
/// the keys of [`ModelScalar::to_key`] between the ends of the range, after trying the estimate
/// and its neighbours, which usually settle it.
fn least<S: ModelScalar>(estimate: S, reaches: impl Fn(S) -> bool) -> Option<S> {
    let at = |key: i64| reaches(S::from_key(key));
    let (mut lo, mut hi) = (
        S::from_f64(-f64::MAX).to_key(),
        S::from_f64(f64::MAX).to_key(),
    );
    if !at(hi) {
        return None;
    }
    if at(lo) {
        return Some(S::from_key(lo));
    }
    let e = estimate.to_key().clamp(lo, hi);
    if at(e) {
        hi = e;
        lo = lo.max(e.saturating_sub(1));
        if lo < hi && at(lo) {
            lo = S::from_f64(-f64::MAX).to_key();
        }
    } else {
        lo = e;
        if e < hi && at(e + 1) {
            hi = e + 1;
        }
    }
    // `!at(lo)` and `at(hi)`: halve until they are neighbours.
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

/// The grid index of `x`: the number of `bounds` at or below it.
#[inline]
pub(super) fn index<S: Scalar>(bounds: &[S], x: S) -> usize {
    bounds.partition_point(|&b| b <= x)
}
