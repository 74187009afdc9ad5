//! Version 3 of the `.friq` format: rules with "don't care" antecedents. Golden bytes, a model
//! without a don't care still written as version 2 byte for byte, decisions on the loaded
//! controller, and the refusals of hostile don't-care sets.

use friq_core::fixed_point::Fx16;
use friq_core::model::{
    encode, encode_dont_care, Controller, DimSpec, ModelError, ModelSpec, PlantSpec, QuantizerSpec,
    Recorded, DONT_CARE_VERSION, VERSION,
};
use friq_core::prelude::*;
use friq_core::Error;

#[path = "support/golden.rs"]
mod golden;

const GOLDEN: &[u8] = include_bytes!("../../fixtures/models/golden-dont-care.friq");

/// The golden example of FORMAT.md (one state `x`, actions ±1), with rule 1 not caring about
/// `x`: "whatever x, action +1 is worth 0.5".
fn encode_with(dont_care: &[DontCare], buf: &mut [u8]) -> Result<usize, ModelError> {
    let spec = golden::spec();
    let rules = [
        golden::rule(-1.0, -1.0, 1.0, Provenance::Corner),
        golden::rule(0.5, 1.0, 0.5, Provenance::Learned),
        golden::rule(1.0, -1.0, -0.5, Provenance::Expert(2)),
    ];
    if dont_care.is_empty() {
        return encode::<f32, 2>(&spec, &rules, buf);
    }
    encode_dont_care::<f32, 2>(&spec, &rules, dont_care, buf)
}

const MASKS: [DontCare; 3] = [DontCare::NONE, DontCare::NONE.with(0), DontCare::NONE];

fn golden() -> Vec<u8> {
    let mut buf = [0u8; 512];
    let n = encode_with(&MASKS, &mut buf).unwrap();
    buf[..n].to_vec()
}

/// Regenerated with `FRIQ_BLESS=1 cargo test -p friq-core --test model_dont_care`.
#[test]
fn golden_bytes_are_stable() {
    let bytes = golden();
    if std::env::var_os("FRIQ_BLESS").is_some() {
        std::fs::write(
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../fixtures/models/golden-dont-care.friq"
            ),
            &bytes,
        )
        .unwrap();
    }
    assert_eq!(
        bytes, GOLDEN,
        "the version-3 layout changed; update FORMAT.md"
    );
    assert_eq!(u16::from_le_bytes([bytes[4], bytes[5]]), DONT_CARE_VERSION);
}

#[test]
fn without_a_dont_care_the_file_is_version_2_byte_for_byte() {
    let (mut a, mut b) = ([0u8; 512], [0u8; 512]);
    let n = encode_with(&[], &mut a).unwrap();
    let m = encode_with(&[DontCare::NONE; 3], &mut b).unwrap();
    assert_eq!(a[..n], b[..m]);
    assert_eq!(u16::from_le_bytes([a[4], a[5]]), VERSION);
    // Version 3 is version 2 with one byte more per rule, and the rule's 0 for the don't care.
    assert_eq!(GOLDEN.len(), n + 3);
}

#[test]
fn the_controller_decides_with_the_dont_care() {
    let mut c: Controller<f32, 2, 4, 8> = Controller::new();
    let info = c.load(GOLDEN).unwrap();
    assert_eq!((info.version, info.rules), (DONT_CARE_VERSION, 3));
    assert!(c.rules().has_dont_care());
    assert_eq!(c.rules().dont_care(1), DontCare::NONE.with(0));
    assert_eq!(c.rules().rule(1).unwrap().antecedents, [0.0, 1.0]);
    // x = −1: q(−1) = 1 (rule 0) beats q(+1) = 0.5 (rule 1, whatever x).
    let d = c.decide(&[-0.7]).unwrap();
    assert_eq!((d.action, d.q), (0, 1.0));
    // x = +1: q(−1) = −0.5 (rule 2), q(+1) = 0.5 (rule 1).
    let d = c.decide(&[0.8]).unwrap();
    assert_eq!((d.action, d.q), (1, 0.5));
    // x = 0: action +1 is still rule 1's exact hit.
    let d = c.decide(&[0.1]).unwrap();
    assert_eq!((d.action, d.q), (1, 0.5));
    assert_eq!(c.decide_f64(&[0.1]), Ok(d));
}

