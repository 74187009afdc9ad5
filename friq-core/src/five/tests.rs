extern crate std;
use super::greedy_memo::*;
use super::kernel::*;
use super::lanes::*;
use super::shepard::*;
use super::*;
use crate::policy::with_action;
use crate::rule::{Provenance, Rule};
use crate::space::PowerMode;
use crate::space::Shepard;
use crate::testing::xorshift;
use crate::universe::Universe;

type Columns<S> = std::vec::Vec<std::vec::Vec<S>>;

/// A weight memo like the host's: entries by key, extended as rules arrive; its four-slot
/// [`WeightMemo`] collides all the time.
struct ListCache<S> {
    entries: std::vec::Vec<(u128, Columns<S>, std::vec::Vec<LaneSum<S>>)>,
    memo: std::vec::Vec<(u64, S)>,
}

impl<S: Scalar> Default for ListCache<S> {
    fn default() -> Self {
        Self {
            entries: std::vec::Vec::new(),
            memo: std::vec![(0, S::ZERO); 4],
        }
    }
}

impl<S: Scalar> WeightCache<S> for ListCache<S> {
    fn prepare(
        &mut self,
        key: u128,
        _epoch: u64,
        n: usize,
        actions: usize,
        mut fill: impl FillWeights<S>,
    ) -> Option<usize> {
        let h = match self.entries.iter().position(|e| e.0 == key) {
            Some(h) => h,
            None => {
                let columns = std::vec![std::vec::Vec::new(); actions];
                let sums = std::vec![LaneSum::default(); actions];
                self.entries.push((key, columns, sums));
                self.entries.len() - 1
            }
        };
        let e = &mut self.entries[h];
        let mut row = std::vec![S::ZERO; actions];
        for r in e.1[0].len()..n {
            fill(r, &mut row, &mut WeightMemo::new(&mut self.memo));
            for ((column, sum), &w) in e.1.iter_mut().zip(e.2.iter_mut()).zip(&row) {
                column.push(w);
                sum.add(r, w);
            }
        }
        Some(h)
    }
    fn column(&self, h: usize, a: usize) -> Option<(&[S], S)> {
        let e = self.entries.get(h)?;
        Some((&e.1[a], e.2[a].total()))
    }
}

/// A memoised weight is the computed one bit for bit, whatever collides in the slots; keys are
/// bit patterns (so the two zeros differ), and the one pattern without a key is computed
/// every time.
#[test]
fn weight_memo_returns_the_computed_weight() {
    let weight = |d2: f64| 1.0 / (d2.sqrt() * d2.sqrt() * d2.sqrt());
    let mut slots = [(0u64, 0.0f64); 5];
    let mut memo = WeightMemo::new(&mut slots);
    assert_eq!(memo.slots.len(), 4, "the power-of-two prefix");
    let inputs = [
        0.25,
        0.5,
        0.25,
        3.0,
        1e-300,
        0.0,
        -0.0,
        0.0,
        f64::INFINITY,
        f64::NAN,
        f64::from_bits(u64::MAX),
        0.5,
    ];
    for round in 0..3 {
        for &d2 in &inputs {
            let mut calls = 0;
            let got = memo.weight(d2, |x| {
                calls += 1;
                weight(x)
            });
            let want = weight(d2);
            assert!(
                got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
                "round {round}: weight({d2:e}) = {got:e}, computed {want:e}"
            );
            if d2.to_bits() == u64::MAX {
                assert_eq!(calls, 1, "the pattern without a key is never kept");
            }
        }
    }
    // The zeros' weights are +∞ and −∞: both kept apart.
    assert_eq!(memo.weight(0.0, weight), f64::INFINITY);
    assert_eq!(memo.weight(-0.0, weight), f64::NEG_INFINITY);
    assert!(memo.misses() > 0);
    // How often `times` lookups of one distance compute it, and the memo's misses.
    let computed = |slots: &mut [(u64, f64)], times: usize| {
        let mut memo = WeightMemo::new(slots);
        let mut calls = 0;
        for _ in 0..times {
            memo.weight(2.0, |x| {
                calls += 1;
                weight(x)
            });
        }
        (calls, memo.misses())
    };
    // Repeats of one distance compute it once.
    assert_eq!(computed(&mut [(0, 0.0); 64], 10), (1, 1));
    // Too few slots, or none: everything computed, nothing kept.
    assert_eq!(computed(&mut [], 3), (3, 0));
    assert_eq!(computed(&mut [(0, 0.0)], 3), (3, 0));
    let mut none = WeightMemo::<f64>::none();
    assert_eq!(none.weight(4.0, weight).to_bits(), weight(4.0).to_bits());
    assert_eq!(none.misses(), 0);
}

