//! FRIQ-learning: the Q update of the rule consequents and incremental rule insertion
//! (paper eq. (4)–(6); spec §4.13–4.14).

use crate::error::{Error, Result};
use crate::five::{conclusion_cached, distance, Conclusion, Five, LaneSum, NoCache, WeightCache};
use crate::rule::{Provenance, Rule};
use crate::rulebase::RuleBase;
use crate::scalar::{Scalar, ScalarKind};
use crate::space::{Located, Space};
use heapless::Vec;

/// How rule consequents take up an update `ΔQ`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum UpdateMode {
    /// FRIRL-C and the MATLAB framework: an exact hit gets `q_h := Q_now + ΔQ`; off exact hits,
    /// every rule with normalised weight `w_r > threshold` is *overwritten* with
    /// `q_r := Q_now + ΔQ·w_r` (spec §4.13). The reference profile uses this.
    #[default]
    Reference,
    /// The paper's eq. (4): `q_h += ΔQ` on an exact hit, otherwise `q_r += ΔQ·w_r` for the rules
    /// with `w_r > threshold` (a threshold of 0 gives the literal formula: every rule).
    Paper,
}

/// Learning parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LearnerConfig<S> {
    /// Step size α ∈ (0, 1].
    pub alpha: S,
    /// Discount factor γ ∈ [0, 1].
    pub gamma: S,
    /// A rule is inserted when `ΔQ > insert_above` …
    pub insert_above: S,
    /// … or `ΔQ < insert_below` (asymmetric in the reference: +1 / −4).
    pub insert_below: S,
    /// Weight significance threshold of the update (strict `>`), in [0, 1).
    pub weight_threshold: S,
    /// FRIRL's `skip_rules = 1`: the most recently appended rule takes no updates until the next
    /// large-ΔQ event ("MATLAB backward compatibility"; on in the reference).
    pub exclude_newest: bool,
    /// How consequents are updated.
    pub mode: UpdateMode,
    /// Largest number of rules the learner may create (at most the rule base's compiled capacity).
    pub capacity: usize,
}

impl<S: Scalar> LearnerConfig<S> {
    /// The configuration of [`Learner::placeholder`].
    fn placeholder() -> Self {
        Self {
            alpha: S::ONE,
            gamma: S::ZERO,
            insert_above: S::ZERO,
            insert_below: S::ZERO,
            weight_threshold: S::ZERO,
            exclude_newest: false,
            mode: UpdateMode::Reference,
            capacity: 0,
        }
    }

    /// Checks every parameter's range.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad parameter.
    pub fn validate(&self) -> Result<()> {
        let check = |name: &'static str, v: S, ok: bool| {
            if v.is_finite() && ok {
                Ok(())
            } else {
                Err(Error::InvalidParameter {
                    name,
                    value: v.to_f64(),
                })
            }
        };
        check(
            "alpha",
            self.alpha,
            self.alpha > S::ZERO && self.alpha <= S::ONE,
        )?;
        check(
            "gamma",
            self.gamma,
            self.gamma >= S::ZERO && self.gamma <= S::ONE,
        )?;
        check("insert_above", self.insert_above, true)?;
        check(
            "insert_below",
            self.insert_below,
            self.insert_below <= self.insert_above,
        )?;
        check(
            "weight_threshold",
            self.weight_threshold,
            self.weight_threshold >= S::ZERO && self.weight_threshold < S::ONE,
        )?;
        Ok(())
    }
}

/// The possible rule positions of one dimension ("grid") and its epsilon (the value step).
#[derive(Clone, Debug, PartialEq)]
pub struct Grid<S, const P: usize> {
    values: Vec<S, P>,
    epsilon: S,
}

impl<S: Scalar, const P: usize> Grid<S, P> {
    /// A grid of strictly increasing finite values with the given epsilon.
    ///
    /// # Errors
    /// [`Error::InvalidGrid`] for an empty, unsorted or duplicated grid or more than `P` values,
    /// [`Error::InvalidParameter`] for an epsilon that is not finite and positive.
    pub fn new(values: &[S], epsilon: S, dim: u8) -> Result<Self> {
        let mut grid = Self::single_point();
        grid.assign(values, epsilon, dim)?;
        Ok(grid)
    }

