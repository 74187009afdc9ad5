//! Profiles: every setting of a run in one struct, read from TOML.
//!
//! The profiles in `fixtures/profiles/` are compiled into the binary (`--profile NAME`); any other
//! file loads with `--config FILE`. Unknown keys and bad values are errors that name the file, the
//! line and column, and the key.

use crate::error::{locate_key, HostError};
use friq_core::env::acrobot::AcrobotParams;
use friq_core::env::cartpole::{CartPoleParams, CartPoleQuantizer};
use friq_core::env::mountain_car::MountainCarParams;
use serde::Deserialize;
use std::path::Path;

/// The profiles compiled into the binary: name and TOML text.
pub const BUILTIN_PROFILES: &[(&str, &str)] = &[
    (
        "reference",
        include_str!("../../fixtures/profiles/reference.toml"),
    ),
    ("paper", include_str!("../../fixtures/profiles/paper.toml")),
    (
        "cartpole",
        include_str!("../../fixtures/profiles/cartpole.toml"),
    ),
    (
        "acrobot",
        include_str!("../../fixtures/profiles/acrobot.toml"),
    ),
];

/// Which plant a profile drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EnvironmentKind {
    /// FRIRL's mountain car (`[mountain_car]`, 2 state dimensions).
    MountainCar,
    /// FRIRL's cart-pole (`[cartpole]`, 4 state dimensions).
    #[serde(rename = "cartpole")]
    CartPole,
    /// FRIRL's acrobot (`[acrobot]`, 4 state dimensions).
    Acrobot,
}

impl EnvironmentKind {
    /// The name used in profiles.
    pub fn name(self) -> &'static str {
        match self {
            Self::MountainCar => "mountain_car",
            Self::CartPole => "cartpole",
            Self::Acrobot => "acrobot",
        }
    }

    /// Number of state dimensions of the plant.
    pub fn state_dims(self) -> usize {
        match self {
            Self::MountainCar => 2,
            Self::CartPole | Self::Acrobot => 4,
        }
    }
}

/// How raw plant states are quantized before FIVE sees them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum QuantizerKind {
    /// FRIRL's generic `quantize_observations`: round to the nearest grid point of each state
    /// dimension (`grid` and `step`), clamped at the grid ends.
    #[default]
    Grid,
    /// FRIRL's cart-pole quantizer (sign / round / floor·π/60 / sign), `[cartpole_quantizer]`.
    #[serde(rename = "cartpole")]
    CartPole,
}

/// Where the plant's trigonometric functions come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TrigSource {
    /// The platform's C library through `std` (what the C reference used).
    #[default]
    Std,
    /// The pure-Rust `libm` crate (what a microcontroller uses).
    Libm,
}

/// How consequents are updated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum UpdateRule {
    /// FRIRL: `q := Q_now + ΔQ·w`.
    #[default]
    Reference,
    /// The paper: `q += ΔQ·w`.
    Paper,
}

/// Action selection.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PolicyKind {
    /// Always greedy.
    #[default]
    Greedy,
    /// ε-greedy with the profile's `epsilon` and the run's seed.
    EpsilonGreedy,
    /// The heuristic policy of the paper's eq. (9): the expert's action at an expert rule's
    /// state, greedy elsewhere.
    Heuristic,
}

/// How the Shepard power is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PowerKind {
    /// Plain product.
    #[default]
    Multiplied,
    /// The reference's x87 power, bit-exact.
    Exact,
}

/// `[learning]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Learning {
    /// Step size α.
    pub alpha: f64,
    /// Discount γ.
    pub gamma: f64,
    /// Insert a rule when ΔQ exceeds this.
    pub insert_above: f64,
    /// Insert a rule when ΔQ is below this.
    pub insert_below: f64,
    /// Weight significance threshold of weighted updates.
    pub weight_threshold: f64,
    /// Exclude the newest rule from updates until the next large ΔQ.
    #[serde(default)]
    pub exclude_newest: bool,
    /// Update rule.
    #[serde(default)]
    pub update: UpdateRule,
    /// Policy.
    #[serde(default)]
    pub policy: PolicyKind,
    /// ε of the ε-greedy policy.
    #[serde(default)]
    pub epsilon: f64,
    /// Shepard power λ (default: the number of antecedents).
    pub shepard_power: Option<u32>,
    /// Evaluation of the Shepard power.
    #[serde(default)]
    pub power: PowerKind,
}

