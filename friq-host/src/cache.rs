//! The host's memo of Shepard weights per state cell ([`friq_core::five::WeightCache`]).
//!
//! A training run asks for the greedy action at the same few quantized states thousands of
//! times. The weights there depend only on universe points, and rules are only appended, so each
//! state's weights are computed once per rule and reused; each evaluation then costs one
//! multiply-add per rule and action instead of a square root, a power and a division. The sums
//! run in the same order, so the results are the same bits.

use friq_core::five::{LaneSum, WeightCache};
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

/// Weights per state cell, extended as rules are appended, dropped when the rule base's epoch
/// changes.
#[derive(Clone, Debug, Default)]
pub struct StateWeightCache<S> {
    epoch: u64,
    actions: usize,
    stored: usize,
    index: HashMap<u128, usize, BuildHasherDefault<CellHasher>>,
    entries: Vec<Entry<S>>,
    row: Vec<S>,
}

impl<S: Scalar> WeightCache<S> for StateWeightCache<S> {
    fn prepare(
        &mut self,
        key: u128,
        epoch: u64,
        n: usize,
        actions: usize,
        fill: &mut dyn FnMut(usize, &mut [S]),
    ) -> Option<usize> {
        if epoch != self.epoch || actions != self.actions {
            self.index.clear();
            self.entries.clear();
            self.stored = 0;
            self.epoch = epoch;
            self.actions = actions;
            self.row = vec![S::ZERO; actions];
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
        for r in have..n {
            fill(r, &mut self.row);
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
