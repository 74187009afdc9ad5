//! Turns a [`Profile`] into the core's types: universes, space, learner, corner rules, plant and
//! quantizer.

use crate::config::{
    EnvironmentKind, PolicyKind, PowerKind, Profile, QuantizerKind, TrigSource, UpdateRule,
};
use crate::error::HostError;
use crate::{HostAgent, StdTrig, UNIVERSE_CAPACITY};
use friq_core::env::acrobot::Acrobot;
use friq_core::env::cartpole::{CartPole, CartPoleQuantizer};
use friq_core::env::gym_mountain_car::GymMountainCar;
use friq_core::env::mountain_car::MountainCar;
use friq_core::env::{
    Environment, GridQuantizer, LibmTrig, ObservationGrid, Quantizer, Transition,
};
use friq_core::learner::{Grid, Learner, LearnerConfig, UpdateMode};
use friq_core::policy::Policy;
use friq_core::rule::{DontCare, Provenance, Rule};
use friq_core::space::{PowerMode, Shepard, Space};
use friq_core::universe::{frirl_action_scaling_points, ScalingPoint, Universe};

type U = Universe<f64, UNIVERSE_CAPACITY>;

/// The scaling points of state dimension `k` of a profile: its explicit `scaling`, or the grid
/// points with the dimension's steepness.
pub fn state_scaling(p: &Profile, k: usize) -> Vec<ScalingPoint<f64>> {
    let dim = &p.state[k];
    match &dim.scaling {
        Some(list) => explicit_scaling(list),
        None => p
            .grid(k)
            .iter()
            .map(|&g| ScalingPoint {
                point: g,
                left: dim.steepness,
                right: dim.steepness,
            })
            .collect(),
    }
}

/// The action scaling points of a profile: its explicit `action.scaling`, or FRIRL's
/// ([`frirl_action_scaling_points`]).
///
/// # Errors
/// [`HostError::Config`] if the core refuses the action count.
pub fn action_scaling(p: &Profile) -> Result<Vec<ScalingPoint<f64>>, HostError> {
    match &p.action.scaling {
        Some(list) => Ok(explicit_scaling(list)),
        None => Ok(frirl_action_scaling_points(p.actions().len())
            .map_err(|e| p.invalid("action.values", e.to_string()))?
            .collect()),
    }
}

fn explicit_scaling(list: &[[f64; 3]]) -> Vec<ScalingPoint<f64>> {
    list.iter()
        .map(|&[point, left, right]| ScalingPoint { point, left, right })
        .collect()
}

/// The space of a profile with `D` antecedents, boxed: built straight into its heap allocation,
/// since a space of the host's universe capacity is too large to pass through the stack.
///
/// # Errors
/// [`HostError::Config`] naming the key whose value the core refused.
pub fn space<const D: usize>(
    p: &Profile,
) -> Result<Box<Space<f64, D, UNIVERSE_CAPACITY>>, HostError> {
    let mut space = Box::write(Box::new_uninit(), Space::placeholder());
    build_space(p, &mut space)?;
    Ok(space)
}

/// [`space`], built into `space` where it is: a host space holds `D + 2` vectors of the universe
/// capacity, and each move of a new one copies all of it.
///
/// # Errors
/// As [`space`]; `space` is then the placeholder.
pub fn build_space<const D: usize>(
    p: &Profile,
    space: &mut Space<f64, D, UNIVERSE_CAPACITY>,
) -> Result<(), HostError> {
    let actions = p.actions();
    let action_scaling = action_scaling(p)?;
    check_antecedents::<D>(p)?;
    let shepard = Shepard {
        power: p.learning.shepard_power.unwrap_or(D as u32),
        mode: match p.learning.power {
            PowerKind::Multiplied => PowerMode::Multiplied,
            PowerKind::Exact => PowerMode::Exact,
        },
    };
    let mut failed = None;
    let built = space.rebuild(
        noting_failure(&mut failed, |k, u| build_universe(p, k, u, &action_scaling)),
        &actions,
        shepard,
    );
    built.map_err(|e| {
        let key = dimension_key(
            p,
            failed,
            "universe_points",
            "action.universe_points",
            "action.values",
        );
        p.invalid(&key, e.to_string())
    })
}

/// `build(k, x)` for the builders' `rebuild` closures, remembering the `k` whose building
/// failed, so that the error can name that dimension's key.
fn noting_failure<'a, T>(
    failed: &'a mut Option<usize>,
    mut build: impl FnMut(usize, &mut T) -> friq_core::Result<()> + 'a,
) -> impl FnMut(usize, &mut T) -> friq_core::Result<()> + 'a {
    move |k, x| {
        let r = build(k, x);
        if r.is_err() {
            *failed = Some(k);
        }
        r
    }
}

