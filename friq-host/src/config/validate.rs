//! A profile's bounds: a check table per section ([`friq_core::check`]), the plants' and the
//! quantizer's from the core, run by a short driver; then the core's list checks and the named
//! checks that span keys (which keys go together, counts that must match).

use super::EnvironmentKind;
use super::{
    universe_range, ActionDim, Learning, PolicyKind, Profile, QuantizerKind, RunSettings, StateDim,
};
use crate::error::HostError;
use friq_core::check::bounds::{self, EPISODES, SHEPARD_POWER, STEPS};
use friq_core::check::list::{self, ListProblem};
use friq_core::check::{self, Check, Count, Interval, Invalid, Real};
use friq_core::env::acrobot::AcrobotParams;
use friq_core::env::cartpole::{CartPoleParams, CartPoleQuantizer};
use friq_core::env::gym_mountain_car::GymMountainCarParams;
use friq_core::env::mountain_car::MountainCarParams;

/// The most points a universe or grid may have: the compiled universe capacity.
const MOST_POINTS: u64 = crate::UNIVERSE_CAPACITY as u64;
/// A universe's points: two at least, to have a step.
const UNIVERSE_POINTS: Count = Count::Within {
    min: 2,
    max: MOST_POINTS,
};
/// Generated grid points or actions.
const GENERATED: Count = Count::Within {
    min: 1,
    max: MOST_POINTS,
};
/// A probability or a share: `[0, 1]`.
const UNIT: Real = Real::Within(Interval::closed(0.0, 1.0));
/// A weight threshold: `[0, 1)`.
const BELOW_ONE: Real = Real::Within(Interval::right_open(0.0, 1.0));

// The tables below keep one row a line (`rustfmt::skip`), to read as tables.

/// `[learning]`.
#[rustfmt::skip]
const LEARNING: &[Check<Learning>] = &[
    Check::real("alpha", |l| l.alpha, Real::Within(Interval::left_open(0.0, 1.0))),
    Check::real("gamma", |l| l.gamma, UNIT),
    Check::real("insert_above", |l| l.insert_above, Real::Finite),
    Check::real("insert_below", |l| l.insert_below, Real::NotAbove("insert_above")),
    Check::real("weight_threshold", |l| l.weight_threshold, BELOW_ONE),
    Check::real("epsilon", |l| l.epsilon, UNIT),
    Check::real("epsilon_decay", |l| l.epsilon_decay, Real::Within(Interval::left_open(0.0, 1.0))),
    Check::real("epsilon_min", |l| l.epsilon_min, UNIT),
    Check::real("initial_q", |l| l.initial_q, Real::Finite),
    Check::optional_count("shepard_power", |l| l.shepard_power.map(u64::from), SHEPARD_POWER),
];

/// `[run]` (its capacity and start depend on the state dimensions: [`Profile::validate_run`]).
#[rustfmt::skip]
const RUN: &[Check<RunSettings>] = &[
    Check::count("max_steps", |r| r.max_steps.into(), STEPS),
    Check::count("max_episodes", |r| r.max_episodes.into(), EPISODES),
    Check::real("stop_reward_above", |r| r.stop_reward_above, Real::Finite),
    Check::real("stop_q_tolerance", |r| r.stop_q_tolerance, Real::Finite),
    Check::real("start_share", |r| r.start_share, UNIT),
];

/// Each `[[state]]`.
#[rustfmt::skip]
const STATE: &[Check<StateDim>] = &[
    Check::optional_count("grid_points", |d| d.grid_points.map(|n| n as u64), GENERATED),
    Check::real("step", |d| d.step, Real::Positive),
    bounds::slope("steepness", |d| d.steepness),
    Check::count("universe_points", |d| d.universe_points as u64, UNIVERSE_POINTS),
    Check::real("universe_step", |d| d.universe_step, Real::NormalPositive),
];

/// `[action]`.
#[rustfmt::skip]
const ACTION: &[Check<ActionDim>] = &[
    Check::optional_count("count", |a| a.count.map(|n| n as u64), GENERATED),
    Check::real("step", |a| a.step, Real::Positive),
    Check::count("universe_points", |a| a.universe_points as u64, UNIVERSE_POINTS),
    Check::real("universe_step", |a| a.universe_step, Real::NormalPositive),
];

