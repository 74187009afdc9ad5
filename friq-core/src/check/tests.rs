extern crate std;
use std::string::{String, ToString};

use super::*;
use crate::Error;

struct Item {
    low: f64,
    high: f64,
    step: f64,
    steps: u32,
    points: Option<usize>,
}

const GOOD: Item = Item {
    low: -1.0,
    high: 1.0,
    step: 0.1,
    steps: 4,
    points: None,
};

const TABLE: &[Check<Item>] = &[
    Check::real(
        "high",
        |i| i.high,
        Real::Within(Interval::left_open(0.0, 1.0)),
    ),
    Check::real("low", |i| i.low, Real::NotAbove("high")),
    Check::real("step", |i| i.step, Real::NormalPositive),
    Check::count("steps", |i| i.steps.into(), Count::AtLeast(1)),
    Check::optional_count(
        "points",
        |i| i.points.map(|n| n as u64),
        Count::Within { min: 2, max: 8 },
    ),
];

fn first_error(item: Item) -> (&'static str, String) {
    let e = run(TABLE, &item).unwrap_err();
    (e.key, e.problem.to_string())
}

#[test]
fn a_good_item_passes_every_row() {
    assert_eq!(run(TABLE, &GOOD), Ok(()));
    assert_eq!(
        run(
            TABLE,
            &Item {
                points: Some(8),
                ..GOOD
            }
        ),
        Ok(())
    );
}

#[test]
fn each_rule_names_the_key_and_the_value() {
    let cases = [
        (Item { high: 0.0, ..GOOD }, "high", "0 is outside (0, 1]"),
        (
            Item {
                high: f64::NAN,
                ..GOOD
            },
            "high",
            "NaN is not a finite number",
        ),
        (
            Item {
                low: 2.0,
                high: 0.5,
                ..GOOD
            },
            "low",
            "2 is above high = 0.5",
        ),
        (
            Item {
                low: f64::INFINITY,
                ..GOOD
            },
            "low",
            "inf is not a finite number",
        ),
        (Item { step: -0.5, ..GOOD }, "step", "-0.5 is not positive"),
        (Item { step: 0.0, ..GOOD }, "step", "0 is not positive"),
        (
            Item {
                step: 5e-324,
                ..GOOD
            },
            "step",
            "5e-324 is subnormal (below 2.2250738585072014e-308)",
        ),
        (Item { steps: 0, ..GOOD }, "steps", "must be at least 1"),
        (
            Item {
                points: Some(1),
                ..GOOD
            },
            "points",
            "1 is outside 2..=8",
        ),
        (
            Item {
                points: Some(9),
                ..GOOD
            },
            "points",
            "9 is outside 2..=8",
        ),
    ];
    for (item, key, message) in cases {
        assert_eq!(first_error(item), (key, message.to_string()));
    }
}

#[test]
fn interval_ends_follow_their_openness() {
    let closed = Interval::closed(0.0, 1.0);
    assert!(closed.contains(0.0) && closed.contains(1.0) && !closed.contains(f64::NAN));
    let right = Interval::right_open(0.0, 1.0);
    assert!(right.contains(0.0) && !right.contains(1.0));
    assert_eq!(right.to_string(), "[0, 1)");
    assert!(!Interval::left_open(0.0, 1.0).contains(0.0));
}

#[test]
fn a_relation_to_a_missing_key_is_refused() {
    const BROKEN: &[Check<Item>] = &[Check::real("low", |i| i.low, Real::NotAbove("top"))];
    let e = run(BROKEN, &GOOD).unwrap_err();
    assert_eq!(e.problem, Problem::UnknownKey("top"));
    assert_eq!(
        real(1.0, Real::NotAbove("top")),
        Err(Problem::UnknownKey("top"))
    );
}

#[test]
fn a_refusal_becomes_the_cores_invalid_parameter() {
    let e = run(TABLE, &Item { steps: 0, ..GOOD }).unwrap_err();
    assert_eq!(
        Error::from(e),
        Error::InvalidParameter {
            name: "steps",
            value: 0.0
        }
    );
    assert_eq!(e.to_string(), "`steps`: must be at least 1");
}

