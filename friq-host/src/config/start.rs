//! A start state: one finite value per state dimension, inside the plant's limits and inside
//! the dimension's universe (a run locates the raw start before its first decision). The
//! profile's `run.start` and the `--start` of `friq run` and `friq inspect` pass this one check.

use super::{universe_range, Profile};
use crate::error::HostError;
use friq_core::check::{self, Real};
use friq_core::model::PlantSpec;

/// The plant's limits on one state dimension and the keys they come from.
struct Limit {
    low: f64,
    high: f64,
    keys: &'static str,
}

impl Limit {
    const NONE: Limit = Limit {
        low: f64::NEG_INFINITY,
        high: f64::INFINITY,
        keys: "",
    };

    fn symmetric(limit: f64, key: &'static str) -> Limit {
        Limit {
            low: -limit,
            high: limit,
            keys: key,
        }
    }
}

/// One state dimension as a start state is checked against it: its name and universe range.
pub struct StartDim<'a> {
    /// The dimension's name.
    pub name: &'a str,
    /// Its universe's smallest and largest point.
    pub universe: (f64, f64),
}

/// Why `start` cannot start an episode of `plant` (if known) over `dims`, if it cannot: the
/// wrong number of components, or a component that is not finite, lies outside the plant's
/// limits or outside its dimension's universe.
pub fn start_problem_of(
    plant: Option<&PlantSpec>,
    dims: &[StartDim<'_>],
    start: &[f64],
) -> Option<String> {
    if start.len() != dims.len() {
        return Some(format!(
            "has {} components but the {} has {} state dimensions",
            start.len(),
            if plant.is_some() { "plant" } else { "profile" },
            dims.len()
        ));
    }
    for (k, (&x, dim)) in start.iter().zip(dims).enumerate() {
        let what = format!("component {k} (`{}`)", dim.name);
        if let Err(e) = check::real(x, Real::Finite) {
            return Some(format!("{what}: {e}"));
        }
        let limit = plant.map_or(Limit::NONE, |p| plant_limit(p, k));
        if x < limit.low || x > limit.high {
            return Some(format!(
                "{what} = {x} lies outside the plant's limits [{}, {}] (`{}`)",
                limit.low, limit.high, limit.keys
            ));
        }
        let (lo, hi) = dim.universe;
        if x < lo || x > hi {
            return Some(format!(
                "{what} = {x} lies outside the universe [{lo}, {hi}]"
            ));
        }
    }
    None
}

impl Profile {
    /// Why `start` cannot start an episode of this profile, if it cannot
    /// ([`start_problem_of`] its plant and state dimensions).
    pub fn start_problem(&self, start: &[f64]) -> Option<String> {
        let dims = self.start_dims();
        let plant = self.plant_tables();
        start_problem_of(plant.as_ref(), &dims, start)
            .map(|p| p.replace("the plant has", "the profile has"))
    }

    /// The profile's own `run.start` passes [`Profile::start_problem`]; run after every other
    /// check, so that the universes and the plant's constants are valid.
    pub(super) fn validate_start(&self) -> Result<(), HostError> {
        match self.start_problem(&self.run.start) {
            Some(problem) => Err(self.invalid("run.start", problem)),
            None => Ok(()),
        }
    }

    /// The plant's state box ([`state_box_of`] the profile's plant and universes).
    pub fn state_box(&self) -> Vec<(f64, f64)> {
        state_box_of(self.plant_tables().as_ref(), &self.start_dims())
    }

    /// Gymnasium's start distribution ([`gym_box_of`] the profile's plant).
    pub fn gym_box(&self) -> Vec<(f64, f64)> {
        gym_box_of(self.plant_tables().as_ref(), self.state.len())
    }

    /// The state dimensions as a start is checked against them.
    fn start_dims(&self) -> Vec<StartDim<'_>> {
        self.state
            .iter()
            .map(|d| StartDim {
                name: &d.name,
                universe: universe_range(d.universe_points, d.universe_step),
            })
            .collect()
    }

    /// The plant of the profile's tables (the first present; none for a profile without one).
    fn plant_tables(&self) -> Option<PlantSpec> {
        let mc = self.mountain_car.map(PlantSpec::MountainCar);
        let cp = self.cartpole.map(PlantSpec::CartPole);
        let gym = self.gym_mountain_car.map(PlantSpec::GymMountainCar);
        mc.or(cp).or(self.acrobot.map(PlantSpec::Acrobot)).or(gym)
    }
}

