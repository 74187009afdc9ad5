//! The `.friq` model format: golden bytes, round trips and every typed error.

use friq_core::model::{crc32, encode, frame, Controller, DimSpec, ModelError, ModelSpec, Text};
use friq_core::prelude::*;
use friq_core::ScalarKind;

const GOLDEN: &[u8] = include_bytes!("../../fixtures/models/golden-small.friq");

fn small(buf: &mut [u8]) -> usize {
    let flat = [ScalingPoint {
        point: 0.0,
        left: 1.0,
        right: 1.0,
    }];
    let dims = [
        DimSpec {
            name: "x",
            universe_points: 5,
            universe_step: 0.5,
            scaling: &flat,
            grid: &[-1.0, 0.0, 1.0],
            grid_step: 1.0,
            terms: &["NEG", "ZERO", "POS"],
        },
        DimSpec {
            name: "a",
            universe_points: 3,
            universe_step: 1.0,
            scaling: &flat,
            grid: &[],
            grid_step: 1.0,
            terms: &[],
        },
    ];
    let spec = ModelSpec {
        shepard: Shepard {
            power: 2,
            mode: PowerMode::Multiplied,
        },
        dims: &dims,
        actions: &[-1.0, 1.0],
    };
    let rule = |x: f64, a: f64, q: f64, provenance| Rule {
        antecedents: [x, a],
        q,
        provenance,
    };
    let rules = [
        rule(-1.0, -1.0, 1.0, Provenance::Corner),
        rule(-1.0, 1.0, 0.0, Provenance::Corner),
        rule(1.0, -1.0, -0.5, Provenance::Expert(2)),
        rule(1.0, 1.0, 2.0, Provenance::Learned),
    ];
    encode::<f32, 2>(&spec, &rules, buf).unwrap()
}

fn small_vec() -> Vec<u8> {
    let mut buf = [0u8; 512];
    let n = small(&mut buf);
    buf[..n].to_vec()
}

/// Rewrites the CRC after a deliberate edit, so that the check after it is reached.
fn recrc(bytes: &mut [u8]) {
    let n = bytes.len() - 4;
    let c = crc32(&bytes[..n]);
    bytes[n..].copy_from_slice(&c.to_le_bytes());
}

#[test]
fn golden_bytes_are_stable() {
    let bytes = small_vec();
    if std::env::var_os("FRIQ_BLESS").is_some() {
        std::fs::write(
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../fixtures/models/golden-small.friq"
            ),
            &bytes,
        )
        .unwrap();
    }
    assert_eq!(
        bytes, GOLDEN,
        "the model format changed; update FORMAT.md and bump VERSION"
    );
}

#[test]
fn golden_file_loads_with_names_and_terms() {
    let mut c: Controller<f32, 2, 8, 8> = Controller::new();
    let mut texts = Vec::new();
    let info = c.load_with(GOLDEN, &mut |t| texts.push(t)).unwrap();
    assert_eq!(info.rules, 4);
    assert_eq!(info.states, 1);
    assert_eq!(info.actions, 2);
    assert_eq!(info.bytes as usize, GOLDEN.len());
    assert_eq!(info.header_bytes + info.rule_bytes + 4, info.bytes);
    assert_eq!(texts[0], Text::Name { dim: 0, name: "x" });
    assert_eq!(
        texts[3],
        Text::Term {
            dim: 0,
            index: 2,
            term: "POS"
        }
    );
    assert_eq!(texts[4], Text::Name { dim: 1, name: "a" });
    assert_eq!(c.rules().rule(2).unwrap().provenance, Provenance::Expert(2));
    assert_eq!(c.rules().rule(2).unwrap().q, -0.5);
    // 0.8 quantizes to 1.0: exact hits, q(+1) = 2 > q(-1) = -0.5.
    let g = c.best_action(&[0.8]).unwrap();
    assert_eq!((g.action, g.value), (1, 2.0));
    // -0.7 quantizes to -1.0: action -1 (q = 1).
    assert_eq!(c.best_action(&[-0.7]).unwrap().action, 0);
    // Unquantized 0.0 interpolates between the corners.
    let g = c.best_action_state(&[0.0]).unwrap();
    assert!(g.value > 0.0 && g.value < 2.0);
}

#[test]
fn every_single_bit_flip_is_rejected() {
    let bytes = small_vec();
    for i in 0..bytes.len() {
        for bit in 0..8 {
            let mut b = bytes.clone();
            b[i] ^= 1 << bit;
            let mut c: Controller<f32, 2, 8, 8> = Controller::new();
            assert!(
                c.load(&b).is_err(),
                "flipping bit {bit} of byte {i} gave a valid model"
            );
            assert!(!c.is_loaded());
        }
    }
}