/// `[run]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSettings {
    /// Steps per episode.
    pub max_steps: u32,
    /// Episodes at most.
    pub max_episodes: u32,
    /// Rules at most (at most the compiled capacity).
    pub capacity: usize,
    /// Stop criterion: total reward must exceed this.
    pub stop_reward_above: f64,
    /// Stop criterion: every Q must move by less than this.
    pub stop_q_tolerance: f64,
    /// Raw start state of every episode.
    pub start: Vec<f64>,
    /// Default seed of the random number generator (used only by ε-greedy).
    #[serde(default)]
    pub seed: u64,
}

/// One `[[state]]` dimension.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateDim {
    /// Name (used for expert-rule fields and humanized output).
    pub name: String,
    /// Possible rule positions and quantization grid, literal values ...
    pub grid: Option<Vec<f64>>,
    /// ... or generated: this many points `step` apart, centred on zero.
    pub grid_points: Option<usize>,
    /// Grid step (the epsilon of rule placement and the quantization step).
    pub step: f64,
    /// Slope of the scaling function at every grid point.
    pub steepness: f64,
    /// Explicit scaling points `[point, left slope, right slope]` instead of `steepness`.
    pub scaling: Option<Vec<[f64; 3]>>,
    /// Points of the universe.
    pub universe_points: usize,
    /// Step between universe points.
    pub universe_step: f64,
    /// Linguistic term per grid point (optional).
    #[serde(default)]
    pub terms: Vec<String>,
}

/// `[action]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionDim {
    /// Name.
    pub name: String,
    /// The action values, literal ...
    pub values: Option<Vec<f64>>,
    /// ... or generated: this many values `step` apart, centred on zero.
    pub count: Option<usize>,
    /// Step between actions (the epsilon of rule placement).
    pub step: f64,
    /// Explicit scaling points instead of FRIRL's (`n` points on [−1, 1], slope `(n−1)/2`).
    pub scaling: Option<Vec<[f64; 3]>>,
    /// Points of the universe.
    pub universe_points: usize,
    /// Step between universe points.
    pub universe_step: f64,
    /// Linguistic term per action (optional).
    #[serde(default)]
    pub terms: Vec<String>,
}

/// `[mountain_car]`: the plant's constants.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MountainCarSettings {
    /// Velocity change per unit action.
    pub force: f64,
    /// Gravity coefficient.
    pub gravity: f64,
    /// Hill frequency.
    pub hill_frequency: f64,
    /// Velocity factor per step.
    pub friction: f64,
    /// Velocity bound.
    pub max_speed: f64,
    /// Left wall.
    pub min_position: f64,
    /// Goal position.
    pub goal_position: f64,
    /// Goal reward.
    pub goal_reward: f64,
    /// Reward of every other step.
    pub step_reward: f64,
}

impl MountainCarSettings {
    /// The core's parameter struct.
    pub fn params(&self) -> MountainCarParams {
        MountainCarParams {
            force: self.force,
            gravity: self.gravity,
            hill_frequency: self.hill_frequency,
            friction: self.friction,
            max_speed: self.max_speed,
            min_position: self.min_position,
            goal_position: self.goal_position,
            goal_reward: self.goal_reward,
            step_reward: self.step_reward,
        }
    }
}

/// `[cartpole]`: the plant's constants (spec §B.6–B.7).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CartPoleSettings {
    /// Gravity.
    pub gravity: f64,
    /// Mass of the cart.
    pub cart_mass: f64,
    /// Mass of the pole.
    pub pole_mass: f64,
    /// Half the pole's length.
    pub half_length: f64,
    /// Force per unit action.
    pub force_mag: f64,
    /// Euler time step.
    pub tau: f64,
    /// Failure beyond ±x_limit.
    pub x_limit: f64,
    /// Failure beyond ±theta_limit.
    pub theta_limit: f64,
    /// Base reward of a failure.
    pub failure_reward: f64,
    /// Weight of |x| in the failure reward.
    pub failure_x_weight: f64,
    /// Weight of |θ| in the failure reward.
    pub failure_theta_weight: f64,
    /// Base reward of a surviving step.
    pub base_reward: f64,
    /// Weight of θ² in the reward.
    pub theta_weight: f64,
    /// Weight of |x| in the reward.
    pub x_weight: f64,
    /// Weight of the (signed) θ̇ in the reward.
    pub theta_dot_weight: f64,
}

