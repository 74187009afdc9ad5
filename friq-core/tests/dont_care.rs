//! Property tests of "don't care" antecedents: a rule that does not care about dimension `k`
//! evaluates at a query, bit for bit, as that rule moved onto the query's point in `k` — its
//! conclusion, exact hit, weights and action values, direct or through the host's cache, in
//! every scalar type.

use friq_core::five::Weighting;
use friq_core::fixed_point::{Fx16, Fx32};
use friq_core::prelude::*;
use friq_core::Error;
use friq_host::cache::StateWeightCache;
use proptest::prelude::*;

const P: usize = 128;
const N: usize = 512;

fn space<S: Scalar>() -> Space<S, 3, P> {
    let flat = |x: f64, slope: f64| ScalingPoint {
        point: S::from_f64(x),
        left: S::from_f64(slope),
        right: S::from_f64(slope),
    };
    let u0 =
        Universe::generate(41, S::from_f64(0.05), &[flat(-0.5, 1.0), flat(0.5, 3.0)], 0).unwrap();
    let u1 = Universe::generate(41, S::from_f64(0.1), &[flat(0.0, 1.0)], 1).unwrap();
    let ua = Universe::generate(41, S::from_f64(0.1), &[flat(0.0, 1.0)], 2).unwrap();
    Space::new(
        [u0, u1, ua],
        &[S::from_f64(-1.0), S::ZERO, S::ONE],
        Shepard {
            power: 3,
            mode: PowerMode::Multiplied,
        },
    )
    .unwrap()
}

/// A rule: universe indices of the two states, action index, q.
type Spec = (usize, usize, usize, f64);

fn rule_strategy() -> impl Strategy<Value = Spec> {
    (0usize..41, 0usize..41, 0usize..3, -100.0f64..100.0)
}

fn point<S: Scalar>(space: &Space<S, 3, P>, (i, j, a): (usize, usize, usize)) -> [S; 3] {
    [
        space.universe(0).unwrap().points()[i],
        space.universe(1).unwrap().points()[j],
        space.actions()[a],
    ]
}

/// The rules of `spec`; rule `marked` with a don't care in `k`, or (with `moved`) put on the
/// query's point `at` in `k` instead.
fn build<S: Scalar>(
    space: &Space<S, 3, P>,
    spec: &[Spec],
    marked: usize,
    k: usize,
    moved: Option<(usize, usize, usize)>,
) -> Box<RuleBase<S, 3, N>> {
    let mut rb = Box::new(RuleBase::new());
    for (r, &(i, j, a, q)) in spec.iter().enumerate() {
        let mut at = (i, j, a);
        let mut dont_care = DontCare::NONE;
        if r == marked {
            match moved {
                Some(query) if k == 0 => at.0 = query.0,
                Some(query) => at.1 = query.1,
                None => dont_care = dont_care.with(k),
            }
        }
        let rule = Rule {
            antecedents: point(space, at),
            q: S::from_f64(q),
            provenance: Provenance::Learned,
        };
        rb.push_dont_care(space, rule, dont_care).unwrap();
    }
    assert_eq!(rb.has_dont_care(), moved.is_none());
    rb
}

