//! The `.friq` model format: golden bytes, round trips and every typed error.

use friq_core::env::ObservationGrid;
use friq_core::model::{
    encode, frame, Controller, DimSpec, ModelError, ModelScalar, ModelSpec, PlantSpec,
    QuantizerSpec, Recorded, Text,
};
use friq_core::prelude::*;
use friq_core::{Error, ScalarKind};

#[path = "support/golden.rs"]
mod golden;

const GOLDEN: &[u8] = include_bytes!("../../fixtures/models/golden-small.friq");

fn small(buf: &mut [u8]) -> usize {
    let spec = golden::spec();
    let rules = [
        golden::rule(-1.0, -1.0, 1.0, Provenance::Corner),
        golden::rule(-1.0, 1.0, 0.0, Provenance::Corner),
        golden::rule(1.0, -1.0, -0.5, Provenance::Expert(2)),
        golden::rule(1.0, 1.0, 2.0, Provenance::Learned),
    ];
    encode::<f32, 2>(&spec, &rules, buf).unwrap()
}

fn small_vec() -> Vec<u8> {
    let mut buf = [0u8; 512];
    let n = small(&mut buf);
    buf[..n].to_vec()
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
    let info = c
        .load_with(GOLDEN, &mut |t| {
            if matches!(t, Text::Name { .. } | Text::Term { .. }) {
                texts.push(t)
            }
        })
        .unwrap();
    assert_eq!(info.rules, 4);
    assert_eq!(info.states, 1);
    assert_eq!(info.actions, 2);
    assert_eq!(info.version, 2);
    assert_eq!(info.quantizer, QuantizerSpec::Grid);
    let recorded = info.recorded.unwrap();
    assert_eq!(recorded.plant, PlantSpec::External);
    assert_eq!((recorded.start(), recorded.max_steps), (&[0.0][..], 100));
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
    // 0.1 quantizes to 0.0, where no rule lies: the rules interpolate, +1 the better.
    let d = c.decide(&[0.1]).unwrap();
    assert!(d.action == 1 && d.q > 0.0 && d.q < 2.0, "{d:?}");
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
    b[4] = 4;
    assert_eq!(
        c32.load(&b),
        Err(Error::Model(ModelError::VersionTooNew {
            found: 4,
            supported: 3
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
    golden::recrc(&mut b);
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
    // Capacity `P` bounds the levels, not the universe (5 points here): 3 grid points need 3.
    let mut two_levels: Controller<f32, 2, 8, 2> = Controller::new();
    assert!(matches!(
        two_levels.load(&bytes),
        Err(Error::Model(ModelError::TooManyPoints {
            dim: 0,
            what: "grid points",
            count: 3,
            capacity: 2
        }))
    ));
    let mut three_levels: Controller<f32, 2, 8, 3> = Controller::new();
    assert_eq!(
        three_levels.load(&bytes).map(|i| i.capacities()),
        Ok([2, 4, 3])
    );
    let mut three: Controller<f32, 3, 8, 8> = Controller::new();
    assert_eq!(
        three.load(&bytes),
        Err(Error::Model(ModelError::WrongDimensions {
            file: 1,
            target: 2
        }))
    );

    let f = frame(&bytes).unwrap();
    assert_eq!((f.version, f.kind, f.len), (2, ScalarKind::F32, n));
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
        quantizer: QuantizerSpec::Grid,
        recorded: Recorded::new(PlantSpec::External, &[0.0], 100),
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

/// A fingerprint of everything a load builds: every dimension's quantization levels with their
/// universe indices and VE values, the actions with theirs, and the rules with theirs. FNV-1a
/// over the values' bits.
fn fingerprint<S: ModelScalar, const D: usize, const N: usize, const P: usize>(
    c: &Controller<S, D, N, P>,
) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    };
    for k in 0..D - 1 {
        let levels = c.levels(k);
        eat(levels.len() as u64);
        for &v in levels {
            eat(v.to_f64().to_bits());
            let mut obs = [S::ZERO; 8];
            obs[k] = v;
            if let Ok(located) = c.locate(&obs[..D - 1]) {
                eat(u64::from(located.index[k]));
                eat(located.ve[k].to_f64().to_bits());
            }
        }
    }
    c.actions().iter().for_each(|a| eat(a.to_f64().to_bits()));
    c.action_indices().iter().for_each(|&i| eat(u64::from(i)));
    c.action_ves()
        .iter()
        .for_each(|v| eat(v.to_f64().to_bits()));
    for (ve, index) in c.rules().ve_rows().zip(c.rules().indices()) {
        ve.iter().for_each(|v| eat(v.to_f64().to_bits()));
        index.iter().for_each(|&i| eat(u64::from(i)));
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
            assert!(!c.is_loaded() && c.rules().is_empty() && c.levels(0).is_empty());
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
            golden::recrc(&mut b);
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

/// The observation grids a model file holds (values and step per state dimension).
fn file_grids<S: ModelScalar>(bytes: &[u8]) -> Vec<(Vec<f64>, f64)> {
    let mut c: Box<Controller<S, 5, 512, 64>> = Box::default();
    let mut grids: Vec<(Vec<f64>, f64)> = Vec::new();
    let _ = c.load_with(bytes, &mut |item| match item {
        Text::GridPoint {
            index: 0, value, ..
        } => grids.push((vec![value], 0.0)),
        Text::GridPoint { value, .. } => grids.last_mut().unwrap().0.push(value),
        Text::GridStep { step, .. } => grids.last_mut().unwrap().1 = step,
        _ => {}
    });
    grids
}

/// Quantized in `S`, every observation goes where training's `f64` quantizer (`q`, per
/// dimension) sends its value: on a dense sweep around each grid of `bytes` and at both sides of
/// every bound between its points; and `decide(x)` is `decide_f64(x as f64)`.
fn quantizes_as<S: ModelScalar, const D: usize>(
    bytes: &[u8],
    n: usize,
    q: impl Fn(usize, f64) -> f64,
) {
    let mut c: Box<Controller<S, D, 512, 64>> = Box::default();
    c.load(bytes).unwrap();
    let check = |k: usize, x: S| {
        let mut obs = [S::ZERO; 8];
        obs[k] = x;
        let obs = &obs[..D - 1];
        let got = c.quantize(obs).unwrap()[k];
        let want = S::from_f64(q(k, x.to_f64()));
        assert_eq!(got, want, "{:?} dim {k} at {x:?}", S::KIND);
        let d = c.decide(obs).unwrap();
        let widened: Vec<f64> = obs.iter().map(|v| v.to_f64()).collect();
        assert_eq!(d, c.decide_f64(&widened).unwrap());
    };
    for (k, (grid, step)) in file_grids::<S>(bytes).iter().enumerate() {
        let (lo, hi) = (grid[0], *grid.last().unwrap());
        for i in 0..=n {
            let x = lo - step + (hi - lo + 2.0 * step) * i as f64 / n as f64;
            check(k, S::from_f64(x));
        }
        // Both sides of every place a bound can be: between grid points (round to grid), at
        // and between the levels (floor, round, sign).
        let levels: Vec<f64> = c.levels(k).iter().map(|v| v.to_f64()).collect();
        let mids = |v: &[f64]| {
            v.windows(2)
                .map(|w| (w[0] + w[1]) / 2.0)
                .collect::<Vec<_>>()
        };
        let places = mids(grid)
            .into_iter()
            .chain(mids(&levels))
            .chain(levels.clone());
        for x in places {
            let key = S::from_f64(x).to_key();
            for d in -3..=3 {
                check(k, S::from_key(key + d));
            }
        }
        for x in [0.0, -0.0, 1e-30, -1e-30, 1e30, -1e30] {
            check(k, S::from_f64(x));
            check(k, S::from_key(S::from_f64(x).to_key() + 1));
            check(k, S::from_key(S::from_f64(x).to_key() - 1));
        }
    }
}

/// [`quantizes_as`] with the grid quantizer of the file's grids.
fn quantizes_as_training<S: ModelScalar>(bytes: &[u8]) {
    let grids: Vec<ObservationGrid<64>> = file_grids::<S>(bytes)
        .iter()
        .enumerate()
        .map(|(k, (g, step))| ObservationGrid::new(g, *step, k as u8).unwrap())
        .collect();
    quantizes_as::<S, 3>(bytes, 20_000, |k, x| grids[k].quantize(x, k as u8).unwrap());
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

/// The cart-pole models: quantized in `S` as FRIRL's cart-pole quantizer (sign, round, floor,
/// sign) sends the `f64` value, and the models record their plant and quantizer.
#[test]
fn cartpole_observations_quantize_as_training() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../fixtures/models/");
    let read = |name: &str| std::fs::read(format!("{dir}{name}")).unwrap();
    let bytes = read("cartpole-f64.friq");
    let mut c: Box<Controller<f64, 5, 256, 32>> = Box::default();
    let info = c.load(&bytes).unwrap();
    let QuantizerSpec::CartPole(q) = info.quantizer else {
        panic!("{:?}", info.quantizer)
    };
    assert!(matches!(
        info.recorded.unwrap().plant,
        PlantSpec::CartPole(_)
    ));
    let q = move |k: usize, x: f64| q.quantize_dim(k, x);
    quantizes_as::<f64, 5>(&bytes, 2_000, q);
    quantizes_as::<f32, 5>(&read("cartpole-f32.friq"), 2_000, q);
    quantizes_as::<friq_core::fixed_point::Fx16, 5>(&read("cartpole-i16f16.friq"), 300, q);
    quantizes_as::<friq_core::fixed_point::Fx32, 5>(&read("cartpole-i32f32.friq"), 300, q);
    // The levels are the quantizer's outputs: three signs, three rounded velocities, nine angles.
    let counts: Vec<usize> = (0..4).map(|k| c.levels(k).len()).collect();
    assert_eq!(counts, [3, 3, 9, 3]);
}

/// A version-1 file (the reference run's f32 model as format 1 wrote it) still loads, records
/// no plant, and decides as the version-2 file of the same training run, everywhere.
#[test]
fn version_1_files_load_and_decide_as_before() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../fixtures/models/");
    let read = |name: &str| std::fs::read(format!("{dir}{name}")).unwrap();
    let mut v1: Box<Controller<f32, 3, 128, 10>> = Box::default();
    let mut v2: Box<Controller<f32, 3, 128, 10>> = Box::default();
    let info = v1.load(&read("v1/reference-f32.friq")).unwrap();
    assert_eq!((info.version, info.recorded), (1, None));
    assert_eq!(info.quantizer, QuantizerSpec::Grid);
    assert_eq!(v2.load(&read("reference-f32.friq")).unwrap().version, 2);
    for i in 0..=400 {
        for j in 0..=100 {
            let p = -1.7 + 2.4 * i as f32 / 400.0;
            let v = -0.08 + 0.16 * j as f32 / 100.0;
            assert_eq!(v1.decide(&[p, v]), v2.decide(&[p, v]), "at ({p}, {v})");
        }
    }
}
