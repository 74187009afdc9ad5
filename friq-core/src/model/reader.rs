//! A cursor over a model's payload: postcard items one at a time, with byte offsets for errors,
//! and the sections that need no controller state (the header, the record of version 2, terms).

use super::checks;
use super::error::ModelError;
use super::record::{PlantSpec, QuantizerSpec, Recorded};
use super::wire::ModelScalar;
use crate::env::acrobot::AcrobotParams;
use crate::env::cartpole::{CartPoleParams, CartPoleQuantizer};
use crate::env::gym_mountain_car::GymMountainCarParams;
use crate::env::mountain_car::MountainCarParams;
use crate::env::MAX_STATE_DIMS;
use crate::space::{PowerMode, Shepard};
use serde::Deserialize;

/// The payload header: what comes before the dimensions.
pub(super) struct Header {
    pub states: u8,
    pub actions: u16,
    pub shepard: Shepard,
}

/// A cursor over the payload (the file without its CRC).
pub(super) struct Reader<'a> {
    pub all: &'a [u8],
    pub rest: &'a [u8],
    /// The longest list of points read so far.
    pub points: u16,
}

/// `ModelError::TooManyPoints` of a list.
pub(super) fn too_many(dim: u8, what: &'static str, count: u16, capacity: usize) -> ModelError {
    ModelError::TooManyPoints {
        dim,
        what,
        count: u32::from(count),
        capacity: capacity as u32,
    }
}

impl<'a> Reader<'a> {
    /// Notes a list of `n` points.
    pub fn count(&mut self, n: u16) -> u16 {
        self.points = self.points.max(n);
        n
    }

    pub fn offset(&self) -> u32 {
        (self.all.len() - self.rest.len()) as u32
    }