/// The plant's state box, `(low, high)` per state dimension of `dims`: where `friq eval`'s
/// grids and random starts and the exploring starts of training lie. Mountain car: position from
/// the wall to the goal, velocity within the speed limit; otherwise the plant's limits, and the
/// dimension's universe where the plant sets none.
pub fn state_box_of(plant: Option<&PlantSpec>, dims: &[StartDim<'_>]) -> Vec<(f64, f64)> {
    dims.iter()
        .enumerate()
        .map(|(k, d)| {
            let limit = plant.map_or(Limit::NONE, |p| plant_limit(p, k));
            let high = match (plant, k) {
                (Some(PlantSpec::MountainCar(p)), 0) => p.goal_position,
                (Some(PlantSpec::GymMountainCar(p)), 0) => p.goal_position,
                _ => limit.high,
            };
            (limit.low.max(d.universe.0), high.min(d.universe.1))
        })
        .collect()
}

/// Gymnasium's start distribution of the plant over `n` state dimensions, as a box to draw
/// uniformly from (`low = high` fixes a dimension): MountainCar-v0 position in [−0.6, −0.4] at
/// rest, CartPole-v1 every component in [−0.05, 0.05], Acrobot-v1 (and any other) in
/// [−0.1, 0.1].
pub fn gym_box_of(plant: Option<&PlantSpec>, n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|k| match (plant, k) {
            (Some(PlantSpec::MountainCar(_) | PlantSpec::GymMountainCar(_)), 0) => (-0.6, -0.4),
            (Some(PlantSpec::MountainCar(_) | PlantSpec::GymMountainCar(_)), _) => (0.0, 0.0),
            (Some(PlantSpec::CartPole(_)), _) => (-0.05, 0.05),
            _ => (-0.1, 0.1),
        })
        .collect()
}

/// The states the plant's step keeps a state within, or ends the episode outside of.
fn plant_limit(plant: &PlantSpec, k: usize) -> Limit {
    match plant {
        PlantSpec::MountainCar(p) => match k {
            0 => Limit {
                low: p.min_position,
                high: f64::INFINITY,
                keys: "mountain_car.min_position",
            },
            1 => Limit::symmetric(p.max_speed, "mountain_car.max_speed"),
            _ => Limit::NONE,
        },
        PlantSpec::GymMountainCar(p) => match k {
            0 => Limit {
                low: p.min_position,
                high: p.max_position,
                keys: "gym_mountain_car.min_position, max_position",
            },
            1 => Limit::symmetric(p.max_speed, "gym_mountain_car.max_speed"),
            _ => Limit::NONE,
        },
        PlantSpec::CartPole(p) => match k {
            0 => Limit::symmetric(p.x_limit, "cartpole.x_limit"),
            2 => Limit::symmetric(p.theta_limit, "cartpole.theta_limit"),
            _ => Limit::NONE,
        },
        PlantSpec::Acrobot(p) => match k {
            0 | 1 => Limit::symmetric(p.angle_limit, "acrobot.angle_limit"),
            2 => Limit::symmetric(p.max_speed1, "acrobot.max_speed1"),
            3 => Limit::symmetric(p.max_speed2, "acrobot.max_speed2"),
            _ => Limit::NONE,
        },
        PlantSpec::External => Limit::NONE,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problem(start: &[f64]) -> String {
        Profile::builtin("reference")
            .unwrap()
            .start_problem(start)
            .unwrap_or_default()
    }

    #[test]
    fn every_builtin_start_is_accepted() {
        for (name, _) in crate::config::BUILTIN_PROFILES {
            let p = Profile::builtin(name).unwrap();
            assert_eq!(p.start_problem(&p.run.start), None, "{name}");
        }
    }

    #[test]
    fn a_start_names_its_offending_component() {
        assert!(problem(&[0.0]).contains("has 1 components"));
        assert!(problem(&[f64::NAN, 0.0]).starts_with("component 0 (`position`)"));
        assert!(problem(&[-0.5, f64::INFINITY]).starts_with("component 1 (`velocity`)"));
        let speed = problem(&[-0.5, 0.09]);
        assert!(
            speed.contains("0.09 lies outside the plant's limits [-0.07, 0.07]"),
            "{speed}"
        );
        let wall = problem(&[-1.6, 0.0]);
        assert!(wall.contains("mountain_car.min_position"), "{wall}");
        let far = problem(&[3.0, 0.0]);
        assert!(far.contains("3 lies outside the universe [-2, 2]"), "{far}");
    }
}