impl Profile {
    /// Checks every bound; the first failure is an error at its key.
    pub(super) fn validate(&self) -> Result<(), HostError> {
        self.table("learning", LEARNING, &self.learning)?;
        self.table("run", RUN, &self.run)?;
        self.validate_run()?;
        self.validate_states()?;
        self.validate_action()?;
        self.validate_names()?;
        self.validate_environment()?;
        self.validate_quantizer()?;
        self.validate_heuristic_bias()?;
        self.validate_stop_episodes()?;
        self.validate_start()
    }

    /// The stop criterion's run of quiet episodes: 1 to the episode bound.
    fn validate_stop_episodes(&self) -> Result<(), HostError> {
        let n = self.run.stop_episodes;
        check::count(n.into(), EPISODES)
            .map_err(|p| self.invalid("run.stop_episodes", format!("{n}: {p}")))
    }

    /// A heuristic bias is a finite number ≥ 0, and only for the heuristic policy.
    fn validate_heuristic_bias(&self) -> Result<(), HostError> {
        let Some(bias) = self.learning.heuristic_bias else {
            return Ok(());
        };
        let key = "learning.heuristic_bias";
        if !(bias.is_finite() && bias >= 0.0) {
            return Err(self.invalid(key, format!("{bias}: must be a finite number >= 0")));
        }
        if self.learning.policy != PolicyKind::Heuristic {
            return Err(self.invalid(key, "applies only to `policy = \"heuristic\"`"));
        }
        Ok(())
    }

    /// Runs `table` against the section `item` at `prefix`.
    fn table<T>(&self, prefix: &str, table: &[Check<T>], item: &T) -> Result<(), HostError> {
        check::run(table, item).map_err(|e| self.refused(prefix, e))
    }

    /// The error of a refused row of the section at `prefix`, located at its key.
    fn refused(&self, prefix: &str, e: Invalid) -> HostError {
        self.invalid(&format!("{prefix}.{}", e.key), e.problem.to_string())
    }

    /// The capacity holds the corner rules (the start is checked last: `validate_start`).
    fn validate_run(&self) -> Result<(), HostError> {
        let r = &self.run;
        let corners = 1usize << self.antecedents();
        if r.capacity < corners {
            return Err(self.invalid(
                "run.capacity",
                format!("{} cannot even hold the {corners} corner rules", r.capacity),
            ));
        }
        Ok(())
    }

    /// Each state dimension: its table, then its grid, scaling and terms.
    fn validate_states(&self) -> Result<(), HostError> {
        if self.state.is_empty() {
            return Err(self.invalid("state", "at least one [[state]] dimension is needed"));
        }
        for (k, dim) in self.state.iter().enumerate() {
            let key = |field: &str| format!("state[{k}].{field}");
            self.table(&format!("state[{k}]"), STATE, dim)?;
            self.either(
                (&key("grid"), dim.grid.is_some()),
                (&key("grid_points"), dim.grid_points.is_some()),
            )?;
            self.universe(
                &format!("state[{k}]"),
                dim.universe_points,
                dim.universe_step,
            )?;
            let grid = self.grid(k);
            self.size(&key("grid"), grid.len())?;
            self.list(&key("grid"), list::increasing(&grid))?;
            if let Some(points) = &dim.scaling {
                self.list(&key("scaling"), list::scaling(points))?;
            }
            self.inside(&key("grid"), &grid, dim.universe_points, dim.universe_step)?;
            self.terms(&key("terms"), dim.terms.len(), grid.len(), "grid points")?;
        }
        Ok(())
    }

    /// The action dimension: its table, then its values, scaling and terms.
    fn validate_action(&self) -> Result<(), HostError> {
        let a = &self.action;
        self.table("action", ACTION, a)?;
        self.either(
            ("action.values", a.values.is_some()),
            ("action.count", a.count.is_some()),
        )?;
        self.universe("action", a.universe_points, a.universe_step)?;
        let actions = self.actions();
        self.size("action.values", actions.len())?;
        self.list("action.values", list::increasing(&actions))?;
        match &a.scaling {
            Some(points) => self.list("action.scaling", list::scaling(points))?,
            None if actions.len() == 2 => {
                return Err(self.invalid(
                    "action.values",
                    "FRIRL's action scaling has slope (2-1)/2 = 0 for two actions; give `action.scaling`",
                ))
            }
            None => {}
        }
        self.inside(
            "action.values",
            &actions,
            a.universe_points,
            a.universe_step,
        )?;
        self.terms("action.terms", a.terms.len(), actions.len(), "actions")
    }

