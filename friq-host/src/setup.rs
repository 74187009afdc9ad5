//! Turns a [`Profile`] into the core's types: universes, space, learner, corner rules, plant and
//! quantizer.

use crate::config::{PolicyKind, PowerKind, Profile, UpdateRule};
use crate::error::HostError;
use crate::{HostAgent, UNIVERSE_CAPACITY};
use friq_core::env::{GridQuantizer, ObservationGrid};
use friq_core::learner::{Grid, Learner, LearnerConfig, UpdateMode};
use friq_core::policy::Policy;
use friq_core::rule::{Provenance, Rule};
use friq_core::rulebase::RuleBase;
use friq_core::space::{PowerMode, Shepard, Space};
use friq_core::universe::{frirl_action_scaling, ScalingPoint, Universe};

type U = Universe<f64, UNIVERSE_CAPACITY>;

fn scaling_points(explicit: &Option<Vec<[f64; 3]>>, defaults: impl Fn() -> Vec<ScalingPoint<f64>>) -> Vec<ScalingPoint<f64>> {
    match explicit {
        Some(list) => list
            .iter()
            .map(|&[point, left, right]| ScalingPoint { point, left, right })
            .collect(),
        None => defaults(),
    }
}

/// The space of a profile with `D` antecedents.
///
/// # Errors
/// [`HostError::Config`] naming the key whose value the core refused.
pub fn space<const D: usize>(p: &Profile) -> Result<Space<f64, D, UNIVERSE_CAPACITY>, HostError> {
    let mut universes: Vec<U> = Vec::with_capacity(D);
    for (k, dim) in p.state.iter().enumerate() {
        let grid = p.grid(k);
        let sp = scaling_points(&dim.scaling, || {
            grid.iter()
                .map(|&g| ScalingPoint {
                    point: g,
                    left: dim.steepness,
                    right: dim.steepness,
                })
                .collect()
        });
        let u = U::generate(dim.universe_points, dim.universe_step, &sp, k as u8)
            .map_err(|e| p.invalid(&format!("state[{k}].universe_points"), e.to_string()))?;
        universes.push(u);
    }
    let actions = p.actions();
    let sp = match &p.action.scaling {
        Some(_) => scaling_points(&p.action.scaling, Vec::new),
        None => frirl_action_scaling::<f64, UNIVERSE_CAPACITY>(actions.len())
            .map_err(|e| p.invalid("action.values", e.to_string()))?
            .to_vec(),
    };
    let au = U::generate(p.action.universe_points, p.action.universe_step, &sp, (D - 1) as u8)
        .map_err(|e| p.invalid("action.universe_points", e.to_string()))?;
    universes.push(au);
    let universes: [U; D] = universes
        .try_into()
        .map_err(|_| p.invalid("state", format!("the host was asked for {D} antecedents")))?;
    let shepard = Shepard {
        power: p.learning.shepard_power.unwrap_or(D as u32),
        mode: match p.learning.power {
            PowerKind::Multiplied => PowerMode::Multiplied,
            PowerKind::Exact => PowerMode::Exact,
        },
    };
    Space::new(universes, &actions, shepard).map_err(|e| p.invalid("action.values", e.to_string()))
}

/// The learner of a profile.
///
/// # Errors
/// [`HostError::Config`] naming the key whose value the core refused.
pub fn learner<const D: usize>(p: &Profile) -> Result<Learner<f64, D, UNIVERSE_CAPACITY>, HostError> {
    let mut grids = Vec::with_capacity(D);
    for (k, dim) in p.state.iter().enumerate() {
        grids.push(
            Grid::new(&p.grid(k), dim.step, k as u8)
                .map_err(|e| p.invalid(&format!("state[{k}].grid"), e.to_string()))?,
        );
    }
    grids.push(
        Grid::new(&p.actions(), p.action.step, (D - 1) as u8)
            .map_err(|e| p.invalid("action.values", e.to_string()))?,
    );
    let grids: [Grid<f64, UNIVERSE_CAPACITY>; D] = grids
        .try_into()
        .map_err(|_| p.invalid("state", format!("the host was asked for {D} antecedents")))?;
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
    Learner::new(config, grids).map_err(|e| p.invalid("learning", e.to_string()))
}

/// The policy of a profile.
pub fn policy(p: &Profile) -> Policy {
    match p.learning.policy {
        PolicyKind::Greedy => Policy::Greedy,
        PolicyKind::EpsilonGreedy => Policy::EpsilonGreedy {
            epsilon: p.learning.epsilon,
        },
    }
}

/// The 2^D corner rules (paper eq. (13), spec §4.5): rule `j` takes, for antecedent `i`, the
/// maximum of that dimension's grid if bit `D−1−i` of `j` is set and the minimum otherwise; Q = 0.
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
                q: 0.0,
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
pub fn agent<const D: usize>(p: &Profile, initial: &[Rule<f64, D>]) -> Result<Box<HostAgent<D>>, HostError> {
    if p.run.capacity > crate::RULE_CAPACITY {
        return Err(p.invalid(
            "run.capacity",
            format!("{} exceeds the compiled capacity of {}", p.run.capacity, crate::RULE_CAPACITY),
        ));
    }
    let space = space::<D>(p)?;
    let learner = learner::<D>(p)?;
    let mut agent = Box::new(HostAgent::<D> {
        space,
        rules: RuleBase::new(),
        learner,
        policy: policy(p),
    });
    for r in initial {
        agent
            .rules
            .push(&agent.space, *r)
            .map_err(|e| p.invalid("state", format!("initial rule {:?}: {e}", r.antecedents)))?;
    }
    Ok(agent)
}

/// The generic round-to-grid quantizer of a profile.
///
/// # Errors
/// [`HostError::Config`] for a grid the core refuses.
pub fn quantizer(p: &Profile) -> Result<GridQuantizer<UNIVERSE_CAPACITY>, HostError> {
    let mut grids = Vec::new();
    for (k, dim) in p.state.iter().enumerate() {
        grids.push(
            ObservationGrid::new(&p.grid(k), dim.step, k as u8)
                .map_err(|e| p.invalid(&format!("state[{k}].grid"), e.to_string()))?,
        );
    }
    GridQuantizer::new(&grids).map_err(|e| p.invalid("state", e.to_string()))
}
