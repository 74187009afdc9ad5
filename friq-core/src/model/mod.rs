//! The versioned `.friq` model file and the fixed-capacity [`Controller`] that runs it.
//!
//! A model file carries everything a device needs to make the decisions the trained rule base
//! makes, and a host to run the episode it was trained for: the scalar kind the controller
//! computes in, the plant and its constants (or "external"), the quantizer, the default start and
//! step limit ([`Recorded`]), the universes and their scaling points, the observation grids, the
//! action values, the Shepard power, optional names and linguistic terms, and the rules with their
//! provenance. `FORMAT.md` in this crate specifies it byte by byte:
//!
//! ```text
//! "FRIQ" | version u16 LE | kind, bits, frac | total length u32 LE | postcard payload | CRC-32 LE
//! ```
//!
//! The CRC covers every byte before it, the fixed header included, and the length field makes a
//! truncated file a [`ModelError::Truncated`] rather than a checksum error. Decoding reads the
//! slice in place, one postcard item at a time, straight into a caller-provided [`Controller`]:
//! no allocation. The controller is sized to the model, not to its universes: the load streams
//! each universe (its points and VE values computed one by one with [`Universe`]'s arithmetic)
//! and keeps per state dimension the quantization levels with their universe indices and VE
//! values, the actions with theirs, and the rules; the stack holds each dimension's scaling points
//! during the load.
//!
//! [`Universe`]: crate::universe::Universe
//!
//! A decision ([`Controller::decide`]) is what a device runs and nothing else: quantize the
//! observation to its level (with the universe index and VE value located at load), FIVE's action
//! values at that located query, argmax. Load and decide fail
//! with the one [`Error`](crate::Error) (a file's own faults as [`Error::Model`](crate::Error)).
//!
//! | file | holds |
//! |---|---|
//! | `wire.rs` | magic, version, kind bytes, CRC-32, [`frame`], [`ModelScalar`] |
//! | `error.rs` | [`ModelError`], [`KindName`] |
//! | `encode.rs` | [`encode`], [`ModelSpec`], [`DimSpec`] |
//! | `record.rs` | what version 2 records: [`PlantSpec`], [`QuantizerSpec`], [`Recorded`] |
//! | `reader.rs` | the payload cursor, the header and the record sections |
//! | `decode.rs` | the decoder, one function per section; [`ModelInfo`], [`Item`] |
//! | `stream.rs` | a universe streamed from its parameters, its checks, indices and VE values |
//! | `quantize.rs` | quantization as a step function per dimension, in `f64` and in `S` |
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
pub use encode::{encode, encode_dont_care, DimSpec, ModelSpec};
pub use error::{KindName, ModelError};
pub use record::{PlantSpec, QuantizerSpec, Recorded};
pub use wire::{
    crc32, frame, kind_bytes, kind_from_bytes, Frame, ModelScalar, DONT_CARE_VERSION, FIXED_HEADER,
    MAGIC, NEWEST_VERSION, OLDEST_VERSION, TRAILER, VERSION,
};