impl CartPoleSettings {
    /// The core's parameter struct.
    pub fn params(&self) -> CartPoleParams {
        CartPoleParams {
            gravity: self.gravity,
            cart_mass: self.cart_mass,
            pole_mass: self.pole_mass,
            half_length: self.half_length,
            force_mag: self.force_mag,
            tau: self.tau,
            x_limit: self.x_limit,
            theta_limit: self.theta_limit,
            failure_reward: self.failure_reward,
            failure_x_weight: self.failure_x_weight,
            failure_theta_weight: self.failure_theta_weight,
            base_reward: self.base_reward,
            theta_weight: self.theta_weight,
            x_weight: self.x_weight,
            theta_dot_weight: self.theta_dot_weight,
        }
    }
}

/// `[cartpole_quantizer]`: constants of the cart-pole quantizer (spec §B.8).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CartPoleQuantizerSettings {
    /// Clamp of the rounded cart velocity.
    pub velocity_limit: f64,
    /// Angle step (floor to multiples of it).
    pub angle_step: f64,
    /// Angle clamp.
    pub angle_limit: f64,
}

impl CartPoleQuantizerSettings {
    /// The core's quantizer.
    pub fn quantizer(&self) -> CartPoleQuantizer {
        CartPoleQuantizer {
            velocity_limit: self.velocity_limit,
            angle_step: self.angle_step,
            angle_limit: self.angle_limit,
        }
    }
}

/// `[acrobot]`: the plant's constants (spec §C.3–C.4).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AcrobotSettings {
    /// Mass of link 1.
    pub mass1: f64,
    /// Mass of link 2.
    pub mass2: f64,
    /// Length of link 1.
    pub length1: f64,
    /// Length of link 2.
    pub length2: f64,
    /// Centre of mass of link 1.
    pub com1: f64,
    /// Centre of mass of link 2.
    pub com2: f64,
    /// Moment of inertia of link 1.
    pub inertia1: f64,
    /// Moment of inertia of link 2.
    pub inertia2: f64,
    /// Gravity.
    pub gravity: f64,
    /// Sub-step length.
    pub dt: f64,
    /// Sub-steps per step.
    pub substeps: u32,
    /// Clamp of θ̇1.
    pub max_speed1: f64,
    /// Clamp of θ̇2.
    pub max_speed2: f64,
    /// Clamp of both angles.
    pub angle_limit: f64,
    /// Success height of the tip.
    pub goal_height: f64,
    /// Reward of the successful step.
    pub goal_reward: f64,
    /// Reward of every other step.
    pub step_reward: f64,
}

impl AcrobotSettings {
    /// The core's parameter struct.
    pub fn params(&self) -> AcrobotParams {
        AcrobotParams {
            mass1: self.mass1,
            mass2: self.mass2,
            length1: self.length1,
            length2: self.length2,
            com1: self.com1,
            com2: self.com2,
            inertia1: self.inertia1,
            inertia2: self.inertia2,
            gravity: self.gravity,
            dt: self.dt,
            substeps: self.substeps,
            max_speed1: self.max_speed1,
            max_speed2: self.max_speed2,
            angle_limit: self.angle_limit,
            goal_height: self.goal_height,
            goal_reward: self.goal_reward,
            step_reward: self.step_reward,
        }
    }
}