/// Conclusion, weights and action values of the two bases agree bit for bit.
fn same_evaluations<S: Scalar>(
    spec: &[Spec],
    marked: usize,
    k: usize,
    q: (usize, usize, usize),
) -> Result<(), TestCaseError> {
    let s = space::<S>();
    let marked = marked % spec.len();
    let dc = build(&s, spec, marked, k, None);
    let moved = build(&s, spec, marked, k, Some(q));
    prop_assert_eq!(dc.dont_care(marked), DontCare::NONE.with(k));
    let x = point(&s, q);
    let (a, b) = (
        Five::new(&s, &dc).conclusion(&x).unwrap(),
        Five::new(&s, &moved).conclusion(&x).unwrap(),
    );
    prop_assert_eq!(a.hit, b.hit);
    prop_assert_eq!(a.value.raw_bits(), b.value.raw_bits());
    let located = s.locate(&x).unwrap();
    prop_assert_eq!(dc.exact(&located.index), moved.exact(&located.index));

    let (mut wa, mut wb) = (vec![S::ZERO; spec.len()], vec![S::ZERO; spec.len()]);
    let ha = Five::new(&s, &dc).weights(&x, &mut wa).unwrap();
    let hb = Five::new(&s, &moved).weights(&x, &mut wb).unwrap();
    prop_assert_eq!(ha, hb);
    if ha == Weighting::Spread {
        for (u, v) in wa.iter().zip(&wb) {
            prop_assert_eq!(u.raw_bits(), v.raw_bits());
        }
    }

    let state = &x[..2];
    let (mut va, mut vb) = ([S::ZERO; 3], [S::ZERO; 3]);
    Five::new(&s, &dc).action_values(state, &mut va).unwrap();
    Five::new(&s, &moved).action_values(state, &mut vb).unwrap();
    for (u, v) in va.iter().zip(&vb) {
        prop_assert_eq!(u.raw_bits(), v.raw_bits());
    }
    prop_assert_eq!(
        Five::new(&s, &dc).best_action(state).unwrap(),
        Five::new(&s, &moved).best_action(state).unwrap()
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, .. ProptestConfig::default() })]

    #[test]
    fn a_dont_care_is_the_rule_moved_to_the_query_f64(
        spec in prop::collection::vec(rule_strategy(), 1..120),
        marked in any::<usize>(), k in 0usize..2,
        q in (0usize..41, 0usize..41, 0usize..3),
    ) {
        same_evaluations::<f64>(&spec, marked, k, q)?;
    }

    #[test]
    fn a_dont_care_is_the_rule_moved_to_the_query_f32(
        spec in prop::collection::vec(rule_strategy(), 1..120),
        marked in any::<usize>(), k in 0usize..2,
        q in (0usize..41, 0usize..41, 0usize..3),
    ) {
        same_evaluations::<f32>(&spec, marked, k, q)?;
    }

    #[test]
    fn a_dont_care_is_the_rule_moved_to_the_query_fixed(
        spec in prop::collection::vec(rule_strategy(), 1..120),
        marked in any::<usize>(), k in 0usize..2,
        q in (0usize..41, 0usize..41, 0usize..3),
    ) {
        same_evaluations::<Fx16>(&spec, marked, k, q)?;
        same_evaluations::<Fx32>(&spec, marked, k, q)?;
    }

    /// Through the host's weight cache (which declines a base with a don't care) the values are
    /// the direct ones, and so the moved base's cached ones.
    #[test]
    fn cached_values_of_a_dont_care_base_are_the_moved_bases(
        spec in prop::collection::vec(rule_strategy(), 1..120),
        marked in any::<usize>(), k in 0usize..2,
        q in (0usize..41, 0usize..41, 0usize..3),
    ) {
        let s = space::<f64>();
        let marked = marked % spec.len();
        let dc = build(&s, &spec, marked, k, None);
        let moved = build(&s, &spec, marked, k, Some(q));
        let x = point(&s, q);
        let (mut ca, mut cb) = (StateWeightCache::default(), StateWeightCache::default());
        let a = Five::new(&s, &dc).with_cache(&mut ca).conclusion(&x).unwrap();
        let b = Five::new(&s, &moved).with_cache(&mut cb).conclusion(&x).unwrap();
        prop_assert_eq!(a.hit, b.hit);
        prop_assert_eq!(a.value.to_bits(), b.value.to_bits());
        let (mut va, mut vb) = ([0.0; 3], [0.0; 3]);
        for _ in 0..2 {
            Five::new(&s, &dc).with_cache(&mut ca).action_values(&x[..2], &mut va).unwrap();
            Five::new(&s, &moved).with_cache(&mut cb).action_values(&x[..2], &mut vb).unwrap();
            for (u, v) in va.iter().zip(&vb) {
                prop_assert_eq!(u.to_bits(), v.to_bits());
            }
        }
    }
}

/// Exact hits: the first rule in rule order that covers the query, whether it has don't cares
/// or not; the action is always cared for.
#[test]
fn exact_hits_take_the_first_covering_rule() {
    let s = space::<f64>();
    let mut rb: RuleBase<f64, 3, 8> = RuleBase::new();
    let rule = |at, q| Rule {
        antecedents: point(&s, at),
        q,
        provenance: Provenance::Learned,
    };
    // 0: full on (3, 4, 1); 1: don't care in 0 at (_, 4, 1); 2: full on (5, 4, 1).
    rb.push(&s, rule((3, 4, 1), 1.0)).unwrap();
    rb.push_dont_care(&s, rule((9, 4, 1), 2.0), DontCare::NONE.with(0))
        .unwrap();
    rb.push(&s, rule((5, 4, 1), 3.0)).unwrap();
    let hit = |at| rb.exact(&s.locate(&point(&s, at)).unwrap().index);
    assert_eq!(hit((3, 4, 1)), Some(0));
    assert_eq!(hit((5, 4, 1)), Some(1));
    assert_eq!(hit((9, 4, 1)), Some(1));
    assert_eq!(hit((9, 4, 0)), None);
    assert_eq!(hit((9, 5, 1)), None);
    let c = Five::new(&s, &rb)
        .conclusion(&point(&s, (5, 4, 1)))
        .unwrap();
    assert_eq!((c.hit, c.value), (Some(1), 2.0));
    // The stored value of a don't care is kept as given.
    assert_eq!(rb.rule(1).unwrap().antecedents, point(&s, (9, 4, 1)));
    assert_eq!(rb.dont_care(0), DontCare::NONE);
    assert_eq!(
        rb.push_dont_care(&s, rule((1, 1, 1), 0.0), DontCare::NONE.with(2)),
        Err(Error::InvalidDontCare { dim: 2 })
    );
    assert_eq!(
        rb.push_dont_care(&s, rule((1, 1, 1), 0.0), DontCare::from_bits(0b1000_0001)),
        Err(Error::InvalidDontCare { dim: 7 })
    );
    assert_eq!(rb.len(), 3);
    rb.clear();
    assert!(!rb.has_dont_care());
}