/// The profile key of an error in building dimension `failed` (the states, then the action):
/// `state[k].{field}` or `action_key`, and `otherwise` when no dimension failed.
fn dimension_key(
    p: &Profile,
    failed: Option<usize>,
    field: &str,
    action_key: &str,
    otherwise: &str,
) -> String {
    match failed {
        Some(k) if k < p.state.len() => format!("state[{k}].{field}"),
        Some(_) => action_key.into(),
        None => otherwise.into(),
    }
}

/// The profile's state dimensions plus the action must make the `D` antecedents asked for.
fn check_antecedents<const D: usize>(p: &Profile) -> Result<(), HostError> {
    if p.state.len() + 1 == D {
        Ok(())
    } else {
        Err(p.invalid("state", format!("the host was asked for {D} antecedents")))
    }
}

/// Builds universe `k` of a profile (the state dimensions, then the action) into `u`.
fn build_universe(
    p: &Profile,
    k: usize,
    u: &mut U,
    action_scaling: &[ScalingPoint<f64>],
) -> friq_core::Result<()> {
    match p.state.get(k) {
        Some(dim) => u.regenerate(
            dim.universe_points,
            dim.universe_step,
            &state_scaling(p, k),
            k as u8,
        ),
        None => u.regenerate(
            p.action.universe_points,
            p.action.universe_step,
            action_scaling,
            k as u8,
        ),
    }
}

/// The learner of a profile.
///
/// # Errors
/// [`HostError::Config`] naming the key whose value the core refused.
pub fn learner<const D: usize>(
    p: &Profile,
) -> Result<Learner<f64, D, UNIVERSE_CAPACITY>, HostError> {
    let mut learner = Learner::placeholder();
    build_learner(p, &mut learner)?;
    Ok(learner)
}

/// [`learner`], built into `learner` where it is: a host learner holds `D` grids of the universe
/// capacity, and each move of a new one copies all of it.
///
/// # Errors
/// As [`learner`]; `learner` is then the placeholder.
pub fn build_learner<const D: usize>(
    p: &Profile,
    learner: &mut Learner<f64, D, UNIVERSE_CAPACITY>,
) -> Result<(), HostError> {
    check_antecedents::<D>(p)?;
    let l = &p.learning;
    let config = LearnerConfig {
        alpha: l.alpha,
        gamma: l.gamma,
        insert_above: l.insert_above,
        insert_below: l.insert_below,
        weight_threshold: l.weight_threshold,
        exclude_newest: l.exclude_newest,
        mode: match l.update {
            UpdateRule::Reference => UpdateMode::Reference,
            UpdateRule::Paper => UpdateMode::Paper,
        },
        capacity: p.run.capacity,
    };
    let mut failed = None;
    let built = learner.rebuild(
        config,
        noting_failure(
            &mut failed,
            |k, g: &mut Grid<f64, UNIVERSE_CAPACITY>| match p.state.get(k) {
                Some(dim) => g.assign(&p.grid(k), dim.step, k as u8),
                None => g.assign(&p.actions(), p.action.step, k as u8),
            },
        ),
    );
    built.map_err(|e| {
        let key = dimension_key(p, failed, "grid", "action.values", "learning");
        p.invalid(&key, e.to_string())
    })
}

/// The policy of a profile.
pub fn policy(p: &Profile) -> Policy {
    match p.learning.policy {
        PolicyKind::Greedy => Policy::Greedy,
        PolicyKind::EpsilonGreedy => Policy::EpsilonGreedy {
            epsilon: p.learning.epsilon,
        },
        PolicyKind::Heuristic => match p.learning.heuristic_bias {
            None => Policy::Heuristic,
            Some(bias) => Policy::BiasedHeuristic { bias },
        },
    }
}

/// The 2^D corner rules (paper eq. (13), spec §4.5): rule `j` takes, for antecedent `i`, the
/// maximum of that dimension's grid if bit `D−1−i` of `j` is set and the minimum otherwise; Q is
/// the profile's `learning.initial_q` (0 unless it asks for optimistic initial values).
pub fn corner_rules<const D: usize>(p: &Profile) -> Vec<Rule<f64, D>> {
    let mut ranges = Vec::with_capacity(D);
    for k in 0..p.state.len() {
        let g = p.grid(k);
        ranges.push((g[0], g[g.len() - 1]));
    }
    let a = p.actions();
    ranges.push((a[0], a[a.len() - 1]));
    (0..1usize << D)
        .map(|j| {
            let mut antecedents = [0.0; D];
            for (i, slot) in antecedents.iter_mut().enumerate() {
                let (lo, hi) = ranges[i];
                *slot = if (j >> (D - 1 - i)) & 1 == 1 { hi } else { lo };
            }
            Rule {
                antecedents,
                q: p.learning.initial_q,
                provenance: Provenance::Corner,
            }
        })
        .collect()
}

