//! The fixed-capacity rule base: rules in insertion order, their cached universe indices and VE
//! values, and an O(1) exact-hit index keyed by the universe indices.
//!
//! A rule may have "don't care" antecedents ([`DontCare`]): its universe index there is
//! [`DONT_CARE`] (no universe has that many points) and its cached VE value 0. The hit table keeps
//! such rules too, under a key no query has, so exact hits on them are found by a scan over the
//! rules, which only a rule base holding one pays for (see [`RuleBase::exact`]).

use crate::error::{Error, Result};
use crate::rule::{DontCare, Provenance, Rule};
use crate::scalar::Scalar;
use crate::space::{Located, Space};
use core::hash::Hasher;
use heapless::Vec;

/// [`Hasher`] for hash maps keyed by [`cell_key`]: one multiply of the folded 128-bit key. The
/// keys are small integers packed 16 bits apart; the multiply spreads them into the high bits.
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
        // std's hash maps take their bucket from the low bits: swap the well-mixed high half in.
        self.0 = folded.wrapping_mul(0x9e37_79b9_7f4a_7c15).rotate_left(32);
    }
}

/// The universe index of a don't-care antecedent in [`RuleBase::indices`]: above every index of
/// a universe (at most 65,535 points).
pub const DONT_CARE: u16 = u16::MAX;

/// Whether a rule on `cell` (with [`DONT_CARE`] where it does not care) covers the query cell
/// `query`: every cared-for antecedent on the query's universe point.
#[inline]
fn covers<const D: usize>(cell: &[u16; D], query: &[u16; D]) -> bool {
    cell.iter()
        .zip(query)
        .all(|(&c, &q)| c == q || c == DONT_CARE)
}

/// Packs universe indices into one key (16 bits per antecedent, at most 8 antecedents).
#[inline]
pub fn cell_key(index: &[u16]) -> u128 {
    index
        .iter()
        .fold(0u128, |acc, &i| (acc << 16) | u128::from(i))
}

/// The exact-hit index: open addressing with linear probing. Each slot holds a rule's index plus
/// one (0 is empty); the keys themselves are the rule base's own index column, so a slot costs 4
/// bytes. The capacity is `2 · N` slots, of which only a power-of-two prefix of at least twice the
/// number of rules is in use: it grows by doubling and rehashing, so the load stays at most ½, and
/// an empty rule base touches none of its capacity (no zeroing of unused slots, no page faults).
#[derive(Clone)]
struct CellTable<const N: usize> {
    // Pairs only to get `2 · N` slots without const-generic arithmetic; read flattened.
    slots: Vec<[u32; 2], N>,
}

/// Slots of the smallest table.
const MIN_SLOTS: usize = 4;

impl<const N: usize> CellTable<N> {
    const fn new() -> Self {
        Self { slots: Vec::new() }
    }

    fn clear(&mut self) {
        self.slots.clear();
    }

    /// The home slot of a cell in a table of `len` slots (a power of two, at least 4): the top
    /// bits of a multiplicative hash of its indices, rotated in 16 bits apart. The hash need not
    /// be injective (slots are confirmed against the rule's own indices); in u64 arithmetic it
    /// costs two instructions per antecedent, where packing a `u128` key costs several.
    #[inline]
    fn home(cell: &[u16], len: usize) -> usize {
        let packed = cell
            .iter()
            .fold(0u64, |acc, &i| acc.rotate_left(16) ^ u64::from(i));
        (packed.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> (64 - len.trailing_zeros())) as usize
    }

    /// The first rule on `query`, given every rule's indices.
    #[inline]
    fn find<const D: usize>(&self, indices: &[[u16; D]], query: &[u16; D]) -> Option<usize> {
        let slots = self.slots.as_flattened();
        if slots.is_empty() {
            return None;
        }
        let mask = slots.len() - 1;
        let mut i = Self::home(query, slots.len());
        // At most half the slots are full, so an empty slot ends every probe; the bound only
        // makes termination obvious.
        for _ in 0..slots.len() {
            let rule = slots.get(i).copied()?.checked_sub(1)? as usize;
            if indices.get(rule) == Some(query) {
                return Some(rule);
            }
            i = (i + 1) & mask;
        }
        None
    }

