//! Gymnasium's MountainCar-v0 (`gymnasium/envs/classic_control/mountain_car.py`), step for step:
//! a wall at −1.2 that stops only a car moving into it, a right end at 0.6, no friction, the
//! goal at 0.5 reached with a velocity of at least `goal_velocity`, a reward of −1 every step.
//!
//! FRIRL's [`super::mountain_car::MountainCar`] is another plant, not these constants: it adds
//! the action and the pull to the velocity one after the other (Gymnasium sums them first), damps
//! the velocity, stops the car at its wall whatever its velocity and has no right end or goal
//! velocity. As Gymnasium, the state is kept in `f64` and observed in `f32`: [`Environment::state`]
//! is the observation, each value rounded to `f32`; [`GymMountainCar::internal`] the state itself.
//! Gymnasium's pull is `math.cos`, the platform C library's: the host's `std` trig gives its bits.

use super::{check_state, Environment, Transition, Trig};
use crate::check::{self, Check, Invalid, Real};
use crate::error::Result;
use core::marker::PhantomData;

/// Gymnasium's constants, named as its `MountainCarEnv` attributes; a profile's
/// `[gym_mountain_car]` table, key for key.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct GymMountainCarParams {
    /// Velocity change per unit of action (0.001; Gymnasium's action `a` is the unit `a − 1`).
    pub force: f64,
    /// Gravity (0.0025): the pull is `cos(3x) · (−gravity)`.
    pub gravity: f64,
    /// Velocity bound (0.07): `v ∈ [−max_speed, max_speed]`.
    pub max_speed: f64,
    /// Left end (−1.2): the position is clipped to it, and a car moving left stops there.
    pub min_position: f64,
    /// Right end (0.6): the position is clipped to it.
    pub max_position: f64,
    /// Goal position (0.5).
    pub goal_position: f64,
    /// Least velocity at the goal that ends the episode (0).
    pub goal_velocity: f64,
}

impl Default for GymMountainCarParams {
    /// MountainCar-v0's.
    fn default() -> Self {
        Self {
            force: 0.001,
            gravity: 0.0025,
            max_speed: 0.07,
            min_position: -1.2,
            max_position: 0.6,
            goal_position: 0.5,
            goal_velocity: 0.0,
        }
    }
}

impl GymMountainCarParams {
    /// The bounds of every constant: finite; a positive maximum speed, and the left end not
    /// above the goal, nor the goal above the right end (else no episode can end at the goal).
    pub const CHECKS: &'static [Check<Self>] = &[
        Check::real("force", |p| p.force, Real::Finite),
        Check::real("gravity", |p| p.gravity, Real::Finite),
        Check::real("max_speed", |p| p.max_speed, Real::Positive),
        Check::real(
            "min_position",
            |p| p.min_position,
            Real::NotAbove("goal_position"),
        ),
        Check::real(
            "goal_position",
            |p| p.goal_position,
            Real::NotAbove("max_position"),
        ),
        Check::real("max_position", |p| p.max_position, Real::Finite),
        Check::real("goal_velocity", |p| p.goal_velocity, Real::Finite),
    ];

    /// Checks every constant against [`GymMountainCarParams::CHECKS`].
    ///
    /// ```
    /// use friq_core::env::gym_mountain_car::GymMountainCarParams;
    /// assert!(GymMountainCarParams::default().validate().is_ok());
    /// let p = GymMountainCarParams { max_speed: 0.0, ..Default::default() };
    /// assert_eq!(p.validate().unwrap_err().key, "max_speed");
    /// ```
    ///
    /// # Errors
    /// [`Invalid`] naming the first bad constant.
    pub fn validate(&self) -> core::result::Result<(), Invalid> {
        check::run(Self::CHECKS, self)
    }
}

/// Gymnasium's reward of every step.
pub const STEP_REWARD: f64 = -1.0;

/// The MountainCar-v0 plant, generic over the `cos` it uses.
#[derive(Clone, Debug)]
pub struct GymMountainCar<T> {
    params: GymMountainCarParams,
    /// Position and velocity, in `f64` as Gymnasium keeps them.
    internal: [f64; 2],
    /// The state rounded to `f32`, as Gymnasium returns it.
    observed: [f64; 2],
    trig: PhantomData<T>,
}

/// A value as Gymnasium observes it: rounded to `f32` (to nearest, ties to even, as numpy).
#[inline]
fn observe([x, v]: [f64; 2]) -> [f64; 2] {
    [f64::from(x as f32), f64::from(v as f32)]
}

impl<T: Trig> GymMountainCar<T> {
    /// A car at rest at (−0.5, 0), the middle of Gymnasium's start distribution.
    ///
    /// ```
    /// use friq_core::env::{Environment, LibmTrig};
    /// use friq_core::env::gym_mountain_car::{GymMountainCar, GymMountainCarParams};
    /// let mut car = GymMountainCar::<LibmTrig>::new(GymMountainCarParams::default());
    /// car.reset(&[-0.5, 0.0]).unwrap();
    /// let t = car.step(1.0);
    /// assert_eq!(t.reward, -1.0);
    /// assert!(!t.done);
    /// ```
    pub fn new(params: GymMountainCarParams) -> Self {
        let state = [-0.5, 0.0];
        Self {
            params,
            internal: state,
            observed: observe(state),
            trig: PhantomData,
        }
    }