/// Split sums (`f32`'s four lanes, `FastF32`'s eight): the cached conclusions and action
/// values are the direct ones bit for bit, across block boundaries and partial last lanes,
/// while rules arrive one by one; and every value stays within the consequents' range.
#[test]
fn split_sums_agree_cached_and_direct() {
    split_sums_agree::<f32>(4);
    #[cfg(feature = "fast-math")]
    split_sums_agree::<crate::fast_math::FastF32>(8);
}

fn split_sums_agree<F: Scalar>(lanes: usize) {
    let u = || Universe::<F, 64>::generate(33, F::from_f64(0.0625), &[], 0).unwrap();
    let actions = [F::from_f64(-1.0), F::ZERO, F::ONE];
    let shepard = Shepard {
        power: 3,
        mode: PowerMode::Multiplied,
    };
    let space: Space<F, 3, 64> = Space::new([u(), u(), u()], &actions, shepard).unwrap();
    let mut rules: RuleBase<F, 3, 256> = RuleBase::default();
    let mut cache = ListCache::<F>::default();
    let mut next = xorshift(0x2545_f491_4f6c_dd1d);
    let at = |i: u64| F::from_f64(-1.0 + 0.0625 * (i % 33) as f64);
    assert_eq!(<F as Scalar>::SUM_LANES, lanes);
    for n in 1..=150u64 {
        let rule = Rule {
            antecedents: [at(next()), at(next()), actions[next() as usize % 3]],
            q: F::from_f64((next() % 2000) as f64 - 1000.0),
            provenance: Provenance::Learned,
        };
        rules.push(&space, rule).unwrap();
        // Odd universe points: never a rule.
        let state = [at(2 * (next() % 16) + 1), at(2 * (next() % 16) + 1)];
        let (mut direct, mut cached) = ([F::ZERO; 3], [F::ZERO; 3]);
        Five::new(&space, &rules)
            .action_values(&state, &mut direct)
            .unwrap();
        Five::new(&space, &rules)
            .with_cache(&mut cache)
            .action_values(&state, &mut cached)
            .unwrap();
        let lo = rules
            .q()
            .iter()
            .fold(F::ZERO, |m, &q| if q < m { q } else { m });
        let hi = rules
            .q()
            .iter()
            .fold(F::ZERO, |m, &q| if q > m { q } else { m });
        for a in 0..3 {
            let bits = |x: F| x.to_f64().to_bits();
            assert_eq!(bits(direct[a]), bits(cached[a]), "{n} rules, action {a}");
            let x = [state[0], state[1], actions[a]];
            let c = Five::new(&space, &rules).conclusion(&x).unwrap().value;
            let located = space.locate(&x).unwrap();
            let cc = Five::new(&space, &rules)
                .with_cache(&mut cache)
                .conclusion(&located)
                .unwrap();
            assert_eq!((bits(c), bits(cc.value)), (bits(direct[a]), bits(c)));
            let slack = F::from_f64(1e-3);
            assert!(lo - slack <= c && c <= hi + slack, "{n} rules: {c:?}");
        }
    }
    assert!(rules.len() > 100);
}

/// `w[i]` to `den[(start + i) mod k]` and `w[i]·q[i]` to `num[(start + i) mod k]`, one rule
/// at a time: what every way of adding split sums must give, bit for bit.
fn lanes_one_by_one(k: usize, start: usize, w: &[f32], q: &[f32]) -> ([f32; 8], [f32; 8]) {
    let (mut num, mut den) = ([0.5f32; 8], [0.25f32; 8]);
    for (i, (&wi, &qi)) in w.iter().zip(q).enumerate() {
        num[(start + i) % k] += wi * qi;
        den[(start + i) % k] += wi;
    }
    (num, den)
}

