//! Discrete universes, scaling functions and vague environments (FIVE, paper eq. (3)).
//!
//! A dimension's universe is a fixed-resolution list of points. A scaling function `v(x)` says how
//! much a unit of distance is worth at `x`; its primitive integral over the universe is the *vague
//! environment* `VE`, and the scaled distance of two values is `|VE(idx(p)) − VE(idx(q))|`. FIVE
//! sees its inputs only through the universe indices of [`Universe::index`].

use crate::error::{Error, Result};
use crate::scalar::Scalar;
use heapless::Vec;

/// One point of a scaling function: its position and the slopes to its left and right.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScalingPoint<S> {
    /// Position on the universe.
    pub point: S,
    /// Scaling factor just left of the point.
    pub left: S,
    /// Scaling factor just right of the point.
    pub right: S,
}

/// Generates `n` evenly spaced values centred on zero, exactly as FRIRL-C's `frirl_gen_fixres_arr`:
/// the first half is `from + step·i` with `from = −(n−1)·step/2`, the second half the exact mirror
/// of the first. Used for universes and for generated grids.
///
/// # Errors
/// [`Error::InvalidUniverse`] if `n` exceeds `P` or `step` is not finite and positive;
/// [`Error::SubnormalStep`] for a positive step below [`Scalar::MIN_NORMAL`].
pub fn generate_points<S: Scalar, const P: usize>(n: usize, step: S, dim: u8) -> Result<Vec<S, P>> {
    check_points::<S, P>(n, step, dim)?;
    let mut out = Vec::new();
    write_points(&mut out, n, step);
    Ok(out)
}

/// The points of [`generate_points`] into `out`, which is cleared first, for `n` and `step` that
/// [`check_points`] accepted (a larger `n` than `P` is cut at `P`).
fn write_points<S: Scalar, const P: usize>(out: &mut Vec<S, P>, n: usize, step: S) {
    out.clear();
    for i in 0..n {
        // At most `P` points (`check_points`): the push cannot fail.
        let _ = out.push(point_at(n, step, i));
    }
}

/// Point `i` of the `n` points of [`generate_points`], computed alone: the first half is
/// `from + step·i`, the second half the negated mirror `−u[n−1−i]` (the same arithmetic, so the
/// same bits, as generating them all).
#[inline]
pub(crate) fn point_at<S: Scalar>(n: usize, step: S, i: usize) -> S {
    let from = -(S::from_f64(n.saturating_sub(1) as f64) * step) / S::from_f64(2.0);
    if i <= n / 2 {
        from + step * S::from_f64(i as f64)
    } else {
        -(from + step * S::from_f64((n - 1 - i) as f64))
    }
}

/// The errors of [`generate_points`].
fn check_points<S: Scalar, const P: usize>(n: usize, step: S, dim: u8) -> Result<()> {
    check_points_within(n, step, dim, P)
}

/// The errors of [`generate_points`] for a capacity of `capacity` points.
pub(crate) fn check_points_within<S: Scalar>(
    n: usize,
    step: S,
    dim: u8,
    capacity: usize,
) -> Result<()> {
    if n == 0 || n > capacity || !step.is_finite() || step <= S::ZERO {
        return Err(Error::InvalidUniverse {
            dim,
            points: n as u32,
            capacity: capacity as u32,
        });
    }
    if step.to_f64() < S::MIN_NORMAL {
        return Err(Error::SubnormalStep {
            dim,
            value: step.to_f64(),
        });
    }
    Ok(())
}

/// Checks scaling points: finite positions in strictly increasing order, positive finite slopes.
pub(crate) fn check_scaling<S: Scalar>(scaling: &[ScalingPoint<S>], dim: u8) -> Result<()> {
    for (i, sp) in scaling.iter().enumerate() {
        for slope in [sp.left, sp.right] {
            if !slope.is_finite() || slope <= S::ZERO {
                return Err(Error::InvalidSlope {
                    dim,
                    index: i as u16,
                    value: slope.to_f64(),
                });
            }
        }
        if !sp.point.is_finite() {
            return Err(Error::NotFinite {
                dim,
                value: sp.point.to_f64(),
            });
        }
    }
    for (i, pair) in scaling.windows(2).enumerate() {
        if let [a, b] = pair {
            if a.point >= b.point {
                return Err(Error::UnsortedScalingPoints {
                    dim,
                    index: (i + 1) as u16,
                });
            }
        }
    }
    Ok(())
}

