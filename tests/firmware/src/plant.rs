//! The plant of the build, chosen by the features `cartpole`, `acrobot` (the first on wins; none:
//! the mountain car, of the reference model or with `tuned` the tuned one), the controller sized to its model, and the plant built from the
//! constants the model records (with libm's `sin`/`cos`, as the host's runs of a model).

use crate::scalar::S;
use friq_core::env::LibmTrig;
use friq_core::model::{Controller, PlantSpec};

#[cfg(not(any(feature = "cartpole", feature = "acrobot")))]
mod chosen {
    use super::*;
    use friq_core::env::mountain_car::MountainCar;

    pub const NAME: &str = "mountain_car";
    pub const STATES: usize = 2;
    /// Two states and the action; 128 rules (a power of two above the reference's 110; 256
    /// above the tuned model's 171); 10 quantization levels per dimension and actions (the
    /// position grid has 10 points).
    #[cfg(not(feature = "tuned"))]
    pub type Ctl = Controller<S, 3, 128, 10>;
    #[cfg(feature = "tuned")]
    pub type Ctl = Controller<S, 3, 256, 10>;
    pub type Plant = MountainCar<LibmTrig>;

    pub fn build(spec: &PlantSpec) -> Option<Plant> {
        match *spec {
            PlantSpec::MountainCar(p) => Some(MountainCar::new(p)),
            _ => None,
        }
    }
}
#[cfg(feature = "cartpole")]
mod chosen {
    use super::*;
    use friq_core::env::cartpole::CartPole;

    pub const NAME: &str = "cartpole";
    pub const STATES: usize = 4;
    /// Four states and the action; 256 rules (the power of two the rule base needs above the
    /// model's 182); 21 actions, the longest list.
    pub type Ctl = Controller<S, 5, 256, 21>;
    pub type Plant = CartPole<LibmTrig>;

    pub fn build(spec: &PlantSpec) -> Option<Plant> {
        match *spec {
            PlantSpec::CartPole(p) => CartPole::new(p).ok(),
            _ => None,
        }
    }
}
#[cfg(all(feature = "acrobot", not(feature = "cartpole")))]
mod chosen {
    use super::*;
    use friq_core::env::acrobot::Acrobot;

    pub const NAME: &str = "acrobot";
    pub const STATES: usize = 4;
    /// Four states and the action; 512 rules (the power of two above the model's 367); 5
    /// levels per dimension and actions.
    pub type Ctl = Controller<S, 5, 512, 5>;
    pub type Plant = Acrobot<LibmTrig>;

    pub fn build(spec: &PlantSpec) -> Option<Plant> {
        match *spec {
            PlantSpec::Acrobot(p) => Acrobot::new(p).ok(),
            _ => None,
        }
    }
}

/// `STATES`: the plant's state dimensions (the controller's less the action's).
pub use chosen::{build, Ctl, Plant, NAME, STATES};