    /// The grid `{0}` with epsilon 1 (empty if `P` is 0), for [`Grid::assign`] to overwrite.
    fn single_point() -> Self {
        let mut grid = Self {
            values: crate::empty_vec::empty(),
            epsilon: S::ONE,
        };
        grid.set_single_point();
        grid
    }

    /// Makes `self` [`Grid::single_point`] where it is.
    fn set_single_point(&mut self) {
        self.values.clear();
        let _ = self.values.push(S::ZERO);
        self.epsilon = S::ONE;
    }

    /// Makes this grid the one [`Grid::new`] builds from the same arguments, in place: only
    /// `values` and the lengths are written, nothing of the unused capacity.
    ///
    /// # Errors
    /// As [`Grid::new`]; the grid is then unchanged.
    pub fn assign(&mut self, values: &[S], epsilon: S, dim: u8) -> Result<()> {
        if !epsilon.is_finite() || epsilon <= S::ZERO {
            return Err(Error::InvalidParameter {
                name: "grid step",
                value: epsilon.to_f64(),
            });
        }
        if values.is_empty() {
            return Err(Error::InvalidGrid { dim, index: 0 });
        }
        let mut prev: Option<S> = None;
        for (i, &v) in values.iter().enumerate() {
            if !v.is_finite() || prev.is_some_and(|p| p >= v) || i >= P {
                return Err(Error::InvalidGrid {
                    dim,
                    index: i as u16,
                });
            }
            prev = Some(v);
        }
        self.values.clear();
        // At most `P` values, checked above: this cannot fail.
        let _ = self.values.extend_from_slice(values);
        self.epsilon = epsilon;
        Ok(())
    }

    /// The possible positions, ascending.
    pub fn values(&self) -> &[S] {
        &self.values
    }

    /// The epsilon (value step) of the dimension.
    pub fn epsilon(&self) -> S {
        self.epsilon
    }

    /// The "possible rule position" for observation `o` (FRIRL's `check_possible_states`, spec
    /// §4.14): the nearer grid neighbour (an exact tie goes to the upper one), or — when the
    /// neighbours are more than two epsilons apart and `o` lies in the middle half between them —
    /// their midpoint, which then joins the grid in order.
    ///
    /// # Errors
    /// [`Error::CapacityExceeded`] when a subdivision would exceed the grid's capacity `P` (the
    /// grid is left unchanged).
    pub fn snap(&mut self, o: S, dim: u8) -> Result<S> {
        let i = match self.values.iter().position(|&g| o < g) {
            None => {
                return self
                    .values
                    .last()
                    .copied()
                    .ok_or(Error::InvalidGrid { dim, index: 0 })
            }
            Some(i) => i,
        };
        let (lo, hi) = match (
            i.checked_sub(1).and_then(|j| self.values.get(j)),
            self.values.get(i),
        ) {
            (Some(&lo), Some(&hi)) => (lo, hi),
            (None, Some(&hi)) => return Ok(hi),
            _ => {
                return Err(Error::InvalidGrid {
                    dim,
                    index: i as u16,
                })
            }
        };
        let diff = (hi - lo).abs();
        let two = S::from_f64(2.0);
        let four = S::from_f64(4.0);
        let three = S::from_f64(3.0);
        let quarter = diff / four;
        if self.epsilon <= diff / two && quarter + lo <= o && o <= quarter * three + lo {
            let mid = lo + diff / two;
            self.values
                .insert(i, mid)
                .map_err(|_| Error::CapacityExceeded { capacity: P as u32 })?;
            return Ok(mid);
        }
        Ok(if (o - lo) < (hi - o) { lo } else { hi })
    }
}

/// What a large ΔQ did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Large {
    /// A rule was appended at this index.
    Inserted(usize),
    /// A rule already sits at the snapped position (this one); the ordinary update followed.
    Found(usize),
    /// No rule exists at the snapped position but the rule base is at capacity: the ordinary
    /// update followed, no rule was added. Learning goes on with updates only.
    CapacityExceeded,
}

