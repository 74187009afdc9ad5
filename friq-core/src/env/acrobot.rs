//! The acrobot of FRIRL-C's `examples/acrobot` (spec §C.3–C.4): a two-link pendulum actuated at
//! the elbow. One 0.2-s step computes the accelerations once and integrates them over four 0.05-s
//! sub-steps with velocity clamps; the angles are then clamped (not wrapped) to ±π. The episode
//! succeeds when the tip rises above `goal_height`.
//!
//! Every expression keeps the C program's operation order. The plant is chaotic: an ulp of
//! `sin`/`cos` grows to a different quantized state within a few hundred steps (spec §F).

use super::{check_state, Environment, Transition, Trig};
use crate::check::{self, Check, Count, Invalid, Real};
use crate::error::Result;
use core::f64::consts::PI;
use core::marker::PhantomData;

/// Constants of the plant and its reward; a profile's `[acrobot]` table, key for key.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct AcrobotParams {
    /// Mass of link 1 (1).
    pub mass1: f64,
    /// Mass of link 2 (1).
    pub mass2: f64,
    /// Length of link 1 (1).
    pub length1: f64,
    /// Length of link 2 (1); it does not enter the dynamics, only the geometry of the reward.
    pub length2: f64,
    /// Position of link 1's centre of mass (0.5).
    pub com1: f64,
    /// Position of link 2's centre of mass (0.5).
    pub com2: f64,
    /// Moment of inertia of link 1 (1).
    pub inertia1: f64,
    /// Moment of inertia of link 2 (1).
    pub inertia2: f64,
    /// Gravity (9.8).
    pub gravity: f64,
    /// Sub-step (0.05 s).
    pub dt: f64,
    /// Sub-steps per step, with the accelerations frozen (4).
    pub substeps: u32,
    /// Clamp of θ̇1 (4π).
    pub max_speed1: f64,
    /// Clamp of θ̇2 (9π).
    pub max_speed2: f64,
    /// Clamp of both angles after the sub-steps (π).
    pub angle_limit: f64,
    /// Success when `(0 − cos θ1) − cos θ2 ≥ goal_height` (1).
    pub goal_height: f64,
    /// Reward of the successful step (1000).
    pub goal_reward: f64,
    /// Reward of every other step (−10).
    pub step_reward: f64,
}

impl Default for AcrobotParams {
    /// The constants of FRIRL-C's acrobot example.
    fn default() -> Self {
        Self {
            mass1: 1.0,
            mass2: 1.0,
            length1: 1.0,
            length2: 1.0,
            com1: 0.5,
            com2: 0.5,
            inertia1: 1.0,
            inertia2: 1.0,
            gravity: 9.8,
            dt: 0.05,
            substeps: 4,
            max_speed1: 4.0 * PI,
            max_speed2: 9.0 * PI,
            angle_limit: PI,
            goal_height: 1.0,
            goal_reward: 1000.0,
            step_reward: -10.0,
        }
    }
}

impl AcrobotParams {
    /// The bounds of every constant: all finite; the physical ones and the limits positive; at
    /// least one sub-step.
    pub const CHECKS: &'static [Check<Self>] = &[
        Check::real("mass1", |p| p.mass1, Real::Positive),
        Check::real("mass2", |p| p.mass2, Real::Positive),
        Check::real("length1", |p| p.length1, Real::Positive),
        Check::real("length2", |p| p.length2, Real::Positive),
        Check::real("com1", |p| p.com1, Real::Positive),
        Check::real("com2", |p| p.com2, Real::Positive),
        Check::real("inertia1", |p| p.inertia1, Real::Positive),
        Check::real("inertia2", |p| p.inertia2, Real::Positive),
        Check::real("dt", |p| p.dt, Real::Positive),
        Check::real("max_speed1", |p| p.max_speed1, Real::Positive),
        Check::real("max_speed2", |p| p.max_speed2, Real::Positive),
        Check::real("angle_limit", |p| p.angle_limit, Real::Positive),
        Check::real("gravity", |p| p.gravity, Real::Finite),
        Check::real("goal_height", |p| p.goal_height, Real::Finite),
        Check::real("goal_reward", |p| p.goal_reward, Real::Finite),
        Check::real("step_reward", |p| p.step_reward, Real::Finite),
        Check::count("substeps", |p| p.substeps.into(), Count::AtLeast(1)),
    ];

    /// Checks every constant against [`AcrobotParams::CHECKS`].
    ///
    /// # Errors
    /// [`Invalid`] naming the first bad constant.
    pub fn validate(&self) -> core::result::Result<(), Invalid> {
        check::run(Self::CHECKS, self)
    }
}