/// 41 weights and consequents whose sums round differently in different orders.
fn lane_terms(seed: u64) -> ([f32; 41], [f32; 41]) {
    let mut next = xorshift(seed);
    let mut term = || (next() % 100_000) as f32 / 7.0 + 1.0 / ((next() % 997) as f32 + 1.0);
    let w = core::array::from_fn(|_| term());
    let q = core::array::from_fn(|_| term() - 5000.0);
    (w, q)
}

/// The written-out lanes (used on 32-bit Arm) add whole groups as one rule at a time would,
/// for two, four and eight lanes, in each of their three forms, and take nothing at an
/// unaligned start.
#[test]
fn unrolled_lanes_add_as_one_by_one() {
    for k in [2, 4, 8] {
        for n in 0..=41 {
            let (w, q) = lane_terms(0x9e37_79b9 + n as u64);
            let (w, q) = (&w[..n], &q[..n]);
            for start in [0, k, 3 * k, 1, k + 1] {
                let (num_ref, den_ref) = lanes_one_by_one(k, start, w, q);
                let (only_num, _) = lanes_one_by_one(k, start, w, q);
                let (mut num, mut den) = ([0.5f32; 8], [0.25f32; 8]);
                let taken = groups_unrolled(Some(&mut num), Some(&mut den), k, start, w, q);
                let (mut num1, mut den1) = ([0.5f32; 8], [0.25f32; 8]);
                let taken1 = groups_unrolled(Some(&mut num1), None, k, start, w, q);
                let taken2 = groups_unrolled(None, Some(&mut den1), k, start, w, q);
                let whole = if start % k == 0 { n / k * k } else { 0 };
                assert_eq!(
                    (taken, taken1, taken2),
                    (whole, whole, whole),
                    "{k} {n} {start}"
                );
                for (i, (&wi, &qi)) in w.iter().zip(q).enumerate().skip(taken) {
                    for (a, b) in [(&mut num, &mut den), (&mut num1, &mut den1)] {
                        a[(start + i) % k] += wi * qi;
                        b[(start + i) % k] += wi;
                    }
                }
                let bits = |x: [f32; 8]| x.map(f32::to_bits);
                assert_eq!(
                    bits(num),
                    bits(num_ref),
                    "{k} lanes, {n} rules from {start}"
                );
                assert_eq!(
                    bits(den),
                    bits(den_ref),
                    "{k} lanes, {n} rules from {start}"
                );
                assert_eq!(
                    bits(num1),
                    bits(only_num),
                    "{k} lanes, {n} rules from {start}"
                );
                assert_eq!(
                    bits(den1),
                    bits(den_ref),
                    "{k} lanes, {n} rules from {start}"
                );
            }
        }
    }
}

/// `LaneSum`'s own adding (loops over the lanes on hosts) is one rule at a time too, for
/// `f32`'s four lanes, aligned or not, in every form.
#[test]
fn lane_sums_add_as_one_by_one() {
    assert_eq!(<f32 as Scalar>::SUM_LANES, 4);
    for n in 0..=41 {
        let (w, q) = lane_terms(0x51_7cc1 + n as u64);
        let (w, q) = (&w[..n], &q[..n]);
        for start in [0, 4, 12, 1, 6] {
            let (num_ref, den_ref) = lanes_one_by_one(4, start, w, q);
            let fresh = |init: f32| LaneSum {
                lanes: [init; MAX_LANES],
            };
            let (mut num, mut den) = (fresh(0.5), fresh(0.25));
            LaneSum::add_weighted(&mut num, &mut den, start, w, q);
            let (mut num1, mut den1) = (fresh(0.5), fresh(0.25));
            num1.add_products(start, w, q);
            den1.add_all(start, w);
            let bits = |x: LaneSum<f32>| x.lanes.map(f32::to_bits);
            let want = |x: [f32; 8]| x.map(f32::to_bits);
            for (got, want_) in [
                (num, num_ref),
                (num1, num_ref),
                (den, den_ref),
                (den1, den_ref),
            ] {
                assert_eq!(bits(got), want(want_), "{n} rules from {start}");
            }
            let total = ((num_ref[0] + num_ref[1]) + (num_ref[2] + num_ref[3])).to_bits();
            assert_eq!(num.total().to_bits(), total, "{n} rules from {start}");
        }
    }
}

