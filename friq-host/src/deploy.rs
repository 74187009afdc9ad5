//! Deployment on the host side: export a trained rule base as a `.friq` model file, read rules
//! TSV files back, load model files of any scalar kind, and run them greedily.
//!
//! Training is always `f64`; the scalar type only chooses what the exported controller computes
//! in. The plant stays `f64` everywhere.

use crate::config::{EnvironmentKind, PowerKind, Profile, TrigSource};
use crate::error::HostError;
use crate::train::RuleRow;
use crate::{StdTrig, UNIVERSE_CAPACITY};
use friq_core::env::mountain_car::{MountainCar, MountainCarParams};
use friq_core::env::{LibmTrig, Trig};
use friq_core::fixed_point::{Fx16, Fx32};
use friq_core::model::{
    encode, frame, Controller, DimSpec, ModelError, ModelInfo, ModelScalar, ModelSpec, Text,
};
use friq_core::rule::{Provenance, Rule};
use friq_core::space::{PowerMode, Shepard};
use friq_core::universe::ScalingPoint;
use friq_core::Error;
use friq_core::{Scalar, ScalarKind};

/// Re-exported: the export writes the scaling points exactly as [`crate::setup::space`] builds
/// them.
pub use crate::setup::{action_scaling, state_scaling};

/// Rules a host-side controller holds. A controller is built on the stack before it is boxed
/// (no `unsafe` to build it in place), so this stays well below the training capacity: about
/// 400 KiB for `f64`, safe on a 2 MiB test thread. Larger models are refused with
/// `Error::Model(ModelError::TooManyRules { .. })`.
pub const MODEL_RULE_CAPACITY: usize = 4096;

/// Antecedents supported by the host (two state dimensions and the action).
pub const HOST_DIMS: usize = 3;

/// A controller as the host holds it.
pub type HostController<S> = Controller<S, HOST_DIMS, MODEL_RULE_CAPACITY, UNIVERSE_CAPACITY>;

/// What the exported controller computes in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum ScalarType {
    /// IEEE binary64 (the training type).
    #[default]
    F64,
    /// IEEE binary32.
    F32,
    /// Fixed point I16F16, saturating.
    I16f16,
    /// Fixed point I32F32, saturating.
    I32f32,
}

impl ScalarType {
    /// The kind recorded in the model file.
    pub fn kind(self) -> ScalarKind {
        match self {
            ScalarType::F64 => f64::KIND,
            ScalarType::F32 => f32::KIND,
            ScalarType::I16f16 => Fx16::KIND,
            ScalarType::I32f32 => Fx32::KIND,
        }
    }

    /// The type of a recorded kind.
    pub fn of_kind(kind: ScalarKind) -> Option<Self> {
        [
            ScalarType::F64,
            ScalarType::F32,
            ScalarType::I16f16,
            ScalarType::I32f32,
        ]
        .into_iter()
        .find(|t| t.kind() == kind)
    }

    /// The Rust type a device's controller computes in: `f64`, `f32`,
    /// `friq_core::fixed_point::Fx16` or `friq_core::fixed_point::Fx32`.
    pub fn rust_type(self) -> &'static str {
        match self {
            ScalarType::F64 => "f64",
            ScalarType::F32 => "f32",
            ScalarType::I16f16 => "friq_core::fixed_point::Fx16",
            ScalarType::I32f32 => "friq_core::fixed_point::Fx32",
        }
    }

    /// `f64`, `f32`, `i16f16` or `i32f32`.
    pub fn name(self) -> &'static str {
        match self {
            ScalarType::F64 => "f64",
            ScalarType::F32 => "f32",
            ScalarType::I16f16 => "i16f16",
            ScalarType::I32f32 => "i32f32",
        }
    }
}

