//! Property tests of the core's invariants (proptest). Float tolerances are stated at each
//! property.

use friq_core::env::mountain_car::{MountainCar, MountainCarParams};
use friq_core::env::{GridQuantizer, LibmTrig, ObservationGrid};
use friq_core::five::{self, Weighting};
use friq_core::learner::{Grid, Large, Learner, LearnerConfig, UpdateMode};
use friq_core::policy::Policy;
use friq_core::prelude::*;
use friq_core::run::{construct, Agent, ConstructConfig, Plant, StopCriterion};
// The host's memo: the cache the cached paths run with in training.
use friq_host::cache::StateWeightCache;
use proptest::prelude::*;
use rand_core::SeedableRng;

const P: usize = 128;
const N: usize = 4096;

fn space<S: Scalar>(power: u32) -> Space<S, 3, P> {
    let flat = |x: f64, slope: f64| ScalingPoint {
        point: S::from_f64(x),
        left: S::from_f64(slope),
        right: S::from_f64(slope),
    };
    // A non-constant scaling function in dimension 0 exercises the general VE.
    let u0 = Universe::generate(
        101,
        S::from_f64(0.02),
        &[flat(-0.5, 1.0), flat(0.5, 3.0)],
        0,
    )
    .unwrap();
    let u1 = Universe::generate(101, S::from_f64(0.002), &[flat(0.0, 1.0)], 1).unwrap();
    let ua = Universe::generate(
        41,
        S::from_f64(0.1),
        &[flat(-1.0, 1.0), flat(0.0, 1.0), flat(1.0, 1.0)],
        2,
    )
    .unwrap();
    Space::new(
        [u0, u1, ua],
        &[S::from_f64(-1.0), S::ZERO, S::ONE],
        Shepard {
            power,
            mode: PowerMode::Multiplied,
        },
    )
    .unwrap()
}

/// A rule: universe indices of the two states, action index, q.
fn rule_strategy() -> impl Strategy<Value = (usize, usize, usize, f64)> {
    (0usize..101, 0usize..101, 0usize..3, -1000.0f64..1000.0)
}

fn build<S: Scalar>(
    space: &Space<S, 3, P>,
    spec: &[(usize, usize, usize, f64)],
) -> Box<RuleBase<S, 3, N>> {
    let mut rb = Box::new(RuleBase::new());
    for &(i, j, a, q) in spec {
        let ant = [
            space.universe(0).unwrap().points()[i],
            space.universe(1).unwrap().points()[j],
            space.actions()[a],
        ];
        rb.push(
            space,
            Rule {
                antecedents: ant,
                q: S::from_f64(q),
                provenance: Provenance::Learned,
            },
        )
        .unwrap();
    }
    rb
}