/// Value of the (linear) scaling function at `x`, as FIVEGScFunc defines it for sorted points.
///
/// `last_element` tells whether `x` is the last universe point, which decides the slope used when
/// `x` sits exactly on the last scaling point.
fn scaling_at<S: Scalar>(points: &[ScalingPoint<S>], x: S, last_element: bool) -> S {
    let (first, last) = match (points.first(), points.last()) {
        (Some(f), Some(l)) => (f, l),
        _ => return S::ONE,
    };
    if x < first.point {
        return first.left;
    }
    for pair in points.windows(2) {
        if let [p1, p2] = pair {
            if p1.point <= x && x < p2.point {
                let (s1, s2) = (p1.right, p2.left);
                if s1 == s2 {
                    return s1;
                }
                return (s2 - s1) / (p2.point - p1.point) * (x - p1.point) + s1;
            }
        }
    }
    if last_element && x == last.point {
        last.left
    } else {
        last.right
    }
}

/// A dimension's discrete universe with its vague environment.
#[derive(Clone, Debug)]
pub struct Universe<S, const P: usize> {
    points: Vec<S, P>,
    ve: Vec<S, P>,
    resolution: S,
}

impl<S: Scalar, const P: usize> Universe<S, P> {
    /// Builds the universe of `n` points with step `step` ([`generate_points`]), its scaling function
    /// from `scaling` (sorted, strictly increasing points; positive finite slopes) and its vague
    /// environment by the trapezoid recurrence `VE[j+1] = VE[j] + ((u[j+1] − u[j])·(v[j] + v[j+1]))·½`.
    ///
    /// An empty `scaling` means a constant scaling factor of one.
    ///
    /// # Errors
    /// [`Error::InvalidUniverse`] for fewer than two or more than `P` points (or more than `u16`
    /// can index), [`Error::UnsortedScalingPoints`] or [`Error::InvalidSlope`] for bad scaling points.
    pub fn generate(n: usize, step: S, scaling: &[ScalingPoint<S>], dim: u8) -> Result<Self> {
        let mut universe = Self {
            points: Vec::new(),
            ve: Vec::new(),
            resolution: S::ZERO,
        };
        universe.regenerate(n, step, scaling, dim)?;
        Ok(universe)
    }

    /// A universe of no points, not valid as it is: storage for the model decoder to
    /// [regenerate](Universe::regenerate) in place. `const`, so that a controller holding one
    /// can be built in a `static`.
    pub(crate) const fn unbuilt() -> Self {
        Self {
            points: Vec::new(),
            ve: Vec::new(),
            resolution: S::ZERO,
        }
    }

    /// [`Universe::unbuilt`] built at run time, writing only the lengths
    /// ([`crate::empty_vec::empty`] says why).
    pub(crate) fn unbuilt_at_run_time() -> Self {
        Self {
            points: crate::empty_vec::empty(),
            ve: crate::empty_vec::empty(),
            resolution: S::ZERO,
        }
    }

    /// Makes `self` `Universe::generate(2, 1, &[], k)` where it is, written without the
    /// arithmetic: the points ±½, the vague environment 0 and 1. (With `P < 2` no universe fits;
    /// this one then has fewer points.)
    pub(crate) fn set_two_points(&mut self) {
        self.points.clear();
        self.ve.clear();
        for (x, v) in [(-0.5, 0.0), (0.5, 1.0)] {
            let _ = self.points.push(S::from_f64(x));
            let _ = self.ve.push(S::from_f64(v));
        }
        self.resolution = S::ONE;
    }

