//! Judges of hand-made rule bases for the strategies' unit tests: a rule's VE position is its
//! antecedents, and whether a candidate passes is a closure of known answer.

use super::Judge;
use crate::error::HostError;
use crate::train::RuleRow;
use friq_core::rule::Provenance;

/// A judge that asks a closure; it counts the calls and keeps the accepted candidates.
pub(crate) struct FnJudge<F> {
    pass: F,
    /// Candidates asked about.
    pub calls: usize,
    /// The candidates accepted, in order.
    pub accepted: Vec<Vec<RuleRow>>,
}

impl<F: FnMut(&[RuleRow]) -> bool> Judge for FnJudge<F> {
    fn accept(&mut self, candidate: &[RuleRow]) -> Result<bool, HostError> {
        self.calls += 1;
        let ok = (self.pass)(candidate);
        if ok {
            self.accepted.push(candidate.to_vec());
        }
        Ok(ok)
    }

    fn ve(&self, rule: &RuleRow) -> Vec<f64> {
        let dc = |k| rule.dont_care.contains(k);
        let at = |(k, &x)| if dc(k) { f64::NAN } else { x };
        rule.antecedents.iter().enumerate().map(at).collect()
    }
}

/// A judge passing what `pass` passes.
pub(crate) fn judge<F: FnMut(&[RuleRow]) -> bool>(pass: F) -> FnJudge<F> {
    FnJudge {
        pass,
        calls: 0,
        accepted: Vec::new(),
    }
}

/// A judge passing every candidate that holds all of `needed` (a base that needs these rules).
pub(crate) fn needs(needed: Vec<RuleRow>) -> FnJudge<impl FnMut(&[RuleRow]) -> bool> {
    judge(move |c: &[RuleRow]| needed.iter().all(|n| c.contains(n)))
}

/// A learned rule.
pub(crate) fn rule(antecedents: &[f64], q: f64) -> RuleRow {
    RuleRow {
        antecedents: antecedents.to_vec(),
        dont_care: friq_core::rule::DontCare::NONE,
        q,
        provenance: Provenance::Learned,
    }
}

/// The q values of `rules`, for short assertions.
pub(crate) fn qs(rules: &[RuleRow]) -> Vec<f64> {
    rules.iter().map(|r| r.q).collect()
}