/// What the consequent update did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UpdateKind {
    /// A rule was inserted; no consequent changed.
    Inserted(usize),
    /// Exact hit on this rule, which was updated.
    Exact(usize),
    /// Exact hit on the excluded newest rule: nothing changed.
    SkippedNewest(usize),
    /// Shepard-weighted update over rules `0..limit`; `updated` of them passed the threshold.
    Weighted {
        /// Rules at or past this index were excluded.
        limit: usize,
        /// How many rules were updated.
        updated: usize,
    },
}

/// The outcome of one learning step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Update<S> {
    /// `Q(s, a)` before the update.
    pub q_now: S,
    /// `Q(s', a')`.
    pub q_next: S,
    /// `ΔQ = α (r + γ Q(s', a') − Q(s, a))`.
    pub delta_q: S,
    /// Set when ΔQ was outside the insertion band.
    pub large: Option<Large>,
    /// What happened to the consequents.
    pub kind: UpdateKind,
}

/// One transition to learn from: `prev = (s, a)`, the reward, `next = (s', a')` (antecedent
/// vectors, states then the action value).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experience<'a, S> {
    /// `(s, a)`.
    pub prev: &'a [S],
    /// The reward of the transition.
    pub reward: S,
    /// `(s', a')`.
    pub next: &'a [S],
}

/// What the caller already knows of an [`Experience`], which spares the learner work; the results
/// are the same bits. [`Known::default`] knows nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Known<'a, S, const D: usize> {
    q_next: Option<S>,
    prev: Option<(&'a Located<S, D>, Option<usize>)>,
    q_now: Option<Conclusion<S>>,
}

impl<S, const D: usize> Default for Known<'_, S, D> {
    fn default() -> Self {
        Self {
            q_next: None,
            prev: None,
            q_now: None,
        }
    }
}

impl<'a, S, const D: usize> Known<'a, S, D> {
    /// `Q(s', a')`, as the greedy choice computed it (with the same bits).
    pub fn q_next(self, q: S) -> Self {
        Self {
            q_next: Some(q),
            ..self
        }
    }

    /// `prev` located (as the greedy choice that picked its action located it), and the rule on
    /// its cell if an earlier [`RuleBase::exact`] of that cell found one (`None` looks it up).
    pub fn prev_located(self, located: &'a Located<S, D>, hit: Option<usize>) -> Self {
        Self {
            prev: Some((located, hit)),
            ..self
        }
    }

    /// `Q(s, a)`, where known: the conclusion at the located `prev` exactly as
    /// `Cached::conclusion` gives it against the current rule base and cache (the greedy
    /// step's, when its state shares the cell).
    pub(crate) fn q_now(self, now: Option<Conclusion<S>>) -> Self {
        Self { q_now: now, ..self }
    }
}

/// The FRIQ learner: parameters, per-dimension possible rule positions, and the state FRIRL keeps
/// across steps and episodes (whether the newest rule is excluded from updates).
#[derive(Clone, Debug)]
pub struct Learner<S, const D: usize, const P: usize> {
    config: LearnerConfig<S>,
    grids: [Grid<S, P>; D],
    newest_excluded: bool,
    // The last snap of each dimension, `(observation, position)`, while its grid is unchanged:
    // large-ΔQ events come in runs at the same few observations, and a grid changes only when
    // it subdivides.
    last_snap: [Option<(S, S)>; D],
}

impl<S: Scalar, const D: usize, const P: usize> Learner<S, D, P> {
    /// A learner with its possible rule positions (states first, the action set last).
    ///
    /// # Errors
    /// As [`LearnerConfig::validate`].
    pub fn new(config: LearnerConfig<S>, grids: [Grid<S, P>; D]) -> Result<Self> {
        config.validate()?;
        Ok(Self {
            config,
            grids,
            newest_excluded: false,
            last_snap: [None; D],
        })
    }

