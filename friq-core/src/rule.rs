//! A rule of the Q-function rule base (paper eq. (1)) and where it came from (eq. (14)).

/// Where a rule came from. Kept through learning and through every file format, so that expert
/// rules can be fetched back after learning to validate the expert.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Provenance {
    /// One of the 2^(n+1) corner rules of the initial rule base.
    #[default]
    Corner,
    /// The expert production rule with this 0-based index in the expert's file.
    Expert(u16),
    /// Inserted by the learner.
    Learned,
}

/// `If s₁ is S₁ And … And a is A Then Q = q`: antecedents (states then action) and consequent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rule<S, const D: usize> {
    /// Antecedent values, states first, the action last, stored exactly as given.
    pub antecedents: [S; D],
    /// Consequent: the rule's Q value.
    pub q: S,
    /// Origin of the rule.
    pub provenance: Provenance,
}

/// The antecedents of a rule that are "don't care": bit `k` set means antecedent `k` matches
/// every value of its dimension, so it adds nothing to the rule's distance to a query and does
/// not take part in the exact-hit test. The action antecedent is always cared for. Kept beside
/// the rule (by [`crate::rulebase::RuleBase`]) rather than in [`Rule`], so that a rule base
/// without a don't care is exactly what it was.
///
/// ```
/// use friq_core::rule::DontCare;
/// let d = DontCare::NONE.with(1);
/// assert!(d.contains(1) && !d.contains(0));
/// assert_eq!(d.bits(), 0b10);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct DontCare(u8);

impl DontCare {
    /// Every antecedent cared for: an ordinary rule.
    pub const NONE: Self = Self(0);

    /// The set whose bit `k` is bit `k` of `bits`.
    ///
    /// ```
    /// use friq_core::rule::DontCare;
    /// assert!(DontCare::from_bits(1).contains(0));
    /// ```
    #[inline]
    pub const fn from_bits(bits: u8) -> Self {
        Self(bits)
    }

    /// The bits: bit `k` set for a don't care in antecedent `k`.
    ///
    /// ```
    /// use friq_core::rule::DontCare;
    /// assert_eq!(DontCare::NONE.with(0).with(2).bits(), 0b101);
    /// ```
    #[inline]
    pub const fn bits(self) -> u8 {
        self.0
    }

    /// The set with antecedent `k` (below 8) added; unchanged for `k ≥ 8`.
    ///
    /// ```
    /// use friq_core::rule::DontCare;
    /// assert!(DontCare::NONE.with(3).contains(3));
    /// ```
    #[inline]
    pub const fn with(self, k: usize) -> Self {
        if k < 8 {
            Self(self.0 | (1 << k))
        } else {
            self
        }
    }

    /// The set with antecedent `k` removed.
    ///
    /// ```
    /// use friq_core::rule::DontCare;
    /// assert_eq!(DontCare::NONE.with(3).without(3), DontCare::NONE);
    /// ```
    #[inline]
    pub const fn without(self, k: usize) -> Self {
        if k < 8 {
            Self(self.0 & !(1 << k))
        } else {
            self
        }
    }

    /// Whether antecedent `k` is a don't care.
    ///
    /// ```
    /// use friq_core::rule::DontCare;
    /// assert!(!DontCare::NONE.contains(0));
    /// ```
    #[inline]
    pub const fn contains(self, k: usize) -> bool {
        k < 8 && self.0 & (1 << k) != 0
    }

    /// `true` when every antecedent is cared for.
    ///
    /// ```
    /// use friq_core::rule::DontCare;
    /// assert!(DontCare::NONE.is_empty());
    /// ```
    #[inline]
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Number of don't-care antecedents.
    ///
    /// ```
    /// use friq_core::rule::DontCare;
    /// assert_eq!(DontCare::from_bits(0b110).count(), 2);
    /// ```
    #[inline]
    pub const fn count(self) -> u32 {
        self.0.count_ones()
    }
}