/// A whole profile.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// Profile name.
    pub name: String,
    /// The plant.
    pub environment: EnvironmentKind,
    /// Trigonometric functions of the plant.
    #[serde(default)]
    pub trig: TrigSource,
    /// The observation quantizer.
    #[serde(default)]
    pub quantizer: QuantizerKind,
    /// Learning parameters.
    pub learning: Learning,
    /// Run settings.
    pub run: RunSettings,
    /// State dimensions, in antecedent order.
    pub state: Vec<StateDim>,
    /// The action dimension.
    pub action: ActionDim,
    /// Mountain-car constants (required for `environment = "mountain_car"`).
    pub mountain_car: Option<MountainCarSettings>,
    /// Cart-pole constants (required for `environment = "cartpole"`).
    pub cartpole: Option<CartPoleSettings>,
    /// Acrobot constants (required for `environment = "acrobot"`).
    pub acrobot: Option<AcrobotSettings>,
    /// Cart-pole quantizer constants (required for `quantizer = "cartpole"`).
    pub cartpole_quantizer: Option<CartPoleQuantizerSettings>,
    /// Where the profile came from (file name or `builtin:NAME`), for error messages.
    #[serde(skip)]
    pub origin: String,
    /// The TOML text, to locate keys in error messages.
    #[serde(skip)]
    pub source: String,
}

impl Profile {
    /// Parses a profile from TOML text; `origin` names it in errors.
    ///
    /// # Errors
    /// [`HostError::Config`] with line and column for syntax errors, unknown keys, wrong types
    /// and invalid values.
    pub fn parse(text: &str, origin: &str) -> Result<Self, HostError> {
        let profile: Profile =
            toml::from_str(text).map_err(|e| HostError::from_toml(origin, text, &e))?;
        profile.completed(text, origin)
    }

    /// A profile just deserialized, with its source text and origin for error messages, and
    /// validated.
    fn completed(mut self, text: &str, origin: &str) -> Result<Self, HostError> {
        self.origin = origin.to_string();
        self.source = text.to_string();
        self.validate()?;
        Ok(self)
    }

    /// Loads a profile file.
    ///
    /// # Errors
    /// [`HostError::Io`] if it cannot be read, otherwise as [`Profile::parse`].
    pub fn load(path: &Path) -> Result<Self, HostError> {
        let text = std::fs::read_to_string(path).map_err(|e| HostError::io(path, &e))?;
        Self::parse(&text, &path.display().to_string())
    }

    /// A compiled-in profile by name, parsed from its embedded TOML.
    ///
    /// # Errors
    /// [`HostError::Usage`] for an unknown name.
    pub fn builtin(name: &str) -> Result<Self, HostError> {
        let (_, text) = BUILTIN_PROFILES
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or_else(|| {
                let known: Vec<&str> = BUILTIN_PROFILES.iter().map(|(n, _)| *n).collect();
                HostError::Usage(format!(
                    "unknown profile `{name}` (built in: {})",
                    known.join(", ")
                ))
            })?;
        Self::parse(text, &format!("builtin:{name}"))
    }

    /// An error about the value at `key` (a dotted path such as `state[1].grid`).
    pub fn invalid(&self, key: &str, message: impl Into<String>) -> HostError {
        let (line, col) = locate_key(&self.source, key).unwrap_or((1, 1));
        HostError::Config {
            file: self.origin.clone(),
            line,
            col,
            message: format!("`{key}`: {}", message.into()),
        }
    }

    /// Number of antecedents (states plus the action).
    pub fn antecedents(&self) -> usize {
        self.state.len() + 1
    }

    /// The grid of state dimension `k`.
    pub fn grid(&self, k: usize) -> Vec<f64> {
        let dim = &self.state[k];
        match (&dim.grid, dim.grid_points) {
            (Some(g), _) => g.clone(),
            (None, Some(n)) => generate(n, dim.step),
            (None, None) => Vec::new(),
        }
    }

    /// The action values.
    pub fn actions(&self) -> Vec<f64> {
        match (&self.action.values, self.action.count) {
            (Some(v), _) => v.clone(),
            (None, Some(n)) => generate(n, self.action.step),
            (None, None) => Vec::new(),
        }
    }

