//! What an evaluation returns: a conclusion, how weights came out, the greedy choice.

use crate::scalar::Scalar;

/// The result of a FIVE conclusion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conclusion<S> {
    /// The interpolated (or exactly hit) Q value.
    pub value: S,
    /// The rule hit exactly, if the query sits on a rule's universe point.
    pub hit: Option<usize>,
}

/// How a weight computation came out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Weighting {
    /// The query sits exactly on rule `h`; no weights are computed.
    Hit(usize),
    /// Normalised weights were written for every rule.
    Spread,
}

/// The greedy choice at a state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Greedy<S> {
    /// Index of the best action (the lowest index among equal maxima).
    pub action: usize,
    /// Its Q value, `max_a Q(s, a)`.
    pub value: S,
}

/// Index and value of the first maximum (a strict `<` scan, so ties go to the lowest index).
pub fn argmax<S: Scalar>(values: &[S]) -> Greedy<S> {
    let mut best = Greedy {
        action: 0,
        value: values.first().copied().unwrap_or(S::ZERO),
    };
    for (a, &v) in values.iter().enumerate().skip(1) {
        if best.value < v {
            best = Greedy {
                action: a,
                value: v,
            };
        }
    }
    best
}
