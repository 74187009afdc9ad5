//! Export: a rule base trained with a profile, as a model file of any scalar type that records
//! the profile's plant, quantizer, start state and step limit.

use super::loaded::{load, LoadedModel, HOST_MAX_STATES};
use super::{model_error, ScalarType};
use crate::config::{EnvironmentKind, PowerKind, Profile, QuantizerKind};
use crate::error::HostError;
use crate::setup::{action_scaling, state_scaling};
use crate::train::RuleRow;
use friq_core::fixed_point::{Fx16, Fx32};
use friq_core::model::{
    encode_dont_care, DimSpec, ModelError, ModelScalar, ModelSpec, PlantSpec, QuantizerSpec,
    Recorded,
};
use friq_core::rule::{DontCare, Rule};
use friq_core::space::{PowerMode, Shepard};
use friq_core::universe::ScalingPoint;

/// Encodes `rules` (trained with `profile`) as a model file computing in `scalar`, and checks
/// that the file loads back.
///
/// # Errors
/// [`HostError::Config`] for a profile the host cannot export, [`HostError::Model`] naming
/// `origin` for values the scalar type cannot represent.
pub fn export(
    profile: &Profile,
    rules: &[RuleRow],
    scalar: ScalarType,
    origin: &str,
) -> Result<Vec<u8>, HostError> {
    export_loaded(profile, rules, scalar, origin).map(|(bytes, _)| bytes)
}

/// The model format holds `profile`'s rule base and plant: 1 to [`HOST_MAX_STATES`] state
/// dimensions, and the plant's table present. `friq train --model-out` checks this before
/// training.
///
/// # Errors
/// [`HostError::Config`] at the profile's `state` or `environment` otherwise.
pub fn exportable(profile: &Profile) -> Result<(), HostError> {
    let states = profile.state.len();
    if !(1..=HOST_MAX_STATES).contains(&states) {
        return Err(profile.invalid(
            "state",
            format!(
                "the host exports models of 1 to {HOST_MAX_STATES} state dimensions, not {states}"
            ),
        ));
    }
    plant_spec(profile).map(|_| ())
}

/// The plant of a profile, as a model records it.
///
/// # Errors
/// [`HostError::Config`] if the profile lacks its plant's table.
pub fn plant_spec(profile: &Profile) -> Result<PlantSpec, HostError> {
    let missing = |t: &str| profile.invalid("environment", format!("missing [{t}]"));
    Ok(match profile.environment {
        EnvironmentKind::MountainCar => PlantSpec::MountainCar(
            profile
                .mountain_car
                .ok_or_else(|| missing("mountain_car"))?,
        ),
        EnvironmentKind::CartPole => {
            PlantSpec::CartPole(profile.cartpole.ok_or_else(|| missing("cartpole"))?)
        }
        EnvironmentKind::Acrobot => {
            PlantSpec::Acrobot(profile.acrobot.ok_or_else(|| missing("acrobot"))?)
        }
        EnvironmentKind::External => PlantSpec::External,
        EnvironmentKind::GymMountainCar => PlantSpec::GymMountainCar(
            profile
                .gym_mountain_car
                .ok_or_else(|| missing("gym_mountain_car"))?,
        ),
    })
}

/// The quantizer of a profile, as a model records it.
fn quantizer_spec(profile: &Profile) -> Result<QuantizerSpec, HostError> {
    match (profile.quantizer, profile.cartpole_quantizer) {
        (QuantizerKind::Grid, _) => Ok(QuantizerSpec::Grid),
        (QuantizerKind::CartPole, Some(q)) => Ok(QuantizerSpec::CartPole(q)),
        (QuantizerKind::CartPole, None) => {
            Err(profile.invalid("quantizer", "`cartpole` needs a [cartpole_quantizer] table"))
        }
    }
}