/// The fused loops (chunks of `CHUNK` or `WIDE` rules, the host's, each chunk's terms added
/// at once or after the next chunk's weights) and the blocked ones (blocks of `BLOCK`, the
/// Cortex-M4F's) give the same bits for every rule count, in whole and partial chunks and
/// blocks, for every power, and find the same first non-finite weight when the query sits on
/// a rule's point.
fn fused_and_blocked_agree<S: Scalar>() {
    let u = || Universe::<S, 64>::generate(33, S::from_f64(0.0625), &[], 0).unwrap();
    let actions = [S::from_f64(-1.0), S::ZERO, S::ONE];
    let shepards = [(3, PowerMode::Multiplied), (2, PowerMode::Multiplied)]
        .into_iter()
        .chain([(5, PowerMode::Multiplied), (4, PowerMode::Multiplied)])
        .chain([(3, PowerMode::Exact)]);
    for (power, mode) in shepards {
        let space: Space<S, 3, 64> =
            Space::new([u(), u(), u()], &actions, Shepard { power, mode }).unwrap();
        let mut rules: RuleBase<S, 3, 256> = RuleBase::default();
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        let at = |i: u64| S::from_f64(-1.0 + 0.0625 * (i % 33) as f64);
        let bits = |x: S| x.to_f64().to_bits();
        for n in 1..=140u64 {
            let rule = Rule {
                antecedents: [at(next()), at(next()), actions[next() as usize % 3]],
                q: S::from_f64((next() % 2000) as f64 - 1000.0),
                provenance: Provenance::Learned,
            };
            rules.push(&space, rule).unwrap();
            // Odd points are never a rule's; every seventh query sits on the last rule.
            let last = rules.rule(rules.len() - 1).unwrap().antecedents;
            let x = if n % 7 == 0 {
                last
            } else {
                let odd = |v: u64| at(2 * (v % 16) + 1);
                [odd(next()), odd(next()), actions[next() as usize % 3]]
            };
            let located = space.locate(&x).unwrap();
            let blocked = shepard_blocked(&space, &rules, &located.ve);
            let what = (power, n, x.map(|v| v.to_f64()));
            for fused in [
                shepard_fused::<S, 3, 256, 64, CHUNK, false>(&space, &rules, &located.ve),
                shepard_fused::<S, 3, 256, 64, CHUNK, true>(&space, &rules, &located.ve),
                shepard_fused::<S, 3, 256, 64, WIDE, false>(&space, &rules, &located.ve),
                shepard_fused::<S, 3, 256, 64, WIDE, true>(&space, &rules, &located.ve),
            ] {
                assert_eq!(fused.hit, blocked.hit, "{what:?}");
                assert_eq!(bits(fused.value), bits(blocked.value), "{what:?}");
            }
            let (mut vf, mut vb) = ([S::ZERO; 3], [S::ZERO; 3]);
            let pending = [0u16, 1, 2];
            let zf = pending_fused(&space, &rules, &located.ve, &pending, &mut vf);
            let zb = pending_blocked(&space, &rules, &located.ve, &pending, &mut vb);
            assert_eq!(zf, zb, "{what:?}");
            if !zf {
                assert_eq!(vf.map(bits), vb.map(bits), "{what:?}");
            }
        }
    }
}

#[test]
fn fused_and_blocked_loops_agree_f64() {
    fused_and_blocked_agree::<f64>();
}

#[test]
fn fused_and_blocked_loops_agree_f32() {
    fused_and_blocked_agree::<f32>();
}

#[cfg(feature = "fixed")]
#[test]
fn fused_and_blocked_loops_agree_fixed_point() {
    fused_and_blocked_agree::<crate::fixed_point::Fx32>();
}

#[cfg(feature = "fast-math")]
#[test]
fn fused_and_blocked_loops_agree_split_sums() {
    fused_and_blocked_agree::<crate::fast_math::FastF32>();
}