    /// Records rule `id` (the next rule, not yet in `indices`) as the first on `cell`, which has
    /// no rule yet. `false` only if the table cannot grow (more than `N` rules).
    fn insert<const D: usize>(&mut self, indices: &[[u16; D]], id: usize, cell: &[u16; D]) -> bool {
        let needed = (2 * (id + 1)).max(MIN_SLOTS).next_power_of_two();
        if self.slots.as_flattened().len() < needed && !self.rebuild(indices, needed) {
            return false;
        }
        self.place(cell, id)
    }

    /// Writes `id` into the first empty slot of `cell`'s probe sequence.
    fn place<const D: usize>(&mut self, cell: &[u16; D], id: usize) -> bool {
        let Ok(value) = u32::try_from(id + 1) else {
            return false;
        };
        let slots = self.slots.as_flattened_mut();
        let len = slots.len();
        if len == 0 {
            return false;
        }
        let mut i = Self::home(cell, len);
        for _ in 0..len {
            match slots.get_mut(i) {
                Some(s) if *s == 0 => {
                    *s = value;
                    return true;
                }
                Some(_) => i = (i + 1) & (len - 1),
                None => return false,
            }
        }
        false
    }

    /// Rehashes every rule into `len` slots, keeping the first rule of each cell.
    fn rebuild<const D: usize>(&mut self, indices: &[[u16; D]], len: usize) -> bool {
        self.slots.clear();
        if self.slots.resize(len / 2, [0, 0]).is_err() {
            return false;
        }
        for (rule, cell) in indices.iter().enumerate() {
            if self.find(indices, cell).is_none() && !self.place(cell, rule) {
                return false;
            }
        }
        true
    }
}

/// The Q-function rule base (paper eq. (1)).
///
/// `D` is the number of antecedents (states plus action, at most 8), `N` the capacity: a power of
/// two, at least 2 (the exact-hit table doubles up to `2 · N` slots). The type never allocates;
/// with a large `N` it is big (about `N · (18·D + 20)` bytes for f64), so hosts keep it on the
/// heap or in a static. Building one writes only its length fields: the capacity is touched as
/// rules arrive.
#[derive(Clone)]
pub struct RuleBase<S, const D: usize, const N: usize> {
    antecedents: Vec<[S; D], N>,
    q: Vec<S, N>,
    provenance: Vec<Provenance, N>,
    index: Vec<[u16; D], N>,
    // Structure of arrays: one column of cached VE values per antecedent, so the interpolation
    // loops read contiguous memory and vectorize.
    ve: [Vec<S, N>; D],
    cells: CellTable<N>,
    /// How many rules have a don't-care antecedent: while 0, FIVE runs exactly as it did before
    /// don't cares existed (one test of this count per evaluation).
    partial: u32,
    epoch: u64,
    q_writes: u64,
}

/// [`Error::InvalidDontCare`] unless every antecedent of `dont_care` is a state antecedent of a
/// rule with `D` antecedents.
fn check_dont_care<const D: usize>(dont_care: DontCare) -> Result<()> {
    let allowed = (1u16 << (D - 1)) - 1;
    let extra = u16::from(dont_care.bits()) & !allowed;
    if extra == 0 {
        Ok(())
    } else {
        Err(Error::InvalidDontCare {
            dim: extra.trailing_zeros() as u8,
        })
    }
}

/// Kept here for the callers that name it so; it lives in a module of its own, below the
/// universes, the space and the rule base alike.
pub(crate) use crate::empty_vec::empty;

impl<S: Scalar, const D: usize, const N: usize> Default for RuleBase<S, D, N> {
    /// The same empty rule base as [`RuleBase::new`], built at run time without touching the
    /// capacity: only the length fields are written, so a large rule base on the heap costs no
    /// page faults until rules arrive. Prefer it over `new` outside `const` contexts.
    fn default() -> Self {
        let () = Self::VALID;
        Self {
            antecedents: empty(),
            q: empty(),
            provenance: empty(),
            index: empty(),
            ve: core::array::from_fn(|_| empty()),
            cells: CellTable { slots: empty() },
            partial: 0,
            epoch: 0,
            // A 0 the optimiser cannot see: a plain one here (or one from `array::from_fn`, as
            // in `empty`) made it build the host's whole agent on the stack and copy it into
            // its heap allocation, touching every page of the capacity.
            q_writes: core::hint::black_box(0),
        }
    }
}

