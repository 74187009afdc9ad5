//! How much each rule of a model takes part in its greedy decisions: how often it decided, and
//! its normalised FIVE weight accumulated over every `Q(s, a)` evaluation of those decisions.

use super::loaded::HostController;
use friq_core::five::{Query, Weighting};
use friq_core::model::ModelScalar;
use friq_core::space::Located;
use friq_core::Error;

/// Rule usage tallied over greedy decisions. Every evaluation of `Q(s, a)` hands out a weight of
/// 1 in all: to the exactly hit rule, or spread as FIVE's normalised Shepard weights.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Usage {
    /// Per rule, the decisions it decided: the exactly hit rule of the chosen `(s, a)`, else the
    /// nearest rule in VE distance (first of equals).
    pub decided: Vec<u64>,
    /// Per rule, the accumulated normalised weight.
    pub weight: Vec<f64>,
    /// `Q(s, a)` evaluations tallied (every action at every decision): the sum of `weight`.
    pub evaluations: u64,
}

/// Labels of a rule's weight share, against the share every rule would have if all weighed the
/// same (`1 / rules`): below 1 %, 10 %, 50 %, 200 %, 1000 % of it and above; `zero` for none.
pub const WEIGHT_LABELS: [&str; 7] = [
    "zero",
    "negligible",
    "very low",
    "low",
    "medium",
    "high",
    "very high",
];

impl Usage {
    /// Nothing tallied yet, for a rule base of `rules` rules.
    pub fn new(rules: usize) -> Self {
        Self {
            decided: vec![0; rules],
            weight: vec![0.0; rules],
            evaluations: 0,
        }
    }

    /// Adds `other`'s tallies (of the same rule base) to these.
    pub fn add(&mut self, other: &Usage) {
        for (a, b) in self.decided.iter_mut().zip(&other.decided) {
            *a += b;
        }
        for (a, b) in self.weight.iter_mut().zip(&other.weight) {
            *a += b;
        }
        self.evaluations += other.evaluations;
    }

    /// Rule `r`'s share of all the weight handed out, in [0, 1] (0 before any evaluation).
    pub fn share(&self, r: usize) -> f64 {
        match (self.weight.get(r), self.evaluations) {
            (Some(&w), e) if e > 0 => w / e as f64,
            _ => 0.0,
        }
    }

    /// Rule `r`'s label from [`WEIGHT_LABELS`].
    pub fn label(&self, r: usize) -> &'static str {
        let weight = self.weight.get(r).copied().unwrap_or(0.0);
        let relative = self.share(r) * self.weight.len() as f64;
        let rank = if weight <= 0.0 {
            0
        } else {
            1 + [0.01, 0.1, 0.5, 2.0, 10.0]
                .iter()
                .take_while(|&&bound| relative >= bound)
                .count()
        };
        WEIGHT_LABELS.get(rank).copied().unwrap_or("very high")
    }

    /// Rules that decided at least once.
    pub fn rules_deciding(&self) -> usize {
        self.decided.iter().filter(|&&c| c > 0).count()
    }

    /// Rules with any weight.
    pub fn rules_weighted(&self) -> usize {
        self.weight.iter().filter(|&&w| w > 0.0).count()
    }

    /// Tallies the decision `action` of `c` at `observation`: every action's evaluation, and
    /// the rule that decided.
    pub(super) fn tally<S: ModelScalar, const D: usize>(
        &mut self,
        c: &HostController<S, D>,
        observation: &[S],
        action: usize,
    ) -> Result<(), Error> {
        let state = c.locate(observation)?;
        let mut weights = vec![S::ZERO; c.rules().len()];
        for a in 0..c.action_indices().len() {
            let query = with_action(c, &state, a);
            let hit = match c.five().weights(Query::Located(&query), &mut weights)? {
                Weighting::Hit(h) => {
                    if let Some(w) = self.weight.get_mut(h) {
                        *w += 1.0;
                    }
                    Some(h)
                }
                Weighting::Spread => {
                    for (total, w) in self.weight.iter_mut().zip(&weights) {
                        *total += w.to_f64();
                    }
                    None
                }
            };
            self.evaluations += 1;
            if a == action {
                let rule = hit.or_else(|| nearest(c, &query.ve));
                if let Some(slot) = rule.and_then(|r| self.decided.get_mut(r)) {
                    *slot += 1;
                }
            }
        }
        Ok(())
    }
}

/// The located `state` with its action slot set to action `a`.
fn with_action<S: ModelScalar, const D: usize>(
    c: &HostController<S, D>,
    state: &Located<S, D>,
    a: usize,
) -> Located<S, D> {
    let mut query = *state;
    if let (Some(&i), Some(&v), Some(slot), Some(e)) = (
        c.action_indices().get(a),
        c.action_ves().get(a),
        query.index.last_mut(),
        query.ve.last_mut(),
    ) {
        (*slot, *e) = (i, v);
    }
    query
}

/// The rule nearest `query` in VE distance (first of equals).
fn nearest<S: ModelScalar, const D: usize>(
    c: &HostController<S, D>,
    query: &[S; D],
) -> Option<usize> {
    let mut best: Option<(f64, usize)> = None;
    let rules = c.rules();
    for (r, ve) in (0..rules.len()).filter_map(|r| Some((r, rules.ve_toward(r, query)?))) {
        let d: f64 = ve
            .iter()
            .zip(query)
            .map(|(&a, &b)| (a.to_f64() - b.to_f64()).powi(2))
            .sum();
        if best.is_none_or(|(m, _)| d < m) {
            best = Some((d, r));
        }
    }
    best.map(|(_, r)| r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_rank_a_share_against_the_even_share() {
        let mut u = Usage::new(4);
        u.weight = vec![0.0, 0.001, 0.5, 3.499];
        u.evaluations = 4;
        // Even share 0.25: relative 0, 0.001, 0.5, 3.499.
        assert_eq!(
            (0..4).map(|r| u.label(r)).collect::<Vec<_>>(),
            ["zero", "negligible", "medium", "high"]
        );
        assert_eq!(u.rules_weighted(), 3);
        assert!((u.share(2) - 0.125).abs() < 1e-12);
    }

    #[test]
    fn tallies_add_up() {
        let mut a = Usage::new(2);
        a.decided = vec![1, 0];
        a.weight = vec![0.75, 0.25];
        a.evaluations = 1;
        let b = a.clone();
        a.add(&b);
        assert_eq!(a.decided, [2, 0]);
        assert_eq!(a.weight, [1.5, 0.5]);
        assert_eq!(a.evaluations, 2);
        assert_eq!(a.rules_deciding(), 1);
    }
}