fn query<S: Scalar>(space: &Space<S, 3, P>, i: usize, j: usize, a: usize) -> [S; 3] {
    [
        space.universe(0).unwrap().points()[i],
        space.universe(1).unwrap().points()[j],
        space.actions()[a],
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    /// The conclusion lies within [min q, max q] (to 4 ulps of the largest |q|); an exact hit
    /// returns the first such rule's q exactly.
    #[test]
    fn conclusion_is_bounded_and_exact_hits_are_exact(
        rules in prop::collection::vec(rule_strategy(), 1..300),
        (i, j, a) in (0usize..101, 0usize..101, 0usize..3),
    ) {
        let s = space::<f64>(3);
        let rb = build(&s, &rules);
        let x = query(&s, i, j, a);
        let c = Five::new(&s, &rb).conclusion(&x).unwrap();
        let qs: Vec<f64> = rb.q().to_vec();
        let (lo, hi) = qs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &q| (l.min(q), h.max(q)));
        let slack = 4.0 * f64::EPSILON * lo.abs().max(hi.abs());
        prop_assert!(c.value >= lo - slack && c.value <= hi + slack, "{} outside [{lo}, {hi}]", c.value);
        let first = rules.iter().position(|&(ri, rj, ra, _)| (ri, rj, ra) == (i, j, a));
        prop_assert_eq!(c.hit, first);
        if let Some(h) = first {
            prop_assert_eq!(c.value.to_bits(), qs[h].to_bits());
        }
    }

    /// Weights are ≥ 0 and sum to 1: within 1e-12 relative in f64 for up to 4096 rules, within
    /// 1e-4 in f32.
    #[test]
    fn weights_are_a_partition_of_unity(
        rules in prop::collection::vec(rule_strategy(), 1..4096),
        (i, j) in (0usize..101, 0usize..101),
    ) {
        let s = space::<f64>(3);
        let rb = build(&s, &rules);
        // Odd velocity indices plus the middle action are rarely rules; skip exact hits.
        let x = query(&s, i, j, 1);
        let mut w = vec![0.0; rb.len()];
        if let Weighting::Spread = Five::new(&s, &rb).weights(&x, &mut w).unwrap() {
            prop_assert!(w.iter().all(|&v| v >= 0.0));
            let sum: f64 = w.iter().sum();
            prop_assert!((sum - 1.0).abs() <= 1e-12, "sum {sum}");
        }
        let s32 = space::<f32>(3);
        let rb32 = build(&s32, &rules);
        let x32 = query(&s32, i, j, 1);
        let mut w32 = vec![0.0f32; rb32.len()];
        if let Weighting::Spread = Five::new(&s32, &rb32).weights(&x32, &mut w32).unwrap() {
            prop_assert!(w32.iter().all(|&v| v >= 0.0));
            let sum: f64 = w32.iter().map(|&v| f64::from(v)).sum();
            prop_assert!((sum - 1.0).abs() <= 1e-4, "f32 sum {sum}");
        }
    }

    /// The scaled distance is symmetric, zero on equal points, and satisfies the triangle
    /// inequality up to 4 ulps.
    #[test]
    fn scaled_distance_is_a_metric(a in -1.0f64..1.0, b in -1.0f64..1.0, c in -1.0f64..1.0) {
        let s = space::<f64>(3);
        let u = s.universe(0).unwrap();
        let d = |x, y| u.scaled_distance(x, y, 0).unwrap();
        prop_assert_eq!(d(a, b), d(b, a));
        prop_assert_eq!(d(a, a), 0.0);
        prop_assert!(d(a, c) <= d(a, b) + d(b, c) + 4.0 * f64::EPSILON * 8.0);
    }

    /// Without exact hits, the conclusion does not depend on rule order (to 1e-9 relative of the
    /// largest |q|).
    #[test]
    fn conclusion_does_not_depend_on_rule_order(
        rules in prop::collection::vec(rule_strategy(), 2..200),
        (i, j) in (0usize..101, 0usize..101),
        seed in any::<u64>(),
    ) {
        let s = space::<f64>(3);
        let x = query(&s, i, j, 1);
        prop_assume!(!rules.iter().any(|&(ri, rj, ra, _)| (ri, rj, ra) == (i, j, 1)));
        let mut shuffled = rules.clone();
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
        for k in (1..shuffled.len()).rev() {
            let m = (rand_core::RngCore::next_u64(&mut rng) % (k as u64 + 1)) as usize;
            shuffled.swap(k, m);
        }
        let a = Five::new(&s, &build(&s, &rules)).conclusion(&x).unwrap().value;
        let b = Five::new(&s, &build(&s, &shuffled)).conclusion(&x).unwrap().value;
        let scale = rules.iter().fold(1.0f64, |m, r| m.max(r.3.abs()));
        prop_assert!((a - b).abs() <= 1e-9 * scale, "{a} vs {b}");
    }

    /// The greedy pass gives, bit for bit, the conclusion at every action, cached or not.
    #[test]
    fn action_values_equal_conclusions_cached_or_not(
        rules in prop::collection::vec(rule_strategy(), 1..300),
        (i, j) in (0usize..101, 0usize..101),
    ) {
        let s = space::<f64>(3);
        let rb = build(&s, &rules);
        let state = &query(&s, i, j, 0)[..2];
        let mut direct = [0.0; 3];
        Five::new(&s, &rb).action_values(state, &mut direct).unwrap();
        let mut cache = StateWeightCache::default();
        let mut cached = [0.0; 3];
        Five::new(&s, &rb).with_cache(&mut cache).action_values(state, &mut cached).unwrap();
        Five::new(&s, &rb).with_cache(&mut cache).action_values(state, &mut cached).unwrap();
        for a in 0..3 {
            let c = Five::new(&s, &rb).conclusion(&query(&s, i, j, a)).unwrap().value;
            prop_assert_eq!(direct[a].to_bits(), c.to_bits());
            prop_assert_eq!(cached[a].to_bits(), c.to_bits());
        }
    }

    /// Memoised conclusions and weights equal the direct ones bit for bit, also after rules are
    /// appended to a cached state.
    #[test]
    fn cached_conclusions_and_weights_are_the_direct_ones(
        rules in prop::collection::vec(rule_strategy(), 1..200),
        more in prop::collection::vec(rule_strategy(), 0..50),
        (i, j, a) in (0usize..101, 0usize..101, 0usize..3),
    ) {
        let s = space::<f64>(3);
        let mut rb = build(&s, &rules);
        let mut cache = StateWeightCache::default();
        for stage in 0..2 {
            if stage == 1 {
                for &(ri, rj, ra, q) in &more {
                    let r = Rule { antecedents: query(&s, ri, rj, ra), q, provenance: Provenance::Learned };
                    rb.push(&s, r).unwrap();
                }
            }
            let x = s.locate(&query(&s, i, j, a)).unwrap();
            let direct = Five::new(&s, &rb).conclusion(&x).unwrap();
            let cached = Five::new(&s, &rb).with_cache(&mut cache).conclusion(&x).unwrap();
            prop_assert_eq!(direct.hit, cached.hit);
            prop_assert_eq!(direct.value.to_bits(), cached.value.to_bits());
            let mut w = vec![0.0; rb.len()];
            if let Weighting::Spread = Five::new(&s, &rb).weights(&query(&s, i, j, a), &mut w).unwrap() {
                let (cw, den) = Five::new(&s, &rb).with_cache(&mut cache).weight_column(&x).unwrap();
                for (r, &wr) in w.iter().enumerate() {
                    prop_assert_eq!((cw[r] / den).to_bits(), wr.to_bits());
                }
            }
        }
    }

    /// Subdivision keeps a grid sorted and free of duplicates, and snapping returns a grid value.
    #[test]
    fn grid_subdivision_keeps_the_grid_sorted_and_unique(
        observations in prop::collection::vec(-2.0f64..2.0, 1..200),
        epsilon in 0.01f64..0.5,
    ) {
        let mut g: Grid<f64, 256> = Grid::new(&[-1.0, 0.0, 1.0], epsilon, 0).unwrap();
        for o in observations {
            match g.snap(o, 0) {
                Ok(v) => prop_assert!(g.values().contains(&v)),
                Err(e) => prop_assert_eq!(e, friq_core::Error::CapacityExceeded { capacity: 256 }),
            }
            prop_assert!(g.values().windows(2).all(|w| w[0] < w[1]));
        }
    }
}

