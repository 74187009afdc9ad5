//! The distance and weight kernel: squared VE distances summed in dimension order, and the
//! Shepard weight `1/d^λ` specialised for the common powers.

use crate::scalar::Scalar;
use crate::space::Space;

/// Rules per block of the two-phase loops: the Shepard loops where `shepard::FUSED_CHUNKS` is
/// off, the normalised weights, and the search for the first non-finite weight.
pub(super) const BLOCK: usize = 64;

/// Rules per chunk of the fused Shepard loops. A chunk's weights are independent and vectorize;
/// its sums are a chain in rule order, which an out-of-order core overlaps with the next chunk's
/// square roots and divisions (two phases per block keep them apart). Eight is a multiple of
/// every [`Scalar::SUM_LANES`], so a chunk's terms reach the partial sums in rule order.
pub(super) const CHUNK: usize = 8;

/// Rules per chunk of the host's Shepard conclusion for types with split sums
/// ([`Scalar::SUM_LANES`] > 1), whose sums no longer bound the loop: wider chunks let the
/// compiler compute the weights several rules at a time. `f64`, one chain, keeps [`CHUNK`]
/// (docs/performance.md has the sizes tried).
pub(super) const WIDE: usize = 32;

/// Euclidean distance in VE units between two located points, summed in dimension order from
/// zero (the reference's order; the result's bits depend on it).
#[inline(always)]
pub(crate) fn distance<S: Scalar, const D: usize>(a: &[S; D], b: &[S; D]) -> S {
    let mut s = S::ZERO;
    for (&x, &y) in a.iter().zip(b.iter()) {
        let d = x - y;
        s = s + d * d;
    }
    s.sqrt()
}

/// Calls `$body` with `$w` bound to a weight function `d ↦ 1/d^λ` specialised for the common
/// powers, so the inner loops see a constant power (no loop, no branch per rule).
macro_rules! with_weight {
    ($shepard:expr, |$w:ident| $body:expr) => {{
        let shepard = $shepard;
        match (shepard.mode, shepard.power) {
            ($crate::space::PowerMode::Multiplied, 3) => {
                let $w = |d: S| S::ONE / (d * d * d);
                $body
            }
            ($crate::space::PowerMode::Multiplied, 5) => {
                let $w = |d: S| S::ONE / ((((d * d) * d) * d) * d);
                $body
            }
            ($crate::space::PowerMode::Multiplied, 2) => {
                let $w = |d: S| S::ONE / (d * d);
                $body
            }
            ($crate::space::PowerMode::Multiplied, p) => {
                let $w = move |d: S| S::ONE / d.powi_chain(p);
                $body
            }
            ($crate::space::PowerMode::Exact, p) => {
                let $w = move |d: S| S::ONE / d.powi_exact(p);
                $body
            }
        }
    }};
}
pub(super) use with_weight;

/// Phase one for rules `start .. start + out.len()`: the squared state-and-action distance of
/// every rule of the block to `query` over the first `dims` antecedents, summed in dimension
/// order.
#[inline(always)]
pub(super) fn block_sum_of_squares<S: Scalar, const D: usize>(
    columns: &[&[S]; D],
    query: &[S; D],
    dims: usize,
    start: usize,
    out: &mut [S],
) {
    for s in out.iter_mut() {
        *s = S::ZERO;
    }
    let len = out.len();
    for (column, &q) in columns.iter().zip(query.iter()).take(dims) {
        let column = column.get(start..start + len).unwrap_or(&[]);
        for (s, &v) in out.iter_mut().zip(column) {
            let d = v - q;
            *s = *s + d * d;
        }
    }
}

/// Phases one and two of a block: the Shepard weights of rules `start .. start + w.len()` at
/// `query`, written to `w`. Returns the first rule whose weight is not finite (a zero or
/// underflowed distance), which the callers treat as an exact hit.
#[inline(always)]
pub(super) fn block_weights<S: Scalar, const D: usize, const P: usize>(
    space: &Space<S, D, P>,
    columns: &[&[S]; D],
    query: &[S; D],
    start: usize,
    w: &mut [S],
) -> Option<usize> {
    block_sum_of_squares(columns, query, D, start, w);
    let mut zero = false;
    with_weight!(space.shepard(), |weight| {
        for x in w.iter_mut() {
            let d = x.sqrt();
            *x = weight(d);
            zero |= !x.is_finite();
        }
    });
    if zero {
        Some(
            w.iter()
                .position(|x| !x.is_finite())
                .map_or(start, |i| start + i),
        )
    } else {
        None
    }
}

/// The squared distance of rule `r` to `query` over the first `dims` antecedents, summed in
/// dimension order from zero (as [`block_sum_of_squares`] and [`chunk_sum_of_squares`]).
#[inline(always)]
pub(super) fn rule_sum_of_squares<S: Scalar, const D: usize>(
    columns: &[&[S]; D],
    query: &[S; D],
    dims: usize,
    r: usize,
) -> S {
    let mut s = S::ZERO;
    for (column, &q) in columns.iter().zip(query.iter()).take(dims) {
        let d = column.get(r).copied().unwrap_or(S::ZERO) - q;
        s = s + d * d;
    }
    s
}

/// The squared distances of rules `start .. start + K` to `query` over the first `dims`
/// antecedents, summed in dimension order from zero; `None` past the last whole chunk.
#[inline(always)]
pub(super) fn chunk_sum_of_squares<S: Scalar, const D: usize, const K: usize>(
    columns: &[&[S]; D],
    query: &[S; D],
    dims: usize,
    start: usize,
) -> Option<[S; K]> {
    let mut s = [S::ZERO; K];
    for (column, &q) in columns.iter().zip(query.iter()).take(dims) {
        let column = column.get(start..start + K)?;
        for (x, &v) in s.iter_mut().zip(column) {
            let d = v - q;
            *x = *x + d * d;
        }
    }
    Some(s)
}

/// The first of rules `0..n` whose weight at `query` is not finite (see [`shepard`]).
pub(super) fn first_non_finite<S: Scalar, const D: usize, const P: usize>(
    space: &Space<S, D, P>,
    columns: &[&[S]; D],
    query: &[S; D],
    n: usize,
) -> Option<usize> {
    let mut block = [S::ZERO; BLOCK];
    let mut start = 0;
    while start < n {
        let len = (n - start).min(BLOCK);
        let w = block.get_mut(..len)?;
        if let Some(r) = block_weights(space, columns, query, start, w) {
            return Some(r);
        }
        start += len;
    }
    None
}