    /// The universe of [`Universe::generate`], built into `self`: a universe is two vectors of
    /// capacity `P` (16 KiB at the host's 1024 points), and every move of a new one copies all of
    /// it, however few points it has. On error, `self` is unchanged.
    ///
    /// # Errors
    /// As [`Universe::generate`].
    pub fn regenerate(
        &mut self,
        n: usize,
        step: S,
        scaling: &[ScalingPoint<S>],
        dim: u8,
    ) -> Result<()> {
        if n < 2 || n > usize::from(u16::MAX) {
            return Err(Error::InvalidUniverse {
                dim,
                points: n as u32,
                capacity: P as u32,
            });
        }
        check_points::<S, P>(n, step, dim)?;
        check_scaling(scaling, dim)?;
        // Nothing fails from here on, so `self` is only rewritten once all is checked.
        write_points(&mut self.points, n, step);
        let (first, last) = match (self.points.first(), self.points.last()) {
            (Some(&f), Some(&l)) => (f, l),
            _ => (S::ZERO, S::ZERO),
        };
        self.resolution = (last - first) / S::from_f64((n - 1) as f64);
        self.ve.clear();
        // As many values as points, at most `P`: the pushes cannot fail.
        for (_, ve) in VeWalk::new(n, step, scaling) {
            let _ = self.ve.push(ve);
        }
        Ok(())
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Always `false`: a universe has at least two points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The universe points, ascending.
    pub fn points(&self) -> &[S] {
        &self.points
    }

    /// The vague environment: `VE[j]` is the scaled distance from the first point to point `j`.
    pub fn ve(&self) -> &[S] {
        &self.ve
    }

    /// The fixed resolution `(u[L−1] − u[0]) / (L−1)` used by the index lookup.
    pub fn resolution(&self) -> S {
        self.resolution
    }

    /// Smallest point.
    pub fn min(&self) -> S {
        self.points.first().copied().unwrap_or(S::ZERO)
    }

    /// Largest point.
    pub fn max(&self) -> S {
        self.points.last().copied().unwrap_or(S::ZERO)
    }

    /// VE value at universe index `i` (zero for an index past the end, which [`Universe::index`]
    /// never returns).
    #[inline]
    pub fn ve_at(&self, i: u16) -> S {
        self.ve.get(usize::from(i)).copied().unwrap_or(S::ZERO)
    }

    /// Index of the universe point nearest to `x`, by FRIRL's fixed-resolution lookup
    /// (`get_vag_abs_min_i_fixres`, spec §4.4): `low = trunc((x − u[0]) / resolution)`, then the
    /// nearer of `low` and `low+1`, ties to the lower index. At the upper edge (`low = L−1`) the
    /// answer is `L−1`; the C program reads past its array there.
    ///
    /// # Errors
    /// [`Error::NotFinite`] for NaN or ±∞ and [`Error::OutsideUniverse`] for values below the
    /// first or above the last point. Subnormal values are ordinary values.
    #[inline]
    pub fn index(&self, x: S, dim: u8) -> Result<u16> {
        if !x.is_finite() {
            return Err(Error::NotFinite {
                dim,
                value: x.to_f64(),
            });
        }
        let (min, max) = (self.min(), self.max());
        if x < min || x > max {
            return Err(Error::OutsideUniverse {
                dim,
                value: x.to_f64(),
                min: min.to_f64(),
                max: max.to_f64(),
            });
        }
        Ok(nearest_index(
            x,
            min,
            self.resolution,
            self.points.len(),
            |i| self.points.get(i).copied(),
        ))
    }

    /// [`Universe::index`] of `x` and the VE value there: where a value sits in the vague
    /// environment.
    ///
    /// # Errors
    /// As [`Universe::index`].
    #[inline]
    pub(crate) fn locate(&self, x: S, dim: u8) -> Result<(u16, S)> {
        let i = self.index(x, dim)?;
        Ok((i, self.ve_at(i)))
    }

    /// Scaled distance `|VE(idx(p)) − VE(idx(q))|` of two values of this dimension.
    ///
    /// # Errors
    /// As [`Universe::index`].
    pub fn scaled_distance(&self, p: S, q: S, dim: u8) -> Result<S> {
        let (i, j) = (self.index(p, dim)?, self.index(q, dim)?);
        let (lo, hi) = if i <= j { (i, j) } else { (j, i) };
        Ok(self.ve_at(hi) - self.ve_at(lo))
    }
}

/// FRIRL's fixed-resolution lookup ([`Universe::index`]) of a finite `x` inside a universe of
/// `len` points from `min`, its points read through `point`.
#[inline(always)]
pub(crate) fn nearest_index<S: Scalar>(
    x: S,
    min: S,
    resolution: S,
    len: usize,
    point: impl Fn(usize) -> Option<S>,
) -> u16 {
    let last = len.saturating_sub(1);
    let low = ((x - min) / resolution).trunc_to_i64();
    let low = if low < 0 { 0 } else { (low as usize).min(last) };
    let chosen = match (point(low), point(low + 1)) {
        (Some(lo), Some(hi)) => {
            if (lo - x).abs() <= (hi - x).abs() {
                low
            } else {
                low + 1
            }
        }
        _ => low,
    };
    chosen as u16
}

/// The points of a universe of `n` points with their vague-environment values, one by one:
/// the trapezoid recurrence of [`Universe::generate`], in its order and arithmetic, for callers
/// that keep only some of them (a device's controller keeps the values at its levels).
pub(crate) struct VeWalk<'a, S> {
    scaling: &'a [ScalingPoint<S>],
    n: usize,
    step: S,
    j: usize,
    prev: Option<(S, S, S)>,
}

