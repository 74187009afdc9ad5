//! The golden example of `FORMAT.md` that the model tests encode: one state `x` on three grid
//! points, actions ±1, Shepard power 2, an external plant. Each test picks its own rules.

use friq_core::model::crc32;
use friq_core::model::{DimSpec, ModelSpec, PlantSpec, QuantizerSpec, Recorded};
use friq_core::prelude::*;

static FLAT: [ScalingPoint<f64>; 1] = [ScalingPoint {
    point: 0.0,
    left: 1.0,
    right: 1.0,
}];

static DIMS: [DimSpec<'static>; 2] = [
    DimSpec {
        name: "x",
        universe_points: 5,
        universe_step: 0.5,
        scaling: &FLAT,
        grid: &[-1.0, 0.0, 1.0],
        grid_step: 1.0,
        terms: &["NEG", "ZERO", "POS"],
    },
    DimSpec {
        name: "a",
        universe_points: 3,
        universe_step: 1.0,
        scaling: &FLAT,
        grid: &[],
        grid_step: 1.0,
        terms: &[],
    },
];

/// The example's dimensions, actions and record.
pub fn spec() -> ModelSpec<'static> {
    ModelSpec {
        quantizer: QuantizerSpec::Grid,
        recorded: Recorded::new(PlantSpec::External, &[0.0], 100),
        shepard: Shepard {
            power: 2,
            mode: PowerMode::Multiplied,
        },
        dims: &DIMS,
        actions: &[-1.0, 1.0],
    }
}

/// The rule `x, a → q`.
pub fn rule(x: f64, a: f64, q: f64, provenance: Provenance) -> Rule<f64, 2> {
    Rule {
        antecedents: [x, a],
        q,
        provenance,
    }
}

/// Rewrites the CRC after a deliberate edit, so that the check after it is reached.
pub fn recrc(bytes: &mut [u8]) {
    let n = bytes.len() - 4;
    let c = crc32(&bytes[..n]);
    bytes[n..].copy_from_slice(&c.to_le_bytes());
}