/// [`export`], also returning the file as it loads back.
///
/// # Errors
/// As [`export`].
pub fn export_loaded(
    profile: &Profile,
    rules: &[RuleRow],
    scalar: ScalarType,
    origin: &str,
) -> Result<(Vec<u8>, LoadedModel), HostError> {
    exportable(profile)?;
    let states = profile.state.len();
    let scaling: Vec<Vec<ScalingPoint<f64>>> =
        (0..states).map(|k| state_scaling(profile, k)).collect();
    let action_sp = action_scaling(profile)?;
    let grids: Vec<Vec<f64>> = (0..states).map(|k| profile.grid(k)).collect();
    let terms: Vec<Vec<&str>> = profile
        .state
        .iter()
        .map(|d| d.terms.iter().map(String::as_str).collect())
        .chain(std::iter::once(
            profile.action.terms.iter().map(String::as_str).collect(),
        ))
        .collect();
    let points = |n: usize, key: &str| {
        u16::try_from(n)
            .map_err(|_| profile.invalid(key, format!("{n} points do not fit a model file")))
    };
    let mut dims = Vec::with_capacity(states + 1);
    for (k, d) in profile.state.iter().enumerate() {
        dims.push(DimSpec {
            name: &d.name,
            universe_points: points(d.universe_points, &format!("state[{k}].universe_points"))?,
            universe_step: d.universe_step,
            scaling: &scaling[k],
            grid: &grids[k],
            grid_step: d.step,
            terms: &terms[k],
        });
    }
    dims.push(DimSpec {
        name: &profile.action.name,
        universe_points: points(profile.action.universe_points, "action.universe_points")?,
        universe_step: profile.action.universe_step,
        scaling: &action_sp,
        grid: &[],
        grid_step: profile.action.step,
        terms: &terms[states],
    });
    let actions = profile.actions();
    let spec = ModelSpec {
        shepard: Shepard {
            power: profile
                .learning
                .shepard_power
                .unwrap_or(profile.antecedents() as u32),
            mode: match profile.learning.power {
                PowerKind::Multiplied => PowerMode::Multiplied,
                PowerKind::Exact => PowerMode::Exact,
            },
        },
        quantizer: quantizer_spec(profile)?,
        recorded: Recorded::new(
            plant_spec(profile)?,
            &profile.run.start,
            profile.run.max_steps,
        ),
        dims: &dims,
        actions: &actions,
    };
    let bytes = encode(&spec, rules, scalar, origin)?;
    // The file must load back into the controller it was made for.
    let loaded = load(&bytes, origin)?;
    Ok((bytes, loaded))
}

/// The rules encoded in `scalar` with the spec's dimensions (2 to 7, the action included; the
/// count is checked before: more are encoded as 7 and refused for their antecedent count).
pub(super) fn encode(
    spec: &ModelSpec<'_>,
    rules: &[RuleRow],
    scalar: ScalarType,
    origin: &str,
) -> Result<Vec<u8>, HostError> {
    match spec.dims.len() {
        2 => encode_dims::<2>(spec, rules, scalar, origin),
        3 => encode_dims::<3>(spec, rules, scalar, origin),
        4 => encode_dims::<4>(spec, rules, scalar, origin),
        5 => encode_dims::<5>(spec, rules, scalar, origin),
        6 => encode_dims::<6>(spec, rules, scalar, origin),
        _ => encode_dims::<7>(spec, rules, scalar, origin),
    }
}

/// The rules as `D`-antecedent rules, encoded in `scalar`.
fn encode_dims<const D: usize>(
    spec: &ModelSpec<'_>,
    rules: &[RuleRow],
    scalar: ScalarType,
    origin: &str,
) -> Result<Vec<u8>, HostError> {
    let mut core_rules: Vec<Rule<f64, D>> = Vec::with_capacity(rules.len());
    for (i, r) in rules.iter().enumerate() {
        let antecedents: [f64; D] = r.antecedents.as_slice().try_into().map_err(|_| {
            HostError::Usage(format!(
                "rule {i} has {} antecedents, not {D}",
                r.antecedents.len()
            ))
        })?;
        core_rules.push(Rule {
            antecedents,
            q: r.q,
            provenance: r.provenance,
        });
    }
    let dont_care: Vec<DontCare> = rules.iter().map(|r| r.dont_care).collect();
    let rules = (core_rules.as_slice(), dont_care.as_slice());
    match scalar {
        ScalarType::F64 => encode_in::<f64, D>(spec, rules, origin),
        ScalarType::F32 => encode_in::<f32, D>(spec, rules, origin),
        ScalarType::I16f16 => encode_in::<Fx16, D>(spec, rules, origin),
        ScalarType::I32f32 => encode_in::<Fx32, D>(spec, rules, origin),
    }
}

/// [`encode_dont_care`] of the rules and their don't-care sets into a buffer grown until the
/// model fits (version 2 unless a rule has a don't care).
fn encode_in<S: ModelScalar, const D: usize>(
    spec: &ModelSpec<'_>,
    (rules, dont_care): (&[Rule<f64, D>], &[DontCare]),
    origin: &str,
) -> Result<Vec<u8>, HostError> {
    let mut size = 4096 + 64 * D * rules.len();
    loop {
        let mut buf = vec![0u8; size];
        match encode_dont_care::<S, D>(spec, rules, dont_care, &mut buf) {
            Ok(n) => {
                buf.truncate(n);
                return Ok(buf);
            }
            Err(ModelError::BufferTooSmall { .. }) => size *= 2,
            Err(e) => return Err(model_error(origin, e)),
        }
    }
}