/// A boxed agent seeded with `initial` rules (the corner rules unless an expert merge supplies
/// others).
///
/// # Errors
/// [`HostError::Config`] for a profile the core refuses or a capacity above the compiled one.
pub fn agent<const D: usize>(
    p: &Profile,
    initial: &[Rule<f64, D>],
) -> Result<Box<HostAgent<D>>, HostError> {
    agent_dont_care(p, initial, &[])
}

/// [`agent`] with `dont_care[i]` the don't-care antecedents of `initial[i]` (none past the end
/// of `dont_care`).
///
/// # Errors
/// As [`agent`].
pub fn agent_dont_care<const D: usize>(
    p: &Profile,
    initial: &[Rule<f64, D>],
    dont_care: &[DontCare],
) -> Result<Box<HostAgent<D>>, HostError> {
    if p.run.capacity > crate::RULE_CAPACITY {
        return Err(p.invalid(
            "run.capacity",
            format!(
                "{} exceeds the compiled capacity of {}",
                p.run.capacity,
                crate::RULE_CAPACITY
            ),
        ));
    }
    // Built in its heap allocation, the space and learner from placeholders: the rule base's
    // unused capacity is then never copied, zeroed or touched.
    let mut agent = Box::write(
        Box::new_uninit(),
        HostAgent::<D>::new(
            Space::placeholder(),
            Learner::placeholder(),
            policy(p),
            Default::default(),
        ),
    );
    build_learner(p, &mut agent.learner)?;
    build_space(p, &mut agent.space)?;
    for (i, r) in initial.iter().enumerate() {
        let dc = dont_care.get(i).copied().unwrap_or(DontCare::NONE);
        agent
            .rules
            .push_dont_care(&agent.space, *r, dc)
            .map_err(|e| p.invalid("state", format!("initial rule {:?}: {e}", r.antecedents)))?;
    }
    Ok(agent)
}

/// The round-to-grid quantizer of a profile's state grids, boxed: built straight into its heap
/// allocation (its grids have the universe capacity, and a move copies all of them).
///
/// # Errors
/// [`HostError::Config`] for a grid the core refuses.
pub fn grid_quantizer(p: &Profile) -> Result<Box<GridQuantizer<UNIVERSE_CAPACITY>>, HostError> {
    let mut q = Box::write(Box::new_uninit(), GridQuantizer::placeholder());
    let mut failed = None;
    let built = q.rebuild(
        p.state.len(),
        noting_failure(
            &mut failed,
            |k, g: &mut ObservationGrid<UNIVERSE_CAPACITY>| {
                g.assign(&p.grid(k), p.state[k].step, k as u8)
            },
        ),
    );
    built.map_err(|e| {
        // The quantizer has no action dimension: a failed `k` is a state's.
        let key = dimension_key(p, failed, "grid", "state", "state");
        p.invalid(&key, e.to_string())
    })?;
    Ok(q)
}

/// The quantizer a profile selects (`quantizer = "grid" | "cartpole"`).
#[derive(Clone, Debug)]
pub enum HostQuantizer {
    /// FRIRL's generic round-to-grid quantizer (boxed: its grids have the universe capacity).
    Grid(Box<GridQuantizer<UNIVERSE_CAPACITY>>),
    /// FRIRL's cart-pole quantizer.
    CartPole(CartPoleQuantizer),
}

impl Quantizer for HostQuantizer {
    #[inline]
    fn quantize(&self, state: &[f64], out: &mut [f64]) -> friq_core::Result<()> {
        match self {
            Self::Grid(q) => q.quantize(state, out),
            Self::CartPole(q) => q.quantize(state, out),
        }
    }
}

/// The quantizer of a profile.
///
/// # Errors
/// [`HostError::Config`] for a grid or constant the core refuses.
pub fn quantizer(p: &Profile) -> Result<HostQuantizer, HostError> {
    match (p.quantizer, &p.cartpole_quantizer) {
        (QuantizerKind::Grid, _) => Ok(HostQuantizer::Grid(grid_quantizer(p)?)),
        (QuantizerKind::CartPole, Some(q)) => {
            q.validate().map_err(|e| {
                p.invalid(
                    &format!("cartpole_quantizer.{}", e.key),
                    e.problem.to_string(),
                )
            })?;
            Ok(HostQuantizer::CartPole(*q))
        }
        (QuantizerKind::CartPole, None) => {
            Err(p.invalid("quantizer", "`cartpole` needs a [cartpole_quantizer] table"))
        }
    }
}

