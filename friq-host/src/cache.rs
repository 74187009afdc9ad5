//! The host's memo of Shepard weights per state cell ([`friq_core::five::WeightCache`]).
//!
//! A training run asks for the greedy action at the same few quantized states thousands of
//! times. The weights there depend only on universe points, and rules are only appended, so each
//! state's weights are computed once per rule and reused; each evaluation then costs one
//! multiply-add per rule and action instead of a square root, a power and a division. The sums
//! run in the same order, so the results are the same bits.

use friq_core::five::{FillWeights, LaneSum, WeightCache, WeightMemo};
use friq_core::rulebase::CellHasher;
use friq_core::Scalar;
use std::collections::HashMap;
use std::hash::BuildHasherDefault;

/// Most weights kept (over all states) before new states are no longer memoised: 16 M values,
/// 128 MiB in f64.
pub const MAX_CACHED_WEIGHTS: usize = 1 << 24;

#[derive(Clone, Debug, Default)]
struct Entry<S> {
    /// One column of weights per action, in rule order.
    columns: Vec<Vec<S>>,
    /// Sum of each column, added in rule order.
    sums: Vec<LaneSum<S>>,
}

/// The first number of slots of the weights memoised by squared distance ([`WeightMemo`]): one
/// page in f64.
pub const MEMO_SLOTS_FIRST: usize = 256;

/// The most slots of the memo: 1 MiB in f64. The slots double (and start empty) whenever the
/// weights computed since the last doubling outnumber twice the slots, so a run with many
/// distinct distances gets room for them and one with few touches only a few pages.
pub const MEMO_SLOTS_MAX: usize = 1 << 16;

/// Weights per state cell, extended as rules are appended, and weights by squared distance, both
/// dropped when the rule base's epoch changes.
#[derive(Clone, Debug, Default)]
pub struct StateWeightCache<S> {
    epoch: u64,
    actions: usize,
    stored: usize,
    index: HashMap<u128, usize, BuildHasherDefault<CellHasher>>,
    entries: Vec<Entry<S>>,
    row: Vec<S>,
    /// The [`WeightMemo`]'s slots, allocated when first needed.
    memo: Vec<(u64, S)>,
    /// Weights the memo computed since its slots last doubled.
    memo_misses: usize,
}

impl<S: Scalar> WeightCache<S> for StateWeightCache<S> {
    fn prepare(
        &mut self,
        key: u128,
        epoch: u64,
        n: usize,
        actions: usize,
        mut fill: impl FillWeights<S>,
    ) -> Option<usize> {
        if epoch != self.epoch || actions != self.actions {
            self.index.clear();
            self.entries.clear();
            self.stored = 0;
            self.epoch = epoch;
            self.actions = actions;
            self.row = vec![S::ZERO; actions];
            // The memo's weights hold for one space, as the entries' do: a new epoch may come
            // with another space (another Shepard power), so the memo starts over too.
            self.memo.clear();
            self.memo_misses = 0;
        }
        if actions == 0 {
            return None;
        }
        let handle = match self.index.get(&key) {
            Some(&h) => h,
            None => {
                if self.stored + n * actions > MAX_CACHED_WEIGHTS {
                    return None;
                }
                // Room for the rules there are and as many again, so that appended rules
                // rarely reallocate.
                let room = (2 * n).max(64);
                self.entries.push(Entry {
                    columns: (0..actions).map(|_| Vec::with_capacity(room)).collect(),
                    sums: vec![LaneSum::default(); actions],
                });
                let h = self.entries.len() - 1;
                self.index.insert(key, h);
                h
            }
        };
        let entry = &mut self.entries[handle];
        let have = entry.columns.first().map_or(0, Vec::len);
        if have > n {
            // Fewer rules than memoised without an epoch change cannot happen; start over rather
            // than answer from stale weights.
            self.stored -= have * actions;
            entry.columns.iter_mut().for_each(Vec::clear);
            entry.sums.iter_mut().for_each(|s| *s = LaneSum::default());
        }
        let have = entry.columns.first().map_or(0, Vec::len);
        if have < n && self.memo.is_empty() {
            self.memo = vec![(0, S::ZERO); MEMO_SLOTS_FIRST];
        }
        let mut memo = WeightMemo::new(&mut self.memo);
        for r in have..n {
            fill(r, &mut self.row, &mut memo);
            for ((column, sum), &w) in entry
                .columns
                .iter_mut()
                .zip(entry.sums.iter_mut())
                .zip(&self.row)
            {
                sum.add(r, w);
                column.push(w);
            }
            self.stored += actions;
        }
        self.memo_misses += memo.misses();
        if self.memo_misses > 2 * self.memo.len() && self.memo.len() < MEMO_SLOTS_MAX {
            self.memo = vec![(0, S::ZERO); 2 * self.memo.len()];
            self.memo_misses = 0;
        }
        Some(handle)
    }

