//! The greedy memo's bounds: an interval around each remembered action's weighted sum that
//! stays valid through the learner's writes, and the gate that stops them where they do not pay.

use crate::scalar::Scalar;

/// Whether a [`GreedyMemo`]'s bounds pay, judged as a run goes. Each bound costs its
/// bookkeeping, and pays only if it spares a value before an update it cannot follow (a weighted
/// one, or an appended rule) voids it: after every `BOUND_TRIAL` bounds set, they stop if they
/// spared fewer values than half their number, and are tried again after `BOUND_REST`
/// evaluations that could have used them (where updates are often weighted, as in acrobot, few
/// bounds pay). It outlives the memo, which starts afresh with each episode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct BoundGate {
    pub(super) open: bool,
    pub(super) kept: u32,
    pub(super) spared: u32,
    pub(super) rested: u32,
    /// Values spared in all, for the tests.
    #[cfg(test)]
    pub(super) spared_in_all: u32,
}

impl Default for BoundGate {
    /// Open, with nothing judged yet.
    fn default() -> Self {
        Self {
            open: true,
            kept: 0,
            spared: 0,
            rested: 0,
            #[cfg(test)]
            spared_in_all: 0,
        }
    }
}

impl BoundGate {
    /// Counts an evaluation that could have used bounds while they were stopped; `true` when
    /// they are to be tried again.
    pub(super) fn rest(&mut self) -> bool {
        self.rested += 1;
        if self.rested >= BOUND_REST {
            (self.open, self.kept, self.spared, self.rested) = (true, 0, 0, 0);
        }
        self.open
    }

    /// Counts a bound set; `false` if bounds no longer pay.
    pub(super) fn kept(&mut self) -> bool {
        self.kept += 1;
        if self.kept >= BOUND_TRIAL {
            self.open &= 2 * self.spared >= self.kept;
            (self.kept, self.spared) = (0, 0);
        }
        self.open
    }
}

/// Bounds a [`BoundGate`] sees set between its judgements.
pub(super) const BOUND_TRIAL: u32 = 64;

/// Evaluations a [`BoundGate`] waits before it tries bounds again.
pub(super) const BOUND_REST: u32 = 1024;

/// The largest `|q[r]|`. NaN never wins a comparison here; a NaN consequent is caught where it
/// is read instead (a value, or a write, that is not finite sets no bound and voids `q_max`).
#[inline(always)]
pub(super) fn largest_magnitude<S: Scalar>(q: &[S]) -> S {
    let mut lanes = [S::ZERO; 4];
    let mut chunks = q.chunks_exact(4);
    for chunk in &mut chunks {
        for (m, &x) in lanes.iter_mut().zip(chunk) {
            let x = x.abs();
            if *m < x {
                *m = x;
            }
        }
    }
    for &x in chunks.remainder() {
        let x = x.abs();
        if lanes[0] < x {
            lanes[0] = x;
        }
    }
    let [m0, m1, m2, m3] = lanes;
    let pick = |a: S, b: S| if a < b { b } else { a };
    pick(pick(m0, m2), pick(m1, m3))
}

/// An interval around `T = Σ_r w[r]·q[r]` of one action's weight column `w` (see
/// [`GreedyMemo`]): `T` lies within `radius` of `centre`. `den` is the column's weight sum.
///
/// Every bound below rests on the unit roundoff `u` ([`Scalar::ROUNDOFF`]): a sum of `n`
/// products computed in any order lies within `γ_n·Σ|w·q|` of the exact sum (`γ_n = n·u /
/// (1 − n·u)`; Higham, *Accuracy and Stability of Numerical Algorithms*, §4.2). Shepard weights
/// are not negative, so `Σ|w·q| ≤ q_max·Σw`, and `den` lies within `γ_n` of `Σw`. The margins
/// taken, `4·(n + 2)·u` times the magnitudes involved plus `n + 1` times the smallest normal
/// value, are at least twice what the roundings (the margins' own included) and underflow can
/// take away, for every `n` a rule base holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct ValueBound<S> {
    pub(super) centre: S,
    pub(super) radius: S,
    pub(super) den: S,
}

impl<S: Scalar> ValueBound<S> {
    /// A placeholder for a slot without a bound.
    pub(super) const NONE: Self = Self {
        centre: S::ZERO,
        radius: S::ZERO,
        den: S::ZERO,
    };

    /// `4·(n + 2)·u`.
    pub(super) fn factor(n: usize) -> S {
        S::from_f64(4.0 * (n as f64 + 2.0) * S::ROUNDOFF)
    }

    /// `(n + 1)` times the smallest normal value: more than `n` underflows can lose.
    pub(super) fn tiny(n: usize) -> S {
        S::from_f64((n as f64 + 1.0) * S::MIN_NORMAL)
    }

    /// The bound of `value`, computed now as [`cached_pending`] does (`fl(S / den)`, `S` the
    /// products of `n` rules added as [`LaneSum`] adds them), while every `|q| ≤ q_max`:
    /// `den·value` is within `2·u` of `S`, and `S` within `γ_n·q_max·den` of `T`.
    pub(super) fn at(value: S, den: S, n: usize, q_max: S) -> Option<Self> {
        // A NaN `den` fails the second test.
        if S::ROUNDOFF == 0.0 || !den.is_finite() || den <= S::ZERO {
            return None;
        }
        let centre = den * value;
        let radius = (centre.abs() + q_max * den) * Self::factor(n) + Self::tiny(n);
        (centre.is_finite() && radius.is_finite()).then_some(Self {
            centre,
            radius,
            den,
        })
    }

    /// The bound after `T` changed by `change`, computed as `w·(q_new − q_old)` (within `2·u`
    /// of the exact change; adding it rounds by at most `u·|centre|`).
    pub(super) fn shift(self, change: S) -> Option<Self> {
        let centre = self.centre + change;
        let four_u = S::from_f64(4.0 * S::ROUNDOFF);
        let radius = self.radius
            + (centre.abs() + change.abs() + self.radius) * four_u
            + S::from_f64(S::MIN_NORMAL);
        (centre.is_finite() && radius.is_finite()).then_some(Self {
            centre,
            radius,
            den: self.den,
        })
    }

    /// `(lo, hi)` around the value the action would be computed at now (`n` rules, every
    /// `|q| ≤ q_max`): `S` within `γ_n·q_max·den` of `T`, and rounding is monotonic, so dividing
    /// both ends by the same positive `den` bounds `fl(S / den)`.
    pub(super) fn range(self, n: usize, q_max: S) -> Option<(S, S)> {
        let reach = self.radius
            + (self.centre.abs() + self.radius + q_max * self.den) * Self::factor(n)
            + Self::tiny(n);
        let (lo, hi) = (
            (self.centre - reach) / self.den,
            (self.centre + reach) / self.den,
        );
        (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
    }
}