#[test]
fn lists_name_the_first_bad_element() {
    use list::{increasing, inside, scaling, ListProblem};
    assert_eq!(increasing(&[-1.0, 0.0, 2.0]), Ok(()));
    let cases = [
        (increasing(&[]), "is empty"),
        (increasing(&[0.0, f64::NAN]), "value 1 (NaN) is not finite"),
        (
            increasing(&[-0.1571, -0.2094]),
            "value 1 (-0.2094) is not greater than value 0 (-0.1571)",
        ),
        (
            increasing(&[1.0, 1.0]),
            "value 1 (1) is not greater than value 0 (1)",
        ),
        (
            inside(&[0.0, -9.5], -4.0, 4.0),
            "value 1 (-9.5) lies outside the universe [-4, 4]",
        ),
        (scaling(&[]), "is empty"),
        (
            scaling(&[[0.0, f64::NAN, 1.0]]),
            "point 0 has a non-finite entry",
        ),
        (
            scaling(&[[0.0, 1.0, 1.0], [1.0, 0.0, 1.0]]),
            "point 1 has a slope that is not positive",
        ),
        (
            scaling(&[[1.0, 1.0, 1.0], [0.0, 1.0, 1.0]]),
            "point 1 (0) is not greater than the one before",
        ),
    ];
    for (result, message) in cases {
        assert_eq!(result.map_err(|e| e.to_string()), Err(message.to_string()));
    }
    assert_eq!(inside(&[-4.0, 4.0], -4.0, 4.0), Ok(()));
    assert_eq!(scaling(&[[0.0, 1.0, 2.0], [1.0, 3.0, 4.0]]), Ok(()));
    assert!(matches!(
        increasing(&[2.0, 1.0]),
        Err(ListProblem::NotIncreasing { index: 1, .. })
    ));
}

#[test]
fn slopes_names_and_values_in_their_own_type_are_checked() {
    use list::{distinct, increasing_in, inside, inside_in, scaling, scaling_in, ListProblem};
    let cases = [
        (
            scaling(&[[0.0, 1e-300, 1.0]]),
            "point 0 has a slope 1e-300 outside [1e-6, 1e6]",
        ),
        (
            scaling(&[[0.0, 1.0, 1e200]]),
            "point 0 has a slope 1e200 outside [1e-6, 1e6]",
        ),
        (
            distinct(&["position", "velocity", "position"]),
            "dimension 2 has the name of dimension 0",
        ),
        (
            inside(&[f64::NAN], -1.0, 1.0),
            "value 0 (NaN) lies outside the universe [-1, 1]",
        ),
        (
            increasing_in([0.5f32, 0.5]),
            "value 1 (0.5) is not greater than value 0 (0.5)",
        ),
        (
            inside_in([0.0f32, 2.0], -1.0, 1.0),
            "value 1 (2) lies outside the universe [-1, 1]",
        ),
    ];
    for (result, message) in cases {
        assert_eq!(result.map_err(|e| e.to_string()), Err(message.to_string()));
    }
    // The bounds themselves pass; no scaling points (a model's constant slope) pass too.
    assert_eq!(scaling(&[[0.0, 1e-6, 1e6]]), Ok(()));
    assert_eq!(scaling_in([]), Ok(()));
    // Unnamed dimensions are not one name; the action's name counts like any other.
    assert_eq!(distinct(&["", "", "force"]), Ok(()));
    assert_eq!(
        distinct(&["force", "force"]),
        Err(ListProblem::SameName { index: 1, first: 0 })
    );
}

#[test]
fn huge_and_tiny_values_are_written_with_an_exponent() {
    let range = Interval::closed(1e-100, 1e100);
    assert_eq!(range.to_string(), "[1e-100, 1e100]");
    assert_eq!(Interval::closed(0.0, 1.0).to_string(), "[0, 1]");
    let outside = Problem::Outside {
        value: 1e-300,
        range,
    };
    assert_eq!(outside.to_string(), "1e-300 is outside [1e-100, 1e100]");
}
