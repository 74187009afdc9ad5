//! The universe, VE and index facts of the cart-pole and acrobot profiles, as read from the C
//! process (spec §B.4 and §C.2). FIVE sees its inputs only through these indices, and several of
//! them sit on exact or near ties, so each one is checked.

#![allow(clippy::approx_constant)] // the C source's truncated π/4 and π/2 literals, on purpose
#![allow(clippy::excessive_precision)] // values copied digit for digit from the spec (17 digits)

use friq_host::config::Profile;
use friq_host::setup;
use friq_tests::hexf;

type Space5 = friq_core::space::Space<f64, 5, { friq_host::UNIVERSE_CAPACITY }>;

fn space(name: &str) -> Box<Space5> {
    setup::space::<5>(&Profile::builtin(name).unwrap()).unwrap()
}

fn index(space: &Space5, dim: usize, x: f64) -> u16 {
    space.universe(dim).unwrap().index(x, dim as u8).unwrap()
}

#[test]
fn cartpole_universes_and_vague_environments() {
    let s = space("cartpole");
    let udiv = [
        "0x1.0624dd2f1a9fcp-6",
        "0x1.0624dd2f1a9fcp-5",
        "0x1.9bc65b68b71c3p-9",
        "0x1.0624dd2f1a9fcp-6",
        "0x1.0624dd2f1a9fcp-7",
    ];
    let ve_last = [
        15.999999999999996,
        31.999999999999993,
        67.500000000000128,
        15.999999999999996,
        79.999999999998636,
    ];
    for k in 0..5 {
        let u = s.universe(k).unwrap();
        assert_eq!(u.len(), 1001, "dimension {k}");
        assert_eq!(u.resolution(), hexf(udiv[k]), "udiv of dimension {k}");
        assert_eq!(
            *u.ve().last().unwrap(),
            ve_last[k],
            "last VE of dimension {k}"
        );
    }
    let theta = s.universe(2).unwrap();
    assert_eq!(theta.min(), hexf("-0x1.921fb54442d18p+0"));
    assert_eq!(theta.max(), hexf("0x1.921fb54442d18p+0"));
    assert_eq!(
        theta.ve()[500],
        33.749999999999787,
        "the VE recurrence accumulates rounding"
    );
}

#[test]
fn cartpole_index_of_every_value_that_reaches_five() {
    let s = space("cartpole");
    // x: both exact half-way ties resolve to the lower index.
    assert_eq!(index(&s, 0, -1.0), 437);
    assert_eq!(index(&s, 0, 1.0), 562);
    let u0 = s.universe(0).unwrap();
    assert_eq!(u0.ve_at(437), 6.992);
    assert_eq!(u0.ve_at(562), 8.9919999999999991);
    // ẋ.
    assert_eq!(index(&s, 1, -1.0), 469);
    assert_eq!(index(&s, 1, 0.0), 500);
    assert_eq!(index(&s, 1, -0.0), 500);
    assert_eq!(index(&s, 1, 1.0), 531);
    // θ: the grid literals and the quantized k·π/60 land on the same indices.
    let literals = [
        -0.2094, -0.1571, -0.1047, -0.0524, 0.0, 0.0524, 0.1047, 0.1571, 0.2094,
    ];
    let expected = [433, 450, 467, 483, 500, 517, 533, 550, 567];
    let td = std::f64::consts::PI / 60.0;
    for (k, (&lit, &want)) in (-4..=4).zip(literals.iter().zip(&expected)) {
        assert_eq!(index(&s, 2, lit), want, "θ literal {lit}");
        assert_eq!(index(&s, 2, f64::from(k) * td), want, "θ = {k}·π/60");
    }
    // θ̇ (0 is the raw default only).
    assert_eq!(index(&s, 3, -1.0), 437);
    assert_eq!(index(&s, 3, 0.0), 500);
    assert_eq!(index(&s, 3, 1.0), 562);
    // The 21 actions; ±0.5 are exact ties and the odd tenths near ties.
    let actions = [
        375, 387, 400, 412, 425, 437, 450, 462, 475, 488, 500, 512, 525, 538, 550, 562, 575, 588,
        600, 613, 625,
    ];
    assert_eq!(s.actions().len(), 21);
    for (a, (&value, &want)) in s.actions().iter().zip(&actions).enumerate() {
        assert_eq!(index(&s, 4, value), want, "action {a} = {value}");
        assert_eq!(s.action_indices()[a], want);
    }
    let ves = s.action_ves();
    assert_eq!(ves[0], 29.999999999999702);
    assert_eq!(ves[1], 30.959999999999681);
    assert_eq!(ves[2], 31.999999999999659);
    assert_eq!(ves[20], 49.999999999999275);
    // The action values are MATLAB's symmetric −1:0.1:1.
    for (k, &a) in s.actions().iter().enumerate() {
        let want = if k <= 10 {
            -1.0 + k as f64 * 0.1
        } else {
            1.0 - (20 - k) as f64 * 0.1
        };
        assert_eq!(a, want, "action {k}");
    }
}

