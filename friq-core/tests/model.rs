//! The `.friq` model format: golden bytes, round trips and every typed error.

use friq_core::model::{
    crc32, encode, frame, Controller, DimSpec, ModelError, ModelScalar, ModelSpec, Text,
};
use friq_core::prelude::*;
use friq_core::{Error, ScalarKind};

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
    let d = c.decide(&[0.8]).unwrap();
    assert_eq!((d.action, d.value, d.q), (1, 1.0, 2.0));
    assert_eq!(c.decide_f64(&[0.8]), Ok(d));
    // -0.7 quantizes to -1.0: action -1 (q = 1).
    assert_eq!(c.decide(&[-0.7]).unwrap().action, 0);
    assert_eq!(c.decide(&[-0.7]).unwrap().value, -1.0);
    // Unquantized 0.0 interpolates between the corners.
    let mut q = [0.0; 2];
    c.action_values(&[0.0], &mut q).unwrap();
    assert!(q[1] > 0.0 && q[1] < 2.0);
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
    assert_eq!(
        c32.load(&b),
        Err(Error::Model(ModelError::BadMagic { found: *b"XRIQ" }))
    );

    let mut b = bytes.clone();
    b[4] = 2;
    assert_eq!(
        c32.load(&b),
        Err(Error::Model(ModelError::VersionTooNew {
            found: 2,
            supported: 1
        }))
    );
    b[4] = 0;
    assert_eq!(
        c32.load(&b),
        Err(Error::Model(ModelError::VersionTooOld {
            found: 0,
            supported: 1
        }))
    );

    let n = bytes.len() as u32;
    assert_eq!(
        c32.load(&bytes[..bytes.len() - 1]),
        Err(Error::Model(ModelError::Truncated {
            expected: n,
            found: n - 1
        }))
    );
    assert!(matches!(
        c32.load(&bytes[..3]),
        Err(Error::Model(ModelError::Truncated { .. }))
    ));
    let mut longer = bytes.clone();
    longer.push(0);
    assert_eq!(
        c32.load(&longer),
        Err(Error::Model(ModelError::TrailingBytes {
            expected: n,
            found: n + 1
        }))
    );

    let mut b = bytes.clone();
    let last = b.len() - 5;
    b[last] ^= 0x40;
    assert!(matches!(
        c32.load(&b),
        Err(Error::Model(ModelError::BadCrc { .. }))
    ));

    let mut c64: Controller<f64, 2, 8, 8> = Controller::new();
    assert_eq!(
        c64.load(&bytes),
        Err(Error::Model(ModelError::WrongScalarKind {
            file: ScalarKind::F32,
            target: ScalarKind::F64
        }))
    );
    let mut b = bytes.clone();
    b[6] = 9;
    recrc(&mut b);
    assert!(matches!(
        c32.load(&b),
        Err(Error::Model(ModelError::UnknownScalarKind { code: 9, .. }))
    ));

    let mut small_cap: Controller<f32, 2, 2, 8> = Controller::new();
    assert_eq!(
        small_cap.load(&bytes),
        Err(Error::Model(ModelError::TooManyRules {
            count: 4,
            capacity: 2
        }))
    );
    let mut tiny_universe: Controller<f32, 2, 8, 4> = Controller::new();
    assert!(matches!(
        tiny_universe.load(&bytes),
        Err(Error::Model(ModelError::TooManyPoints {
            dim: 0,
            what: "universe points",
            count: 5,
            capacity: 4
        }))
    ));
    let mut three: Controller<f32, 3, 8, 8> = Controller::new();
    assert_eq!(
        three.load(&bytes),
        Err(Error::Model(ModelError::WrongDimensions {
            file: 1,
            target: 2
        }))
    );

    let f = frame(&bytes).unwrap();
    assert_eq!((f.version, f.kind, f.len), (1, ScalarKind::F32, n));
    // A failed load leaves the controller empty, never half-loaded.
    c32.load(&bytes).unwrap();
    assert!(c32.load(&bytes[..10]).is_err());
    assert_eq!(c32.decide(&[0.0]), Err(Error::EmptyRuleBase));
    assert_eq!(c32.decide_f64(&[0.0]), Err(Error::EmptyRuleBase));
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

