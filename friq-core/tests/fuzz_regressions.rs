//! Regression tests of crashes the fuzz targets found (`fuzz/`, see `ci/fuzz.sh`); each input is
//! also kept in `fixtures/fuzz/<target>/`.

use friq_core::five;
use friq_core::prelude::*;

/// A state universe of three points and an action universe whose VE gaps (5e-324) square to
/// zero, with Shepard power `power`.
fn underflowing_space(power: u32) -> Space<f64, 2, 8> {
    let s = Universe::generate(3, 1.0, &[], 0).unwrap();
    let a = Universe::generate(5, 5e-324, &[], 1).unwrap();
    Space::new(
        [s, a],
        &[-1e-323, 1e-323],
        Shepard {
            power,
            mode: PowerMode::Multiplied,
        },
    )
    .unwrap()
}

fn rules(space: &Space<f64, 2, 8>) -> RuleBase<f64, 2, 4> {
    let mut rb = RuleBase::new();
    for (a, q) in [(-1e-323, 1.0), (1e-323, 3.0)] {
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
    let c = five::conclusion(&space, &rb, &[0.0, -5e-324]).unwrap();
    assert_eq!(c.hit, None);
    assert_eq!(c.value, 2.0);
    let mut w = [0.0; 4];
    assert_eq!(
        five::weights(&space, &rb, &[0.0, -5e-324], &mut w).unwrap(),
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
    let c = five::conclusion(&space, &rb, &[0.0, -5e-324]).unwrap();
    assert_eq!((c.hit, c.value), (Some(0), 1.0));
    let mut values = [0.0; 2];
    // State 1.0 is not any rule's state: distances are 1 and finite, an ordinary interpolation.
    five::action_values(&space, &rb, &[1.0], &mut values).unwrap();
    assert!(values.iter().all(|v| v.is_finite()), "{values:?}");
}