/// The acrobot plant, generic over the `sin`/`cos` it uses. State `(θ1, θ2, θ̇1, θ̇2)`.
#[derive(Clone, Debug)]
pub struct Acrobot<T> {
    params: AcrobotParams,
    state: [f64; 4],
    /// What the next step needs of the state alone, computed as soon as the state is known (end
    /// of a step, reset), so that its `sin`/`cos` overlap the agent's choice of the action.
    ahead: Ahead,
    trig: PhantomData<T>,
}

/// The parts of a step's accelerations that do not depend on the torque (spec §C.3), each
/// computed by the C program's expression: the torque enters only `acc2`, first, so
/// `acc2 = (((a + push) − coriolis) − phi2) / inertia` is the C program's expression too.
#[derive(Clone, Copy, Debug)]
struct Ahead {
    d1: f64,
    d2: f64,
    phi1: f64,
    phi2: f64,
    /// `d2/d1·phi1`.
    push: f64,
    /// `m2·l1·lc2·θ̇1·θ̇1·sin θ2`.
    coriolis: f64,
    /// `(m2·lc2·lc2 + I2) − d2·d2/d1`.
    inertia: f64,
}

/// The sub-steps with the accelerations frozen, each velocity clamped before its angle moves,
/// then the angles clamped (not wrapped).
#[inline(always)]
fn integrate(p: &AcrobotParams, state: [f64; 4], acc1: f64, acc2: f64) -> [f64; 4] {
    let [mut t1, mut t2, mut w1, mut w2] = state;
    for _ in 0..p.substeps {
        w1 = clamp(w1 + acc1 * p.dt, p.max_speed1);
        t1 += w1 * p.dt;
        w2 = clamp(w2 + acc2 * p.dt, p.max_speed2);
        t2 += w2 * p.dt;
    }
    [clamp(t1, p.angle_limit), clamp(t2, p.angle_limit), w1, w2]
}

/// [`Ahead`] at `state`, given `cos θ2` (at the end of a step, the reward's height has computed it).
#[inline(always)]
fn ahead_at<T: Trig>(p: &AcrobotParams, state: [f64; 4], c2: f64) -> Ahead {
    let [t1, t2, w1, w2] = state;
    let (m1, m2, l1, lc1, lc2, g) = (p.mass1, p.mass2, p.length1, p.com1, p.com2, p.gravity);
    let s2 = T::sin(t2);
    let d1 = ((m1 * lc1 * lc1 + m2 * ((l1 * l1 + lc2 * lc2) + 2.0 * l1 * lc2 * c2)) + p.inertia1)
        + p.inertia2;
    let d2 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + p.inertia2;
    let half_pi = PI / 2.0;
    let phi2 = m2 * lc2 * g * T::cos((t1 + t2) - half_pi);
    let phi1 = (-m2 * l1 * lc2 * w2 * s2 * (w2 - 2.0 * w1)
        + (m1 * lc1 + m2 * l1) * g * T::cos(t1 - half_pi))
        + phi2;
    Ahead {
        d1,
        d2,
        phi1,
        phi2,
        push: d2 / d1 * phi1,
        coriolis: m2 * l1 * lc2 * w1 * w1 * s2,
        inertia: (m2 * lc2 * lc2 + p.inertia2) - d2 * d2 / d1,
    }
}