    fn validate(&self) -> Result<(), HostError> {
        let finite = |key: &str, v: f64| -> Result<(), HostError> {
            if v.is_finite() {
                Ok(())
            } else {
                Err(self.invalid(key, format!("{v} is not a finite number")))
            }
        };
        let l = &self.learning;
        finite("learning.alpha", l.alpha)?;
        if !(l.alpha > 0.0 && l.alpha <= 1.0) {
            return Err(self.invalid("learning.alpha", format!("{} is outside (0, 1]", l.alpha)));
        }
        finite("learning.gamma", l.gamma)?;
        if !(0.0..=1.0).contains(&l.gamma) {
            return Err(self.invalid("learning.gamma", format!("{} is outside [0, 1]", l.gamma)));
        }
        finite("learning.insert_above", l.insert_above)?;
        finite("learning.insert_below", l.insert_below)?;
        if l.insert_below > l.insert_above {
            return Err(self.invalid(
                "learning.insert_below",
                format!(
                    "{} is above insert_above = {}",
                    l.insert_below, l.insert_above
                ),
            ));
        }
        finite("learning.weight_threshold", l.weight_threshold)?;
        if !(0.0..1.0).contains(&l.weight_threshold) {
            return Err(self.invalid(
                "learning.weight_threshold",
                format!("{} is outside [0, 1)", l.weight_threshold),
            ));
        }
        finite("learning.epsilon", l.epsilon)?;
        if !(0.0..=1.0).contains(&l.epsilon) {
            return Err(self.invalid(
                "learning.epsilon",
                format!("{} is outside [0, 1]", l.epsilon),
            ));
        }
        let r = &self.run;
        if r.max_steps == 0 {
            return Err(self.invalid("run.max_steps", "must be at least 1"));
        }
        if r.max_episodes == 0 {
            return Err(self.invalid("run.max_episodes", "must be at least 1"));
        }
        if r.capacity < 1 << self.antecedents() {
            return Err(self.invalid(
                "run.capacity",
                format!(
                    "{} cannot even hold the {} corner rules",
                    r.capacity,
                    1usize << self.antecedents()
                ),
            ));
        }
        finite("run.stop_reward_above", r.stop_reward_above)?;
        finite("run.stop_q_tolerance", r.stop_q_tolerance)?;
        if r.start.len() != self.state.len() {
            return Err(self.invalid(
                "run.start",
                format!(
                    "has {} components but the profile has {} state dimensions",
                    r.start.len(),
                    self.state.len()
                ),
            ));
        }
        for &v in &r.start {
            finite("run.start", v)?;
        }
        if self.state.is_empty() {
            return Err(self.invalid("state", "at least one [[state]] dimension is needed"));
        }
        for (k, dim) in self.state.iter().enumerate() {
            let key = |f: &str| format!("state[{k}].{f}");
            if let Some(n) = dim.grid_points {
                if !(1..=crate::UNIVERSE_CAPACITY).contains(&n) {
                    return Err(self.invalid(
                        &key("grid_points"),
                        format!("{n} is outside 1..={}", crate::UNIVERSE_CAPACITY),
                    ));
                }
            }
            match (&dim.grid, dim.grid_points) {
                (Some(_), Some(_)) => {
                    return Err(self.invalid(
                        &key("grid_points"),
                        "give either `grid` or `grid_points`, not both",
                    ))
                }
                (None, None) => {
                    return Err(self.invalid(&key("grid"), "missing (or give `grid_points`)"))
                }
                _ => {}
            }
            finite(&key("step"), dim.step)?;
            if dim.step <= 0.0 {
                return Err(self.invalid(&key("step"), format!("{} is not positive", dim.step)));
            }
            let grid = self.grid(k);
            check_sorted(self, &key("grid"), &grid)?;
            finite(&key("steepness"), dim.steepness)?;
            if dim.steepness <= 0.0 {
                return Err(self.invalid(
                    &key("steepness"),
                    format!("{} is not positive", dim.steepness),
                ));
            }
            if let Some(sp) = &dim.scaling {
                check_scaling(self, &key("scaling"), sp)?;
            }
            check_universe(
                self,
                &key("universe_points"),
                &key("universe_step"),
                dim.universe_points,
                dim.universe_step,
            )?;
            let (lo, hi) = universe_range(dim.universe_points, dim.universe_step);
            for (i, &g) in grid.iter().enumerate() {
                if g < lo || g > hi {
                    return Err(self.invalid(
                        &key("grid"),
                        format!("value {i} ({g}) lies outside the universe [{lo}, {hi}]"),
                    ));
                }
            }
            if !dim.terms.is_empty() && dim.terms.len() != grid.len() {
                return Err(self.invalid(
                    &key("terms"),
                    format!("{} terms for {} grid points", dim.terms.len(), grid.len()),
                ));
            }
        }
        let a = &self.action;
        if let Some(n) = a.count {
            if !(1..=crate::UNIVERSE_CAPACITY).contains(&n) {
                return Err(self.invalid(
                    "action.count",
                    format!("{n} is outside 1..={}", crate::UNIVERSE_CAPACITY),
                ));
            }
        }
        match (&a.values, a.count) {
            (Some(_), Some(_)) => {
                return Err(
                    self.invalid("action.count", "give either `values` or `count`, not both")
                )
            }
            (None, None) => return Err(self.invalid("action.values", "missing (or give `count`)")),
            _ => {}
        }
        finite("action.step", a.step)?;
        if a.step <= 0.0 {
            return Err(self.invalid("action.step", format!("{} is not positive", a.step)));
        }
        let actions = self.actions();
        check_sorted(self, "action.values", &actions)?;
        if let Some(sp) = &a.scaling {
            check_scaling(self, "action.scaling", sp)?;
        } else if actions.len() == 2 {
            return Err(self.invalid(
                "action.values",
                "FRIRL's action scaling has slope (2-1)/2 = 0 for two actions; give `action.scaling`",
            ));
        }
        check_universe(
            self,
            "action.universe_points",
            "action.universe_step",
            a.universe_points,
            a.universe_step,
        )?;
        let (lo, hi) = universe_range(a.universe_points, a.universe_step);
        for (i, &v) in actions.iter().enumerate() {
            if v < lo || v > hi {
                return Err(self.invalid(
                    "action.values",
                    format!("value {i} ({v}) lies outside the universe [{lo}, {hi}]"),
                ));
            }
        }
        if !a.terms.is_empty() && a.terms.len() != actions.len() {
            return Err(self.invalid(
                "action.terms",
                format!("{} terms for {} actions", a.terms.len(), actions.len()),
            ));
        }
        self.validate_environment()?;
        self.validate_quantizer()?;
        Ok(())
    }
}