    /// The smallest valid learner, to be [rebuilt](Learner::rebuild) in place: every grid `{0}`
    /// with epsilon 1, α = 1, γ = 0, thresholds 0, [`UpdateMode::Reference`], capacity 0.
    ///
    /// Building it writes one value per grid and the lengths, nothing of their capacity, so it
    /// can be built right where it is to stay (in a heap allocation, say) and rebuilt there,
    /// where [`Learner::new`] takes grids built elsewhere and moves them in.
    pub fn placeholder() -> Self {
        Self {
            config: LearnerConfig::placeholder(),
            grids: core::array::from_fn(|_| Grid::single_point()),
            newest_excluded: false,
            last_snap: [None; D],
        }
    }

    /// Rebuilds the learner in place with the grids that `grid(k, g)` builds into each `g`
    /// (states first, the action last; [`Grid::assign`] does it without moving one), then
    /// `config` as [`Learner::new`] takes it, and the state of a new learner.
    ///
    /// # Errors
    /// The first error of `grid`, or as [`LearnerConfig::validate`]. On error the learner is the
    /// [placeholder](Learner::placeholder), never a mixture of the old and the new.
    pub fn rebuild(
        &mut self,
        config: LearnerConfig<S>,
        mut grid: impl FnMut(usize, &mut Grid<S, P>) -> Result<()>,
    ) -> Result<()> {
        let built = self
            .grids
            .iter_mut()
            .enumerate()
            .try_for_each(|(k, g)| grid(k, g))
            .and_then(|()| config.validate());
        self.newest_excluded = false;
        self.last_snap = [None; D];
        match built {
            Ok(()) => {
                self.config = config;
                Ok(())
            }
            Err(e) => {
                // In place, not `*self = Self::placeholder()`: that temporary would put all the
                // grids' capacity in this function's stack frame.
                self.config = LearnerConfig::placeholder();
                self.grids.iter_mut().for_each(Grid::set_single_point);
                Err(e)
            }
        }
    }

    /// The parameters.
    pub fn config(&self) -> &LearnerConfig<S> {
        &self.config
    }

    /// The possible rule positions of every dimension (they grow when a grid subdivides).
    pub fn grids(&self) -> &[Grid<S, P>; D] {
        &self.grids
    }

    /// Whether the most recently inserted rule is currently excluded from updates.
    pub fn newest_excluded(&self) -> bool {
        self.newest_excluded
    }

    /// One learning step from the transition `t`, with what the caller already knows of it (`known`).
    ///
    /// # Errors
    /// Location errors of the antecedents, [`Error::EmptyRuleBase`], a non-finite reward
    /// ([`Error::NotFinite`]), or [`Error::CapacityExceeded`] when a grid cannot subdivide.
    pub fn update<const N: usize>(
        &mut self,
        space: &Space<S, D, P>,
        rules: &mut RuleBase<S, D, N>,
        t: Experience<'_, S>,
        known: Known<'_, S, D>,
    ) -> Result<Update<S>> {
        self.update_with(space, rules, t, known, &mut NoCache, |_| {})
    }