/// A fingerprint of everything a load builds: every universe (points, vague environment,
/// resolution), the actions with their indices and VE values, the Shepard weighting, the grids
/// and the rules. FNV-1a over the values' bits.
fn fingerprint<S: ModelScalar, const D: usize, const N: usize, const P: usize>(
    c: &Controller<S, D, N, P>,
) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    };
    if let Some(space) = c.space() {
        for u in space.universes() {
            eat(u.len() as u64);
            u.points().iter().for_each(|p| eat(p.to_f64().to_bits()));
            u.ve().iter().for_each(|v| eat(v.to_f64().to_bits()));
            eat(u.resolution().to_f64().to_bits());
        }
        space
            .actions()
            .iter()
            .for_each(|a| eat(a.to_f64().to_bits()));
        space
            .action_indices()
            .iter()
            .for_each(|&i| eat(u64::from(i)));
        space
            .action_ves()
            .iter()
            .for_each(|v| eat(v.to_f64().to_bits()));
        let shepard = space.shepard();
        eat(u64::from(shepard.power));
        eat(shepard.mode as u64);
    }
    for g in c.grids() {
        eat(g.values().len() as u64);
        g.values().iter().for_each(|v| eat(v.to_bits()));
        eat(g.step().to_bits());
    }
    for r in c.rules().iter() {
        r.antecedents.iter().for_each(|a| eat(a.to_f64().to_bits()));
        eat(r.q.to_f64().to_bits());
        eat(match r.provenance {
            Provenance::Corner => 1 << 32,
            Provenance::Expert(k) => 2 << 32 | u64::from(k),
            Provenance::Learned => 3 << 32,
        });
    }
    h
}

/// What loading `bytes` gives, as one line: the error, or the rule count and the fingerprint.
fn outcome<S: ModelScalar, const D: usize, const N: usize, const P: usize>(
    c: &mut Controller<S, D, N, P>,
    bytes: &[u8],
) -> String {
    match c.load(bytes) {
        Ok(info) => format!("ok rules={} {:016x}", info.rules, fingerprint(c)),
        Err(e) => {
            assert!(!c.is_loaded() && c.rules().is_empty() && c.grids().is_empty());
            // The fixture records the model error itself, and the core's refusals as they are.
            match e {
                Error::Model(m) => format!("{m:?}"),
                e => format!("{e:?}"),
            }
        }
    }
}

/// Every corruption of the first `upto` bytes of `bytes` by the XOR `masks`, its CRC rewritten
/// so that decoding reaches the edited field; each loaded into a fresh controller and into one
/// controller reused across all of them, which must give the same.
fn corruptions<S: ModelScalar, const D: usize, const N: usize, const P: usize>(
    name: &str,
    bytes: &[u8],
    upto: usize,
    masks: &[u8],
    out: &mut String,
) {
    let mut reused: Box<Controller<S, D, N, P>> = Box::default();
    for i in 0..upto.min(bytes.len() - 4) {
        for &mask in masks {
            let mut b = bytes.to_vec();
            b[i] ^= mask;
            recrc(&mut b);
            let fresh = outcome(&mut Box::<Controller<S, D, N, P>>::default(), &b);
            let again = outcome(&mut reused, &b);
            assert_eq!(
                fresh, again,
                "{name}: byte {i} ^ {mask:#04x}, reused controller"
            );
            out.push_str(&format!("{name} {i} ^{mask:02x} {fresh}\n"));
        }
        // Interleave a valid load, so that the reused controller goes from a full model to
        // whatever the next corruption builds.
        assert!(reused.load(bytes).is_ok());
    }
}