#[test]
fn a_fixed_point_controller_decides_the_same() {
    let mut buf = [0u8; 512];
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
            terms: &[],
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
        quantizer: QuantizerSpec::Grid,
        recorded: Recorded::new(PlantSpec::External, &[0.0], 100),
        shepard: Shepard {
            power: 2,
            mode: PowerMode::Multiplied,
        },
        dims: &dims,
        actions: &[-1.0, 1.0],
    };
    let rules = [
        Rule {
            antecedents: [-1.0, 1.0],
            q: 2.0,
            provenance: Provenance::Learned,
        },
        Rule {
            antecedents: [0.0, -1.0],
            q: 1.0,
            provenance: Provenance::Learned,
        },
    ];
    let n =
        encode_dont_care::<Fx16, 2>(&spec, &rules, &[DontCare::NONE, MASKS[1]], &mut buf).unwrap();
    let mut c: Controller<Fx16, 2, 4, 8> = Controller::new();
    c.load(&buf[..n]).unwrap();
    // At x = +1 neither action is a hit of a full rule: −1 is rule 1's (whatever x), +1 is
    // interpolated from rule 0 (2.0) and rule 1 (1.0, at distance 2 in the action only).
    let d = c.decide_f64(&[1.0]).unwrap();
    assert_eq!(d.action, 1);
    assert!(d.q.to_f64() > 1.0 && d.q.to_f64() < 2.0, "{d:?}");
    let d = c.decide_f64(&[-1.0]).unwrap();
    assert_eq!((d.action, d.q.to_f64()), (1, 2.0));
}

#[test]
fn every_single_bit_flip_is_rejected() {
    for i in 0..GOLDEN.len() {
        for bit in 0..8 {
            let mut b = GOLDEN.to_vec();
            b[i] ^= 1 << bit;
            let mut c: Controller<f32, 2, 4, 8> = Controller::new();
            assert!(c.load(&b).is_err(), "bit {bit} of byte {i}");
        }
    }
}

/// The offset of rule `i`'s don't-care byte in the golden file: the rules start after the
/// count at 0x7c, each 4 + 4 + 4 bytes, its provenance, its set.
fn set_offset(i: usize) -> usize {
    let provenance = [1, 1, 2];
    0x7d + (0..i).map(|r| 12 + provenance[r] + 1).sum::<usize>() + 12 + provenance[i]
}

#[test]
fn hostile_sets_are_refused() {
    assert_eq!(GOLDEN[set_offset(1)], 0b01);
    assert_eq!(GOLDEN[set_offset(0)], 0);
    let mut c: Controller<f32, 2, 4, 8> = Controller::new();
    // The action cared for.
    let mut b = GOLDEN.to_vec();
    b[set_offset(0)] = 0b10;
    golden::recrc(&mut b);
    assert_eq!(c.load(&b), Err(Error::InvalidDontCare { dim: 1 }));
    // No such antecedent.
    b[set_offset(0)] = 0x80;
    golden::recrc(&mut b);
    assert_eq!(c.load(&b), Err(Error::InvalidDontCare { dim: 7 }));
    // A don't care written as another value than 0.
    let mut b = GOLDEN.to_vec();
    b[set_offset(0)] = 0b01;
    golden::recrc(&mut b);
    assert!(matches!(
        c.load(&b),
        Err(Error::Model(ModelError::Malformed { .. }))
    ));
    assert!(!c.is_loaded());
    // The encoder refuses what the reader would.
    let mut buf = [0u8; 512];
    assert!(matches!(
        encode_with(&[DontCare::NONE.with(1); 3], &mut buf),
        Err(ModelError::InvalidSpec { dim: 1, .. })
    ));
    assert!(matches!(
        encode_with(&[DontCare::NONE; 2], &mut buf),
        Err(ModelError::InvalidSpec { .. })
    ));
}