    /// [`Learner::update`] with memoised Shepard weights (see [`WeightCache`]; the results are
    /// the same bits), calling `on_weighted(r)` for every rule a weighted update changes.
    ///
    /// # Errors
    /// As [`Learner::update`].
    pub fn update_with<C: WeightCache<S>, const N: usize>(
        &mut self,
        space: &Space<S, D, P>,
        rules: &mut RuleBase<S, D, N>,
        t: Experience<'_, S>,
        known: Known<'_, S, D>,
        cache: &mut C,
        mut on_weighted: impl FnMut(usize),
    ) -> Result<Update<S>> {
        let Experience { prev, reward, next } = t;
        if !reward.is_finite() {
            return Err(Error::NotFinite {
                dim: D as u8,
                value: reward.to_f64(),
            });
        }
        let q_p = match known.q_next {
            Some(q) => q,
            None => Five::new(space, rules).conclusion(next)?.value,
        };
        let (here, hit) = match known.prev {
            Some((l, hit)) => (*l, hit),
            None => (space.locate(prev)?, None),
        };
        let now = match known.q_now {
            Some(now) => now,
            None => conclusion_cached(space, rules, &here, hit, cache)?,
        };
        let cfg = self.config;
        let dq = cfg.alpha * ((reward + cfg.gamma * q_p) - now.value);
        let mut large = None;
        if dq > cfg.insert_above || dq < cfg.insert_below {
            let mut cand = [S::ZERO; D];
            for (k, (((c, &o), grid), last)) in cand
                .iter_mut()
                .zip(prev.iter())
                .zip(self.grids.iter_mut())
                .zip(self.last_snap.iter_mut())
                .enumerate()
            {
                *c = match *last {
                    Some((was, snapped)) if was == o => snapped,
                    _ => {
                        let before = grid.values().len();
                        let snapped = grid.snap(o, k as u8)?;
                        *last = (grid.values().len() == before).then_some((o, snapped));
                        snapped
                    }
                };
            }
            // Observations on the grid snap to themselves: then the candidate is `prev`, already
            // located and concluded.
            let found = if cand.as_slice() == prev {
                now
            } else {
                Five::new(space, rules).conclusion(&cand)?
            };
            match found.hit {
                None if rules.len() < cfg.capacity.min(N) => {
                    let id = rules.push(
                        space,
                        Rule {
                            antecedents: cand,
                            q: found.value + dq,
                            provenance: Provenance::Learned,
                        },
                    )?;
                    self.newest_excluded = true;
                    return Ok(Update {
                        q_now: now.value,
                        q_next: q_p,
                        delta_q: dq,
                        large: Some(Large::Inserted(id)),
                        kind: UpdateKind::Inserted(id),
                    });
                }
                None => large = Some(Large::CapacityExceeded),
                Some(h) => large = Some(Large::Found(h)),
            }
            // The most recent large-ΔQ event appended nothing.
            self.newest_excluded = false;
        }
        let target = Target {
            here: &here,
            now,
            dq,
        };
        let kind = self.update_rules(rules, space, target, &mut on_weighted, cache);
        Ok(Update {
            q_now: now.value,
            q_next: q_p,
            delta_q: dq,
            large,
            kind,
        })
    }

    /// Takes the target's `dq` up into the consequents: the exact hit's, or every rule's whose
    /// normalised weight at `here` is above the threshold.
    fn update_rules<C: WeightCache<S>, const N: usize>(
        &self,
        rules: &mut RuleBase<S, D, N>,
        space: &Space<S, D, P>,
        target: Target<'_, S, D>,
        on_weighted: &mut impl FnMut(usize),
        cache: &mut C,
    ) -> UpdateKind {
        let Target { here, now, dq } = target;
        let (q_now, hit) = (now.value, now.hit);
        let n = rules.len();
        let limit = if self.config.exclude_newest && self.newest_excluded {
            n.saturating_sub(1)
        } else {
            n
        };
        let mode = self.config.mode;
        if let Some(h) = hit {
            if h >= limit {
                return UpdateKind::SkippedNewest(h);
            }
            if let Some(q) = rules.q_mut().get_mut(h) {
                *q = match mode {
                    UpdateMode::Reference => q_now + dq,
                    UpdateMode::Paper => *q + dq,
                };
            }
            return UpdateKind::Exact(h);
        }
        let threshold = self.config.weight_threshold;
        if let Some((w, den)) = Five::new(space, rules)
            .with_cache(cache)
            .weight_column(here)
        {
            let skip_below = certainly_at_most(threshold, den);
            let q = rules.q_mut();
            let m = limit.min(w.len()).min(q.len());
            let (w, q) = (
                w.get(..m).unwrap_or(&[]),
                q.get_mut(..m).unwrap_or_default(),
            );
            let mut updated = 0;
            let mut update = |start: usize, wc: &[S], qc: &mut [S]| {
                for (i, (&wr, q)) in wc.iter().zip(qc.iter_mut()).enumerate() {
                    let weight = wr / den;
                    if weight > threshold {
                        *q = match mode {
                            UpdateMode::Reference => q_now + dq * weight,
                            UpdateMode::Paper => *q + dq * weight,
                        };
                        updated += 1;
                        on_weighted(start + i);
                    }
                }
            };
            // Chunks whose weights are all below the bound are skipped whole: one compare a
            // weight, which the compiler vectorizes, instead of a division. Exact chunks, so that
            // the test is a fixed sequence of vector compares (with `chunks`, each chunk's length
            // was a loop of its own).
            const CHUNK: usize = 8;
            let mut w_chunks = w.chunks_exact(CHUNK);
            let mut q_chunks = q.chunks_exact_mut(CHUNK);
            let mut start = 0;
            for (wc, qc) in (&mut w_chunks).zip(&mut q_chunks) {
                if !wc.iter().fold(true, |all, &x| all & (x < skip_below)) {
                    update(start, wc, qc);
                }
                start += CHUNK;
            }
            update(start, w_chunks.remainder(), q_chunks.into_remainder());
            return UpdateKind::Weighted { limit, updated };
        }
        // Two passes instead of a weight buffer: the normaliser over all rules (the excluded one
        // included), then each rule's weight again, bit-identical, to update in place.
        let mut sum = LaneSum::default();
        for r in 0..n {
            if let Some(ve) = rules.ve_toward(r, &here.ve) {
                sum.add(r, space.weight(distance(&ve, &here.ve)));
            }
        }
        let den = sum.total();
        let mut updated = 0;
        for r in 0..limit {
            let w = match rules.ve_toward(r, &here.ve) {
                Some(ve) => space.weight(distance(&ve, &here.ve)) / den,
                None => break,
            };
            if w > threshold {
                if let Some(q) = rules.q_mut().get_mut(r) {
                    *q = match mode {
                        UpdateMode::Reference => q_now + dq * w,
                        UpdateMode::Paper => *q + dq * w,
                    };
                }
                updated += 1;
                on_weighted(r);
            }
        }
        UpdateKind::Weighted { limit, updated }
    }
}

