//! The versioned `.friq` model file and the fixed-capacity [`Controller`] that runs it.
//!
//! A model file carries everything a device needs to make the decisions the trained rule base
//! makes: the scalar kind the controller computes in, the universes and their scaling points
//! (from which the device rebuilds the vague environments), the observation grids (so that
//! observations are quantized exactly as in training), the action values, the Shepard power,
//! optional names and linguistic terms, and the rules with their provenance. `FORMAT.md` in this
//! crate specifies it byte by byte:
//!
//! ```text
//! "FRIQ" | version u16 LE | kind, bits, frac | total length u32 LE | postcard payload | CRC-32 LE
//! ```
//!
//! The CRC covers every byte before it, the fixed header included, and the length field makes a
//! truncated file a [`ModelError::Truncated`] rather than a checksum error. Decoding reads the
//! slice in place, one postcard item at a time, straight into a caller-provided [`Controller`]:
//! no allocation, and the universes, grids and actions are written where they stay; the one
//! buffer on the stack holds a universe's scaling points (three scalars per point of the
//! universe capacity).
//!
//! A decision ([`Controller::decide`]) is what a device runs and nothing else: quantize the
//! observation, locate it in the universes, FIVE's action values, argmax. Load and decide fail
//! with the one [`Error`](crate::Error) (a file's own faults as [`Error::Model`](crate::Error)).
//!
//! | file | holds |
//! |---|---|
//! | `wire.rs` | magic, version, kind bytes, CRC-32, [`frame`], [`ModelScalar`] |
//! | `error.rs` | [`ModelError`], [`KindName`] |
//! | `encode.rs` | [`encode`], [`ModelSpec`], [`DimSpec`] |
//! | `decode.rs` | the decoder, one function per section; [`ModelInfo`], [`Text`] |
//! | `quantize.rs` | quantization of observations in the controller's scalar type |
//! | `controller.rs` | [`Controller`], [`Decision`] |
//!
//! ```
//! use friq_core::model::{encode, Controller, DimSpec, ModelSpec, PlantSpec, QuantizerSpec, Recorded};
//! use friq_core::prelude::*;
//!
//! # fn main() -> Result<(), friq_core::Error> {
//! let flat = [ScalingPoint { point: 0.0, left: 1.0, right: 1.0 }];
//! let dims = [
//!     DimSpec { name: "x", universe_points: 5, universe_step: 0.5, scaling: &flat,
//!               grid: &[-1.0, 0.0, 1.0], grid_step: 1.0, terms: &["NEG", "ZERO", "POS"] },
//!     DimSpec { name: "a", universe_points: 3, universe_step: 1.0, scaling: &flat,
//!               grid: &[], grid_step: 1.0, terms: &[] },
//! ];
//! let spec = ModelSpec { shepard: Shepard { power: 2, mode: PowerMode::Multiplied },
//!                        dims: &dims, actions: &[-1.0, 1.0], quantizer: QuantizerSpec::Grid,
//!                        recorded: Recorded::new(PlantSpec::External, &[0.0], 100) };
//! let rules = [
//!     Rule { antecedents: [-1.0, -1.0], q: 1.0, provenance: Provenance::Corner },
//!     Rule { antecedents: [-1.0, 1.0], q: 0.0, provenance: Provenance::Corner },
//!     Rule { antecedents: [1.0, -1.0], q: 0.0, provenance: Provenance::Corner },
//!     Rule { antecedents: [1.0, 1.0], q: 2.0, provenance: Provenance::Learned },
//! ];
//! let mut file = [0u8; 256];
//! let len = encode::<f32, 2>(&spec, &rules, &mut file)?;
//!
//! let mut controller: Controller<f32, 2, 8, 8> = Controller::new();
//! let info = controller.load(&file[..len])?;
//! assert_eq!(info.rules, 4);
//! // Observation 0.8 is quantized to the grid point 1.0, where action 1 (+1) is best.
//! let decision = controller.decide(&[0.8])?;
//! assert_eq!((decision.action, decision.value, decision.q), (1, 1.0, 2.0));
//! # Ok(())
//! # }
//! ```

mod checks;
mod controller;
mod decode;
mod encode;
pub(crate) mod error;
mod quantize;
mod reader;
mod record;
mod stream;
mod wire;

pub use controller::{Controller, Decision};
pub use decode::{Item, ModelInfo, Text};
pub use encode::{encode, DimSpec, ModelSpec};
pub use error::{KindName, ModelError};
pub use record::{PlantSpec, QuantizerSpec, Recorded};
pub use wire::{
    crc32, frame, kind_bytes, kind_from_bytes, Frame, ModelScalar, FIXED_HEADER, MAGIC,
    OLDEST_VERSION, TRAILER, VERSION,
};
