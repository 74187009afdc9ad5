//! The cart-pole of FRIRL-C's `examples/cartpole` (spec §B.6–B.8): one Euler step of τ = 0.02 s of
//! the classic Barto–Sutton–Anderson equations, a continuous reward that punishes angle, position
//! and angular velocity, failure when the cart leaves ±4 or the pole falls past ±π/4, and FRIRL's
//! custom quantizer (sign / round / floor to 3° / sign).
//!
//! Every expression keeps the C program's operation order, so that the states, rewards and
//! therefore the episode totals agree bit for bit with the reference given the same `sin`/`cos`.

use super::{check_state, Environment, Quantizer, Transition, Trig};
use crate::check::{self, Check, Invalid, Real};
use crate::error::{Error, Result};
use core::marker::PhantomData;

/// Constants of the plant, its reward and its failure test; a profile's `[cartpole]` table, key
/// for key.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct CartPoleParams {
    /// Gravity g (9.8).
    pub gravity: f64,
    /// Mass of the cart (1.0).
    pub cart_mass: f64,
    /// Mass of the pole (0.1).
    pub pole_mass: f64,
    /// Half the pole's length (0.5).
    pub half_length: f64,
    /// Force per unit of action (10.0): the applied force is `action · force_mag`.
    pub force_mag: f64,
    /// Euler time step τ (0.02).
    pub tau: f64,
    /// The episode fails when `x < −x_limit` or `x > x_limit` (4.0).
    pub x_limit: f64,
    /// … or when `θ < −1·θ_limit` or `θ > θ_limit` (π/4).
    pub theta_limit: f64,
    /// Failure reward: `(failure_reward − failure_x_weight·|x|) − failure_theta_weight·|θ|`
    /// (−10000).
    pub failure_reward: f64,
    /// 50.
    pub failure_x_weight: f64,
    /// 100.
    pub failure_theta_weight: f64,
    /// Reward of a surviving step:
    /// `((base_reward − (theta_weight·θ)·θ) − x_weight·|x|) − theta_dot_weight·θ̇` (10).
    pub base_reward: f64,
    /// 1000.
    pub theta_weight: f64,
    /// 5.
    pub x_weight: f64,
    /// 10 (θ̇ enters signed).
    pub theta_dot_weight: f64,
}

impl Default for CartPoleParams {
    /// The constants of FRIRL-C's cart-pole example.
    fn default() -> Self {
        Self {
            gravity: 9.8,
            cart_mass: 1.0,
            pole_mass: 0.1,
            half_length: 0.5,
            force_mag: 10.0,
            tau: 0.02,
            x_limit: 4.0,
            theta_limit: core::f64::consts::PI / 4.0,
            failure_reward: -10000.0,
            failure_x_weight: 50.0,
            failure_theta_weight: 100.0,
            base_reward: 10.0,
            theta_weight: 1000.0,
            x_weight: 5.0,
            theta_dot_weight: 10.0,
        }
    }
}

impl CartPoleParams {
    /// The bounds of every constant: all finite; the masses, length, step and limits positive.
    pub const CHECKS: &'static [Check<Self>] = &[
        Check::real("cart_mass", |p| p.cart_mass, Real::Positive),
        Check::real("pole_mass", |p| p.pole_mass, Real::Positive),
        Check::real("half_length", |p| p.half_length, Real::Positive),
        Check::real("tau", |p| p.tau, Real::Positive),
        Check::real("x_limit", |p| p.x_limit, Real::Positive),
        Check::real("theta_limit", |p| p.theta_limit, Real::Positive),
        Check::real("gravity", |p| p.gravity, Real::Finite),
        Check::real("force_mag", |p| p.force_mag, Real::Finite),
        Check::real("failure_reward", |p| p.failure_reward, Real::Finite),
        Check::real("failure_x_weight", |p| p.failure_x_weight, Real::Finite),
        Check::real(
            "failure_theta_weight",
            |p| p.failure_theta_weight,
            Real::Finite,
        ),
        Check::real("base_reward", |p| p.base_reward, Real::Finite),
        Check::real("theta_weight", |p| p.theta_weight, Real::Finite),
        Check::real("x_weight", |p| p.x_weight, Real::Finite),
        Check::real("theta_dot_weight", |p| p.theta_dot_weight, Real::Finite),
    ];

    /// Checks every constant against [`CartPoleParams::CHECKS`].
    ///
    /// # Errors
    /// [`Invalid`] naming the first bad constant.
    pub fn validate(&self) -> core::result::Result<(), Invalid> {
        check::run(Self::CHECKS, self)
    }
}

/// The cart-pole plant, generic over the `sin`/`cos` it uses. State `(x, ẋ, θ, θ̇)`.
#[derive(Clone, Debug)]
pub struct CartPole<T> {
    params: CartPoleParams,
    total_mass: f64,
    pole_mass_length: f64,
    four_thirds: f64,
    state: [f64; 4],
    trig: PhantomData<T>,
}