impl<'a, S: Scalar> VeWalk<'a, S> {
    /// The walk over the universe `n`, `step`, `scaling` (already checked).
    pub(crate) fn new(n: usize, step: S, scaling: &'a [ScalingPoint<S>]) -> Self {
        Self {
            scaling,
            n,
            step,
            j: 0,
            prev: None,
        }
    }
}

impl<S: Scalar> Iterator for VeWalk<'_, S> {
    /// `(u[j], VE[j])`.
    type Item = (S, S);

    #[inline]
    fn next(&mut self) -> Option<(S, S)> {
        if self.j >= self.n {
            return None;
        }
        let j = self.j;
        let x = point_at(self.n, self.step, j);
        let s = if self.scaling.is_empty() {
            S::ONE
        } else {
            scaling_at(self.scaling, x, j + 1 == self.n)
        };
        let acc = match self.prev {
            None => S::ZERO,
            Some((prev_x, prev_scale, acc)) => {
                acc + ((x - prev_x) * (prev_scale + s)) * S::from_f64(0.5)
            }
        };
        self.prev = Some((x, s, acc));
        self.j += 1;
        Some((x, acc))
    }
}

/// FRIRL's action scaling points: `n` points `i·(2/(n−1)) − 1`, each with the slope `(n−1)/2` in
/// *integer* division (the C program's choice; the MATLAB version divides in reals).
///
/// # Errors
/// [`Error::InvalidActions`] if `n` is zero or above `P`.
pub fn frirl_action_scaling<S: Scalar, const P: usize>(
    n: usize,
) -> Result<Vec<ScalingPoint<S>, P>> {
    if n > P {
        return Err(Error::InvalidActions { count: n as u32 });
    }
    Ok(frirl_action_scaling_points(n)?.collect())
}