impl Profile {
    fn validate_environment(&self) -> Result<(), HostError> {
        let env = self.environment;
        if self.state.len() != env.state_dims() {
            return Err(self.invalid(
                "state",
                format!(
                    "{} has exactly {} state dimensions, the profile gives {}",
                    env.name(),
                    env.state_dims(),
                    self.state.len()
                ),
            ));
        }
        // Exactly the plant's own table: a table of another plant is a mistake, not a no-op.
        for (table, given, wanted) in [
            (
                "mountain_car",
                self.mountain_car.is_some(),
                EnvironmentKind::MountainCar,
            ),
            (
                "cartpole",
                self.cartpole.is_some(),
                EnvironmentKind::CartPole,
            ),
            ("acrobot", self.acrobot.is_some(), EnvironmentKind::Acrobot),
        ] {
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
        let core = |table: &str, e: friq_core::Error| {
            match e {
            friq_core::Error::InvalidParameter { name, value } => self.invalid(
                &format!("{table}.{name}"),
                format!("{value} is out of range (masses, lengths, time steps, sub-steps and limits must be positive; every constant finite)"),
            ),
            other => self.invalid(table, other.to_string()),
        }
        };
        if let Some(mc) = &self.mountain_car {
            for (k, v) in [
                ("force", mc.force),
                ("gravity", mc.gravity),
                ("hill_frequency", mc.hill_frequency),
                ("friction", mc.friction),
                ("max_speed", mc.max_speed),
                ("min_position", mc.min_position),
                ("goal_position", mc.goal_position),
                ("goal_reward", mc.goal_reward),
                ("step_reward", mc.step_reward),
            ] {
                if !v.is_finite() {
                    return Err(self.invalid(
                        &format!("mountain_car.{k}"),
                        format!("{v} is not a finite number"),
                    ));
                }
            }
        }
        if let Some(cp) = &self.cartpole {
            cp.params().validate().map_err(|e| core("cartpole", e))?;
        }
        if let Some(ab) = &self.acrobot {
            ab.params().validate().map_err(|e| core("acrobot", e))?;
        }
        Ok(())
    }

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
            (QuantizerKind::CartPole, Some(q)) => {
                if self.state.len() != 4 {
                    return Err(self.invalid(
                        "quantizer",
                        format!(
                            "the cartpole quantizer needs 4 state dimensions, the profile gives {}",
                            self.state.len()
                        ),
                    ));
                }
                q.quantizer().validate().map_err(|e| match e {
                    friq_core::Error::InvalidParameter { name, value } => self.invalid(
                        &format!("cartpole_quantizer.{name}"),
                        format!("{value} is not a positive finite number"),
                    ),
                    other => self.invalid("cartpole_quantizer", other.to_string()),
                })
            }
        }
    }
}

