//! A model file loaded on the host: a controller of any scalar type and any state count the
//! host supports, with what the file says about each dimension (names, terms, universes,
//! scaling points, grids).

use super::{model_error, ScalarType};
use crate::error::HostError;
use crate::train::RuleRow;
use friq_core::fixed_point::{Fx16, Fx32};
use friq_core::model::{frame, Controller, Item, ModelError, ModelInfo, ModelScalar};
use friq_core::universe::{ScalingPoint, Universe};
use friq_core::{Scalar, ScalarKind};

/// Rules a host-side controller holds. A controller is built on the stack before it is boxed
/// (no `unsafe` to build it in place), so this stays well below the training capacity. Larger
/// models are refused with `Error::Model(ModelError::TooManyRules { .. })`.
pub const MODEL_RULE_CAPACITY: usize = 4096;

/// Quantization levels per dimension, actions and scaling points of a host-side controller.
pub const MODEL_POINT_CAPACITY: usize = 256;

/// Most state dimensions of a model the host loads (the controllers are compiled for 1 to 6).
pub const HOST_MAX_STATES: usize = 6;

/// A controller as the host holds it, with `D` antecedents.
pub type HostController<S, const D: usize = 3> =
    Controller<S, D, MODEL_RULE_CAPACITY, MODEL_POINT_CAPACITY>;

/// A host controller of one scalar type, for any supported number of antecedents.
pub enum Dims<S> {
    /// One state dimension.
    D2(Box<HostController<S, 2>>),
    /// Two.
    D3(Box<HostController<S, 3>>),
    /// Three.
    D4(Box<HostController<S, 4>>),
    /// Four.
    D5(Box<HostController<S, 5>>),
    /// Five.
    D6(Box<HostController<S, 6>>),
    /// Six.
    D7(Box<HostController<S, 7>>),
}

/// A loaded controller of any scalar type and state count the host supports.
pub enum AnyController {
    /// `f64`.
    F64(Dims<f64>),
    /// `f32`.
    F32(Dims<f32>),
    /// I16F16.
    I16f16(Dims<Fx16>),
    /// I32F32.
    I32f32(Dims<Fx32>),
}

/// `$body` with `$c` bound to the typed controller of a [`Dims`].
macro_rules! with_dims_of {
    ($dims:expr, $c:ident => $body:expr) => {
        match $dims {
            $crate::deploy::Dims::D2($c) => $body,
            $crate::deploy::Dims::D3($c) => $body,
            $crate::deploy::Dims::D4($c) => $body,
            $crate::deploy::Dims::D5($c) => $body,
            $crate::deploy::Dims::D6($c) => $body,
            $crate::deploy::Dims::D7($c) => $body,
        }
    };
}

/// `$body` with `$c` bound to the typed controller of an [`AnyController`].
macro_rules! with_controller {
    ($any:expr, $c:ident => $body:expr) => {
        match $any {
            $crate::deploy::AnyController::F64(d) => $crate::deploy::with_dims_of!(d, $c => $body),
            $crate::deploy::AnyController::F32(d) => $crate::deploy::with_dims_of!(d, $c => $body),
            $crate::deploy::AnyController::I16f16(d) => $crate::deploy::with_dims_of!(d, $c => $body),
            $crate::deploy::AnyController::I32f32(d) => $crate::deploy::with_dims_of!(d, $c => $body),
        }
    };
}
pub(crate) use {with_controller, with_dims_of};

/// What the file says about one dimension, besides the controller's parts.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DimFile {
    /// Name (may be empty).
    pub name: String,
    /// Linguistic terms (per grid point; per action for the action), possibly empty.
    pub terms: Vec<String>,
    /// Universe points.
    pub universe_points: u16,
    /// Universe step (in the model's scalar type, as `f64`).
    pub universe_step: f64,
    /// Scaling points (in the model's scalar type, as `f64`).
    pub scaling: Vec<ScalingPoint<f64>>,
    /// Observation grid (states only) and its step.
    pub grid: Vec<f64>,
    /// Grid step.
    pub grid_step: f64,
    /// The universe as generated in the scalar type: smallest and largest point, VE extent.
    pub universe_range: (f64, f64, f64),
}

/// A model file loaded on the host.
pub struct LoadedModel {
    /// What the loader found.
    pub info: ModelInfo,
    /// The CRC-32 trailer.
    pub crc: u32,
    /// Scalar type.
    pub scalar: ScalarType,
    /// The dimensions as the file describes them, the action last.
    pub dims: Vec<DimFile>,
    /// The controller.
    pub controller: AnyController,
}