fn mountain_agent(
    capacity: usize,
    policy: Policy,
) -> (Box<Agent<f64, 3, 64, P>>, GridQuantizer<P>) {
    let flat = |x: f64| ScalingPoint {
        point: x,
        left: 1.0,
        right: 1.0,
    };
    let pg = [
        -1.5, -1.295, -1.09, -0.885, -0.68, -0.475, -0.27, -0.065, 0.14, 0.345,
    ];
    let vg = [-0.07, -0.042, -0.014, 0.014, 0.042, 0.07];
    let sp: Vec<_> = pg.iter().map(|&x| flat(x)).collect();
    let sv: Vec<_> = vg.iter().map(|&x| flat(x)).collect();
    let space = Space::new(
        [
            Universe::generate(41, 0.1, &sp, 0).unwrap(),
            Universe::generate(41, 0.005, &sv, 1).unwrap(),
            Universe::generate(41, 0.1, &[flat(-1.0), flat(0.0), flat(1.0)], 2).unwrap(),
        ],
        &[-1.0, 0.0, 1.0],
        Shepard {
            power: 3,
            mode: PowerMode::Multiplied,
        },
    )
    .unwrap();
    let learner = Learner::new(
        LearnerConfig {
            alpha: 0.5,
            gamma: 1.0,
            insert_above: 1.0,
            insert_below: -4.0,
            weight_threshold: 0.05,
            exclude_newest: true,
            mode: UpdateMode::Reference,
            capacity,
        },
        [
            Grid::new(&pg, 0.205, 0).unwrap(),
            Grid::new(&vg, 0.028, 1).unwrap(),
            Grid::new(&[-1.0, 0.0, 1.0], 1.0, 2).unwrap(),
        ],
    )
    .unwrap();
    let mut agent = Box::new(Agent::new(space, learner, policy, five::NoCache));
    for j in 0..8usize {
        let pick = |bit: usize, lo: f64, hi: f64| if (j >> bit) & 1 == 1 { hi } else { lo };
        let r = Rule {
            antecedents: [
                pick(2, -1.5, 0.345),
                pick(1, -0.07, 0.07),
                pick(0, -1.0, 1.0),
            ],
            q: 0.0,
            provenance: Provenance::Corner,
        };
        agent.rules.push(&agent.space, r).unwrap();
    }
    let q = GridQuantizer::new(&[
        ObservationGrid::new(&pg, 0.205, 0).unwrap(),
        ObservationGrid::new(&vg, 0.028, 1).unwrap(),
    ])
    .unwrap();
    (agent, q)
}