/// FRIRL's generated values (`frirl_gen_fixres_arr`), as the core computes them.
pub fn generate(n: usize, step: f64) -> Vec<f64> {
    // Callers validate `n` against the capacity first; an invalid request yields no points.
    friq_core::universe::generate_points::<f64, { crate::UNIVERSE_CAPACITY }>(n, step, 0)
        .map(|v| v.to_vec())
        .unwrap_or_default()
}

/// The smallest and largest points of a generated universe.
pub fn universe_range(points: usize, step: f64) -> (f64, f64) {
    let u = generate(points, step);
    (
        u.first().copied().unwrap_or(0.0),
        u.last().copied().unwrap_or(0.0),
    )
}

fn check_sorted(p: &Profile, key: &str, values: &[f64]) -> Result<(), HostError> {
    if values.is_empty() {
        return Err(p.invalid(key, "is empty"));
    }
    for (i, v) in values.iter().enumerate() {
        if !v.is_finite() {
            return Err(p.invalid(key, format!("value {i} ({v}) is not finite")));
        }
        if i > 0 && values[i - 1] >= *v {
            return Err(p.invalid(
                key,
                format!(
                    "value {i} ({v}) is not greater than value {} ({})",
                    i - 1,
                    values[i - 1]
                ),
            ));
        }
    }
    Ok(())
}

fn check_scaling(p: &Profile, key: &str, points: &[[f64; 3]]) -> Result<(), HostError> {
    if points.is_empty() {
        return Err(p.invalid(key, "is empty"));
    }
    for (i, [x, l, r]) in points.iter().enumerate() {
        if !(x.is_finite() && l.is_finite() && r.is_finite()) {
            return Err(p.invalid(key, format!("point {i} has a non-finite entry")));
        }
        if *l <= 0.0 || *r <= 0.0 {
            return Err(p.invalid(key, format!("point {i} has a slope that is not positive")));
        }
        if i > 0 && points[i - 1][0] >= *x {
            return Err(p.invalid(
                key,
                format!("point {i} ({x}) is not greater than the one before"),
            ));
        }
    }
    Ok(())
}

fn check_universe(
    p: &Profile,
    points_key: &str,
    step_key: &str,
    points: usize,
    step: f64,
) -> Result<(), HostError> {
    if !(2..=crate::UNIVERSE_CAPACITY).contains(&points) {
        return Err(p.invalid(
            points_key,
            format!("{points} is outside 2..={}", crate::UNIVERSE_CAPACITY),
        ));
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(p.invalid(step_key, format!("{step} is not a positive finite number")));
    }
    let min_normal = <f64 as friq_core::Scalar>::MIN_NORMAL;
    if step < min_normal {
        // The core refuses it too (`Error::SubnormalStep`); naming the step here points at the key.
        return Err(p.invalid(
            step_key,
            format!("{step:e} is subnormal (below {min_normal:e})"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_profile_parses() {
        for (name, _) in BUILTIN_PROFILES {
            let profile = Profile::builtin(name).unwrap();
            assert_eq!(profile.origin, format!("builtin:{name}"));
        }
    }

    #[test]
    fn an_unknown_builtin_profile_is_a_usage_error() {
        let err = Profile::builtin("no such profile").unwrap_err().to_string();
        assert!(err.contains("unknown profile `no such profile`"), "{err}");
    }
}
