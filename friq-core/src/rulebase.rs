//! The fixed-capacity rule base: rules in insertion order, their cached universe indices and VE
//! values, and an O(1) exact-hit index keyed by the universe indices.

use crate::error::{Error, Result};
use crate::rule::{Provenance, Rule};
use crate::scalar::Scalar;
use crate::space::Space;
use core::hash::Hasher;
use hash32::BuildHasherDefault;
use heapless::{IndexMap, Vec};

/// Hasher for packed cell keys: one multiply-xorshift of the 128-bit key. The keys are small
/// integers packed 16 bits apart, so this spreads them well and costs a few cycles.
#[derive(Default)]
pub struct CellHasher(u64);

impl Hasher for CellHasher {
    #[inline]
    fn finish(&self) -> u64 {
        self.0
    }
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }
    #[inline]
    fn write_u128(&mut self, key: u128) {
        let folded = (key as u64) ^ ((key >> 64) as u64).rotate_left(29);
        let h = folded.wrapping_mul(0x9e37_79b9_7f4a_7c15);
        // heapless keeps the low 16 bits of `finish`; the multiply mixes best into the high
        // half, so swap the halves.
        self.0 = h.rotate_left(32);
    }
}

impl hash32::Hasher for CellHasher {
    #[inline]
    fn finish32(&self) -> u32 {
        self.0 as u32
    }
}

/// Packs universe indices into one key (16 bits per antecedent, at most 8 antecedents).
#[inline]
pub fn cell_key(index: &[u16]) -> u128 {
    index
        .iter()
        .fold(0u128, |acc, &i| (acc << 16) | u128::from(i))
}

type CellIndex<const N: usize> = IndexMap<u128, u32, BuildHasherDefault<CellHasher>, N>;

/// The Q-function rule base (paper eq. (1)).
///
/// `D` is the number of antecedents (states plus action, at most 8), `N` the capacity: a power of
/// two, at least 2 and at most 65536 (the exact-hit index is a fixed-capacity hash map). The type
/// never allocates; with a large `N` it is big (about `N · (16·D + 40)` bytes), so hosts keep it on
/// the heap or in a static.
#[derive(Clone)]
pub struct RuleBase<S, const D: usize, const N: usize> {
    antecedents: Vec<[S; D], N>,
    q: Vec<S, N>,
    provenance: Vec<Provenance, N>,
    index: Vec<[u16; D], N>,
    // Structure of arrays: one column of cached VE values per antecedent, so the interpolation
    // loops read contiguous memory and vectorize.
    ve: [Vec<S, N>; D],
    cells: CellIndex<N>,
    epoch: u64,
}

impl<S: Scalar, const D: usize, const N: usize> Default for RuleBase<S, D, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<S: Scalar, const D: usize, const N: usize> RuleBase<S, D, N> {
    /// An empty rule base. Nothing is initialised beyond the hash index's slot table.
    pub const fn new() -> Self {
        const {
            assert!(D >= 1 && D <= 8, "a rule has 1 to 8 antecedents");
        }
        Self {
            antecedents: Vec::new(),
            q: Vec::new(),
            provenance: Vec::new(),
            index: Vec::new(),
            ve: [const { Vec::new() }; D],
            cells: IndexMap::new(),
            epoch: 0,
        }
    }

    /// Number of rules.
    #[inline]
    pub fn len(&self) -> usize {
        self.q.len()
    }