fn model_error(path: &str, error: impl Into<Error>) -> HostError {
    HostError::Model {
        path: path.to_string(),
        error: error.into(),
    }
}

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
    let scaling: Vec<Vec<ScalingPoint<f64>>> = (0..profile.state.len())
        .map(|k| state_scaling(profile, k))
        .collect();
    let action_sp = action_scaling(profile)?;
    let grids: Vec<Vec<f64>> = (0..profile.state.len()).map(|k| profile.grid(k)).collect();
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
    let mut dims = Vec::with_capacity(HOST_DIMS);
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
        terms: &terms[HOST_DIMS - 1],
    });
    let actions = profile.actions();
    let spec = ModelSpec {
        shepard: Shepard {
            power: profile.learning.shepard_power.unwrap_or(HOST_DIMS as u32),
            mode: match profile.learning.power {
                PowerKind::Multiplied => PowerMode::Multiplied,
                PowerKind::Exact => PowerMode::Exact,
            },
        },
        dims: &dims,
        actions: &actions,
    };
    let mut core_rules: Vec<Rule<f64, HOST_DIMS>> = Vec::with_capacity(rules.len());
    for (i, r) in rules.iter().enumerate() {
        let antecedents: [f64; HOST_DIMS] = r.antecedents.as_slice().try_into().map_err(|_| {
            HostError::Usage(format!(
                "rule {i} has {} antecedents, not {HOST_DIMS}",
                r.antecedents.len()
            ))
        })?;
        core_rules.push(Rule {
            antecedents,
            q: r.q,
            provenance: r.provenance,
        });
    }
    let mut size = 4096 + 64 * rules.len();
    let bytes = loop {
        let mut buf = vec![0u8; size];
        let result = match scalar {
            ScalarType::F64 => encode::<f64, HOST_DIMS>(&spec, &core_rules, &mut buf),
            ScalarType::F32 => encode::<f32, HOST_DIMS>(&spec, &core_rules, &mut buf),
            ScalarType::I16f16 => encode::<Fx16, HOST_DIMS>(&spec, &core_rules, &mut buf),
            ScalarType::I32f32 => encode::<Fx32, HOST_DIMS>(&spec, &core_rules, &mut buf),
        };
        match result {
            Ok(n) => {
                buf.truncate(n);
                break buf;
            }
            Err(ModelError::BufferTooSmall { .. }) => size *= 2,
            Err(e) => return Err(model_error(origin, e)),
        }
    };
    // The file must load back into the controller it was made for.
    let loaded = load(&bytes, origin)?;
    Ok((bytes, loaded))
}

/// The model format holds `profile`'s plant: the host exports models with exactly 2 state
/// dimensions (mountain car). `friq train --model-out` checks this before training.
///
/// # Errors
/// [`HostError::Config`] at the profile's `state` otherwise.
pub fn exportable(profile: &Profile) -> Result<(), HostError> {
    if profile.antecedents() != HOST_DIMS {
        return Err(profile.invalid(
            "state",
            "the host exports models with exactly 2 state dimensions",
        ));
    }
    Ok(())
}

fn parse_provenance(s: &str) -> Option<Provenance> {
    match s {
        "corner" => Some(Provenance::Corner),
        "learned" => Some(Provenance::Learned),
        _ => {
            let k: u32 = s.strip_prefix("expert:")?.parse().ok()?;
            let k = u16::try_from(k.checked_sub(1)?).ok()?;
            Some(Provenance::Expert(k))
        }
    }
}