#[test]
fn every_corruption_of_a_header_decodes_as_recorded() {
    let mut got = String::new();
    corruptions::<f32, 2, 8, 8>("small", GOLDEN, GOLDEN.len(), &[0x01, 0x80, 0xff], &mut got);
    let reference = include_bytes!("../../fixtures/models/reference-f32.friq");
    let mut c: Box<Controller<f32, 3, 128, 64>> = Box::default();
    let header = c.load(reference).unwrap().header_bytes as usize;
    corruptions::<f32, 3, 128, 64>("reference-f32", reference, header, &[0x01, 0x80], &mut got);
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../fixtures/models/corruption-outcomes.txt"
    );
    if std::env::var_os("FRIQ_BLESS").is_some() {
        std::fs::write(path, &got).unwrap();
    }
    let want = std::fs::read_to_string(path).unwrap();
    for (n, (g, w)) in got.lines().zip(want.lines()).enumerate() {
        assert_eq!(g, w, "{path}:{}", n + 1);
    }
    assert_eq!(
        got.lines().count(),
        want.lines().count(),
        "{path}: line count"
    );
}

/// Quantized in `S`, every observation goes to the grid point training's `f64` quantizer sends
/// its value to: on a dense sweep of each grid and at both sides of every bound.
fn quantizes_as_training<S: ModelScalar>(bytes: &[u8]) {
    let mut c: Box<Controller<S, 3, 128, 64>> = Box::default();
    c.load(bytes).unwrap();
    let check = |k: usize, x: S| {
        let mut obs = [S::ZERO; 2];
        obs[k] = x;
        let got = c.quantize(&obs).unwrap()[k];
        let want = S::from_f64(c.grids()[k].quantize(x.to_f64(), k as u8).unwrap());
        assert_eq!(got, want, "{:?} dim {k} at {x:?}", S::KIND);
        let d = c.decide(&obs).unwrap();
        assert_eq!(d, c.decide_f64(&obs.map(|v| v.to_f64())).unwrap());
    };
    for (k, grid) in c.grids().iter().enumerate() {
        let (lo, hi) = (grid.values()[0], *grid.values().last().unwrap());
        let n = 20_000;
        for i in 0..=n {
            let x = lo - grid.step() + (hi - lo + 2.0 * grid.step()) * i as f64 / n as f64;
            check(k, S::from_f64(x));
        }
        for w in 1..grid.values().len() {
            let mid = (grid.values()[w - 1] + grid.values()[w]) / 2.0;
            let key = S::from_f64(mid).to_key();
            for d in -3..=3 {
                check(k, S::from_key(key + d));
            }
        }
    }
}

#[test]
fn observations_in_the_scalar_type_quantize_as_training() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../fixtures/models/");
    let read = |name: &str| std::fs::read(format!("{dir}{name}")).unwrap();
    quantizes_as_training::<f64>(&read("reference-f64.friq"));
    quantizes_as_training::<f32>(&read("reference-f32.friq"));
    quantizes_as_training::<friq_core::fixed_point::Fx16>(&read("reference-i16f16.friq"));
    quantizes_as_training::<friq_core::fixed_point::Fx32>(&read("reference-i32f32.friq"));
    // Around zero, where the velocity grid has a bound, the floats are densest.
    let mut c: Box<Controller<f32, 3, 128, 64>> = Box::default();
    c.load(&read("reference-f32.friq")).unwrap();
    for x in [
        0.0f32,
        -0.0,
        1e-30,
        -1e-30,
        f32::MIN_POSITIVE,
        -f32::MIN_POSITIVE,
    ] {
        let d = c.decide(&[-0.5, x]).unwrap();
        assert_eq!(d, c.decide_f64(&[-0.5, f64::from(x)]).unwrap());
    }
    assert!(matches!(
        c.decide(&[f32::NAN, 0.0]),
        Err(Error::NotFinite { dim: 0, .. })
    ));
}