fn run_to_end(
    capacity: usize,
    policy: Policy,
    seed: u64,
    episodes: u32,
) -> (Vec<(u32, f64, usize)>, Vec<u64>, u32) {
    let (mut agent, q) = mountain_agent(capacity, policy);
    let mut env = MountainCar::<LibmTrig>::new(MountainCarParams::default());
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let mut log = Vec::new();
    let mut refusals = 0;
    let cfg = ConstructConfig {
        max_steps: 300,
        max_episodes: episodes,
        stop: StopCriterion::frirl(-5000.0, 500.0),
    };
    construct(
        &mut agent,
        Plant {
            env: &mut env,
            quantizer: &q,
            start: &[-0.5, 0.0],
        },
        &cfg,
        &mut rng,
        &mut (),
        |r| {
            refusals += r.result.capacity_refusals;
            log.push((r.result.steps, r.result.total_reward, r.rules));
        },
    )
    .unwrap();
    let bits = agent.rules.q().iter().map(|q| q.to_bits()).collect();
    (log, bits, refusals)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    /// The same seed replays the same ε-greedy run bit for bit.
    #[test]
    fn same_seed_same_run(seed in any::<u64>(), epsilon in 0.0f64..0.3) {
        let policy = Policy::EpsilonGreedy { epsilon };
        let a = run_to_end(64, policy, seed, 4);
        let b = run_to_end(64, policy, seed, 4);
        prop_assert_eq!(a, b);
    }

    /// The learner never exceeds its capacity; a full rule base is reported and learning goes on
    /// with updates only.
    #[test]
    fn learner_respects_capacity(capacity in 8usize..40, seed in any::<u64>()) {
        let (log, _, refusals) = run_to_end(capacity, Policy::EpsilonGreedy { epsilon: 0.1 }, seed, 3);
        prop_assert!(log.iter().all(|&(_, _, rules)| rules <= capacity));
        // Rules only stop growing at the capacity because large ΔQ events are refused.
        if refusals > 0 {
            prop_assert_eq!(log.last().map(|l| l.2), Some(capacity));
        }
    }
}