/// Point `i mod 9` of the nine-point universes of [`greedy_space`].
fn grid_point(i: u64) -> f64 {
    -1.0 + 0.25 * (i % 9) as f64
}

/// Two nine-point state universes on [−1, 1], the action universe `ua` with `actions`.
fn greedy_space(ua: Universe<f64, 64>, actions: &[f64]) -> Space<f64, 3, 64> {
    let u = || Universe::<f64, 64>::generate(9, 0.25, &[], 0).unwrap();
    Space::new(
        [u(), u(), ua],
        actions,
        Shepard {
            power: 3,
            mode: PowerMode::Multiplied,
        },
    )
    .unwrap()
}

/// The conclusion the greedy pass handed on for action `also` at `state` is the direct one,
/// bit for bit.
fn assert_direct(
    space: &Space<f64, 3, 64>,
    rules: &RuleBase<f64, 3, 256>,
    state: &Located<f64, 3>,
    also: usize,
    handed: Conclusion<f64>,
    step: usize,
) {
    let full = with_action(space, state, also).unwrap();
    let direct = Five::new(space, rules).conclusion(&full).unwrap();
    assert_eq!(
        (handed.hit, handed.value.to_bits()),
        (direct.hit, direct.value.to_bits()),
        "step {step}"
    );
}

/// Appends a learned rule at `antecedents` with consequent `q`; its index.
fn push_learned(
    space: &Space<f64, 3, 64>,
    rules: &mut RuleBase<f64, 3, 256>,
    antecedents: [f64; 3],
    q: f64,
) -> usize {
    let rule = Rule {
        antecedents,
        q,
        provenance: Provenance::Learned,
    };
    rules.push(space, rule).unwrap()
}

/// The greedy choice `g` and its hit are the memo-less ones at `state`, bit for bit.
fn assert_memoless(
    space: &Space<f64, 3, 64>,
    rules: &RuleBase<f64, 3, 256>,
    state: &Located<f64, 3>,
    (g, hit): (Greedy<f64>, Option<usize>),
    step: usize,
) {
    let plain = Five::new(space, rules).best_action(state).unwrap();
    assert_eq!(
        (g.action, g.value.to_bits()),
        (plain.action, plain.value.to_bits()),
        "step {step}"
    );
    let chosen = with_action(space, state, g.action).unwrap();
    assert_eq!(hit, rules.exact(&chosen.index), "step {step}");
}

/// The greedy memo, kept across evaluations at a few repeating cells while consequents
/// change and rules arrive (misses turning into hits), gives the memo-less choice bit for bit
/// and the chosen cell's exact hit.
#[test]
fn greedy_memo_is_the_memoless_choice() {
    let ua = Universe::<f64, 64>::generate(9, 0.25, &[], 0).unwrap();
    let space = greedy_space(ua, &[-1.0, 0.0, 1.0]);
    let point = grid_point;
    let mut rules: RuleBase<f64, 3, 256> = RuleBase::default();
    let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
    push_learned(&space, &mut rules, [-1.0, -1.0, -1.0], 0.0);
    push_learned(&space, &mut rules, [1.0, 1.0, 1.0], 5.0);
    let (mut memo, mut cache) = (GreedyMemo::default(), ListCache::default());
    let (mut from_memo, mut hits) = (0, 0);
    let (mut concluded_count, mut interpolated) = (0, 0);
    for step in 0..4000 {
        let cell = next() % 3;
        let state = space.locate_state(&[point(cell), point(cell * 2)]).unwrap();
        let before = memo;
        let also = step % 3;
        let GreedyStep {
            greedy: g,
            hit,
            also: concluded,
        } = best_action_hit(&space, &rules, &state, &mut cache, &mut memo, Some(also)).unwrap();
        // The conclusion the pass hands on for `also` is the learner's, bit for bit.
        if let Some(c) = concluded {
            assert_direct(&space, &rules, &state, also, c, step);
            let full = with_action(&space, &state, also).unwrap();
            let learner = conclusion_cached(&space, &rules, &full, None, &mut cache);
            assert_eq!(learner.unwrap(), c, "step {step}");
            concluded_count += 1;
            interpolated += usize::from(c.hit.is_none());
        }
        assert_memoless(&space, &rules, &state, (g, hit), step);
        from_memo += usize::from(before.valid && before.cell[..2] == state.index[..2]);
        hits += usize::from(hit.is_some());
        let r = next();
        if r.is_multiple_of(5) && rules.len() < 200 {
            let a = space.actions()[(r >> 8) as usize % 3];
            push_learned(
                &space,
                &mut rules,
                [point(r >> 16), point(r >> 24), a],
                (r >> 32) as f64 / 1e9,
            );
        } else if let Some(q) = rules.q_mut().get_mut((r >> 8) as usize % 2) {
            *q += 0.5;
        }
    }
    assert!(
        from_memo > 1000 && hits > 100,
        "{from_memo} from the memo, {hits} hits"
    );
    assert!(
        concluded_count > 3000 && interpolated > 1000,
        "{concluded_count} conclusions handed on, {interpolated} interpolated"
    );
}

