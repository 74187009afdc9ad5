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
//! ```
//! use friq_core::model::{encode, Controller, DimSpec, ModelSpec};
//! use friq_core::prelude::*;
//!
//! # fn main() -> Result<(), friq_core::model::ModelError> {
//! let flat = [ScalingPoint { point: 0.0, left: 1.0, right: 1.0 }];
//! let dims = [
//!     DimSpec { name: "x", universe_points: 5, universe_step: 0.5, scaling: &flat,
//!               grid: &[-1.0, 0.0, 1.0], grid_step: 1.0, terms: &["NEG", "ZERO", "POS"] },
//!     DimSpec { name: "a", universe_points: 3, universe_step: 1.0, scaling: &flat,
//!               grid: &[], grid_step: 1.0, terms: &[] },
//! ];
//! let spec = ModelSpec { shepard: Shepard { power: 2, mode: PowerMode::Multiplied },
//!                        dims: &dims, actions: &[-1.0, 1.0] };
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
//! assert_eq!(controller.best_action(&[0.8]).map(|g| g.action), Ok(1));
//! # Ok(())
//! # }
//! ```

mod controller;
mod decode;
mod encode;
mod error;
mod wire;

pub use controller::{Controller, EpisodeOutcome};
pub use decode::{ModelInfo, Text};
pub use encode::{encode, DimSpec, ModelSpec};
pub use error::ModelError;
pub use wire::{
    crc32, frame, kind_bytes, kind_from_bytes, Frame, KindName, ModelScalar, FIXED_HEADER, MAGIC,
    TRAILER, VERSION,
};
