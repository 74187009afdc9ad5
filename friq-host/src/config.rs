//! Profiles: every setting of a run in one struct, read from TOML.
//!
//! The profiles in `fixtures/profiles/` are compiled into the binary (`--profile NAME`); any other
//! file loads with `--config FILE`. Unknown keys and bad values are errors that name the file, the
//! line and column, and the key. The plants' tables deserialize into the core's parameter
//! structs; every bound is a row of a check table ([`friq_core::check`]).

pub mod start;
mod validate;

use crate::error::{locate_key, HostError};
use friq_core::env::acrobot::AcrobotParams;
use friq_core::env::cartpole::{CartPoleParams, CartPoleQuantizer};
use friq_core::env::gym_mountain_car::GymMountainCarParams;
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
        "paper-protocol",
        include_str!("../../fixtures/profiles/paper-protocol.toml"),
    ),
    (
        "cartpole",
        include_str!("../../fixtures/profiles/cartpole.toml"),
    ),
    (
        "acrobot",
        include_str!("../../fixtures/profiles/acrobot.toml"),
    ),
    ("tuned", include_str!("../../fixtures/profiles/tuned.toml")),
    (
        "gym_mountain_car",
        include_str!("../../fixtures/profiles/gym_mountain_car.toml"),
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
    /// Gymnasium's MountainCar-v0 (`[gym_mountain_car]`, 2 state dimensions).
    GymMountainCar,
    /// A plant of the program's own (no table, any number of state dimensions): trained with
    /// [`crate::train::train_plant`], recorded in a model as [`friq_core::model::PlantSpec::External`].
    External,
}

impl EnvironmentKind {
    /// The name used in profiles.
    pub fn name(self) -> &'static str {
        match self {
            Self::MountainCar => "mountain_car",
            Self::CartPole => "cartpole",
            Self::Acrobot => "acrobot",
            Self::GymMountainCar => "gym_mountain_car",
            Self::External => "external",
        }
    }

    /// Number of state dimensions of the plant (`None` for an external one: any).
    pub fn state_dims(self) -> Option<usize> {
        match self {
            Self::MountainCar | Self::GymMountainCar => Some(2),
            Self::CartPole | Self::Acrobot => Some(4),
            Self::External => None,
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
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default, clap::ValueEnum)]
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
    /// With the heuristic policy: follow the expert through a bias ξ on its action's value
    /// instead of always (`argmax Q + ξ·[a = Â]` at an expert rule's state); absent: eq. (9).
    #[serde(default)]
    pub heuristic_bias: Option<f64>,
    /// Shepard power λ (default: the number of antecedents).
    pub shepard_power: Option<u32>,
    /// Evaluation of the Shepard power.
    #[serde(default)]
    pub power: PowerKind,
    /// Consequent of the corner rules (0; above the values a policy can earn, optimistic
    /// initial values that make the greedy policy try what it has not tried).
    #[serde(default)]
    pub initial_q: f64,
    /// ε-greedy's factor per episode, in (0, 1]: ε of episode e is
    /// `max(epsilon_min, epsilon · epsilon_decay^(e−1))` (1: constant ε).
    #[serde(default = "one")]
    pub epsilon_decay: f64,
    /// ε-greedy's floor of the decay.
    #[serde(default)]
    pub epsilon_min: f64,
    /// Backward sweeps over each episode's transitions after it (replay; 0: none).
    #[serde(default)]
    pub replay_sweeps: u32,
}

fn one() -> f64 {
    1.0
}

/// When a run stops before its episode cap.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum StopRule {
    /// FRIRL's criterion (`stop_reward_above`, `stop_q_tolerance`): an episode that repeats
    /// the previous one, adds no rule and moves no Q by the tolerance (`stop_episodes` of them
    /// in a row).
    #[default]
    Frirl,
    /// The paper's: `stop_episodes` episodes in a row that add no rule and move no Q by the
    /// tolerance (its "e.g. 0.05"), above `stop_reward_above`, without FRIRL's repeat.
    Paper,
    /// Never on its own: learning goes on past a solved, repeated episode (to the episode cap,
    /// or an early stop by `patience`).
    None,
}

/// Where training episodes start.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum EpisodeStarts {
    /// Every episode from `run.start`.
    #[default]
    Fixed,
    /// Uniformly over the plant's state box (exploring starts), with probability `start_share`.
    Box,
    /// Gymnasium's start distribution of the plant, with probability `start_share`.
    Gym,
}

fn one_episode() -> u32 {
    1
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
    /// Default seed of the random number generator (ε-greedy, sampled starts).
    #[serde(default)]
    pub seed: u64,
    /// When the run stops before `max_episodes`.
    #[serde(default)]
    pub stop: StopRule,
    /// Quiet episodes in a row that the stop criterion needs.
    #[serde(default = "one_episode")]
    pub stop_episodes: u32,
    /// Where episodes start.
    #[serde(default)]
    pub episode_starts: EpisodeStarts,
    /// The probability that an episode starts from a sampled state instead of `start`.
    #[serde(default = "one")]
    pub start_share: f64,
    /// Evaluate the greedy controller every this many episodes on `eval_starts`, and keep the
    /// best rule base (0: never).
    #[serde(default)]
    pub eval_every: u32,
    /// The evaluation's starts, as `friq eval --starts` takes them (`start`: `run.start` alone).
    #[serde(default = "start_only")]
    pub eval_starts: String,
    /// Stop when the evaluation has not improved for this many episodes (0: never).
    #[serde(default)]
    pub patience: u32,
}

fn start_only() -> String {
    "start".into()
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
    pub mountain_car: Option<MountainCarParams>,
    /// Cart-pole constants (required for `environment = "cartpole"`).
    pub cartpole: Option<CartPoleParams>,
    /// Acrobot constants (required for `environment = "acrobot"`).
    pub acrobot: Option<AcrobotParams>,
    /// Gymnasium's MountainCar-v0 constants (required for `environment = "gym_mountain_car"`).
    pub gym_mountain_car: Option<GymMountainCarParams>,
    /// Cart-pole quantizer constants (required for `quantizer = "cartpole"`).
    pub cartpole_quantizer: Option<CartPoleQuantizer>,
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
    /// [`HostError::Io`] if it cannot be read or exceeds [`crate::input::PROFILE`], otherwise as
    /// [`Profile::parse`].
    pub fn load(path: &Path) -> Result<Self, HostError> {
        let text = crate::input::read_text(path, crate::input::PROFILE)?;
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