/// Reads a rules TSV as `friq train --rules-out` writes it: a header with the profile's state
/// names, `action` (or the action's name), `q` and `origin`, then one rule per line.
///
/// # Errors
/// [`HostError::Config`] naming `origin`, the line and the column of the first bad header name,
/// field count, number or origin, or of the first row past [`crate::input::TSV_ROWS`].
pub fn parse_rules(text: &str, origin: &str, profile: &Profile) -> Result<Vec<RuleRow>, HostError> {
    let bad = |line: usize, col: usize, message: String| HostError::Config {
        file: origin.to_string(),
        line,
        col,
        message,
    };
    let mut lines = text.lines().enumerate();
    let Some((_, header)) = lines.next() else {
        return Err(bad(
            1,
            1,
            "empty rules file (expected a header line)".into(),
        ));
    };
    let mut expected: Vec<String> = profile.state.iter().map(|s| s.name.clone()).collect();
    expected.push("action".into());
    expected.push("q".into());
    expected.push("origin".into());
    let names: Vec<&str> = header.split('\t').collect();
    let mut col = 1;
    for (i, want) in expected.iter().enumerate() {
        let got = names.get(i).copied().unwrap_or("");
        let ok = got == want || (i + 3 == expected.len() && got == profile.action.name);
        if !ok {
            return Err(bad(
                1,
                col,
                format!("column {} is `{got}`, expected `{want}`", i + 1),
            ));
        }
        col += got.chars().count() + 1;
    }
    if names.len() != expected.len() {
        return Err(bad(
            1,
            col,
            format!("{} columns, expected {}", names.len(), expected.len()),
        ));
    }
    let dims = profile.antecedents();
    let mut rows = Vec::new();
    for (n, line) in lines {
        let line_no = n + 1;
        if line.trim().is_empty() {
            continue;
        }
        if rows.len() == crate::input::TSV_ROWS {
            return Err(bad(
                line_no,
                1,
                format!(
                    "more than {} rules (the compiled rule capacity)",
                    crate::input::TSV_ROWS
                ),
            ));
        }
        let fields: Vec<&str> = line.split('\t').collect();
        if fields.len() != expected.len() {
            return Err(bad(
                line_no,
                1,
                format!("{} fields, expected {}", fields.len(), expected.len()),
            ));
        }
        let mut col = 1;
        let mut values = Vec::with_capacity(dims + 1);
        for (i, f) in fields.iter().take(dims + 1).enumerate() {
            let v: f64 = f
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| {
                    bad(
                        line_no,
                        col,
                        format!("`{}`: `{f}` is not a finite number", expected[i]),
                    )
                })?;
            values.push(v);
            col += f.chars().count() + 1;
        }
        let origin_field = fields[dims + 1];
        let provenance = parse_provenance(origin_field).ok_or_else(|| {
            bad(
                line_no,
                col,
                format!("`origin`: `{origin_field}` is not corner, learned or expert:K"),
            )
        })?;
        let q = values.pop().unwrap_or(0.0);
        rows.push(RuleRow {
            antecedents: values,
            q,
            provenance,
        });
    }
    Ok(rows)
}

/// A loaded controller of any scalar type the host supports.
pub enum AnyController {
    /// `f64`.
    F64(Box<HostController<f64>>),
    /// `f32`.
    F32(Box<HostController<f32>>),
    /// I16F16.
    I16f16(Box<HostController<Fx16>>),
    /// I32F32.
    I32f32(Box<HostController<Fx32>>),
}

macro_rules! with_controller {
    ($any:expr, $c:ident => $body:expr) => {
        match $any {
            AnyController::F64($c) => $body,
            AnyController::F32($c) => $body,
            AnyController::I16f16($c) => $body,
            AnyController::I32f32($c) => $body,
        }
    };
}

/// A model file loaded on the host, with its names and terms.
pub struct LoadedModel {
    /// What the loader found.
    pub info: ModelInfo,
    /// The CRC-32 trailer.
    pub crc: u32,
    /// Scalar type.
    pub scalar: ScalarType,
    /// Dimension names, the action last.
    pub names: Vec<String>,
    /// Terms per dimension (per grid point; per action for the last), possibly empty.
    pub terms: Vec<Vec<String>>,
    /// The controller.
    pub controller: AnyController,
}

fn load_into<S: ModelScalar>(
    bytes: &[u8],
    origin: &str,
    names: &mut Vec<String>,
    terms: &mut Vec<Vec<String>>,
) -> Result<(Box<HostController<S>>, ModelInfo), HostError> {
    let mut c: Box<HostController<S>> = Box::default();
    let info = c
        .load_with(bytes, &mut |t| match t {
            Text::Name { name, .. } => {
                names.push(name.to_string());
                terms.push(Vec::new());
            }
            Text::Term { term, .. } => {
                if let Some(last) = terms.last_mut() {
                    last.push(term.to_string());
                }
            }
        })
        .map_err(|e| model_error(origin, e))?;
    Ok((c, info))
}

