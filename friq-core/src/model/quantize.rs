//! Quantization of observations as a step function per state dimension, exactly as training
//! quantizes their `f64` values, without `f64` arithmetic at decision time.
//!
//! Training's quantizers (the grid's round-and-clamp, the cart-pole's sign, round and floor) are
//! monotone in the observation, so each is a step function: the observations it sends to level
//! `w` or above are those from some least value `b_w` on. The load finds every level and every
//! `b_w` exactly, in `f64` and in the controller's scalar type; a decision then counts the bounds
//! at or below the observation, by binary search, and takes the level's universe index and VE
//! value, which the load located once.

use super::wire::ModelScalar;
use heapless::Vec;

/// One state dimension's quantization levels, ascending: per level its value, the least
/// observation (in `S` and in `f64`) quantized to it or above (from the second level on), and
/// where its value lies in the universe.
#[derive(Clone, Debug)]
pub(super) struct Levels<S, const P: usize> {
    values: Vec<S, P>,
    bounds: Vec<S, P>,
    bounds_f64: Vec<f64, P>,
    index: Vec<u16, P>,
    ve: Vec<S, P>,
}

/// Why a dimension's levels could not be built.
#[derive(Clone, Copy)]
pub(super) enum LevelError {
    /// More than `P` levels (the count found when the capacity ran out: `P + 1`).
    TooMany(u16),
    /// A level (its value) is reached by no value of `S`.
    Unreachable { value: f64 },
}

impl<S: ModelScalar, const P: usize> Levels<S, P> {
    /// No levels (writing only the lengths).
    pub fn empty() -> Self {
        Self {
            values: crate::empty_vec::empty(),
            bounds: crate::empty_vec::empty(),
            bounds_f64: crate::empty_vec::empty(),
            index: crate::empty_vec::empty(),
            ve: crate::empty_vec::empty(),
        }
    }

    /// `const` [`Levels::empty`], for a controller in a static.
    pub const fn new() -> Self {
        Self {
            values: Vec::new(),
            bounds: Vec::new(),
            bounds_f64: Vec::new(),
            index: Vec::new(),
            ve: Vec::new(),
        }
    }

    /// The levels of the monotone quantizer `q` (finite `f64` in, `f64` out), their bounds in
    /// `f64` and in `S`, each bound searched from `estimate(level)` out (any value will do; a
    /// close one saves steps). Their locations are left for [`Levels::locate`].
    pub fn rebuild(
        &mut self,
        q: impl Fn(f64) -> f64,
        estimate: impl Fn(usize) -> f64,
    ) -> Result<(), LevelError> {
        self.clear();
        let mut lo = -f64::MAX;
        let mut value = q(lo);
        let full = LevelError::TooMany(P.saturating_add(1).min(usize::from(u16::MAX)) as u16);
        self.values.push(S::from_f64(value)).map_err(|_| full)?;
        loop {
            let guess = estimate(self.values.len());
            let from = if guess.is_finite() && guess > lo {
                guess
            } else {
                lo
            };
            let Some(bound) = least::<f64>(from, |x| q(x) > value) else {
                return Ok(());
            };
            value = q(bound);
            lo = bound;
            let reaches = |x: S| q(x.to_f64()) >= value;
            let in_s =
                least(S::from_f64(bound), reaches).ok_or(LevelError::Unreachable { value })?;
            self.values.push(S::from_f64(value)).map_err(|_| full)?;
            self.bounds_f64.push(bound).map_err(|_| full)?;
            self.bounds.push(in_s).map_err(|_| full)?;
        }
    }

    /// Locates every level's value with `locate` (its universe index and VE value).
    ///
    /// # Errors
    /// The first error of `locate`.
    pub fn locate<E>(&mut self, mut locate: impl FnMut(S) -> Result<u16, E>) -> Result<(), E> {
        self.index.clear();
        for &v in &self.values {
            // As many as the levels, at most `P`.
            let _ = self.index.push(locate(v)?);
        }
        Ok(())
    }

    /// The levels' universe indices (non-decreasing), after [`Levels::locate`].
    pub fn indices(&self) -> &[u16] {
        &self.index
    }

    /// Their VE values, to be written in level order by the caller after [`Levels::locate`].
    pub fn ve_mut(&mut self) -> &mut Vec<S, P> {
        &mut self.ve
    }

    /// The level values in `S` (the state FIVE sees).
    pub fn values(&self) -> &[S] {
        &self.values
    }

    /// Empties the levels.
    pub fn clear(&mut self) {
        self.values.clear();
        self.bounds.clear();
        self.bounds_f64.clear();
        self.index.clear();
        self.ve.clear();
    }

    /// The level of `x` (finite): as many as the bounds at or below it.
    #[inline]
    pub fn level(&self, x: S) -> usize {
        self.bounds.partition_point(|&b| b <= x)
    }

    /// The level of an `f64` `x` (finite), as training's quantizer sends it.
    #[inline]
    pub fn level_f64(&self, x: f64) -> usize {
        self.bounds_f64.partition_point(|&b| b <= x)
    }

    /// Level `w`'s value, universe index and VE value.
    #[inline]
    pub fn at(&self, w: usize) -> (S, u16, S) {
        (
            self.values.get(w).copied().unwrap_or(S::ZERO),
            self.index.get(w).copied().unwrap_or(0),
            self.ve.get(w).copied().unwrap_or(S::ZERO),
        )
    }

    /// The VE value of a level at universe index `i`, if one lies there.
    pub fn ve_of_index(&self, i: u16) -> Option<S> {
        let w = self.index.partition_point(|&j| j < i);
        (self.index.get(w) == Some(&i))
            .then(|| self.ve.get(w).copied())
            .flatten()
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
