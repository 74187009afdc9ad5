//! The mountain car of FRIRL (spec §4.10): left wall at −1.5, friction factor 0.999 applied
//! before the velocity clamp, goal at 0.45, no right wall.

use super::{check_state, Environment, Transition, Trig};
use crate::check::{self, Check, Invalid, Real};
use crate::error::Result;
use core::marker::PhantomData;

/// Constants of the plant and its reward; a profile's `[mountain_car]` table, key for key.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct MountainCarParams {
    /// Velocity change per unit of action (0.001).
    pub force: f64,
    /// Gravity coefficient multiplying `cos(hill_frequency · x)` (−0.0025).
    pub gravity: f64,
    /// Hill frequency (3.0).
    pub hill_frequency: f64,
    /// Velocity factor per step (0.999).
    pub friction: f64,
    /// Velocity bound (0.07): `v ∈ [−max_speed, max_speed]`.
    pub max_speed: f64,
    /// Left wall (−1.5): reaching it stops the car.
    pub min_position: f64,
    /// Goal position (0.45).
    pub goal_position: f64,
    /// Reward on reaching the goal (1000 in the reference, 100 in the paper).
    pub goal_reward: f64,
    /// Reward of every other step (−10).
    pub step_reward: f64,
}

impl Default for MountainCarParams {
    fn default() -> Self {
        Self {
            force: 0.001,
            gravity: -0.0025,
            hill_frequency: 3.0,
            friction: 0.999,
            max_speed: 0.07,
            min_position: -1.5,
            goal_position: 0.45,
            goal_reward: 1000.0,
            step_reward: -10.0,
        }
    }
}

impl MountainCarParams {
    /// The bounds of every constant: finite; a positive maximum speed, and the wall not above
    /// the goal (else no episode can end at the goal).
    pub const CHECKS: &'static [Check<Self>] = &[
        Check::real("force", |p| p.force, Real::Finite),
        Check::real("gravity", |p| p.gravity, Real::Finite),
        Check::real("hill_frequency", |p| p.hill_frequency, Real::Finite),
        Check::real("friction", |p| p.friction, Real::Finite),
        Check::real("max_speed", |p| p.max_speed, Real::Positive),
        Check::real(
            "min_position",
            |p| p.min_position,
            Real::NotAbove("goal_position"),
        ),
        Check::real("goal_position", |p| p.goal_position, Real::Finite),
        Check::real("goal_reward", |p| p.goal_reward, Real::Finite),
        Check::real("step_reward", |p| p.step_reward, Real::Finite),
    ];

    /// Checks every constant against [`MountainCarParams::CHECKS`].
    ///
    /// # Errors
    /// [`Invalid`] naming the first bad constant.
    pub fn validate(&self) -> core::result::Result<(), Invalid> {
        check::run(Self::CHECKS, self)
    }
}

/// The mountain-car plant, generic over the `cos` it uses.
#[derive(Clone, Debug)]
pub struct MountainCar<T> {
    params: MountainCarParams,
    state: [f64; 2],
    /// The hill's pull at the current position, `slope_at(x)`, computed at the end of a step so
    /// that its `cos` overlaps the agent's choice of the next action instead of following it.
    slope: f64,
    trig: PhantomData<T>,
}

impl<T: Trig> MountainCar<T> {
    /// A car at rest at (−0.5, 0).
    pub fn new(params: MountainCarParams) -> Self {
        let state = [-0.5, 0.0];
        Self {
            params,
            state,
            slope: slope_at::<T>(&params, state[0]),
            trig: PhantomData,
        }
    }

    /// The plant's constants.
    pub fn params(&self) -> &MountainCarParams {
        &self.params
    }
}

/// The hill's pull on the velocity at position `x`: `gravity · cos(hill_frequency · x)`.
#[inline(always)]
fn slope_at<T: Trig>(p: &MountainCarParams, x: f64) -> f64 {
    p.gravity * T::cos(p.hill_frequency * x)
}

impl<T: Trig> Environment for MountainCar<T> {
    fn state_dims(&self) -> usize {
        2
    }

    fn reset(&mut self, start: &[f64]) -> Result<()> {
        check_state(start, 2)?;
        if let [x, v] = *start {
            self.state = [x, v];
            self.slope = slope_at::<T>(&self.params, x);
        }
        Ok(())
    }

    fn state(&self) -> &[f64] {
        &self.state
    }

    #[inline]
    fn step(&mut self, action: f64) -> Transition {
        let p = &self.params;
        let [x, v] = self.state;
        let mut v = ((v + p.force * action) + self.slope) * p.friction;
        if v < -p.max_speed {
            v = -p.max_speed;
        }
        if v > p.max_speed {
            v = p.max_speed;
        }
        let mut x = x + v;
        if x <= p.min_position {
            x = p.min_position;
            v = 0.0;
        }
        self.state = [x, v];
        self.slope = slope_at::<T>(p, x);
        if x >= p.goal_position {
            Transition {
                reward: p.goal_reward,
                done: true,
                success: true,
            }
        } else {
            Transition {
                reward: p.step_reward,
                done: false,
                success: false,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::LibmTrig;
    use crate::testing::compare_with_oracle;

    #[test]
    fn wall_stops_the_car_and_goal_ends_the_episode() {
        let mut car = MountainCar::<LibmTrig>::new(MountainCarParams::default());
        car.reset(&[-1.49, -0.07]).unwrap();
        let t = car.step(-1.0);
        assert_eq!(car.state(), &[-1.5, 0.0]);
        assert!(!t.done);
        assert_eq!(t.reward, -10.0);
        car.reset(&[0.44, 0.07]).unwrap();
        let t = car.step(1.0);
        assert!(t.done && t.success);
        assert_eq!(t.reward, 1000.0);
        assert!(car.reset(&[0.0]).is_err());
    }

    /// The plant's equations written out, with the hill's pull computed where it is used.
    fn direct_step(p: &MountainCarParams, [x, v]: [f64; 2], action: f64) -> [f64; 2] {
        let v =
            ((v + p.force * action) + p.gravity * LibmTrig::cos(p.hill_frequency * x)) * p.friction;
        let v = v.clamp(-p.max_speed, p.max_speed);
        let x = x + v;
        if x <= p.min_position {
            [p.min_position, 0.0]
        } else {
            [x, v]
        }
    }

    #[test]
    fn the_pull_computed_ahead_is_the_pull_at_the_position() {
        // Bit for bit against the equations, from the start, after resets to other positions
        // (a stale pull would show at the first step after one), and at the wall.
        let p = MountainCarParams::default();
        let mut car = MountainCar::<LibmTrig>::new(p);
        let restarts = [
            [-1.45, -0.07],
            [-0.9, 0.01],
            [0.3, 0.05],
            [-1.2, 0.0],
            [0.4, -0.07],
            [-1.49, -0.03],
        ];
        let at_wall = compare_with_oracle(
            &mut car,
            |state, action| direct_step(&p, state, action),
            &restarts,
            &[-1.0, 0.0, 1.0],
            3000,
            |&state| state == [p.min_position, 0.0],
        );
        assert!(at_wall > 0);
    }
}