/// Loads a model file of any supported scalar kind.
///
/// # Errors
/// [`HostError::Model`] naming `origin` with the loader's error.
pub fn load(bytes: &[u8], origin: &str) -> Result<LoadedModel, HostError> {
    let f = frame(bytes).map_err(|e| model_error(origin, e))?;
    let scalar = ScalarType::of_kind(f.kind).ok_or_else(|| {
        model_error(
            origin,
            ModelError::WrongScalarKind {
                file: f.kind,
                target: ScalarKind::F64,
            },
        )
    })?;
    let mut names = Vec::new();
    let mut terms = Vec::new();
    let (controller, info) = match scalar {
        ScalarType::F64 => load_into::<f64>(bytes, origin, &mut names, &mut terms)
            .map(|(c, i)| (AnyController::F64(c), i))?,
        ScalarType::F32 => load_into::<f32>(bytes, origin, &mut names, &mut terms)
            .map(|(c, i)| (AnyController::F32(c), i))?,
        ScalarType::I16f16 => load_into::<Fx16>(bytes, origin, &mut names, &mut terms)
            .map(|(c, i)| (AnyController::I16f16(c), i))?,
        ScalarType::I32f32 => load_into::<Fx32>(bytes, origin, &mut names, &mut terms)
            .map(|(c, i)| (AnyController::I32f32(c), i))?,
    };
    Ok(LoadedModel {
        info,
        crc: f.crc,
        scalar,
        names,
        terms,
        controller,
    })
}

impl LoadedModel {
    /// The type alias of the smallest controller that loads this model on a device, e.g.
    /// `type Ctl = friq_core::model::Controller<f32, 3, 128, 41>;`.
    pub fn controller_alias(&self) -> String {
        let [d, n, p] = self.info.capacities();
        format!(
            "type Ctl = friq_core::model::Controller<{}, {d}, {n}, {p}>;",
            self.scalar.rust_type()
        )
    }
}

/// A greedy closed-loop episode of a model.
#[derive(Clone, Debug, PartialEq)]
pub struct GreedyRun {
    /// Decisions taken.
    pub steps: u32,
    /// Goal reached.
    pub success: bool,
    /// Total reward.
    pub total_reward: f64,
    /// The chosen action indices, in order.
    pub actions: Vec<u16>,
    /// How often each rule decided: the exactly hit rule of the chosen `(s, a)`, else the
    /// nearest rule in VE distance (first of equals).
    pub usage: Vec<u32>,
}

/// FNV-1a (32 bit) of the action sequence, one byte per action index: the checksum the firmware
/// prints.
pub fn action_checksum(actions: &[u16]) -> u32 {
    let mut h: u32 = 0x811c_9dc5;
    for &a in actions {
        h ^= u32::from(a as u8);
        h = h.wrapping_mul(0x0100_0193);
    }
    h
}

/// The mountain-car constants of a profile.
///
/// # Errors
/// [`HostError::Config`] if the profile has no `[mountain_car]` table.
pub fn mountain_car_params(profile: &Profile) -> Result<MountainCarParams, HostError> {
    if profile.environment != EnvironmentKind::MountainCar {
        return Err(profile.invalid(
            "environment",
            format!(
                "model files and their closed loop cover mountain car only, not `{}`",
                profile.environment.name()
            ),
        ));
    }
    profile
        .mountain_car
        .ok_or_else(|| profile.invalid("environment", "missing [mountain_car]"))
}

fn run_with<S: ModelScalar, T: Trig>(
    c: &HostController<S>,
    params: MountainCarParams,
    start: &[f64],
    max_steps: u32,
) -> Result<GreedyRun, Error> {
    use friq_core::env::Environment;
    let mut env = MountainCar::<T>::new(params);
    env.reset(start)?;
    let mut run = GreedyRun {
        steps: 0,
        success: false,
        total_reward: 0.0,
        actions: Vec::new(),
        usage: vec![0u32; c.rules().len()],
    };
    while run.steps < max_steps {
        // The observation as a device's sensor gives it, in the controller's scalar type.
        let observation: Vec<S> = env.state().iter().map(|&x| S::from_f64(x)).collect();
        let decision = c.decide(&observation)?;
        run.actions.push(decision.action as u16);
        if let Some(rule) = deciding_rule(c, &observation, decision.action)? {
            if let Some(slot) = run.usage.get_mut(rule) {
                *slot += 1;
            }
        }
        let t = env.step(decision.value.to_f64());
        run.steps += 1;
        run.total_reward += t.reward;
        if t.done {
            run.success = t.success;
            break;
        }
    }
    Ok(run)
}

/// The rule that decided `action` at `observation`: the exactly hit rule of the quantized
/// `(s, a)`, else the nearest rule in VE distance (first of equals).
fn deciding_rule<S: ModelScalar>(
    c: &HostController<S>,
    observation: &[S],
    action: usize,
) -> Result<Option<usize>, Error> {
    let Some(space) = c.space() else {
        return Ok(None);
    };
    let mut x = c.quantize(observation)?;
    x[HOST_DIMS - 1] = space.action(action)?;
    let located = space.locate(&x)?;
    Ok(c.rules()
        .exact(&located.index)
        .or_else(|| nearest(c, &located.ve)))
}