    pub fn take<T: Deserialize<'a>>(&mut self, what: &'static str) -> Result<T, ModelError> {
        let offset = self.offset();
        let (v, rest) = postcard::take_from_bytes::<T>(self.rest)
            .map_err(|_| ModelError::Malformed { offset, what })?;
        self.rest = rest;
        Ok(v)
    }

    pub fn scalar<S: ModelScalar>(&mut self, what: &'static str) -> Result<S, ModelError> {
        let offset = self.offset();
        let (raw, rest) = postcard::take_from_bytes::<S::Raw>(self.rest)
            .map_err(|_| ModelError::Malformed { offset, what })?;
        self.rest = rest;
        Ok(S::from_raw(raw))
    }

    fn malformed(&self, back: u32, what: &'static str) -> ModelError {
        ModelError::Malformed {
            offset: self.offset().saturating_sub(back),
            what,
        }
    }

    /// State dimensions, actions and the Shepard weighting, checked against `D` and `P`.
    pub fn header<const D: usize, const P: usize>(&mut self) -> Result<Header, ModelError> {
        let states: u8 = self.take("the number of state dimensions")?;
        if usize::from(states) + 1 != D {
            return Err(ModelError::WrongDimensions {
                file: states,
                target: (D - 1) as u8,
            });
        }
        let actions: u16 = self.take("the number of actions")?;
        self.count(actions);
        if usize::from(actions) > P {
            return Err(too_many(states, "actions", actions, P));
        }
        let power: u32 = self.take("the Shepard power")?;
        let mode = match self.take::<u8>("the power mode")? {
            0 => PowerMode::Multiplied,
            1 => PowerMode::Exact,
            _ => return Err(self.malformed(1, "the power mode (0 or 1)")),
        };
        let shepard = Shepard { power, mode };
        checks::shepard(shepard)?;
        Ok(Header {
            states,
            actions,
            shepard,
        })
    }

    /// Version 2's record: the plant, the quantizer, the start state and the step limit, each
    /// checked as a profile's.
    pub fn record(&mut self, states: u8) -> Result<(Recorded, QuantizerSpec), ModelError> {
        let plant = self.plant()?;
        if plant.states().is_some_and(|n| n != usize::from(states)) {
            return Err(self.malformed(0, "the plant: its state count is not the model's"));
        }
        let quantizer = match self.take::<u8>("the quantizer")? {
            0 => QuantizerSpec::Grid,
            1 => QuantizerSpec::CartPole(CartPoleQuantizer {
                velocity_limit: self.take("a quantizer constant")?,
                angle_step: self.take("a quantizer constant")?,
                angle_limit: self.take("a quantizer constant")?,
            }),
            _ => return Err(self.malformed(1, "the quantizer (0 or 1)")),
        };
        if let QuantizerSpec::CartPole(q) = quantizer {
            q.validate()
                .map_err(|invalid| ModelError::Refused { dim: None, invalid })?;
            if states != 4 {
                return Err(self.malformed(0, "the cart-pole quantizer of 4 state dimensions"));
            }
        }
        let mut start = [0.0; MAX_STATE_DIMS];
        for slot in start.iter_mut().take(usize::from(states)) {
            *slot = self.take("a start value")?;
        }
        let start = start.get(..usize::from(states)).unwrap_or(&[]);
        if let Some((dim, &value)) = start.iter().enumerate().find(|(_, x)| !f64::is_finite(**x)) {
            return Err(ModelError::List {
                dim: dim as u8,
                what: "start",
                problem: crate::check::list::ListProblem::NotFinite { index: dim, value },
            });
        }
        let max_steps: u32 = self.take("the step limit")?;
        if max_steps == 0 {
            return Err(self.malformed(1, "the step limit (at least 1)"));
        }
        Ok((Recorded::new(plant, start, max_steps), quantizer))
    }

    /// The plant and its constants, checked as a profile's table.
    fn plant(&mut self) -> Result<PlantSpec, ModelError> {
        const C: &str = "a plant constant";
        let plant = match self.take::<u8>("the plant")? {
            0 => PlantSpec::External,
            1 => PlantSpec::MountainCar(MountainCarParams {
                force: self.take(C)?,
                gravity: self.take(C)?,
                hill_frequency: self.take(C)?,
                friction: self.take(C)?,
                max_speed: self.take(C)?,
                min_position: self.take(C)?,
                goal_position: self.take(C)?,
                goal_reward: self.take(C)?,
                step_reward: self.take(C)?,
            }),
            2 => PlantSpec::CartPole(CartPoleParams {
                gravity: self.take(C)?,
                cart_mass: self.take(C)?,
                pole_mass: self.take(C)?,
                half_length: self.take(C)?,
                force_mag: self.take(C)?,
                tau: self.take(C)?,
                x_limit: self.take(C)?,
                theta_limit: self.take(C)?,
                failure_reward: self.take(C)?,
                failure_x_weight: self.take(C)?,
                failure_theta_weight: self.take(C)?,
                base_reward: self.take(C)?,
                theta_weight: self.take(C)?,
                x_weight: self.take(C)?,
                theta_dot_weight: self.take(C)?,
            }),
            3 => PlantSpec::Acrobot(AcrobotParams {
                mass1: self.take(C)?,
                mass2: self.take(C)?,
                length1: self.take(C)?,
                length2: self.take(C)?,
                com1: self.take(C)?,
                com2: self.take(C)?,
                inertia1: self.take(C)?,
                inertia2: self.take(C)?,
                gravity: self.take(C)?,
                dt: self.take(C)?,
                substeps: self.take(C)?,
                max_speed1: self.take(C)?,
                max_speed2: self.take(C)?,
                angle_limit: self.take(C)?,
                goal_height: self.take(C)?,
                goal_reward: self.take(C)?,
                step_reward: self.take(C)?,
            }),
            4 => PlantSpec::GymMountainCar(GymMountainCarParams {
                force: self.take(C)?,
                gravity: self.take(C)?,
                max_speed: self.take(C)?,
                min_position: self.take(C)?,
                max_position: self.take(C)?,
                goal_position: self.take(C)?,
                goal_velocity: self.take(C)?,
            }),
            _ => return Err(self.malformed(1, "the plant (0 to 4)")),
        };
        let refused = |invalid| ModelError::Refused { dim: None, invalid };
        match plant {
            PlantSpec::External => Ok(()),
            PlantSpec::MountainCar(p) => p.validate().map_err(refused),
            PlantSpec::CartPole(p) => p.validate().map_err(refused),
            PlantSpec::Acrobot(p) => p.validate().map_err(refused),
            PlantSpec::GymMountainCar(p) => p.validate().map_err(refused),
        }?;
        Ok(plant)
    }

    /// A dimension's linguistic terms: none, or `expected` of them, each handed to `item`.
    pub fn terms(
        &mut self,
        dim: u8,
        expected: u16,
        item: &mut dyn FnMut(super::decode::Item<'a>),
    ) -> Result<(), ModelError> {
        let n_terms: u16 = self.take("the number of terms")?;
        if n_terms != 0 && n_terms != expected {
            return Err(self.malformed(0, "terms: their number differs from the grid's"));
        }
        for index in 0..n_terms {
            let term: &'a str = self.take("a term")?;
            item(super::decode::Item::Term { dim, index, term });
        }
        Ok(())
    }
}
