//! Deployment on the host side: export a trained rule base as a `.friq` model file, read rules
//! TSV files back (`tsv.rs`), load model files of any scalar kind and state count (`loaded.rs`),
//! rebuild a model's training space (`view.rs`), run models greedily (`greedy.rs`), tally
//! each rule's part in the decisions (`usage.rs`) and write a loaded model again with other rules
//! (`rewrite.rs`).
//!
//! Training is always `f64`; the scalar type only chooses what the exported controller computes
//! in. The plant stays `f64` everywhere.

mod export;
mod greedy;
mod loaded;
mod rewrite;
mod tsv;
mod usage;
mod view;

pub use export::{export, export_loaded, exportable, plant_spec};
pub use greedy::{action_checksum, plant, GreedyRun};
pub use loaded::{
    load, universe_in, AnyController, DimFile, Dims, HostController, LoadedModel, HOST_MAX_STATES,
    MODEL_POINT_CAPACITY, MODEL_RULE_CAPACITY,
};
pub(crate) use loaded::{with_controller, with_dims_of};
pub use rewrite::rewrite;
pub use tsv::parse_rules;
pub use usage::{Usage, WEIGHT_LABELS};
pub use view::{training_view, TrainingView};

use crate::error::HostError;
use friq_core::fixed_point::{Fx16, Fx32};
use friq_core::Error;
use friq_core::{Scalar, ScalarKind};

/// Re-exported: the export writes the scaling points exactly as [`crate::setup::space`] builds
/// them.
pub use crate::setup::{action_scaling, state_scaling};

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