    /// `true` when there are no rules.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.q.is_empty()
    }

    /// The compiled capacity `N`.
    pub const fn capacity(&self) -> usize {
        N
    }

    /// Removes every rule.
    pub fn clear(&mut self) {
        self.antecedents.clear();
        self.q.clear();
        self.provenance.clear();
        self.index.clear();
        for column in &mut self.ve {
            column.clear();
        }
        self.cells.clear();
        self.epoch += 1;
    }

    /// Changes whenever rules are removed (rules are otherwise only appended and their
    /// antecedents never change), so that memoised per-rule weights know when to start over.
    #[inline]
    pub fn epoch(&self) -> u64 {
        self.epoch
    }

    /// Appends a rule at the end of the rule order, caching its universe indices and VE values.
    /// A rule on the same universe point as an earlier one is kept (FRIRL allows it), but exact
    /// hits keep resolving to the earlier rule.
    ///
    /// Returns the new rule's index.
    ///
    /// # Errors
    /// [`Error::CapacityExceeded`] when `N` rules are stored (the rule base is unchanged), or an
    /// antecedent error of [`Space::locate`].
    pub fn push<const P: usize>(
        &mut self,
        space: &Space<S, D, P>,
        rule: Rule<S, D>,
    ) -> Result<usize> {
        let full = Error::CapacityExceeded { capacity: N as u32 };
        if self.len() >= N {
            return Err(full);
        }
        if !rule.q.is_finite() {
            return Err(Error::NotFinite {
                dim: D as u8,
                value: rule.q.to_f64(),
            });
        }
        let located = space.locate(&rule.antecedents)?;
        let id = self.len();
        let key = cell_key(&located.index);
        if self.cells.get(&key).is_none() {
            self.cells.insert(key, id as u32).map_err(|_| full)?;
        }
        // Capacity was checked above, so none of these pushes can fail; map the impossible
        // failure to the same error rather than panicking.
        self.antecedents.push(rule.antecedents).map_err(|_| full)?;
        self.q.push(rule.q).map_err(|_| full)?;
        self.provenance.push(rule.provenance).map_err(|_| full)?;
        self.index.push(located.index).map_err(|_| full)?;
        for (column, &v) in self.ve.iter_mut().zip(located.ve.iter()) {
            column.push(v).map_err(|_| full)?;
        }
        Ok(id)
    }

    /// The first rule (in rule order) on exactly these universe indices, if any.
    #[inline]
    pub fn exact(&self, index: &[u16; D]) -> Option<usize> {
        self.cells.get(&cell_key(index)).map(|&i| i as usize)
    }

    /// Rule `i`, if it exists.
    pub fn rule(&self, i: usize) -> Option<Rule<S, D>> {
        Some(Rule {
            antecedents: *self.antecedents.get(i)?,
            q: *self.q.get(i)?,
            provenance: *self.provenance.get(i)?,
        })
    }

    /// All rules in rule order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = Rule<S, D>> + '_ {
        self.antecedents
            .iter()
            .zip(self.q.iter())
            .zip(self.provenance.iter())
            .map(|((&antecedents, &q), &provenance)| Rule {
                antecedents,
                q,
                provenance,
            })
    }

    /// The consequents, in rule order.
    #[inline]
    pub fn q(&self) -> &[S] {
        &self.q
    }

    /// The consequents, mutable (the learner's update step).
    #[inline]
    pub fn q_mut(&mut self) -> &mut [S] {
        &mut self.q
    }

    /// Cached VE values of antecedent `k` of every rule, in rule order (empty for `k ≥ D`).
    #[inline]
    pub fn ve_column(&self, k: usize) -> &[S] {
        self.ve.get(k).map_or(&[], |c| c.as_slice())
    }

    /// The cached VE columns, one per antecedent.
    #[inline]
    pub fn ve_columns(&self) -> [&[S]; D] {
        core::array::from_fn(|k| self.ve_column(k))
    }

    /// Cached VE values of every rule's antecedents, rule by rule (gathered from the columns).
    pub fn ve_rows(&self) -> impl ExactSizeIterator<Item = [S; D]> + '_ {
        (0..self.len()).map(|i| self.ve_of(i).unwrap_or([S::ZERO; D]))
    }

    /// Cached VE values of rule `i`'s antecedents.
    pub fn ve_of(&self, i: usize) -> Option<[S; D]> {
        let mut out = [S::ZERO; D];
        for (o, column) in out.iter_mut().zip(self.ve.iter()) {
            *o = *column.get(i)?;
        }
        Some(out)
    }

    /// Cached universe indices of every rule's antecedents.
    #[inline]
    pub fn indices(&self) -> &[[u16; D]] {
        &self.index
    }

    /// Origin of every rule.
    #[inline]
    pub fn provenance(&self) -> &[Provenance] {
        &self.provenance
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::{PowerMode, Shepard};
    use crate::universe::Universe;

    fn space() -> Space<f64, 2, 64> {
        let u = Universe::generate(41, 0.1, &[], 0).unwrap();
        let a = Universe::generate(41, 0.1, &[], 1).unwrap();
        Space::new(
            [u, a],
            &[-1.0, 1.0],
            Shepard {
                power: 2,
                mode: PowerMode::Multiplied,
            },
        )
        .unwrap()
    }

    #[test]
    fn capacity_is_an_error_not_a_panic() {
        let s = space();
        let mut rb: RuleBase<f64, 2, 2> = RuleBase::new();
        let r = |x: f64| Rule {
            antecedents: [x, 1.0],
            q: 0.0,
            provenance: Provenance::Learned,
        };
        assert_eq!(rb.push(&s, r(0.0)), Ok(0));
        assert_eq!(rb.push(&s, r(0.1)), Ok(1));
        assert_eq!(
            rb.push(&s, r(0.2)),
            Err(Error::CapacityExceeded { capacity: 2 })
        );
        assert_eq!(rb.len(), 2);
    }

    #[test]
    fn exact_hits_resolve_to_the_first_rule() {
        let s = space();
        let mut rb: RuleBase<f64, 2, 8> = RuleBase::new();
        for q in [1.0, 2.0] {
            rb.push(
                &s,
                Rule {
                    antecedents: [0.5, -1.0],
                    q,
                    provenance: Provenance::Corner,
                },
            )
            .unwrap();
        }
        let loc = s.locate(&[0.52, -1.0]).unwrap();
        assert_eq!(rb.exact(&loc.index), Some(0));
        assert_eq!(rb.len(), 2);
    }

    #[test]
    fn invalid_rules_are_rejected() {
        let s = space();
        let mut rb: RuleBase<f64, 2, 8> = RuleBase::new();
        let bad = Rule {
            antecedents: [9.0, 1.0],
            q: 0.0,
            provenance: Provenance::Learned,
        };
        assert!(matches!(
            rb.push(&s, bad),
            Err(Error::OutsideUniverse { dim: 0, .. })
        ));
        let nan_q = Rule {
            antecedents: [0.0, 1.0],
            q: f64::NAN,
            provenance: Provenance::Learned,
        };
        assert!(matches!(rb.push(&s, nan_q), Err(Error::NotFinite { .. })));
        assert!(rb.is_empty());
    }
}