/// A don't care needs no value in its universe: it is never located.
#[test]
fn a_dont_care_value_is_not_located() {
    let s = space::<f64>();
    let mut rb: RuleBase<f64, 3, 8> = RuleBase::new();
    let rule = Rule {
        antecedents: [99.0, 0.0, 1.0],
        q: 1.0,
        provenance: Provenance::Learned,
    };
    assert!(rb.push(&s, rule).is_err());
    assert_eq!(rb.push_dont_care(&s, rule, DontCare::NONE.with(0)), Ok(0));
    let c = Five::new(&s, &rb).conclusion(&[0.3, 0.0, 1.0]).unwrap();
    assert_eq!((c.hit, c.value), (Some(0), 1.0));
}

/// A learner on the universe points of `space`: inserts past ΔQ ∉ [−1, 1], updates by weight
/// above 0.001.
fn learner(space: &Space<f64, 3, P>) -> friq_core::learner::Learner<f64, 3, P> {
    use friq_core::learner::{Grid, Learner, LearnerConfig, UpdateMode};
    let grid = |k: usize| Grid::new(space.universe(k).unwrap().points(), 0.001, k as u8).unwrap();
    let config = LearnerConfig {
        alpha: 0.5,
        gamma: 0.9,
        insert_above: 1.0,
        insert_below: -1.0,
        weight_threshold: 0.001,
        exclude_newest: false,
        mode: UpdateMode::Reference,
        capacity: N,
    };
    Learner::new(config, [grid(0), grid(1), grid(2)]).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, .. ProptestConfig::default() })]

    /// A learning step at `(s, a)` updates a base with a don't care as the base with the rule
    /// moved to `(s, a)`, consequent for consequent, through the host's cache or not (with
    /// `Q(s', a')` given: the two bases differ at other points); a rule it inserts is fully
    /// specified.
    #[test]
    fn learning_treats_a_dont_care_as_the_moved_rule(
        spec in prop::collection::vec(rule_strategy(), 1..60),
        marked in any::<usize>(), k in 0usize..2,
        q in (0usize..41, 0usize..41, 0usize..3),
        q_next in -50.0f64..50.0,
        reward in -3.0f64..3.0,
        cached in any::<bool>(),
    ) {
        use friq_core::learner::{Experience, Known, UpdateKind};
        let s = space::<f64>();
        let marked = marked % spec.len();
        let mut dc = build(&s, &spec, marked, k, None);
        let mut moved = build(&s, &spec, marked, k, Some(q));
        let prev = point(&s, q);
        let t = Experience { prev: &prev, reward, next: &prev };
        let known = Known::default().q_next(q_next);
        let step = |rb: &mut RuleBase<f64, 3, N>| {
            let mut cache = StateWeightCache::default();
            let mut l = learner(&s);
            if cached {
                l.update_with(&s, rb, t, known, &mut cache, |_| {}).unwrap()
            } else {
                l.update(&s, rb, t, known).unwrap()
            }
        };
        let (a, b) = (step(&mut dc), step(&mut moved));
        prop_assert_eq!(a.delta_q.to_bits(), b.delta_q.to_bits());
        prop_assert_eq!(a.kind, b.kind);
        prop_assert_eq!(dc.len(), moved.len());
        for (x, y) in dc.q().iter().zip(moved.q()) {
            prop_assert_eq!(x.to_bits(), y.to_bits());
        }
        if let UpdateKind::Inserted(id) = a.kind {
            prop_assert_eq!(dc.dont_care(id), DontCare::NONE);
        }
    }
}