impl<S: Scalar, const D: usize, const N: usize> RuleBase<S, D, N> {
    /// The compile-time checks of `D` and `N`, evaluated by both constructors.
    const VALID: () = {
        assert!(D >= 1 && D <= 8, "a rule has 1 to 8 antecedents");
        assert!(
            N >= 2 && N.is_power_of_two(),
            "the capacity is a power of two, at least 2"
        );
    };

    /// An empty rule base, `const` so that it can live in a static (which then costs nothing
    /// until used). At run time prefer [`RuleBase::default`]: the compiler writes `new()`'s
    /// result with one `memset` over the whole capacity.
    pub const fn new() -> Self {
        let () = Self::VALID;
        Self {
            antecedents: Vec::new(),
            q: Vec::new(),
            provenance: Vec::new(),
            index: Vec::new(),
            ve: [const { Vec::new() }; D],
            cells: CellTable::new(),
            partial: 0,
            epoch: 0,
            q_writes: 0,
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
        self.partial = 0;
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
        if self.len() >= N {
            return Err(Error::CapacityExceeded { capacity: N as u32 });
        }
        if !rule.q.is_finite() {
            return Err(Error::NotFinite {
                dim: D as u8,
                value: rule.q.to_f64(),
            });
        }
        let located = space.locate(&rule.antecedents)?;
        self.push_located(rule, &located)
    }

    /// [`RuleBase::push`] of a rule whose antecedents in `dont_care` are "don't care": located
    /// in the other dimensions only (the values given there are kept, as [`RuleBase::rule`]
    /// returns them, but never read). With [`DontCare::NONE`] it is [`RuleBase::push`].
    ///
    /// ```
    /// use friq_core::prelude::*;
    /// use friq_core::space::{PowerMode, Shepard};
    /// use friq_core::universe::Universe;
    /// let u = |seed| Universe::<f64, 16>::generate(5, 0.5, &[], seed).unwrap();
    /// let shepard = Shepard { power: 2, mode: PowerMode::Multiplied };
    /// let space = Space::new([u(0), u(1), u(2)], &[-1.0, 1.0], shepard).unwrap();
    /// let mut rules: RuleBase<f64, 3, 8> = RuleBase::new();
    /// let rule = Rule { antecedents: [0.0, 0.5, 1.0], q: 2.0, provenance: Provenance::Learned };
    /// rules.push_dont_care(&space, rule, DontCare::NONE.with(1)).unwrap();
    /// assert_eq!(rules.dont_care(0), DontCare::NONE.with(1));
    /// // Any value of the second state dimension hits the rule.
    /// let at = space.locate(&[0.0, -1.0, 1.0]).unwrap();
    /// assert_eq!(rules.exact(&at.index), Some(0));
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidDontCare`] for a don't care in the action or past the last antecedent,
    /// otherwise as [`RuleBase::push`].
    pub fn push_dont_care<const P: usize>(
        &mut self,
        space: &Space<S, D, P>,
        rule: Rule<S, D>,
        dont_care: DontCare,
    ) -> Result<usize> {
        if dont_care.is_empty() {
            return self.push(space, rule);
        }
        check_dont_care::<D>(dont_care)?;
        if self.len() >= N {
            return Err(Error::CapacityExceeded { capacity: N as u32 });
        }
        let mut located = Located {
            index: [DONT_CARE; D],
            ve: [S::ZERO; D],
        };
        for (k, ((&x, i), v)) in rule
            .antecedents
            .iter()
            .zip(located.index.iter_mut())
            .zip(located.ve.iter_mut())
            .enumerate()
        {
            if !dont_care.contains(k) {
                let universe = space.universe(k).ok_or(Error::WrongDimensionCount {
                    expected: D as u8,
                    found: k as u8,
                })?;
                (*i, *v) = universe.locate(x, k as u8)?;
            }
        }
        self.push_located(rule, &located)
    }

    /// [`RuleBase::push`] of a rule already located (its universe indices and VE values), for a
    /// controller that keeps no universes. A [`DONT_CARE`] index makes that antecedent a don't
    /// care (its VE value is then stored as 0).
    ///
    /// # Errors
    /// As [`RuleBase::push`], but for the location; [`Error::InvalidDontCare`] for a don't care
    /// in the action.
    pub(crate) fn push_located(
        &mut self,
        rule: Rule<S, D>,
        located: &Located<S, D>,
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
        if located.index.last() == Some(&DONT_CARE) {
            return Err(Error::InvalidDontCare { dim: (D - 1) as u8 });
        }
        let partial = located.index.contains(&DONT_CARE);
        let id = self.len();
        // The table keeps the first rule of each index pattern, a don't care's too (no query
        // has its key, so it is never found there).
        if self.cells.find(&self.index, &located.index).is_none()
            && !self.cells.insert(&self.index, id, &located.index)
        {
            return Err(full);
        }
        // Capacity was checked above, so none of these pushes can fail; map the impossible
        // failure to the same error rather than panicking.
        self.antecedents.push(rule.antecedents).map_err(|_| full)?;
        self.q.push(rule.q).map_err(|_| full)?;
        self.provenance.push(rule.provenance).map_err(|_| full)?;
        self.index.push(located.index).map_err(|_| full)?;
        for ((column, &v), &i) in self
            .ve
            .iter_mut()
            .zip(located.ve.iter())
            .zip(&located.index)
        {
            column
                .push(if i == DONT_CARE { S::ZERO } else { v })
                .map_err(|_| full)?;
        }
        self.partial += u32::from(partial);
        Ok(id)
    }

    /// The exact hit of the query cell `index`: the first rule (in rule order) whose every
    /// cared-for antecedent is on the query's universe point (all of them, for a rule without a
    /// don't care), if any. While the rule base holds no don't care this is one look-up in the
    /// hit table; otherwise the rules before the table's hit are scanned as well.
    #[inline]
    pub fn exact(&self, index: &[u16; D]) -> Option<usize> {
        let full = self.cells.find(&self.index, index);
        if self.partial == 0 {
            return full;
        }
        self.first_covering(index, full)
    }

    /// [`RuleBase::exact`] of a rule base without a don't care: the hit table alone.
    #[inline(always)]
    pub(crate) fn exact_in_table(&self, index: &[u16; D]) -> Option<usize> {
        self.cells.find(&self.index, index)
    }

    /// The first rule before `full` (or anywhere, without one) that covers `index`, else `full`.
    #[inline(never)]
    fn first_covering(&self, index: &[u16; D], full: Option<usize>) -> Option<usize> {
        let end = full.unwrap_or(self.len());
        self.index
            .get(..end)
            .and_then(|before| before.iter().position(|cell| covers(cell, index)))
            .or(full)
    }

    /// `rule`, if it is an exact hit of these universe indices: a hit found earlier, checked
    /// against its cell before it is trusted.
    #[inline]
    pub(crate) fn on_cell(&self, rule: Option<usize>, index: &[u16; D]) -> Option<usize> {
        rule.filter(|&r| {
            self.index
                .get(r)
                .is_some_and(|c| c == index || (self.partial != 0 && covers(c, index)))
        })
    }

    /// Whether some rule has a don't-care antecedent.
    ///
    /// ```
    /// use friq_core::prelude::*;
    /// use friq_core::space::{PowerMode, Shepard};
    /// use friq_core::universe::Universe;
    /// let u = |seed| Universe::<f64, 16>::generate(5, 0.5, &[], seed).unwrap();
    /// let shepard = Shepard { power: 2, mode: PowerMode::Multiplied };
    /// let space = Space::new([u(0), u(1), u(2)], &[-1.0, 1.0], shepard).unwrap();
    /// let mut rules: RuleBase<f64, 3, 8> = RuleBase::new();
    /// let rule = Rule { antecedents: [0.0, 0.5, 1.0], q: 2.0, provenance: Provenance::Learned };
    /// rules.push(&space, rule).unwrap();
    /// assert!(!rules.has_dont_care());
    /// rules.push_dont_care(&space, rule, DontCare::NONE.with(0)).unwrap();
    /// assert!(rules.has_dont_care());
    /// ```
    #[inline]
    pub fn has_dont_care(&self) -> bool {
        self.partial != 0
    }

    /// The don't-care antecedents of rule `i` ([`DontCare::NONE`] past the last rule).
    ///
    /// ```
    /// use friq_core::prelude::*;
    /// use friq_core::space::{PowerMode, Shepard};
    /// use friq_core::universe::Universe;
    /// let u = |seed| Universe::<f64, 16>::generate(5, 0.5, &[], seed).unwrap();
    /// let shepard = Shepard { power: 2, mode: PowerMode::Multiplied };
    /// let space = Space::new([u(0), u(1), u(2)], &[-1.0, 1.0], shepard).unwrap();
    /// let mut rules: RuleBase<f64, 3, 8> = RuleBase::new();
    /// let rule = Rule { antecedents: [0.0, 0.5, 1.0], q: 2.0, provenance: Provenance::Learned };
    /// rules.push_dont_care(&space, rule, DontCare::NONE.with(1)).unwrap();
    /// assert_eq!(rules.dont_care(0), DontCare::NONE.with(1));
    /// assert_eq!(rules.indices()[0][1], friq_core::rulebase::DONT_CARE);
    /// assert_eq!(rules.dont_care(1), DontCare::NONE);
    /// ```
    pub fn dont_care(&self, i: usize) -> DontCare {
        let mut out = DontCare::NONE;
        if let Some(cell) = self.index.get(i) {
            for (k, &c) in cell.iter().enumerate() {
                if c == DONT_CARE {
                    out = out.with(k);
                }
            }
        }
        out
    }

    /// The cached VE values of rule `i` as seen from a query with VE values `query`: a don't-care
    /// antecedent takes the query's value, so that it adds exactly zero to the distance.
    ///
    /// ```
    /// use friq_core::prelude::*;
    /// use friq_core::space::{PowerMode, Shepard};
    /// use friq_core::universe::Universe;
    /// let u = |seed| Universe::<f64, 16>::generate(5, 0.5, &[], seed).unwrap();
    /// let shepard = Shepard { power: 2, mode: PowerMode::Multiplied };
    /// let space = Space::new([u(0), u(1), u(2)], &[-1.0, 1.0], shepard).unwrap();
    /// let mut rules: RuleBase<f64, 3, 8> = RuleBase::new();
    /// let rule = Rule { antecedents: [0.0, 0.5, 1.0], q: 2.0, provenance: Provenance::Learned };
    /// rules.push_dont_care(&space, rule, DontCare::NONE.with(0)).unwrap();
    /// let ve = rules.ve_of(0).unwrap();
    /// let query = [0.25, 0.0, 1.0];
    /// assert_eq!(rules.ve_toward(0, &query), Some([0.25, ve[1], ve[2]]));
    /// ```
    #[inline]
    pub fn ve_toward(&self, i: usize, query: &[S; D]) -> Option<[S; D]> {
        let mut ve = self.ve_of(i)?;
        if self.partial != 0 {
            for ((v, &c), &x) in ve.iter_mut().zip(self.index.get(i)?).zip(query) {
                if c == DONT_CARE {
                    *v = x;
                }
            }
        }
        Some(ve)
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

    /// The consequents, mutable (the learner's update step). Each call counts as a write (see
    /// [`RuleBase::q_writes`]).
    #[inline]
    pub fn q_mut(&mut self) -> &mut [S] {
        self.q_writes = self.q_writes.wrapping_add(1);
        &mut self.q
    }

    /// How many times [`RuleBase::q_mut`] was called (wrapping): what remembers something of the
    /// consequents can tell from it that none was written since.
    #[inline]
    pub fn q_writes(&self) -> u64 {
        self.q_writes
    }

    /// Cached VE values of antecedent `k` of every rule, in rule order (empty for `k ≥ D`; 0 for
    /// a don't care, see [`RuleBase::ve_toward`]).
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

    /// Cached universe indices of every rule's antecedents ([`DONT_CARE`] for a don't care).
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
    fn exact_hits_survive_every_table_growth() {
        let s = space();
        let mut rb: RuleBase<f64, 2, 1024> = RuleBase::default();
        let mut state = 7u32;
        for n in 0..1024 {
            // A fixed pseudo-random walk over the 41 × 41 cells, so cells repeat.
            state = state.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            let (x, a) = ((state >> 8) % 41, (state >> 20) % 41);
            let rule = Rule {
                antecedents: [f64::from(x) * 0.1 - 2.0, f64::from(a) * 0.1 - 2.0],
                q: f64::from(n),
                provenance: Provenance::Learned,
            };
            assert_eq!(rb.push(&s, rule), Ok(n as usize));
            if n % 97 == 0 || n == 1023 {
                for cell in rb.indices() {
                    let first = rb.indices().iter().position(|c| c == cell);
                    assert_eq!(rb.exact(cell), first, "after {} rules", n + 1);
                }
                assert_eq!(rb.exact(&[40, 41]), None);
            }
        }
        assert!(rb.push(&s, rb.rule(0).unwrap()).is_err());
        rb.clear();
        assert_eq!(rb.exact(&[0, 0]), None);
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