/// The greedy memo's bounds, kept across evaluations at a few cells while single consequents
/// change by steps of every size and sign (reported as the learner's are), rules arrive,
/// and now and then consequents change unreported or many at once: every bound holds the
/// value it bounds, every choice is the memo-less one bit for bit, and bounds spare values.
#[test]
fn greedy_memo_bounds_hold_their_values() {
    let ua = Universe::<f64, 64>::generate(9, 0.25, &[], 0).unwrap();
    let space = greedy_space(ua, &[-1.0, 0.0, 1.0]);
    let point = grid_point;
    let mut rules: RuleBase<f64, 3, 256> = RuleBase::default();
    let mut next = xorshift(0x51af_d7ed_558c_cd27);
    let push = |rules: &mut RuleBase<f64, 3, 256>, x: f64, y: f64, a: f64, q: f64| {
        push_learned(&space, rules, [x, y, a], q)
    };
    for (i, a) in [-1.0, 0.0, 1.0].into_iter().enumerate() {
        push(&mut rules, -1.0, -1.0, a, -(i as f64));
        push(&mut rules, 1.0, 1.0, a, i as f64);
        push(&mut rules, point(3), point(5), a, 0.5);
    }
    // One action's rule at each of the three cells the run keeps to: the other two actions
    // are interpolated there.
    for cell in 0..3u64 {
        push(&mut rules, point(cell + 1), point(cell * 2 + 1), -1.0, -1.0);
    }
    let states: std::vec::Vec<_> = (0..3u64)
        .map(|c| {
            space
                .locate_state(&[point(c + 1), point(c * 2 + 1)])
                .unwrap()
        })
        .collect();
    let (mut memo, mut cache) = (GreedyMemo::default(), ListCache::default());
    let (mut checked, mut below) = (0, 0);
    let mut cell = 0;
    for step in 0..6000 {
        let r = next();
        if r.is_multiple_of(8) {
            cell = (r >> 3) as usize % 3;
        }
        let state = states[cell];
        let also = Some((r >> 5) as usize % 3).filter(|_| r.is_multiple_of(5));
        let GreedyStep {
            greedy: g,
            hit,
            also: handed,
        } = best_action_hit(&space, &rules, &state, &mut cache, &mut memo, also).unwrap();
        assert_memoless(&space, &rules, &state, (g, hit), step);
        if let (Some(a), Some(c)) = (also, handed) {
            assert_direct(&space, &rules, &state, a, c, step);
        }
        // The learner's kind of change: one consequent, most often the chosen one's rule,
        // by a step of any size and sign.
        let r = next();
        let rule = match hit {
            Some(h) if !r.is_multiple_of(3) => h,
            _ => (r >> 8) as usize % rules.len(),
        };
        let size = [1e-9, 1e-3, 0.1, 3.0, 1e4][(r >> 20) as usize % 5];
        let change = size * (((r >> 24) % 2001) as f64 / 1000.0 - 1.0);
        let old = rules.q()[rule];
        rules.q_mut()[rule] = old + change;
        memo.wrote(&rules, rule, old);
        match (r >> 40) % 64 {
            0 => {
                // Unreported: the next evaluation must notice by the count.
                let i = (r >> 48) as usize % rules.len();
                rules.q_mut()[i] += 0.25;
            }
            1 if rules.len() < 200 => {
                let a = space.actions()[(r >> 46) as usize % 3];
                let id = push(&mut rules, point(r >> 50), point(r >> 54), a, -2.0);
                memo.rewritten(&rules, rules.q()[id].abs());
            }
            2 => {
                for q in rules.q_mut().iter_mut().step_by(3) {
                    *q *= -1.5;
                }
                memo.forget();
            }
            _ => {}
        }
        // Every bound the memo still trusts holds the value it bounds, at the consequents now.
        let trusted = memo.valid
            && memo.writes == rules.q_writes()
            && memo.q_len == rules.len()
            && memo.rules == rules.len();
        if let (Some(q_max), true) = (memo.q_max, trusted) {
            memo.move_bounds(&cache);
            let memo_state = states
                .iter()
                .find(|s| s.index[..2] == memo.cell[..2])
                .copied()
                .unwrap();
            let largest = rules.q().iter().fold(0.0f64, |m, q| m.max(q.abs()));
            assert!(
                largest <= q_max,
                "step {step}: |q| up to {largest}, q_max {q_max}"
            );
            let mut values = [0.0; 3];
            for (a, v) in values.iter_mut().enumerate() {
                let full = with_action(&space, &memo_state, a).unwrap();
                *v = Five::new(&space, &rules)
                    .with_cache(&mut cache)
                    .conclusion(&full)
                    .unwrap()
                    .value;
            }
            for (a, &v) in values.iter().enumerate() {
                if let Some((lo, hi)) = memo.bound(a).and_then(|b| b.range(rules.len(), q_max)) {
                    assert!(lo <= v && v <= hi, "step {step}: {v} outside [{lo}, {hi}]");
                    checked += 1;
                    below += usize::from(values.iter().any(|&o| hi < o));
                }
            }
        }
    }
    let spared = memo.gate.spared_in_all;
    assert!(
        checked > 600 && below > 300 && spared > 250,
        "{checked} bounds checked, {below} below another value, {spared} values spared"
    );
}