#[test]
fn a_full_rule_base_is_reported_as_capacity_exceeded() {
    // Capacity of the corners alone: every large ΔQ at a new point is refused.
    let (mut agent, q) = mountain_agent(8, Policy::Greedy);
    let mut env = MountainCar::<LibmTrig>::new(MountainCarParams::default());
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
    let mut saw = 0u32;
    struct Count<'a>(&'a mut u32);
    impl friq_core::run::Observer<f64, 3> for Count<'_> {
        fn step(&mut self, r: &friq_core::run::StepRecord<'_, f64, 3>) {
            if r.update.large == Some(Large::CapacityExceeded) {
                *self.0 += 1;
            }
        }
    }
    let cfg = ConstructConfig {
        max_steps: 200,
        max_episodes: 2,
        stop: StopCriterion::frirl(-5000.0, 500.0),
    };
    construct(
        &mut agent,
        Plant {
            env: &mut env,
            quantizer: &q,
            start: &[-0.5, 0.0],
        },
        &cfg,
        &mut rng,
        &mut Count(&mut saw),
        |_| {},
    )
    .unwrap();
    assert_eq!(agent.rules.len(), 8);
    assert!(saw > 0, "large ΔQ events at new points must be reported");
}

/// A planned run's episodes, final consequents' bits and best evaluation's episode.
type PlannedRun = (Vec<(u32, f64, usize)>, Vec<u64>, Option<u32>);

/// [`run_to_end`] through `construct_planned` with `plan`.
fn planned_to_end(
    plan: &friq_core::training::Plan<'_>,
    policy: Policy,
    seed: u64,
    episodes: u32,
) -> PlannedRun {
    let (mut agent, q) = mountain_agent(64, policy);
    let mut env = MountainCar::<LibmTrig>::new(MountainCarParams::default());
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let mut log = Vec::new();
    let cfg = ConstructConfig {
        max_steps: 300,
        max_episodes: episodes,
        stop: StopCriterion::frirl(-5000.0, 500.0),
    };
    let mut replay = vec![friq_core::replay::Transition::default(); 300];
    let out = friq_core::training::construct_planned(
        &mut agent,
        Plant {
            env: &mut env,
            quantizer: &q,
            start: &[-0.5, 0.0],
        },
        &cfg,
        plan,
        &mut rng,
        &mut (),
        &mut replay,
        |r| log.push((r.result.steps, r.result.total_reward, r.rules)),
        |_, _| {},
    )
    .unwrap();
    let bits = agent.rules.q().iter().map(|q| q.to_bits()).collect();
    (log, bits, out.best.map(|b| b.episode))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, .. ProptestConfig::default() })]

    /// A plan that asks for nothing, or only for evaluations, runs `construct`'s episodes bit for
    /// bit: evaluating between episodes neither learns nor draws a random number.
    #[test]
    fn an_empty_or_evaluating_plan_runs_constructs_episodes(seed in any::<u64>(), epsilon in 0.0f64..0.3) {
        let policy = Policy::EpsilonGreedy { epsilon };
        let (log, bits, _) = run_to_end(64, policy, seed, 4);
        let empty = friq_core::training::Plan::default();
        let (a, b, best) = planned_to_end(&empty, policy, seed, 4);
        prop_assert_eq!((&log, &bits, best), (&a, &b, None));
        let starts = [-0.5, 0.0, -1.0, 0.01];
        let evaluating = friq_core::training::Plan {
            evaluation: Some(friq_core::training::Evaluation {
                every: 2,
                patience: 0,
                starts: &starts,
                max_steps: 300,
            }),
            ..empty
        };
        let (a, b, best) = planned_to_end(&evaluating, policy, seed, 4);
        prop_assert_eq!((&log, &bits), (&a, &b));
        prop_assert!(best.is_some());
    }

    /// The same seed replays the same planned run (ε decay, exploring starts, replay) bit for bit.
    #[test]
    fn same_seed_same_planned_run(seed in any::<u64>()) {
        let plan = friq_core::training::Plan {
            epsilon: Some(friq_core::schedule::EpsilonSchedule { start: 0.2, decay: 0.9, min: 0.01 }),
            starts: friq_core::schedule::StartSampler::uniform(&[-1.2, -0.07], &[0.4, 0.07], 0.5).unwrap(),
            ignore_convergence: true,
            evaluation: None,
            replay_sweeps: 1,
        };
        let a = planned_to_end(&plan, Policy::Greedy, seed, 4);
        let b = planned_to_end(&plan, Policy::Greedy, seed, 4);
        prop_assert_eq!(a, b);
    }
}