/// Records the file's items into `dims`.
fn record(dims: &mut Vec<DimFile>, item: Item<'_>) {
    if let Item::Name { name, .. } = item {
        dims.push(DimFile {
            name: name.to_string(),
            ..DimFile::default()
        });
        return;
    }
    let Some(d) = dims.last_mut() else { return };
    match item {
        Item::Name { .. } => {}
        Item::Term { term, .. } => d.terms.push(term.to_string()),
        Item::Universe { points, step, .. } => {
            d.universe_points = points;
            d.universe_step = step;
        }
        Item::Scaling { point, .. } => d.scaling.push(point),
        Item::GridPoint { value, .. } => d.grid.push(value),
        Item::GridStep { step, .. } => d.grid_step = step,
    }
}

/// The universe of `d` generated in `S` (as the training space of that type holds it).
pub fn universe_in<S: Scalar, const P: usize>(
    d: &DimFile,
    k: usize,
) -> friq_core::Result<Universe<S, P>> {
    let scaling: Vec<ScalingPoint<S>> = d
        .scaling
        .iter()
        .map(|p| ScalingPoint {
            point: S::from_f64(p.point),
            left: S::from_f64(p.left),
            right: S::from_f64(p.right),
        })
        .collect();
    Universe::generate(
        usize::from(d.universe_points),
        S::from_f64(d.universe_step),
        &scaling,
        k as u8,
    )
}

fn load_typed<S: ModelScalar, const D: usize>(
    bytes: &[u8],
    origin: &str,
    dims: &mut Vec<DimFile>,
) -> Result<(Box<HostController<S, D>>, ModelInfo), HostError> {
    let mut c: Box<HostController<S, D>> = Box::default();
    let info = c
        .load_with(bytes, &mut |item| record(dims, item))
        .map_err(|e| model_error(origin, e))?;
    for (k, d) in dims.iter_mut().enumerate() {
        let u = universe_in::<S, { crate::UNIVERSE_CAPACITY }>(d, k)
            .map_err(|e| model_error(origin, e))?;
        d.universe_range = (
            u.min().to_f64(),
            u.max().to_f64(),
            u.ve().last().map_or(0.0, |v| v.to_f64()),
        );
    }
    Ok((c, info))
}

fn load_dims<S: ModelScalar>(
    bytes: &[u8],
    origin: &str,
    states: u8,
    dims: &mut Vec<DimFile>,
) -> Result<(Dims<S>, ModelInfo), HostError> {
    Ok(match states {
        1 => load_typed::<S, 2>(bytes, origin, dims).map(|(c, i)| (Dims::D2(c), i))?,
        2 => load_typed::<S, 3>(bytes, origin, dims).map(|(c, i)| (Dims::D3(c), i))?,
        3 => load_typed::<S, 4>(bytes, origin, dims).map(|(c, i)| (Dims::D4(c), i))?,
        4 => load_typed::<S, 5>(bytes, origin, dims).map(|(c, i)| (Dims::D5(c), i))?,
        5 => load_typed::<S, 6>(bytes, origin, dims).map(|(c, i)| (Dims::D6(c), i))?,
        6 => load_typed::<S, 7>(bytes, origin, dims).map(|(c, i)| (Dims::D7(c), i))?,
        n => {
            return Err(model_error(
                origin,
                ModelError::WrongDimensions {
                    file: n,
                    target: HOST_MAX_STATES as u8,
                },
            ))
        }
    })
}

/// Loads a model file of any supported scalar kind and state count.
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
    // The state count is the payload's first byte (a one-byte varint below 128).
    let states = bytes
        .get(friq_core::model::FIXED_HEADER)
        .copied()
        .unwrap_or(0);
    let mut dims = Vec::new();
    let (controller, info) = match scalar {
        ScalarType::F64 => load_dims::<f64>(bytes, origin, states, &mut dims)
            .map(|(c, i)| (AnyController::F64(c), i))?,
        ScalarType::F32 => load_dims::<f32>(bytes, origin, states, &mut dims)
            .map(|(c, i)| (AnyController::F32(c), i))?,
        ScalarType::I16f16 => load_dims::<Fx16>(bytes, origin, states, &mut dims)
            .map(|(c, i)| (AnyController::I16f16(c), i))?,
        ScalarType::I32f32 => load_dims::<Fx32>(bytes, origin, states, &mut dims)
            .map(|(c, i)| (AnyController::I32f32(c), i))?,
    };
    Ok(LoadedModel {
        info,
        crc: f.crc,
        scalar,
        dims,
        controller,
    })
}

