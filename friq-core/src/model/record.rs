//! What a version-2 model records besides its rule base: the plant it was trained on, the
//! quantizer of its observations, the default start state and the step limit of an episode, so
//! that a model runs, and is inspected, without the profile it came from.

use crate::env::acrobot::AcrobotParams;
use crate::env::cartpole::{CartPoleParams, CartPoleQuantizer};
use crate::env::gym_mountain_car::GymMountainCarParams;
use crate::env::mountain_car::MountainCarParams;
use crate::env::MAX_STATE_DIMS;

/// The plant a model was trained on, with its constants as the core's plants take them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlantSpec {
    /// A plant the format does not know (a user's own): the model decides, but no host can
    /// simulate it.
    External,
    /// [`crate::env::mountain_car::MountainCar`].
    MountainCar(MountainCarParams),
    /// [`crate::env::cartpole::CartPole`].
    CartPole(CartPoleParams),
    /// [`crate::env::acrobot::Acrobot`].
    Acrobot(AcrobotParams),
    /// [`crate::env::gym_mountain_car::GymMountainCar`], Gymnasium's MountainCar-v0.
    GymMountainCar(GymMountainCarParams),
}

impl PlantSpec {
    /// Its wire code.
    pub(super) fn code(&self) -> u8 {
        match self {
            PlantSpec::External => 0,
            PlantSpec::MountainCar(_) => 1,
            PlantSpec::CartPole(_) => 2,
            PlantSpec::Acrobot(_) => 3,
            PlantSpec::GymMountainCar(_) => 4,
        }
    }

    /// `external`, `mountain_car`, `cartpole`, `acrobot` or `gym_mountain_car` (a profile's
    /// `environment`).
    ///
    /// ```
    /// use friq_core::model::PlantSpec;
    /// assert_eq!(PlantSpec::External.name(), "external");
    /// ```
    pub fn name(&self) -> &'static str {
        match self {
            PlantSpec::External => "external",
            PlantSpec::MountainCar(_) => "mountain_car",
            PlantSpec::CartPole(_) => "cartpole",
            PlantSpec::Acrobot(_) => "acrobot",
            PlantSpec::GymMountainCar(_) => "gym_mountain_car",
        }
    }

    /// The plant's number of state dimensions (`None` for an external plant: any).
    ///
    /// ```
    /// use friq_core::model::PlantSpec;
    /// use friq_core::env::mountain_car::MountainCarParams;
    /// assert_eq!(PlantSpec::MountainCar(MountainCarParams::default()).states(), Some(2));
    /// ```
    pub fn states(&self) -> Option<usize> {
        match self {
            PlantSpec::External => None,
            PlantSpec::MountainCar(_) | PlantSpec::GymMountainCar(_) => Some(2),
            PlantSpec::CartPole(_) | PlantSpec::Acrobot(_) => Some(4),
        }
    }
}

impl From<MountainCarParams> for PlantSpec {
    fn from(p: MountainCarParams) -> Self {
        PlantSpec::MountainCar(p)
    }
}

impl From<GymMountainCarParams> for PlantSpec {
    fn from(p: GymMountainCarParams) -> Self {
        PlantSpec::GymMountainCar(p)
    }
}

impl From<CartPoleParams> for PlantSpec {
    fn from(p: CartPoleParams) -> Self {
        PlantSpec::CartPole(p)
    }
}

impl From<AcrobotParams> for PlantSpec {
    fn from(p: AcrobotParams) -> Self {
        PlantSpec::Acrobot(p)
    }
}

/// How a model's observations are quantized before FIVE sees them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum QuantizerSpec {
    /// FRIRL's round-to-grid quantizer over the model's observation grids
    /// ([`crate::env::ObservationGrid::quantize`]).
    Grid,
    /// FRIRL's cart-pole quantizer (four state dimensions), with its constants.
    CartPole(CartPoleQuantizer),
}

impl QuantizerSpec {
    /// Its wire code.
    pub(super) fn code(&self) -> u8 {
        match self {
            QuantizerSpec::Grid => 0,
            QuantizerSpec::CartPole(_) => 1,
        }
    }

    /// `grid` or `cartpole` (a profile's `quantizer`).
    ///
    /// ```
    /// use friq_core::model::QuantizerSpec;
    /// assert_eq!(QuantizerSpec::Grid.name(), "grid");
    /// ```
    pub fn name(&self) -> &'static str {
        match self {
            QuantizerSpec::Grid => "grid",
            QuantizerSpec::CartPole(_) => "cartpole",
        }
    }
}

/// The episode a version-2 model records: its plant, default start state and step limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Recorded {
    /// The plant.
    pub plant: PlantSpec,
    /// The start state, in its first `states` slots.
    start: [f64; MAX_STATE_DIMS],
    /// State dimensions.
    states: u8,
    /// Step limit of an episode.
    pub max_steps: u32,
}

impl Recorded {
    /// The record of `plant`, `start` (at most [`MAX_STATE_DIMS`] values; more are cut) and
    /// `max_steps`.
    ///
    /// ```
    /// use friq_core::model::{PlantSpec, Recorded};
    /// let r = Recorded::new(PlantSpec::External, &[0.5, -1.0], 200);
    /// assert_eq!(r.start(), &[0.5, -1.0]);
    /// ```
    pub fn new(plant: PlantSpec, start: &[f64], max_steps: u32) -> Self {
        let mut values = [0.0; MAX_STATE_DIMS];
        let n = start.len().min(MAX_STATE_DIMS);
        for (slot, &x) in values.iter_mut().zip(start) {
            *slot = x;
        }
        Self {
            plant,
            start: values,
            states: n as u8,
            max_steps,
        }
    }

    /// The default start state of an episode.
    pub fn start(&self) -> &[f64] {
        self.start.get(..usize::from(self.states)).unwrap_or(&[])
    }
}