/// [`frirl_action_scaling`]'s points one by one, for a collection of any size (a vector of
/// capacity `P` is `P` points long wherever it is moved).
///
/// # Errors
/// [`Error::InvalidActions`] if `n` is zero.
pub fn frirl_action_scaling_points<S: Scalar>(
    n: usize,
) -> Result<impl ExactSizeIterator<Item = ScalingPoint<S>>> {
    if n == 0 {
        return Err(Error::InvalidActions { count: 0 });
    }
    let (slope, r) = if n == 1 {
        (S::ONE, S::ZERO)
    } else {
        // For two actions this is 0, which `Universe::generate` rejects as a slope: FRIRL-C
        // would silently make both actions indistinguishable.
        let slope = S::from_f64(((n - 1) / 2) as f64);
        (
            slope,
            (S::ONE / S::from_f64((n - 1) as f64)) * S::from_f64(2.0),
        )
    };
    Ok((0..n).map(move |i| ScalingPoint {
        // A single action sits at 0.
        point: if n == 1 {
            S::ZERO
        } else {
            S::from_f64(i as f64) * r - S::ONE
        },
        left: slope,
        right: slope,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bits of a universe: points, vague environment, resolution.
    fn bits<const P: usize>(u: &Universe<f64, P>) -> (Vec<u64, P>, Vec<u64, P>, u64) {
        (
            u.points().iter().map(|x| x.to_bits()).collect(),
            u.ve().iter().map(|x| x.to_bits()).collect(),
            u.resolution().to_bits(),
        )
    }

    #[test]
    fn regenerate_builds_what_generate_builds_and_errors_change_nothing() {
        let scaling = flat(&[-1.0, 0.0, 1.5], 2.5);
        let mut u = Universe::<f64, 64>::generate(5, 1.0, &[], 0).unwrap();
        u.regenerate(41, 0.1, &scaling, 0).unwrap();
        let fresh = Universe::<f64, 64>::generate(41, 0.1, &scaling, 0).unwrap();
        assert_eq!(bits(&u), bits(&fresh));
        // Fewer points than before: nothing of the longer universe is left over.
        u.regenerate(3, 0.5, &[], 0).unwrap();
        assert_eq!(
            bits(&u),
            bits(&Universe::<f64, 64>::generate(3, 0.5, &[], 0).unwrap())
        );
        let before = bits(&u);
        let unsorted = flat(&[1.0, 0.0], 1.0);
        let bad_slope = flat(&[0.0], -1.0);
        for (n, step, sp) in [
            (1, 0.1, &[][..]),
            (65, 0.1, &[][..]),
            (41, 0.0, &[][..]),
            (41, f64::NAN, &[][..]),
            (41, 1e-310, &[][..]),
            (41, 0.1, &unsorted[..]),
            (41, 0.1, &bad_slope[..]),
        ] {
            let e = u.regenerate(n, step, sp, 2);
            let direct = Universe::<f64, 64>::generate(n, step, sp, 2);
            assert!(e.is_err(), "{n} {step}");
            assert_eq!(
                e.err(),
                direct.err(),
                "{n} {step}: the same error as generate"
            );
            assert_eq!(bits(&u), before, "{n} {step}: unchanged");
        }
    }

    #[test]
    fn two_points_is_the_two_point_generated_universe() {
        let mut u = Universe::<f64, 8>::generate(5, 0.5, &[], 0).unwrap();
        u.set_two_points();
        assert_eq!(
            bits(&u),
            bits(&Universe::<f64, 8>::generate(2, 1.0, &[], 0).unwrap())
        );
        let mut unbuilt = Universe::<f64, 8>::unbuilt_at_run_time();
        unbuilt.set_two_points();
        assert_eq!(bits(&unbuilt), bits(&u));
    }

    fn flat(points: &[f64], slope: f64) -> heapless::Vec<ScalingPoint<f64>, 64> {
        points
            .iter()
            .map(|&p| ScalingPoint {
                point: p,
                left: slope,
                right: slope,
            })
            .collect()
    }

    #[test]
    fn generated_points_mirror_exactly() {
        let u: Vec<f64, 64> = generate_points(41, 0.1, 0).unwrap();
        assert_eq!(u[0], -2.0);
        assert_eq!(u[1], -f64::from_bits(0x3ffe666666666666));
        assert_eq!(u[23], 0.2999999999999998);
        assert_eq!(u[23], -u[17]);
        let a: Vec<f64, 4> = generate_points(3, 1.0, 0).unwrap();
        assert_eq!(&a[..], &[-1.0, 0.0, 1.0]);
    }

    #[test]
    fn subnormal_steps_are_a_typed_error() {
        assert_eq!(
            Universe::<f64, 64>::generate(41, 5e-324, &[], 2).err(),
            Some(Error::SubnormalStep {
                dim: 2,
                value: 5e-324
            })
        );
        let tiny_f32 = f32::MIN_POSITIVE / 2.0;
        assert!(matches!(
            Universe::<f32, 64>::generate(41, tiny_f32, &[], 0),
            Err(Error::SubnormalStep { dim: 0, .. })
        ));
        // The smallest normal steps still build strictly increasing universes.
        let u = Universe::<f64, 64>::generate(41, f64::MIN_POSITIVE, &[], 0).unwrap();
        assert!(u.points().windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn general_scaling_function_integrates_piecewise_linearly() {
        // Slope 1 at 0 rising linearly to 3 at 1: VE(1) = ∫0^1 (1 + 2x) dx = 2 (trapezoids are exact
        // on a linear function).
        let sp = [
            ScalingPoint {
                point: 0.0,
                left: 1.0,
                right: 1.0,
            },
            ScalingPoint {
                point: 1.0,
                left: 3.0,
                right: 3.0,
            },
        ];
        let u = Universe::<f64, 16>::generate(5, 0.5, &sp, 0).unwrap();
        // points -1, -0.5, 0, 0.5, 1; slope 1 left of 0, then 1 + 2x.
        let ve = u.ve();
        assert_eq!(ve[2], 1.0);
        assert!((ve[4] - 3.0).abs() < 1e-15);
        assert!((ve[3] - (1.0 + 0.5 * (1.0 + 2.0) * 0.5)).abs() < 1e-15);
    }

    #[test]
    fn index_ties_go_low_and_edges_are_safe() {
        let u = Universe::<f64, 64>::generate(41, 0.1, &flat(&[0.0], 1.0), 0).unwrap();
        assert_eq!(u.index(-0.5, 0).unwrap(), 15);
        assert_eq!(u.index(2.0, 0).unwrap(), 40);
        assert_eq!(u.index(-2.0, 0).unwrap(), 0);
        assert!(matches!(
            u.index(2.5, 0),
            Err(Error::OutsideUniverse { .. })
        ));
        assert!(matches!(
            u.index(f64::NAN, 1),
            Err(Error::NotFinite { dim: 1, .. })
        ));
        assert_eq!(u.index(1e-310, 0).unwrap(), 20);
    }

    #[test]
    fn bad_scaling_points_are_errors() {
        let sp = flat(&[0.0, 0.0], 1.0);
        assert!(matches!(
            Universe::<f64, 64>::generate(41, 0.1, &sp, 2),
            Err(Error::UnsortedScalingPoints { dim: 2, index: 1 })
        ));
        let sp = flat(&[0.0], 0.0);
        assert!(matches!(
            Universe::<f64, 64>::generate(41, 0.1, &sp, 0),
            Err(Error::InvalidSlope { .. })
        ));
        assert!(matches!(
            Universe::<f64, 8>::generate(41, 0.1, &[], 0),
            Err(Error::InvalidUniverse { .. })
        ));
    }

    #[test]
    fn action_scaling_points_use_integer_slope() {
        let sp: Vec<ScalingPoint<f64>, 32> = frirl_action_scaling(21).unwrap();
        assert_eq!(sp[0].point, -1.0);
        assert_eq!(sp[0].left, 10.0);
        let sp3: Vec<ScalingPoint<f64>, 32> = frirl_action_scaling(3).unwrap();
        assert_eq!(
            sp3.iter()
                .map(|p| p.point)
                .collect::<heapless::Vec<f64, 3>>()[..],
            [-1.0, 0.0, 1.0]
        );
        let sp4: Vec<ScalingPoint<f64>, 32> = frirl_action_scaling(4).unwrap();
        assert_eq!(sp4[0].left, 1.0);
        let one: Vec<ScalingPoint<f64>, 1> = frirl_action_scaling(1).unwrap();
        assert_eq!(
            one[..],
            [ScalingPoint {
                point: 0.0,
                left: 1.0,
                right: 1.0
            }]
        );
    }

    #[test]
    fn action_scaling_refuses_no_actions_and_more_than_its_capacity() {
        let none = Err(Error::InvalidActions { count: 0 });
        assert_eq!(frirl_action_scaling::<f64, 4>(0), none);
        assert!(frirl_action_scaling_points::<f64>(0).is_err());
        assert_eq!(
            frirl_action_scaling::<f64, 4>(5),
            Err(Error::InvalidActions { count: 5 })
        );
        assert_eq!(frirl_action_scaling_points::<f64>(5).unwrap().len(), 5);
    }
}