/// More actions than the greedy memo keeps: every step is computed afresh, the choice and
/// its hit are the memo-less ones, and a conclusion is handed on only for the first
/// `MEMO_ACTIONS` actions, bit for bit the direct one.
#[test]
fn greedy_step_with_more_actions_than_the_memo_keeps() {
    let ua = Universe::<f64, 64>::generate(21, 0.1, &[], 2).unwrap();
    let actions: std::vec::Vec<f64> = (0..11).map(|i| -1.0 + 0.2 * f64::from(i)).collect();
    let space = greedy_space(ua, &actions);
    let point = grid_point;
    let mut rules: RuleBase<f64, 3, 256> = RuleBase::default();
    let mut next = xorshift(0x2545_f491_4f6c_dd1d);
    let (mut memo, mut cache) = (GreedyMemo::default(), ListCache::default());
    let (mut concluded, mut hits) = (0, 0);
    for step in 0..600 {
        let r = next();
        if rules.len() < 120 {
            let rule = Rule {
                antecedents: [point(r), point(r >> 8), actions[(r >> 16) as usize % 11]],
                q: (r >> 32) as f64 / 1e9,
                provenance: Provenance::Learned,
            };
            rules.push(&space, rule).unwrap();
        }
        let state = space
            .locate_state(&[point(r >> 40), point(r >> 48)])
            .unwrap();
        let also = step % 11;
        let GreedyStep {
            greedy: g,
            hit,
            also: handed,
        } = best_action_hit(&space, &rules, &state, &mut cache, &mut memo, Some(also)).unwrap();
        assert!(!memo.valid, "step {step}");
        let plain = Five::new(&space, &rules).best_action(&state).unwrap();
        assert_eq!(
            (g.action, g.value.to_bits()),
            (plain.action, plain.value.to_bits()),
            "step {step}"
        );
        let chosen = with_action(&space, &state, g.action).unwrap();
        // Hits are kept for the first `MEMO_ACTIONS` actions only.
        let kept = rules
            .exact(&chosen.index)
            .filter(|_| g.action < MEMO_ACTIONS);
        assert_eq!(hit, kept, "step {step}");
        hits += usize::from(hit.is_some());
        if also >= MEMO_ACTIONS {
            assert_eq!(handed, None, "step {step}");
        } else if let Some(c) = handed {
            assert_direct(&space, &rules, &state, also, c, step);
            concluded += 1;
        }
    }
    assert!(
        concluded > 200 && hits > 20,
        "{concluded} handed on, {hits} hits"
    );
}