    fn column(&self, handle: usize, action: usize) -> Option<(&[S], S)> {
        let entry = self.entries.get(handle)?;
        Some((
            entry.columns.get(action)?.as_slice(),
            entry.sums.get(action)?.total(),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use friq_core::prelude::*;
    use rand_core::{RngCore, SeedableRng};
    use rand_pcg::Pcg64Mcg;

    /// One cache over many states and rules: the weight memo fills, collides and doubles, and
    /// every cached conclusion is still the direct one, bit for bit.
    #[test]
    fn a_growing_weight_memo_keeps_the_direct_conclusions() {
        let slope = |x: f64, s: f64| ScalingPoint {
            point: x,
            left: s,
            right: s,
        };
        // An uneven scaling function gives many distinct distances.
        let u0 = Universe::<f64, 128>::generate(101, 0.02, &[slope(-0.5, 1.0), slope(0.5, 3.0)], 0)
            .unwrap();
        let u1 = Universe::generate(101, 0.002, &[slope(0.0, 1.0)], 1).unwrap();
        let ua = Universe::generate(41, 0.1, &[slope(-1.0, 1.0), slope(1.0, 1.0)], 2).unwrap();
        let space: Space<f64, 3, 128> = Space::new(
            [u0, u1, ua],
            &[-1.0, 0.0, 1.0],
            Shepard {
                power: 3,
                mode: PowerMode::Exact,
            },
        )
        .unwrap();
        let point = |d: usize, i: u64| {
            let points = space.universe(d).unwrap().points();
            points[i as usize % points.len()]
        };
        let mut rng = Pcg64Mcg::seed_from_u64(15);
        let mut next = move || rng.next_u64();
        let mut rules: Box<RuleBase<f64, 3, 1024>> = Box::default();
        let mut cache = StateWeightCache::default();
        for round in 0..600 {
            if rules.len() < 800 {
                let r = next();
                let rule = Rule {
                    antecedents: [
                        point(0, r),
                        point(1, r >> 16),
                        space.actions()[(r >> 32) as usize % 3],
                    ],
                    q: (r >> 40) as f64 / 1e4,
                    provenance: Provenance::Learned,
                };
                rules.push(&space, rule).unwrap();
            }
            let r = next();
            let query = [
                point(0, r),
                point(1, r >> 16),
                space.actions()[(r >> 32) as usize % 3],
            ];
            let located = space.locate(&query).unwrap();
            let five = Five::new(&space, &rules);
            let direct = five.conclusion(&located).unwrap();
            let cached = five.with_cache(&mut cache).conclusion(&located).unwrap();
            assert_eq!(direct.hit, cached.hit, "round {round}");
            assert_eq!(
                direct.value.to_bits(),
                cached.value.to_bits(),
                "round {round}"
            );
        }
        assert!(
            cache.memo.len() > MEMO_SLOTS_FIRST,
            "the memo never grew: {} slots",
            cache.memo.len()
        );
    }
}
