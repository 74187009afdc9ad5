//! The bounds a profile and a model share: the Shepard power, a universe's size and width, the
//! scaling slopes, and the counts of a run. The host's profile tables and the model loader both
//! use these, so nothing a profile would refuse can be loaded.

use super::{count, real, Check, Count, Interval, Invalid, Problem, Real};

/// The Shepard power λ: `0..=64`. Each weight costs λ − 1 multiplications (the exact x87 power
/// as many 64-bit products), and past 64 `d^λ` leaves the `f64` range for any VE distance
/// outside `[10^-4.8, 10^4.8]`, so every weight is 0 or ∞; the paper uses the number of
/// antecedents (at most 8).
pub const SHEPARD_POWER: Count = Count::Within { min: 0, max: 64 };

/// A universe's points: two at least (to have a step), at most what a model file can index.
pub const UNIVERSE_POINTS: Count = Count::Within {
    min: 2,
    max: u16::MAX as u64,
};

/// A universe's width `(points − 1) · step`: `[1e-100, 1e100]`. With slopes in [`SLOPE`] the
/// vague environment is then at most 1e106 wide (its squared distances over eight dimensions stay
/// finite) and its steps between neighbours stay normal `f64`s when squared.
pub const UNIVERSE_WIDTH: Interval = Interval::closed(1e-100, 1e100);

/// A scaling slope (a steepness, a scaling point's left or right slope): `[1e-6, 1e6]`, so that
/// a vague environment is neither squeezed to zero width nor stretched out of range.
pub const SLOPE: Real = Real::Within(SLOPE_RANGE);

/// The interval of [`SLOPE`].
pub const SLOPE_RANGE: Interval = Interval::closed(1e-6, 1e6);

/// Steps per episode: `1..=1_000_000` (a thousand times the built-in profiles').
pub const STEPS: Count = Count::Within {
    min: 1,
    max: 1_000_000,
};

/// Episodes of a run: `1..=1_000_000`.
pub const EPISODES: Count = Count::Within {
    min: 1,
    max: 1_000_000,
};

/// Checks the Shepard power against [`SHEPARD_POWER`].
///
/// # Errors
/// [`Invalid`] at key `shepard_power`.
pub fn shepard_power(power: u32) -> Result<(), Invalid> {
    count(u64::from(power), SHEPARD_POWER).map_err(|problem| Invalid {
        key: "shepard_power",
        problem,
    })
}

/// A universe of `points` points `step` apart: the count in [`UNIVERSE_POINTS`], the step a
/// positive normal `f64`, the width in [`UNIVERSE_WIDTH`].
///
/// # Errors
/// [`Invalid`] at `universe_points` or `universe_step`.
pub fn universe(points: u64, step: f64) -> Result<(), Invalid> {
    let at = |key| move |problem| Invalid { key, problem };
    count(points, UNIVERSE_POINTS).map_err(at("universe_points"))?;
    real(step, Real::NormalPositive).map_err(at("universe_step"))?;
    let width = (points - 1) as f64 * step;
    if UNIVERSE_WIDTH.contains(width) {
        Ok(())
    } else {
        Err(Invalid {
            key: "universe_step",
            problem: Problem::WidthOutside {
                step,
                width,
                range: UNIVERSE_WIDTH,
            },
        })
    }
}

/// A row for a steepness or any other single slope.
pub const fn slope<T>(key: &'static str, value: fn(&T) -> f64) -> Check<T> {
    Check::real(key, value, SLOPE)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::string::ToString;

    #[test]
    fn the_power_is_bounded() {
        assert_eq!(shepard_power(0), Ok(()));
        assert_eq!(shepard_power(64), Ok(()));
        let e = shepard_power(u32::MAX).unwrap_err();
        assert_eq!(e.key, "shepard_power");
        assert_eq!(
            e.problem,
            Problem::CountOutside {
                value: u64::from(u32::MAX),
                min: 0,
                max: 64
            }
        );
        assert!(shepard_power(65).is_err());
    }

    #[test]
    fn a_universe_is_bounded_in_points_and_width() {
        assert_eq!(universe(201, 0.01), Ok(()));
        assert_eq!(universe(1, 0.01).unwrap_err().key, "universe_points");
        assert_eq!(universe(65_536, 0.01).unwrap_err().key, "universe_points");
        assert_eq!(universe(3, 0.0).unwrap_err().key, "universe_step");
        assert_eq!(universe(3, 1e-310).unwrap_err().key, "universe_step");
        // 1e307 · 1000 is infinite; 1e-300 · 10 is finite but degenerate.
        for step in [1e307, 1e99, 1e-300] {
            let e = universe(1001, step).unwrap_err();
            assert_eq!(e.key, "universe_step");
            assert!(matches!(e.problem, Problem::WidthOutside { .. }), "{e}");
        }
        let e = universe(1001, 1e307).unwrap_err();
        assert_eq!(
            e.to_string(),
            "`universe_step`: 1e307 makes the universe inf wide, outside [1e-100, 1e100]"
        );
    }

    #[test]
    fn slopes_are_bounded() {
        assert_eq!(real(1.0, SLOPE), Ok(()));
        assert_eq!(real(1e6, SLOPE), Ok(()));
        for bad in [0.0, -1.0, 1e-300, 1e200, f64::NAN] {
            assert!(real(bad, SLOPE).is_err(), "{bad}");
        }
    }
}
