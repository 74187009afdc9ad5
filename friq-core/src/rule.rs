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