impl<T: Trig> CartPole<T> {
    /// A plant at FRIRL's default state `(1, 0, 0, 0)`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a constant [`CartPoleParams::validate`] refuses.
    pub fn new(params: CartPoleParams) -> Result<Self> {
        params.validate()?;
        Ok(Self {
            params,
            // The C program's `MASSCART + MASSPOLE`, `MASSPOLE * LENGTH` and `4.0 / 3.0`, which the
            // compiler folds with the same IEEE operations.
            total_mass: params.cart_mass + params.pole_mass,
            pole_mass_length: params.pole_mass * params.half_length,
            four_thirds: 4.0 / 3.0,
            state: [1.0, 0.0, 0.0, 0.0],
            trig: PhantomData,
        })
    }

    /// The plant's constants.
    pub fn params(&self) -> &CartPoleParams {
        &self.params
    }

    /// Reward and end flag of a (new) state, spec §B.7.
    #[inline]
    pub fn reward(&self, state: &[f64; 4]) -> Transition {
        let p = &self.params;
        let [x, _, theta, theta_dot] = *state;
        if x < -p.x_limit || x > p.x_limit || theta < -p.theta_limit || theta > p.theta_limit {
            Transition {
                reward: (p.failure_reward - p.failure_x_weight * libm::fabs(x))
                    - p.failure_theta_weight * libm::fabs(theta),
                done: true,
                success: false,
            }
        } else {
            Transition {
                reward: ((p.base_reward - (p.theta_weight * theta) * theta)
                    - p.x_weight * libm::fabs(x))
                    - p.theta_dot_weight * theta_dot,
                done: false,
                success: false,
            }
        }
    }
}

impl<T: Trig> Environment for CartPole<T> {
    fn state_dims(&self) -> usize {
        4
    }

    fn reset(&mut self, start: &[f64]) -> Result<()> {
        check_state(start, 4)?;
        let mut s = [0.0; 4];
        s.copy_from_slice(start);
        self.state = s;
        Ok(())
    }

    fn state(&self) -> &[f64] {
        &self.state
    }

    /// One Euler step with force `action · force_mag` (spec §B.6). The end flag means failure;
    /// a good episode simply runs to the step limit.
    #[inline]
    fn step(&mut self, action: f64) -> Transition {
        let p = &self.params;
        let [x, x_dot, theta, theta_dot] = self.state;
        let force = action * p.force_mag;
        let st = T::sin(theta);
        let ct = T::cos(theta);
        let temp =
            (force + ((self.pole_mass_length * theta_dot) * theta_dot) * st) / self.total_mass;
        let theta_acc = ((p.gravity * st) - (ct * temp))
            / (p.half_length * (self.four_thirds - ((p.pole_mass * ct) * ct) / self.total_mass));
        let x_acc = temp - ((self.pole_mass_length * theta_acc) * ct) / self.total_mass;
        let next = [
            x + p.tau * x_dot,
            x_dot + p.tau * x_acc,
            theta + p.tau * theta_dot,
            theta_dot + p.tau * theta_acc,
        ];
        self.state = next;
        self.reward(&next)
    }
}

/// FRIRL's cart-pole quantizer (spec §B.8):
///
/// * `x` → its sign, `−1` or `+1` (an exact zero stays);
/// * `ẋ` → `round(ẋ)` (half away from zero), clamped to `[−velocity_limit, velocity_limit]`;
/// * `θ` → `floor(θ / angle_step) · angle_step`, clamped to `[−angle_limit, angle_limit]` — these
///   are *not* the grid literals, but FIVE sees them through universe indices, which coincide;
/// * `θ̇` → its sign.
///
/// Its constants are a profile's `[cartpole_quantizer]` table, key for key.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct CartPoleQuantizer {
    /// Clamp of the rounded cart velocity (1.0).
    pub velocity_limit: f64,
    /// Angle step `td` (π/60, 3°).
    pub angle_step: f64,
    /// Angle clamp `tw` (π/15, 12°).
    pub angle_limit: f64,
}

impl Default for CartPoleQuantizer {
    /// FRIRL-C's constants: 1, π/60, π/15.
    fn default() -> Self {
        Self {
            velocity_limit: 1.0,
            angle_step: core::f64::consts::PI / 60.0,
            angle_limit: core::f64::consts::PI / 15.0,
        }
    }
}

impl CartPoleQuantizer {
    /// The bounds of the three constants: finite and positive.
    pub const CHECKS: &'static [Check<Self>] = &[
        Check::real("velocity_limit", |q| q.velocity_limit, Real::Positive),
        Check::real("angle_step", |q| q.angle_step, Real::Positive),
        Check::real("angle_limit", |q| q.angle_limit, Real::Positive),
    ];

    /// Checks the constants against [`CartPoleQuantizer::CHECKS`].
    ///
    /// # Errors
    /// [`Invalid`] naming the first bad constant.
    pub fn validate(&self) -> core::result::Result<(), Invalid> {
        check::run(Self::CHECKS, self)
    }

    fn sign(v: f64) -> f64 {
        if v < 0.0 {
            -1.0
        } else if v > 0.0 {
            1.0
        } else {
            v
        }
    }
}

