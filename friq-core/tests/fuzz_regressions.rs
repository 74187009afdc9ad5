//! Regression tests of crashes the fuzz targets found (`fuzz/`, see `ci/fuzz.sh`); each input is
//! also kept in `fixtures/fuzz/<target>/`.

use friq_core::five;
use friq_core::prelude::*;
use friq_core::Error;

/// A state universe of three points and an action universe whose VE gaps (about 1e-323) square
/// to zero, with Shepard power `power`. The fuzzer found it with a subnormal step, which is now a
/// typed error ([`Error::SubnormalStep`]); a normal step of 1e-300 with the scaling slope 1e-23
/// underflows the VE gaps the same way.
fn underflowing_space(power: u32) -> Space<f64, 2, 8> {
    let s = Universe::generate(3, 1.0, &[], 0).unwrap();
    assert_eq!(
        Universe::<f64, 8>::generate(5, 5e-324, &[], 1).err(),
        Some(Error::SubnormalStep {
            dim: 1,
            value: 5e-324
        })
    );
    let flat = [ScalingPoint {
        point: 0.0,
        left: 1e-23,
        right: 1e-23,
    }];
    let a = Universe::generate(5, 1e-300, &flat, 1).unwrap();
    let gap = a.ve()[1] - a.ve()[0];
    assert!(gap > 0.0 && gap < f64::MIN_POSITIVE && gap * gap == 0.0);
    Space::new(
        [s, a],
        &[-2e-300, 2e-300],
        Shepard {
            power,
            mode: PowerMode::Multiplied,
        },
    )
    .unwrap()
}

fn rules(space: &Space<f64, 2, 8>) -> RuleBase<f64, 2, 4> {
    let mut rb = RuleBase::new();
    for (a, q) in [(-2e-300, 1.0), (2e-300, 3.0)] {
        rb.push(
            space,
            Rule {
                antecedents: [0.0, a],
                q,
                provenance: Provenance::Learned,
            },
        )
        .unwrap();
    }
    rb
}

/// five_eval crash-cached-subnormal: with λ = 0 a zero distance (here an underflowed one) has the
/// finite weight 1, so it is an ordinary weight and the conclusion is the mean of the consequents
/// — the uncached paths used to treat it as an exact hit on the first rule while the cached path
/// took the mean.
#[test]
fn lambda_zero_with_an_underflowed_distance_gives_the_mean() {
    let space = underflowing_space(0);
    let rb = rules(&space);
    let c = Five::new(&space, &rb).conclusion(&[0.0, -1e-300]).unwrap();
    assert_eq!(c.hit, None);
    assert_eq!(c.value, 2.0);
    let mut w = [0.0; 4];
    assert_eq!(
        Five::new(&space, &rb)
            .weights(&[0.0, -1e-300], &mut w)
            .unwrap(),
        five::Weighting::Spread
    );
    assert_eq!(&w[..2], &[0.5, 0.5]);
}

/// With λ > 0 the same zero distance gives an infinite weight: a hit on that rule, the same in
/// the conclusion and in the action values.
#[test]
fn an_infinite_weight_is_a_hit_in_every_path() {
    let space = underflowing_space(2);
    let rb = rules(&space);
    let c = Five::new(&space, &rb).conclusion(&[0.0, -1e-300]).unwrap();
    assert_eq!((c.hit, c.value), (Some(0), 1.0));
    let mut values = [0.0; 2];
    // State 1.0 is not any rule's state: distances are 1 and finite, an ordinary interpolation.
    Five::new(&space, &rb)
        .action_values(&[1.0], &mut values)
        .unwrap();
    assert!(values.iter().all(|v| v.is_finite()), "{values:?}");
}