fn clamp(v: f64, limit: f64) -> f64 {
    if v < -limit {
        -limit
    } else if v > limit {
        limit
    } else {
        v
    }
}

impl<T: Trig> Acrobot<T> {
    /// A plant hanging at rest, `(0, 0, 0, 0)`.
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] for a constant [`AcrobotParams::validate`] refuses.
    pub fn new(params: AcrobotParams) -> Result<Self> {
        params.validate()?;
        let state = [0.0; 4];
        Ok(Self {
            params,
            state,
            ahead: ahead_at::<T>(&params, state, T::cos(state[1])),
            trig: PhantomData,
        })
    }

    /// The plant's constants.
    pub fn params(&self) -> &AcrobotParams {
        &self.params
    }
}

impl<T: Trig> Environment for Acrobot<T> {
    fn state_dims(&self) -> usize {
        4
    }

    fn reset(&mut self, start: &[f64]) -> Result<()> {
        check_state(start, 4)?;
        let mut s = [0.0; 4];
        s.copy_from_slice(start);
        self.state = s;
        self.ahead = ahead_at::<T>(&self.params, s, T::cos(s[1]));
        Ok(())
    }

    fn state(&self) -> &[f64] {
        &self.state
    }

    /// One step with torque `action` (spec §C.3). The C program's expressions, left to right:
    ///
    /// ```text
    /// d1   = m1·lc1·lc1 + m2·(l1·l1 + lc2·lc2 + 2·l1·lc2·cos θ2) + I1 + I2
    /// d2   = m2·(lc2·lc2 + l1·lc2·cos θ2) + I2
    /// phi2 = m2·lc2·g·cos(θ1 + θ2 − π/2)
    /// phi1 = −m2·l1·lc2·θ̇2·sin θ2·(θ̇2 − 2·θ̇1) + (m1·lc1 + m2·l1)·g·cos(θ1 − π/2) + phi2
    /// acc2 = (a + d2/d1·phi1 − m2·l1·lc2·θ̇1·θ̇1·sin θ2 − phi2) / (m2·lc2·lc2 + I2 − d2·d2/d1)
    /// acc1 = −(d2·acc2 + phi1) / d1
    /// ```
    ///
    /// All but the torque's part of `acc2` and `acc1` was computed, by the same expressions, when
    /// the state became known.
    #[inline]
    fn step(&mut self, action: f64) -> Transition {
        let p = &self.params;
        let Ahead {
            d1,
            d2,
            phi1,
            phi2,
            push,
            coriolis,
            inertia,
        } = self.ahead;
        let acc2 = (((action + push) - coriolis) - phi2) / inertia;
        let acc1 = -(d2 * acc2 + phi1) / d1;
        let [t1, t2, w1, w2] = integrate(p, self.state, acc1, acc2);
        self.state = [t1, t2, w1, w2];
        let c2 = T::cos(t2);
        let height = (0.0 - T::cos(t1)) - c2;
        self.ahead = ahead_at::<T>(p, self.state, c2);
        if height >= p.goal_height {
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
    use crate::env::{GridQuantizer, ObservationGrid, Quantizer};
    use crate::testing::compare_with_oracle;

    type Plant = Acrobot<crate::env::LibmTrig>;

    // The C source's truncated literals, deliberately not the f64 nearest to π/4 and π/2.
    #[allow(clippy::approx_constant)]
    fn quantizer() -> GridQuantizer<8> {
        let e = 0.785398163397448;
        let angles = [-1.570796326794897, -e, 0.0, e, 1.570796326794897];
        let speeds = [-e, -e + e, e];
        let a = ObservationGrid::new(&angles, e, 0).unwrap();
        let v = ObservationGrid::new(&speeds, e, 2).unwrap();
        GridQuantizer::new(&[a.clone(), a, v.clone(), v]).unwrap()
    }

    #[test]
    fn worked_example_step_one() {
        // Spec §C.7, step 1 from rest with torque −1.
        let mut plant = Plant::new(AcrobotParams::default()).unwrap();
        plant.reset(&[0.0; 4]).unwrap();
        let t = plant.step(-1.0);
        assert_eq!(
            plant.state(),
            &[
                0.017073170731707308,
                -0.04390243902439024,
                0.13658536585365846,
                -0.35121951219512193
            ]
        );
        assert_eq!(t.reward, -10.0);
        assert!(!t.done);
        let mut out = [9.0; 4];
        quantizer().quantize(plant.state(), &mut out).unwrap();
        assert_eq!(out, [0.0; 4]);
    }

    /// The C program's accelerations (spec §C.3), written out again as the oracle for the parts
    /// computed ahead, then the plant's own sub-steps.
    fn direct_step(p: &AcrobotParams, state: [f64; 4], a: f64) -> [f64; 4] {
        use crate::env::LibmTrig as T;
        let [t1, t2, w1, w2] = state;
        let (m1, m2, l1, lc1, lc2, g) = (p.mass1, p.mass2, p.length1, p.com1, p.com2, p.gravity);
        let (i1, i2) = (p.inertia1, p.inertia2);
        let c2 = T::cos(t2);
        let s2 = T::sin(t2);
        let d1 = ((m1 * lc1 * lc1 + m2 * ((l1 * l1 + lc2 * lc2) + 2.0 * l1 * lc2 * c2)) + i1) + i2;
        let d2 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let phi2 = m2 * lc2 * g * T::cos((t1 + t2) - PI / 2.0);
        let phi1 = (-m2 * l1 * lc2 * w2 * s2 * (w2 - 2.0 * w1)
            + (m1 * lc1 + m2 * l1) * g * T::cos(t1 - PI / 2.0))
            + phi2;
        let acc2 = (((a + d2 / d1 * phi1) - m2 * l1 * lc2 * w1 * w1 * s2) - phi2)
            / ((m2 * lc2 * lc2 + i2) - d2 * d2 / d1);
        let acc1 = -(d2 * acc2 + phi1) / d1;
        integrate(p, state, acc1, acc2)
    }

    #[test]
    fn the_dynamics_computed_ahead_are_the_dynamics_at_the_state() {
        // Bit for bit against the equations, from rest, after resets to other states (stale
        // dynamics would show at the first step after one), and on the clamps.
        let p = AcrobotParams::default();
        let mut plant = Plant::new(p).unwrap();
        let restarts = [
            [1.0, -2.0, 3.0, -5.0],
            [-3.0, 3.1, -12.0, 28.0],
            [0.5, 0.0, 0.0, 0.0],
            [PI, -PI, 4.0 * PI, -9.0 * PI],
            [-0.2, 1.3, 0.7, -0.4],
        ];
        let clamped = compare_with_oracle(
            &mut plant,
            |state, torque| direct_step(&p, state, torque),
            &restarts,
            &[-1.0, 0.0, 1.0],
            3000,
            |state| state[0].abs() == PI || state[1].abs() == PI,
        );
        assert!(clamped > 0);
    }

    #[test]
    fn clamps_and_goal() {
        let mut plant = Plant::new(AcrobotParams::default()).unwrap();
        // A huge torque keeps θ̇2 accelerating, so it ends on its clamp.
        plant.reset(&[0.0, 3.1, 0.0, 100.0]).unwrap();
        plant.step(1000.0);
        let s = plant.state();
        assert_eq!(s[1], PI, "the angle is clamped, not wrapped");
        assert_eq!(s[3], 9.0 * PI, "the velocity is clamped in the sub-steps");
        // Both links up: height 2 ≥ 1.
        plant.reset(&[PI, PI, 0.0, 0.0]).unwrap();
        let t = plant.step(0.0);
        assert!(t.done && t.success);
        assert_eq!(t.reward, 1000.0);
        let bad = AcrobotParams {
            substeps: 0,
            ..AcrobotParams::default()
        };
        assert!(Plant::new(bad).is_err());
    }
}