    /// The universe of the section at `prefix`: the core's bounds of a universe (its width).
    fn universe(&self, prefix: &str, points: usize, step: f64) -> Result<(), HostError> {
        bounds::universe(points as u64, step).map_err(|e| self.refused(prefix, e))
    }

    /// A literal list holds no more values than a generated one may.
    fn size(&self, key: &str, len: usize) -> Result<(), HostError> {
        check::count(len as u64, GENERATED).map_err(|e| self.invalid(key, e.to_string()))
    }

    /// No two dimensions (the action included) share a name.
    fn validate_names(&self) -> Result<(), HostError> {
        let names: Vec<&str> = self
            .state
            .iter()
            .map(|d| d.name.as_str())
            .chain(std::iter::once(self.action.name.as_str()))
            .collect();
        list::distinct(&names).map_err(|e| {
            let key = match e {
                ListProblem::SameName { index, .. } if index < self.state.len() => {
                    format!("state[{index}].name")
                }
                _ => "action.name".to_string(),
            };
            self.invalid(&key, e.to_string())
        })
    }

    /// Exactly one of a literal list and a generated count, each `(key, given)`.
    fn either(&self, list: (&str, bool), count: (&str, bool)) -> Result<(), HostError> {
        let name = |key: &str| key.rsplit('.').next().unwrap_or(key).to_string();
        match (list.1, count.1) {
            (true, true) => Err(self.invalid(
                count.0,
                format!(
                    "give either `{}` or `{}`, not both",
                    name(list.0),
                    name(count.0)
                ),
            )),
            (false, false) => {
                Err(self.invalid(list.0, format!("missing (or give `{}`)", name(count.0))))
            }
            _ => Ok(()),
        }
    }

    /// The error of a refused list at `key`.
    fn list(&self, key: &str, checked: Result<(), ListProblem>) -> Result<(), HostError> {
        checked.map_err(|e| self.invalid(key, e.to_string()))
    }

    /// Every value lies inside the universe of `points` points `step` apart.
    fn inside(&self, key: &str, values: &[f64], points: usize, step: f64) -> Result<(), HostError> {
        let (min, max) = universe_range(points, step);
        self.list(key, list::inside(values, min, max))
    }

    /// Terms are optional, but if given there is one per value.
    fn terms(&self, key: &str, terms: usize, values: usize, what: &str) -> Result<(), HostError> {
        if terms != 0 && terms != values {
            return Err(self.invalid(key, format!("{terms} terms for {values} {what}")));
        }
        Ok(())
    }

    /// The plant has its state dimensions and its own table, and its constants pass the
    /// plant's table.
    fn validate_environment(&self) -> Result<(), HostError> {
        let env = self.environment;
        if let Some(n) = env.state_dims().filter(|&n| n != self.state.len()) {
            return Err(self.invalid(
                "state",
                format!(
                    "{} has exactly {n} state dimensions, the profile gives {}",
                    env.name(),
                    self.state.len()
                ),
            ));
        }
        // Exactly the plant's own table: a table of another plant is a mistake, not a no-op.
        for (given, wanted) in [
            (self.mountain_car.is_some(), EnvironmentKind::MountainCar),
            (self.cartpole.is_some(), EnvironmentKind::CartPole),
            (self.acrobot.is_some(), EnvironmentKind::Acrobot),
            (
                self.gym_mountain_car.is_some(),
                EnvironmentKind::GymMountainCar,
            ),
        ] {
            let table = wanted.name();
            if given && env != wanted {
                return Err(self.invalid(
                    table,
                    format!("[{table}] is given but `environment = \"{}\"`", env.name()),
                ));
            }
            if !given && env == wanted {
                return Err(
                    self.invalid("environment", format!("`{table}` needs a [{table}] table"))
                );
            }
        }
        if let Some(p) = &self.mountain_car {
            self.table("mountain_car", MountainCarParams::CHECKS, p)?;
        }
        if let Some(p) = &self.cartpole {
            self.table("cartpole", CartPoleParams::CHECKS, p)?;
        }
        if let Some(p) = &self.acrobot {
            self.table("acrobot", AcrobotParams::CHECKS, p)?;
        }
        if let Some(p) = &self.gym_mountain_car {
            self.table("gym_mountain_car", GymMountainCarParams::CHECKS, p)?;
        }
        Ok(())
    }