#[test]
fn typed_errors() {
    let bytes = small_vec();
    let mut c32: Controller<f32, 2, 8, 8> = Controller::new();

    let mut b = bytes.clone();
    b[0] = b'X';
    assert_eq!(c32.load(&b), Err(ModelError::BadMagic { found: *b"XRIQ" }));

    let mut b = bytes.clone();
    b[4] = 2;
    assert_eq!(
        c32.load(&b),
        Err(ModelError::VersionTooNew {
            found: 2,
            supported: 1
        })
    );
    b[4] = 0;
    assert_eq!(
        c32.load(&b),
        Err(ModelError::VersionTooOld {
            found: 0,
            supported: 1
        })
    );

    let n = bytes.len() as u32;
    assert_eq!(
        c32.load(&bytes[..bytes.len() - 1]),
        Err(ModelError::Truncated {
            expected: n,
            found: n - 1
        })
    );
    assert!(matches!(
        c32.load(&bytes[..3]),
        Err(ModelError::Truncated { .. })
    ));
    let mut longer = bytes.clone();
    longer.push(0);
    assert_eq!(
        c32.load(&longer),
        Err(ModelError::TrailingBytes {
            expected: n,
            found: n + 1
        })
    );

    let mut b = bytes.clone();
    let last = b.len() - 5;
    b[last] ^= 0x40;
    assert!(matches!(c32.load(&b), Err(ModelError::BadCrc { .. })));

    let mut c64: Controller<f64, 2, 8, 8> = Controller::new();
    assert_eq!(
        c64.load(&bytes),
        Err(ModelError::WrongScalarKind {
            file: ScalarKind::F32,
            target: ScalarKind::F64
        })
    );
    let mut b = bytes.clone();
    b[6] = 9;
    recrc(&mut b);
    assert!(matches!(
        c32.load(&b),
        Err(ModelError::UnknownScalarKind { code: 9, .. })
    ));

    let mut small_cap: Controller<f32, 2, 2, 8> = Controller::new();
    assert_eq!(
        small_cap.load(&bytes),
        Err(ModelError::TooManyRules {
            count: 4,
            capacity: 2
        })
    );
    let mut tiny_universe: Controller<f32, 2, 8, 4> = Controller::new();
    assert!(matches!(
        tiny_universe.load(&bytes),
        Err(ModelError::TooManyPoints {
            dim: 0,
            what: "universe points",
            count: 5,
            capacity: 4
        })
    ));
    let mut three: Controller<f32, 3, 8, 8> = Controller::new();
    assert_eq!(
        three.load(&bytes),
        Err(ModelError::WrongDimensions { file: 1, target: 2 })
    );

    let f = frame(&bytes).unwrap();
    assert_eq!((f.version, f.kind, f.len), (1, ScalarKind::F32, n));
    // A failed load leaves the controller empty, never half-loaded.
    c32.load(&bytes).unwrap();
    assert!(c32.load(&bytes[..10]).is_err());
    assert_eq!(
        c32.best_action(&[0.0]),
        Err(friq_core::Error::EmptyRuleBase)
    );
}

#[test]
fn values_outside_the_scalar_range_are_refused() {
    let dims = [
        DimSpec {
            name: "x",
            universe_points: 5,
            universe_step: 0.5,
            scaling: &[],
            grid: &[-1.0, 1.0],
            grid_step: 2.0,
            terms: &["only one"],
        },
        DimSpec {
            name: "a",
            universe_points: 3,
            universe_step: 1.0,
            scaling: &[],
            grid: &[],
            grid_step: 1.0,
            terms: &[],
        },
    ];
    let spec = ModelSpec {
        shepard: Shepard {
            power: 2,
            mode: PowerMode::Multiplied,
        },
        dims: &dims,
        actions: &[-1.0, 1.0],
    };
    let mut buf = [0u8; 512];
    assert!(matches!(
        encode::<f32, 2>(&spec, &[], &mut buf),
        Err(ModelError::InvalidSpec { dim: 0, .. })
    ));
    let mut dims2 = dims;
    dims2[0].terms = &[];
    let spec = ModelSpec {
        dims: &dims2,
        ..spec
    };
    let huge = [Rule {
        antecedents: [1.0, 1.0],
        q: 1e300,
        provenance: Provenance::Learned,
    }];
    assert_eq!(
        encode::<f32, 2>(&spec, &huge, &mut buf),
        Err(ModelError::ValueOutOfRange {
            what: "consequent of rule",
            index: 0,
            value: 1e300
        })
    );
    assert_eq!(
        encode::<f32, 2>(&spec, &huge[..0], &mut buf[..20]),
        Err(ModelError::BufferTooSmall { capacity: 20 })
    );
}