/// The relative-weight path of fixed point against `f64` on the same rule base (every value on a
/// grid both types hold exactly), Shepard powers 0 to 6: conclusions and action values within
/// `tolerance` of `max |q|` (the reciprocal square root's `2^-28` and the rescalings' roundings,
/// times λ), and the same exact hits.
#[cfg(feature = "fixed")]
fn relative_weights_agree_with_f64<S: Scalar>(q_scale: f64, tolerance: f64) {
    fn build<T: Scalar>(power: u32, q_scale: f64) -> (Space<T, 3, 64>, RuleBase<T, 3, 256>) {
        let u = || Universe::<T, 64>::generate(33, T::from_f64(0.0625), &[], 0).unwrap();
        let actions = [T::from_f64(-1.0), T::ZERO, T::ONE];
        let shepard = Shepard {
            power,
            mode: PowerMode::Multiplied,
        };
        let space = Space::new([u(), u(), u()], &actions, shepard).unwrap();
        let mut rules = RuleBase::default();
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
        let at = |i: u64| T::from_f64(-1.0 + 0.0625 * (i % 33) as f64);
        for _ in 0..150 {
            let q = ((next() % 2001) as f64 - 1000.0) / 1000.0 * q_scale;
            let rule = Rule {
                antecedents: [at(next()), at(next()), actions[next() as usize % 3]],
                q: T::from_f64(q),
                provenance: Provenance::Learned,
            };
            rules.push(&space, rule).unwrap();
        }
        (space, rules)
    }
    for power in 0..=6 {
        let (space, rules) = build::<S>(power, q_scale);
        let (space64, rules64) = build::<f64>(power, q_scale);
        let (five, five64) = (Five::new(&space, &rules), Five::new(&space64, &rules64));
        let bound = q_scale * tolerance;
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        for n in 0..200u64 {
            let at = |i: u64| -1.0 + 0.03125 * (i % 65) as f64;
            let x = [
                at(next()),
                at(next()),
                [-1.0, 0.0, 1.0][next() as usize % 3],
            ];
            let x = if n % 9 == 0 {
                rules64
                    .rule(n as usize % rules64.len())
                    .unwrap()
                    .antecedents
            } else {
                x
            };
            let c = five.conclusion(&x.map(S::from_f64)).unwrap();
            let c64 = five64.conclusion(&x).unwrap();
            let what = (power, x);
            assert_eq!(c.hit, c64.hit, "{what:?}");
            let dq = (c.value.to_f64() - c64.value).abs();
            assert!(
                dq <= bound,
                "{what:?}: {} against {}",
                c.value.to_f64(),
                c64.value
            );
            let (mut v, mut v64) = ([S::ZERO; 3], [0.0; 3]);
            let state = [S::from_f64(x[0]), S::from_f64(x[1])];
            five.action_values(&state, &mut v).unwrap();
            five64.action_values(&x[..2], &mut v64).unwrap();
            for (a, b) in v.iter().zip(&v64) {
                assert!(
                    (a.to_f64() - b).abs() <= bound,
                    "{what:?}: {v:?} against {v64:?}"
                );
            }
        }
    }
}

#[cfg(feature = "fixed")]
#[test]
fn relative_weights_agree_with_f64_in_i16f16() {
    // Consequents up to 1,000 and up to 30,000 (these shifted to 28 significant bits in the sums).
    relative_weights_agree_with_f64::<crate::fixed_point::Fx16>(1000.0, 1e-6);
    relative_weights_agree_with_f64::<crate::fixed_point::Fx16>(30000.0, 1e-6);
}

#[cfg(feature = "fixed")]
#[test]
fn relative_weights_agree_with_f64_in_i32f32() {
    relative_weights_agree_with_f64::<crate::fixed_point::Fx32>(1000.0, 1e-6);
    relative_weights_agree_with_f64::<crate::fixed_point::Fx32>(1e8, 1e-6);
}