    /// The cart-pole quantizer has its table and four state dimensions; the grid one neither.
    fn validate_quantizer(&self) -> Result<(), HostError> {
        match (self.quantizer, &self.cartpole_quantizer) {
            (QuantizerKind::Grid, None) => Ok(()),
            (QuantizerKind::Grid, Some(_)) => Err(self.invalid(
                "cartpole_quantizer",
                "[cartpole_quantizer] is given but `quantizer = \"grid\"`",
            )),
            (QuantizerKind::CartPole, None) => {
                Err(self.invalid("quantizer", "`cartpole` needs a [cartpole_quantizer] table"))
            }
            (QuantizerKind::CartPole, Some(_)) if self.state.len() != 4 => Err(self.invalid(
                "quantizer",
                format!(
                    "the cartpole quantizer needs 4 state dimensions, the profile gives {}",
                    self.state.len()
                ),
            )),
            (QuantizerKind::CartPole, Some(q)) => {
                self.table("cartpole_quantizer", CartPoleQuantizer::CHECKS, q)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::BUILTIN_PROFILES;
    use crate::error::locate_key;

    /// The keys of a table's rows, with the profile table they belong to.
    fn keys<T>(prefix: &'static str, table: &[Check<T>]) -> Vec<(&'static str, &'static str)> {
        table.iter().map(|row| (prefix, row.key)).collect()
    }

    #[test]
    fn every_row_names_a_key_of_a_builtin_profile() {
        let rows = [
            keys("learning", LEARNING),
            keys("run", RUN),
            keys("state[0]", STATE),
            keys("action", ACTION),
            keys("mountain_car", MountainCarParams::CHECKS),
            keys("cartpole", CartPoleParams::CHECKS),
            keys("acrobot", AcrobotParams::CHECKS),
            keys("gym_mountain_car", GymMountainCarParams::CHECKS),
            keys("cartpole_quantizer", CartPoleQuantizer::CHECKS),
        ];
        for (prefix, key) in rows.concat() {
            // Located at a line `key = …` of some built-in profile, not at its table's header.
            let found = BUILTIN_PROFILES.iter().any(|(_, text)| {
                locate_key(text, &format!("{prefix}.{key}")).is_some_and(|(line, _)| {
                    let line = text.lines().nth(line - 1).unwrap_or("").trim_start();
                    line.strip_prefix(key)
                        .is_some_and(|rest| rest.trim_start().starts_with('='))
                })
            });
            assert!(found, "`{prefix}.{key}` is in no built-in profile");
        }
    }

    /// The error of the reference profile with `from` replaced by `to` (which must occur).
    fn refusal(from: &str, to: &str) -> String {
        let text = BUILTIN_PROFILES
            .iter()
            .find(|(name, _)| *name == "reference")
            .map(|(_, text)| *text)
            .unwrap();
        assert!(
            text.contains(from),
            "`{from}` is not in the reference profile"
        );
        match Profile::parse(&text.replacen(from, to, 1), "x.toml") {
            Ok(_) => panic!("`{to}` is accepted"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn every_number_has_an_upper_bound_as_well() {
        let cases = [
            ("shepard_power = 3", "shepard_power = 4294967295", "`learning.shepard_power`: 4294967295 is outside 0..=64"),
            ("shepard_power = 3", "shepard_power = 65", "`learning.shepard_power`: 65 is outside 0..=64"),
            ("max_steps = 1000", "max_steps = 4294967295", "`run.max_steps`: 4294967295 is outside 1..=1000000"),
            ("max_episodes = 999", "max_episodes = 1000000000", "`run.max_episodes`: 1000000000 is outside 1..=1000000"),
            ("steepness = 1.0", "steepness = 1e-300", "`state[0].steepness`: 1e-300 is outside [1e-6, 1e6]"),
            ("steepness = 1.0", "steepness = 1e200", "`state[0].steepness`: 1e200 is outside [1e-6, 1e6]"),
            ("universe_step = 0.1", "universe_step = 1e307", "`state[0].universe_step`: 1e307 makes the universe inf wide"),
            ("universe_step = 0.1", "universe_step = 1e-300", "`state[0].universe_step`: 1e-300 makes the universe 4e-299 wide, outside [1e-100, 1e100]"),
            ("universe_step = 0.1\nterms = [\"LEFT\"", "universe_step = 1e99\nterms = [\"LEFT\"", "`action.universe_step`: 1e99 makes the universe 4e100 wide"),
            ("max_speed = 0.07", "max_speed = -0.07", "`mountain_car.max_speed`: -0.07 is not positive"),
            ("goal_position = 0.45", "goal_position = -2.0", "`mountain_car.min_position`: -1.5 is above goal_position = -2"),
            ("name = \"velocity\"", "name = \"position\"", "`state[1].name`: dimension 1 has the name of dimension 0"),
            ("name = \"force\"", "name = \"velocity\"", "`action.name`: dimension 2 has the name of dimension 1"),
        ];
        for (from, to, message) in cases {
            let e = refusal(from, to);
            assert!(e.contains(message), "`{to}`: {e}");
            assert!(e.starts_with("x.toml:"), "`{to}` is not located: {e}");
        }
    }

    #[test]
    fn explicit_scaling_slopes_are_bounded() {
        let e = refusal(
            "steepness = 1.0\nuniverse_points = 41\nuniverse_step = 0.005",
            "steepness = 1.0\nscaling = [[0.0, 1e-300, 1.0]]\nuniverse_points = 41\nuniverse_step = 0.005",
        );
        assert!(
            e.contains("`state[1].scaling`: point 0 has a slope 1e-300 outside [1e-6, 1e6]"),
            "{e}"
        );
    }

    #[test]
    fn builtin_plant_tables_are_the_cores_defaults() {
        // The paper rewards the goal with 100, the C reference with 1000.
        let paper = MountainCarParams {
            goal_reward: 100.0,
            ..MountainCarParams::default()
        };
        let builtin = |name| Profile::builtin(name).unwrap();
        assert_eq!(
            builtin("reference").mountain_car,
            Some(MountainCarParams::default())
        );
        assert_eq!(builtin("paper").mountain_car, Some(paper));
        assert_eq!(
            builtin("cartpole").cartpole,
            Some(CartPoleParams::default())
        );
        assert_eq!(
            builtin("cartpole").cartpole_quantizer,
            Some(CartPoleQuantizer::default())
        );
        assert_eq!(builtin("acrobot").acrobot, Some(AcrobotParams::default()));
    }

    /// The fields serde knows for a plant's table, from its unknown-field error.
    fn fields<T: serde::de::DeserializeOwned + std::fmt::Debug>() -> Vec<String> {
        let e = toml::from_str::<T>("no_such_key = 1")
            .unwrap_err()
            .to_string();
        let list = e
            .split("expected one of")
            .nth(1)
            .unwrap_or_else(|| panic!("{e}"));
        list.split(',')
            .map(|f| f.trim().trim_matches('`').to_string())
            .filter(|f| !f.is_empty())
            .collect()
    }

    fn sorted_keys<T>(table: &[Check<T>]) -> Vec<String> {
        let mut keys: Vec<String> = table.iter().map(|row| row.key.to_string()).collect();
        keys.sort();
        keys
    }

    #[test]
    fn every_constant_of_a_plant_has_exactly_one_row() {
        fn same<T: serde::de::DeserializeOwned + std::fmt::Debug>(table: &[Check<T>]) {
            let mut fields = fields::<T>();
            fields.sort();
            assert_eq!(sorted_keys(table), fields);
        }
        same(MountainCarParams::CHECKS);
        same(CartPoleParams::CHECKS);
        same(AcrobotParams::CHECKS);
        same(CartPoleQuantizer::CHECKS);
    }
}