/// The plant a profile selects, with its trigonometric functions.
#[derive(Clone, Debug)]
pub enum Plant {
    /// Mountain car, platform `cos`.
    MountainCarStd(MountainCar<StdTrig>),
    /// Mountain car, `libm` `cos`.
    MountainCarLibm(MountainCar<LibmTrig>),
    /// Cart-pole, platform `sin`/`cos`.
    CartPoleStd(CartPole<StdTrig>),
    /// Cart-pole, `libm` `sin`/`cos`.
    CartPoleLibm(CartPole<LibmTrig>),
    /// Acrobot, platform `sin`/`cos`.
    AcrobotStd(Acrobot<StdTrig>),
    /// Acrobot, `libm` `sin`/`cos`.
    AcrobotLibm(Acrobot<LibmTrig>),
    /// Gymnasium's MountainCar-v0, platform `cos` (Gymnasium's `math.cos`).
    GymMountainCarStd(GymMountainCar<StdTrig>),
    /// Gymnasium's MountainCar-v0, `libm` `cos`.
    GymMountainCarLibm(GymMountainCar<LibmTrig>),
}

macro_rules! each_plant {
    ($self:expr, $p:ident => $e:expr) => {
        match $self {
            Plant::MountainCarStd($p) => $e,
            Plant::MountainCarLibm($p) => $e,
            Plant::CartPoleStd($p) => $e,
            Plant::CartPoleLibm($p) => $e,
            Plant::AcrobotStd($p) => $e,
            Plant::AcrobotLibm($p) => $e,
            Plant::GymMountainCarStd($p) => $e,
            Plant::GymMountainCarLibm($p) => $e,
        }
    };
}

impl Environment for Plant {
    fn state_dims(&self) -> usize {
        each_plant!(self, p => p.state_dims())
    }
    fn reset(&mut self, start: &[f64]) -> friq_core::Result<()> {
        each_plant!(self, p => p.reset(start))
    }
    fn state(&self) -> &[f64] {
        each_plant!(self, p => p.state())
    }
    #[inline]
    fn step(&mut self, action: f64) -> Transition {
        each_plant!(self, p => p.step(action))
    }
}

/// The plant of a profile (`environment` with its table, `trig`).
///
/// # Errors
/// [`HostError::Config`] for a missing table or a constant the core refuses.
pub fn plant(p: &Profile) -> Result<Plant, HostError> {
    let missing = |t: &str| p.invalid("environment", format!("missing [{t}]"));
    let refused = |t: &str, e: friq_core::Error| p.invalid(t, e.to_string());
    let std = p.trig == TrigSource::Std;
    Ok(match p.environment {
        EnvironmentKind::MountainCar => {
            let params = p.mountain_car.ok_or_else(|| missing("mountain_car"))?;
            if std {
                Plant::MountainCarStd(MountainCar::new(params))
            } else {
                Plant::MountainCarLibm(MountainCar::new(params))
            }
        }
        EnvironmentKind::CartPole => {
            let params = p.cartpole.ok_or_else(|| missing("cartpole"))?;
            if std {
                Plant::CartPoleStd(CartPole::new(params).map_err(|e| refused("cartpole", e))?)
            } else {
                Plant::CartPoleLibm(CartPole::new(params).map_err(|e| refused("cartpole", e))?)
            }
        }
        EnvironmentKind::Acrobot => {
            let params = p.acrobot.ok_or_else(|| missing("acrobot"))?;
            if std {
                Plant::AcrobotStd(Acrobot::new(params).map_err(|e| refused("acrobot", e))?)
            } else {
                Plant::AcrobotLibm(Acrobot::new(params).map_err(|e| refused("acrobot", e))?)
            }
        }
        EnvironmentKind::External => {
            return Err(p.invalid(
                "environment",
                "`external`: the plant is external, friq cannot simulate it (train it with friq_host::train::train_plant or from Python)",
            ))
        }
        EnvironmentKind::GymMountainCar => {
            let params = p
                .gym_mountain_car
                .ok_or_else(|| missing("gym_mountain_car"))?;
            if std {
                Plant::GymMountainCarStd(GymMountainCar::new(params))
            } else {
                Plant::GymMountainCarLibm(GymMountainCar::new(params))
            }
        }
    })
}