    /// The plant's constants.
    pub fn params(&self) -> &GymMountainCarParams {
        &self.params
    }

    /// The state in `f64`, before Gymnasium's rounding of the observation to `f32`.
    pub fn internal(&self) -> [f64; 2] {
        self.internal
    }
}

impl<T: Trig> Environment for GymMountainCar<T> {
    fn state_dims(&self) -> usize {
        2
    }

    fn reset(&mut self, start: &[f64]) -> Result<()> {
        check_state(start, 2)?;
        if let [x, v] = *start {
            self.internal = [x, v];
            self.observed = observe(self.internal);
        }
        Ok(())
    }

    /// Gymnasium's observation: the state rounded to `f32`.
    fn state(&self) -> &[f64] {
        &self.observed
    }

    #[inline]
    fn step(&mut self, action: f64) -> Transition {
        let p = &self.params;
        let [x, v] = self.internal;
        // `velocity += (action - 1) * force + cos(3 * position) * (-gravity)`: summed first.
        let mut v = v + (p.force * action + T::cos(3.0 * x) * (-p.gravity));
        // `np.clip`: the lower bound, then the upper.
        if v < -p.max_speed {
            v = -p.max_speed;
        }
        if v > p.max_speed {
            v = p.max_speed;
        }
        let mut x = x + v;
        if x < p.min_position {
            x = p.min_position;
        }
        if x > p.max_position {
            x = p.max_position;
        }
        if x == p.min_position && v < 0.0 {
            v = 0.0;
        }
        self.internal = [x, v];
        self.observed = observe(self.internal);
        let done = x >= p.goal_position && v >= p.goal_velocity;
        Transition {
            reward: STEP_REWARD,
            done,
            success: done,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::LibmTrig;
    use crate::testing::xorshift;

    fn car() -> GymMountainCar<LibmTrig> {
        GymMountainCar::new(GymMountainCarParams::default())
    }

    #[test]
    fn the_wall_stops_only_a_car_moving_into_it() {
        let mut car = car();
        car.reset(&[-1.19, -0.07]).unwrap();
        let t = car.step(-1.0);
        assert_eq!(car.internal(), [-1.2, 0.0]);
        assert_eq!(t.reward, -1.0);
        assert!(!t.done);
        // At the wall at rest, pushing right: the pull (cos(−3.6) < 0, times −gravity) helps.
        let t = car.step(1.0);
        assert!(
            car.internal()[1] > 0.0 && car.internal()[0] > -1.2,
            "{car:?}"
        );
        assert!(!t.done);
    }

    #[test]
    fn the_goal_needs_the_goal_velocity_and_the_right_end_clips() {
        let mut car = car();
        car.reset(&[0.49, 0.07]).unwrap();
        let t = car.step(1.0);
        assert!(t.done && t.success);
        // Past the goal, moving left: not done (Gymnasium's `velocity >= goal_velocity`).
        car.reset(&[0.55, -0.01]).unwrap();
        assert!(!car.step(-1.0).done);
        car.reset(&[0.59, 0.07]).unwrap();
        car.step(1.0);
        assert_eq!(car.internal()[0], 0.6);
        let mut fast = GymMountainCar::<LibmTrig>::new(GymMountainCarParams {
            goal_velocity: 0.05,
            ..Default::default()
        });
        fast.reset(&[0.49, 0.03]).unwrap();
        assert!(!fast.step(0.0).done);
        assert!(car.reset(&[0.0]).is_err());
    }

    #[test]
    fn the_observation_is_the_state_rounded_to_f32() {
        let mut car = car();
        car.reset(&[-0.523_456_789_012_345_6, 0.0]).unwrap();
        for _ in 0..50 {
            car.step(1.0);
            let [x, v] = car.internal();
            assert_eq!(car.state(), &[x as f32 as f64, v as f32 as f64]);
        }
        assert_ne!(car.state()[0], car.internal()[0]);
    }

    /// Gymnasium's `step` written out as in Python (`np.clip`, then the wall's condition).
    fn direct_step(p: &GymMountainCarParams, [x, v]: [f64; 2], action: f64) -> [f64; 2] {
        let v = v + (p.force * action + LibmTrig::cos(3.0 * x) * (-p.gravity));
        let v = v.max(-p.max_speed).min(p.max_speed);
        let x = (x + v).max(p.min_position).min(p.max_position);
        let v = if x == p.min_position && v < 0.0 {
            0.0
        } else {
            v
        };
        [x, v]
    }

    #[test]
    fn the_plant_is_gymnasiums_step_bit_for_bit() {
        let p = GymMountainCarParams::default();
        let mut car = car();
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        let mut at_wall = 0;
        for start in [[-0.55, 0.0], [-1.1, -0.07], [0.2, 0.05], [-0.45, 0.0]] {
            car.reset(&start).unwrap();
            let mut direct = start;
            for i in 0..1000 {
                let action = [-1.0, 0.0, 1.0][(next() % 3) as usize];
                car.step(action);
                direct = direct_step(&p, direct, action);
                assert_eq!(
                    car.internal().map(f64::to_bits),
                    direct.map(f64::to_bits),
                    "{i}"
                );
                assert_eq!(car.state(), &observe(direct));
                at_wall += usize::from(direct[0] == p.min_position);
            }
        }
        assert!(at_wall > 0);
    }
}