impl LoadedModel {
    /// The type alias of the smallest controller that loads this model on a device, e.g.
    /// `type Ctl = friq_core::model::Controller<f32, 3, 128, 10>;`.
    pub fn controller_alias(&self) -> String {
        let [d, n, p] = self.info.capacities();
        format!(
            "type Ctl = friq_core::model::Controller<{}, {d}, {n}, {p}>;",
            self.scalar.rust_type()
        )
    }

    /// Dimension names, the action last.
    pub fn names(&self) -> Vec<String> {
        self.dims.iter().map(|d| d.name.clone()).collect()
    }

    /// Terms per dimension, the action last.
    pub fn terms(&self) -> Vec<Vec<String>> {
        self.dims.iter().map(|d| d.terms.clone()).collect()
    }

    /// The greedy action index at a raw observation (quantized as in training).
    ///
    /// # Errors
    /// [`HostError::Core`] if the decision fails (e.g. a non-finite observation).
    pub fn decide(&self, observation: &[f64]) -> Result<usize, HostError> {
        with_controller!(&self.controller, c => c.decide_f64(observation).map(|d| d.action))
            .map_err(|e| HostError::core(format!("deciding at {observation:?}"), e))
    }

    /// The greedy action index at a raw observation converted to the controller's scalar type
    /// first, as a device's sensor hands it over (and as [`LoadedModel::run`] decides).
    ///
    /// # Errors
    /// As [`LoadedModel::decide`].
    pub fn decide_in_scalar(&self, observation: &[f64]) -> Result<usize, HostError> {
        fn typed<S: ModelScalar, const D: usize>(
            c: &HostController<S, D>,
            observation: &[f64],
        ) -> friq_core::Result<usize> {
            let s: Vec<S> = observation.iter().map(|&x| S::from_f64(x)).collect();
            c.decide(&s).map(|d| d.action)
        }
        with_controller!(&self.controller, c => typed(c, observation))
            .map_err(|e| HostError::core(format!("deciding at {observation:?}"), e))
    }

    /// `x` converted to the controller's scalar type and back.
    pub fn scalar_round_trip(&self, x: f64) -> f64 {
        match self.scalar {
            ScalarType::F64 => x,
            ScalarType::F32 => f32::from_f64(x).to_f64(),
            ScalarType::I16f16 => Fx16::from_f64(x).to_f64(),
            ScalarType::I32f32 => Fx32::from_f64(x).to_f64(),
        }
    }

    /// The rules, converted to `f64`.
    pub fn rules(&self) -> Vec<RuleRow> {
        with_controller!(&self.controller, c => c
            .rules()
            .iter()
            .enumerate()
            .map(|(i, r)| RuleRow {
                antecedents: r.antecedents.iter().map(|a| a.to_f64()).collect(),
                dont_care: c.rules().dont_care(i),
                q: r.q.to_f64(),
                provenance: r.provenance,
            })
            .collect())
    }

    /// The observation grids, one per state dimension.
    pub fn grids(&self) -> Vec<(Vec<f64>, f64)> {
        let states = usize::from(self.info.states);
        self.dims
            .iter()
            .take(states)
            .map(|d| (d.grid.clone(), d.grid_step))
            .collect()
    }

    /// The action values.
    pub fn actions(&self) -> Vec<f64> {
        with_controller!(&self.controller, c => c.actions().iter().map(|a| a.to_f64()).collect())
    }

    /// Per antecedent: universe points, smallest and largest point, and the VE's extent.
    pub fn universes(&self) -> Vec<(usize, f64, f64, f64)> {
        self.dims
            .iter()
            .map(|d| {
                let (min, max, ve) = d.universe_range;
                (usize::from(d.universe_points), min, max, ve)
            })
            .collect()
    }

    /// The quantization levels of each state dimension, as `f64`.
    pub fn levels(&self) -> Vec<Vec<f64>> {
        let states = usize::from(self.info.states);
        with_controller!(&self.controller, c => (0..states)
            .map(|k| c.levels(k).iter().map(|v| v.to_f64()).collect())
            .collect())
    }
}