fn nearest<S: ModelScalar>(c: &HostController<S>, query: &[S; HOST_DIMS]) -> Option<usize> {
    let mut best: Option<(f64, usize)> = None;
    for (r, ve) in c.rules().ve_rows().enumerate() {
        let d: f64 = ve
            .iter()
            .zip(query)
            .map(|(&a, &b)| (a.to_f64() - b.to_f64()).powi(2))
            .sum();
        if best.is_none_or(|(m, _)| d < m) {
            best = Some((d, r));
        }
    }
    best.map(|(_, r)| r)
}

impl LoadedModel {
    /// Runs one greedy mountain-car episode from the raw state `start` with the given `sin`/`cos`.
    ///
    /// # Errors
    /// [`HostError::Core`] if a decision fails (e.g. a state outside a universe).
    pub fn run(
        &self,
        params: MountainCarParams,
        trig: TrigSource,
        start: &[f64],
        max_steps: u32,
    ) -> Result<GreedyRun, HostError> {
        let r = with_controller!(&self.controller, c => match trig {
            TrigSource::Std => run_with::<_, StdTrig>(c, params, start, max_steps),
            TrigSource::Libm => run_with::<_, LibmTrig>(c, params, start, max_steps),
        });
        r.map_err(|e| HostError::core(format!("running the model from {start:?}"), e))
    }

    /// The greedy action index at a raw observation (quantized as in training).
    ///
    /// # Errors
    /// [`HostError::Core`] if the decision fails (e.g. a non-finite observation).
    pub fn decide(&self, observation: &[f64]) -> Result<usize, HostError> {
        with_controller!(&self.controller, c => c.decide_f64(observation).map(|d| d.action))
            .map_err(|e| HostError::core(format!("deciding at {observation:?}"), e))
    }

    /// The rules, converted to `f64`.
    pub fn rules(&self) -> Vec<RuleRow> {
        with_controller!(&self.controller, c => c
            .rules()
            .iter()
            .map(|r| RuleRow {
                antecedents: r.antecedents.iter().map(|a| a.to_f64()).collect(),
                q: r.q.to_f64(),
                provenance: r.provenance,
            })
            .collect())
    }

    /// The observation grids, one per state dimension.
    pub fn grids(&self) -> Vec<(Vec<f64>, f64)> {
        with_controller!(&self.controller, c => c.grids().iter().map(|g| (g.values().to_vec(), g.step())).collect())
    }

    /// The action values.
    pub fn actions(&self) -> Vec<f64> {
        with_controller!(&self.controller, c => c.space().map(|s| s.actions().iter().map(|a| a.to_f64()).collect()).unwrap_or_default())
    }

    /// Per antecedent: universe points, smallest and largest point, and the VE's extent.
    pub fn universes(&self) -> Vec<(usize, f64, f64, f64)> {
        with_controller!(&self.controller, c => c
            .space()
            .map(|s| {
                s.universes()
                    .iter()
                    .map(|u| (u.len(), u.min().to_f64(), u.max().to_f64(), u.ve().last().map_or(0.0, |v| v.to_f64())))
                    .collect()
            })
            .unwrap_or_default())
    }

    /// `Q(s, a)` of every action at the (unquantized) state `state`, as `f64`.
    ///
    /// # Errors
    /// [`HostError::Core`] for a state outside the universes.
    pub fn action_values(&self, state: &[f64]) -> Result<Vec<f64>, HostError> {
        fn values<S: ModelScalar>(
            c: &HostController<S>,
            state: &[f64],
        ) -> Result<Vec<f64>, friq_core::Error> {
            let s: Vec<S> = state.iter().map(|&x| S::from_f64(x)).collect();
            let n = c.space().map_or(0, |sp| sp.actions().len());
            let mut out = vec![S::ZERO; n];
            c.action_values(&s, &mut out)?;
            Ok(out.iter().map(|v| v.to_f64()).collect())
        }
        with_controller!(&self.controller, c => values(c, state))
            .map_err(|e| HostError::core(format!("evaluating the model at {state:?}"), e))
    }
}