/// Where an update lands: the located `(s, a)`, its conclusion `Q(s, a)` and `ΔQ`.
struct Target<'a, S, const D: usize> {
    here: &'a Located<S, D>,
    now: Conclusion<S>,
    dq: S,
}

/// A bound below which a weight `w` certainly normalises to at most `threshold`:
/// `w < bound` implies `w / den ≤ threshold` after the division's rounding, so a weighted update
/// need not divide such weights (most of them: an interpolated update divides once per rule to
/// update a few). For binary floating point the bound is
/// `threshold · den · (1 − 2⁻²⁰)`, whose margin covers its own two roundings while
/// `threshold · den` is normal (a correctly rounded division is monotone, and `threshold` is
/// representable). Otherwise, and for fixed point, whose products round by absolute amounts, it
/// is zero: every weight is divided.
fn certainly_at_most<S: Scalar>(threshold: S, den: S) -> S {
    let product = threshold * den;
    let binary = matches!(S::KIND, ScalarKind::F64 | ScalarKind::F32);
    if binary && product.is_finite() && product.to_f64() >= 2.0 * S::MIN_NORMAL {
        product * S::from_f64(1.0 - 1.0 / 1_048_576.0)
    } else {
        S::ZERO
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use proptest::prelude::*;
    use std::format;

    /// Every weight the weighted update skips would have normalised to at most the threshold,
    /// in f64 and in f32, and near the bound too: the skip changes no update.
    fn skipped_weights_stay_at_most_the_threshold<S: Scalar>(t: S, den: S, w: S) {
        let bound = certainly_at_most(t, den);
        for x in [w, bound, S::from_f64(bound.to_f64() * (1.0 - 1e-12))] {
            if x < bound {
                assert!(
                    x / den <= t,
                    "{x:?} / {den:?} > {t:?} below the bound {bound:?}"
                );
            }
        }
    }

    proptest! {
        #[test]
        fn skipped_weights_normalise_to_at_most_the_threshold(
            t in 0.0f64..1.0,
            den_exp in -1100i32..1000,
            den_frac in 1.0f64..2.0,
            share in 0.0f64..2.0,
        ) {
            let den = den_frac * 2f64.powi(den_exp);
            skipped_weights_stay_at_most_the_threshold(t, den, share * t * den);
            let (t32, den32) = (t as f32, (den_frac * 2f64.powi(den_exp.clamp(-150, 120))) as f32);
            skipped_weights_stay_at_most_the_threshold(t32, den32, (share as f32) * t32 * den32);
        }
    }

    #[test]
    fn the_skip_bound_is_zero_where_its_margin_does_not_hold() {
        // A subnormal product rounds by more than the margin; an infinite one has no bound.
        assert_eq!(certainly_at_most(0.5, 1e-310), 0.0);
        assert_eq!(certainly_at_most(0.5, f64::INFINITY), 0.0);
        assert_eq!(certainly_at_most(0.0, 3.0), 0.0);
        assert!(certainly_at_most(0.05, 3.0) < 0.05 * 3.0);
        // Fixed point rounds by absolute amounts: always divided.
        #[cfg(feature = "fixed")]
        {
            use crate::fixed_point::Fx32;
            let (t, den) = (Fx32::from_f64(0.05), Fx32::from_f64(2.0));
            assert_eq!(certainly_at_most(t, den), Fx32::ZERO);
        }
    }

    type L = Learner<f64, 3, 16>;

    fn config(alpha: f64) -> LearnerConfig<f64> {
        LearnerConfig {
            alpha,
            gamma: 0.99,
            insert_above: 1.0,
            insert_below: -4.0,
            weight_threshold: 0.0001,
            exclude_newest: true,
            mode: UpdateMode::Reference,
            capacity: 64,
        }
    }

    const GRIDS: [(&[f64], f64); 3] = [
        (&[-1.5, -0.475, 0.345], 0.205),
        (&[-0.07, 0.0, 0.07], 0.035),
        (&[-1.0, 0.0, 1.0], 1.0),
    ];

    fn new_learner() -> L {
        let grids = core::array::from_fn(|k| {
            let (v, e) = GRIDS[k];
            Grid::new(v, e, k as u8).unwrap()
        });
        L::new(config(0.5), grids).unwrap()
    }

    #[test]
    fn rebuild_builds_what_new_builds() {
        let mut l = L::placeholder();
        l.rebuild(config(0.5), |k, g| {
            let (v, e) = GRIDS[k];
            g.assign(v, e, k as u8)
        })
        .unwrap();
        assert_eq!(format!("{l:?}"), format!("{:?}", new_learner()));
    }

    #[test]
    fn a_failed_rebuild_leaves_the_placeholder() {
        let placeholder = format!("{:?}", L::placeholder());
        // A grid fails after the first was rebuilt.
        let mut l = new_learner();
        let e = l.rebuild(config(0.5), |k, g| match k {
            1 => g.assign(&[0.0, 0.0], 1.0, 1),
            _ => g.assign(&[0.0, 1.0], 1.0, k as u8),
        });
        assert_eq!(e, Err(Error::InvalidGrid { dim: 1, index: 1 }));
        assert_eq!(format!("{l:?}"), placeholder);
        // The grids are fine, the configuration is not.
        let mut l = new_learner();
        let e = l.rebuild(config(1.5), |k, g| {
            let (v, e) = GRIDS[k];
            g.assign(v, e, k as u8)
        });
        assert_eq!(
            e,
            Err(Error::InvalidParameter {
                name: "alpha",
                value: 1.5
            })
        );
        assert_eq!(format!("{l:?}"), placeholder);
    }

    #[test]
    fn assign_refuses_what_new_refuses_and_keeps_the_grid() {
        let too_many: [f64; 17] = core::array::from_fn(|i| i as f64);
        let bad: [(&[f64], f64); 6] = [
            (&[], 1.0),
            (&[0.0, f64::NAN], 1.0),
            (&[1.0, 0.0], 1.0),
            (&[0.0, 1.0], 0.0),
            (&[0.0, 1.0], f64::INFINITY),
            (&too_many, 1.0),
        ];
        for (values, epsilon) in bad {
            let mut g: Grid<f64, 16> = Grid::new(&[-1.0, 1.0], 0.5, 2).unwrap();
            let before = g.clone();
            let e = Grid::<f64, 16>::new(values, epsilon, 2).unwrap_err();
            assert_eq!(g.assign(values, epsilon, 2), Err(e), "{values:?} {epsilon}");
            assert_eq!(g, before);
        }
        assert_eq!(
            Grid::<f64, 16>::new(&too_many, 1.0, 2),
            Err(Error::InvalidGrid { dim: 2, index: 16 })
        );
    }
}