impl CartPoleQuantizer {
    /// The quantized value of state variable `k` (`0` x, `1` ẋ, `2` θ, `3` θ̇) alone, as
    /// [`Quantizer::quantize`] computes it; a `k` past 3 is returned as it is.
    #[inline]
    pub fn quantize_dim(&self, k: usize, value: f64) -> f64 {
        match k {
            0 | 3 => Self::sign(value),
            1 => {
                let mut v = crate::scalar::round_f64(value);
                if v > self.velocity_limit {
                    v = self.velocity_limit;
                }
                if v < -self.velocity_limit {
                    v = -self.velocity_limit;
                }
                v
            }
            2 => {
                let mut a = libm::floor(value / self.angle_step) * self.angle_step;
                if a > self.angle_limit {
                    a = self.angle_limit;
                }
                if a < -self.angle_limit {
                    a = -self.angle_limit;
                }
                a
            }
            _ => value,
        }
    }
}

impl Quantizer for CartPoleQuantizer {
    fn quantize(&self, state: &[f64], out: &mut [f64]) -> Result<()> {
        check_state(state, 4)?;
        if out.len() != 4 {
            return Err(Error::WrongDimensionCount {
                expected: 4,
                found: out.len().min(255) as u8,
            });
        }
        for (k, (o, &x)) in out.iter_mut().zip(state).enumerate() {
            *o = self.quantize_dim(k, x);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The platform's `sin`/`cos` are not reachable from `no_std`; the worked example's first
    /// steps only call them at θ where every libm agrees (0 and small angles), so `libm` serves.
    type Plant = CartPole<crate::env::LibmTrig>;

    #[test]
    fn worked_example_of_episode_one() {
        // Spec §B.10.
        let mut plant = Plant::new(CartPoleParams::default()).unwrap();
        plant.reset(&[1.0, 0.0, 0.0, 0.0]).unwrap();
        let t = plant.step(-1.0);
        assert_eq!(
            plant.state(),
            &[1.0, -0.1951219512195122, 0.0, 0.2926829268292683]
        );
        assert_eq!(t.reward, 2.073170731707317);
        assert!(!t.done);
        let q = CartPoleQuantizer::default();
        let mut out = [0.0; 4];
        q.quantize(plant.state(), &mut out).unwrap();
        assert_eq!(out, [1.0, 0.0, 0.0, 1.0]);
        assert!(out[1].is_sign_negative(), "round(-0.195) is -0");

        let t = plant.step(-1.0);
        assert_eq!(
            plant.state(),
            &[
                0.9960975609756098,
                -0.3902439024390244,
                0.005853658536585366,
                0.5853658536585366
            ]
        );
        assert_eq!(t.reward, -0.8684116597263536);

        let t = plant.step(-1.0);
        assert_eq!(
            plant.state(),
            &[
                0.9882926829268293,
                -0.585447355516259,
                0.0175609756097561,
                0.8798869825388553
            ]
        );
        assert_eq!(t.reward, -4.0487211043891485);
        q.quantize(plant.state(), &mut out).unwrap();
        assert_eq!(out, [1.0, -1.0, 0.0, 1.0]);
    }

    #[test]
    fn failure_reward_and_limits() {
        let plant = Plant::new(CartPoleParams::default()).unwrap();
        let t = plant.reward(&[1.0, 0.0, 0.8266, 1.0]);
        assert!(t.done && !t.success);
        assert_eq!(t.reward, (-10000.0 - 50.0) - 100.0 * 0.8266);
        let t = plant.reward(&[-4.5, 0.0, 0.0, 0.0]);
        assert!(t.done);
        let t = plant.reward(&[0.0, 0.0, 0.0, -1.0]);
        assert_eq!(t.reward, 20.0, "θ̇ enters the reward signed");
        let bad = CartPoleParams {
            tau: 0.0,
            ..CartPoleParams::default()
        };
        assert!(matches!(
            Plant::new(bad),
            Err(Error::InvalidParameter { name: "tau", .. })
        ));
    }

    #[test]
    fn quantizer_floors_the_angle_and_clamps() {
        let q = CartPoleQuantizer::default();
        let td = core::f64::consts::PI / 60.0;
        let mut out = [0.0; 4];
        q.quantize(&[-0.3, 1.6, 0.06, -2.0], &mut out).unwrap();
        assert_eq!(out, [-1.0, 1.0, td, -1.0]);
        q.quantize(&[0.3, -0.5, -0.001, 0.0], &mut out).unwrap();
        assert_eq!(out, [1.0, -1.0, -td, 0.0]);
        q.quantize(&[0.3, 0.49, 0.7, 3.0], &mut out).unwrap();
        assert_eq!(out[2], core::f64::consts::PI / 15.0);
        assert_eq!(out[2], 4.0 * td);
        q.quantize(&[0.3, 0.49, -0.7, 3.0], &mut out).unwrap();
        assert_eq!(out[2], -core::f64::consts::PI / 15.0);
        assert!(q.quantize(&[0.0, f64::NAN, 0.0, 0.0], &mut out).is_err());
        assert!(q.quantize(&[0.0, 0.0, 0.0], &mut out[..3]).is_err());
    }
}