#[test]
fn acrobot_universes_and_indices() {
    let s = space("acrobot");
    let udiv = [0.1, 0.1, 0.05, 0.05, 0.1];
    let ve_last = [4.0, 4.0, 2.0, 2.0, 4.0];
    for k in 0..5 {
        let u = s.universe(k).unwrap();
        assert_eq!(u.len(), 41);
        assert_eq!(u.resolution(), udiv[k], "udiv of dimension {k}");
        assert_eq!(
            *u.ve().last().unwrap(),
            ve_last[k],
            "last VE of dimension {k}"
        );
    }
    let angles = [
        -1.570796326794897,
        -0.785398163397448,
        0.0,
        0.785398163397448,
        1.570796326794897,
    ];
    let angle_ve = [
        0.39999999999999991,
        1.2000000000000002,
        2.0,
        2.7999999999999998,
        3.6000000000000001,
    ];
    for k in 0..2 {
        for ((&a, want), &ve) in angles.iter().zip([4, 12, 20, 28, 36]).zip(&angle_ve) {
            assert_eq!(index(&s, k, a), want);
            assert_eq!(s.universe(k).unwrap().ve_at(want), ve);
        }
    }
    let speeds = [-0.785398163397448, 0.0, 0.785398163397448];
    for k in 2..4 {
        for ((&v, want), ve) in speeds
            .iter()
            .zip([4, 20, 36])
            .zip([0.19999999999999996, 1.0, 1.8])
        {
            assert_eq!(index(&s, k, v), want);
            assert_eq!(s.universe(k).unwrap().ve_at(want), ve);
        }
    }
    assert_eq!(s.actions(), [-1.0, 0.0, 1.0]);
    assert_eq!(s.action_indices(), [10, 20, 30]);
    assert_eq!(s.action_ves(), [1.0, 2.0, 3.0]);
}

#[test]
fn corner_rules_put_the_action_fastest() {
    // §A.7 / §B.5: bit (4−i) of the rule number selects the maximum of antecedent i.
    let p = Profile::builtin("cartpole").unwrap();
    let corners = setup::corner_rules::<5>(&p);
    assert_eq!(corners.len(), 32);
    assert_eq!(corners[0].antecedents, [-1.0, -1.0, -0.2094, -1.0, -1.0]);
    assert_eq!(corners[1].antecedents, [-1.0, -1.0, -0.2094, -1.0, 1.0]);
    assert_eq!(corners[16].antecedents, [1.0, -1.0, -0.2094, -1.0, -1.0]);
    assert_eq!(corners[31].antecedents, [1.0, 1.0, 0.2094, 1.0, 1.0]);
    assert!(corners.iter().all(|r| r.q == 0.0));
    let p = Profile::builtin("acrobot").unwrap();
    let corners = setup::corner_rules::<5>(&p);
    assert_eq!(
        corners[0].antecedents,
        [
            -1.570796326794897,
            -1.570796326794897,
            -0.785398163397448,
            -0.785398163397448,
            -1.0
        ]
    );
    assert_eq!(
        corners[31].antecedents,
        [
            1.570796326794897,
            1.570796326794897,
            0.785398163397448,
            0.785398163397448,
            1.0
        ]
    );
}
