//! The judge of a model: a candidate rule base is written as the model with those rules
//! ([`crate::deploy::rewrite`]), loaded, and run greedily from each start on the model's plant
//! (the host's [`LoadedModel::run`], as `friq run` and `friq eval`). It is accepted when every
//! run succeeds, with a total reward above the threshold, in no more steps than the constructed
//! base took from that start, and with a reward within the tolerance of the last accepted base's
//! (or better, if allowed) — the public framework's test, per start.

use super::Judge;
use crate::deploy::{self, LoadedModel};
use crate::error::HostError;
use crate::eval::EvalPlant;
use crate::train::RuleRow;
use crate::UNIVERSE_CAPACITY;
use friq_core::model::{PlantSpec, Recorded};
use friq_core::universe::Universe;
use rayon::prelude::*;
use std::collections::HashMap;

/// When a candidate passes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Criteria {
    /// Acceptable reward: every run's total reward must be above it.
    pub reward_above: f64,
    /// Largest |Δreward| from the last accepted base, per start.
    pub tolerance: f64,
    /// A better reward passes beyond the tolerance too.
    pub allow_better: bool,
    /// Candidates evaluated at most; after that every candidate fails (the framework stops
    /// after 10000 episodes).
    pub most_evaluations: u32,
}

/// What a candidate is run on: the model it comes from, its record, plant and starts.
pub struct Episodes<'a> {
    /// The constructed model.
    pub model: &'a LoadedModel,
    /// What reduced models record (the model's own, or for version 1 a profile's).
    pub recorded: Recorded,
    /// The plant, step limit and start space.
    pub plant: EvalPlant,
    /// The starts of every evaluation.
    pub starts: Vec<Vec<f64>>,
    /// Runs the starts in parallel (off for strategies run in parallel themselves).
    pub parallel: bool,
}

/// One greedy run of a candidate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Run {
    /// Steps.
    pub steps: u32,
    /// Total reward.
    pub reward: f64,
    /// Reached the goal (cart-pole: kept up to the step limit).
    pub success: bool,
}

impl Episodes<'_> {
    /// The model file of `rules`.
    ///
    /// # Errors
    /// As [`deploy::rewrite`].
    pub fn bytes(&self, rules: &[RuleRow]) -> Result<Vec<u8>, HostError> {
        deploy::rewrite(self.model, self.recorded, rules, "a reduced rule base")
    }

    /// Runs the model file `bytes` from every start, each for at most `limits[i]` steps.
    ///
    /// # Errors
    /// A file that does not load, or a run that fails.
    pub fn run(&self, bytes: &[u8], limits: &[u32]) -> Result<Vec<Run>, HostError> {
        let model = deploy::load(bytes, "a reduced rule base")?;
        let plant = &self.plant;
        let one = |(start, &limit): (&Vec<f64>, &u32)| {
            let r = model.run(plant.plant, plant.trig, start, limit)?;
            let kept_up = matches!(plant.plant, PlantSpec::CartPole(_))
                && !r.ended
                && r.steps == plant.max_steps;
            Ok(Run {
                steps: r.steps,
                reward: r.total_reward,
                success: r.success || kept_up,
            })
        };
        if self.parallel {
            self.starts.par_iter().zip(limits).map(one).collect()
        } else {
            self.starts.iter().zip(limits).map(one).collect()
        }
    }
}

/// The judge of candidates of one model.
pub struct ModelJudge<'a> {
    episodes: &'a Episodes<'a>,
    criteria: Criteria,
    /// The constructed base's steps per start: the step limit of a candidate's run.
    limits: Vec<u32>,
    /// The last accepted base's reward per start.
    previous: Vec<f64>,
    universes: Vec<Universe<f64, UNIVERSE_CAPACITY>>,
    /// Runs of candidates already evaluated (k-means proposes some again).
    seen: HashMap<Vec<u8>, Vec<Run>>,
    /// Candidates evaluated (not counting repeats).
    pub evaluations: u32,
}

impl<'a> ModelJudge<'a> {
    /// The judge of `episodes`, after running the constructed base.
    ///
    /// # Errors
    /// [`HostError::Usage`] if the constructed base itself does not pass (a run that fails or
    /// whose reward is not above the threshold: nothing to keep solving).
    pub fn new(episodes: &'a Episodes<'a>, criteria: Criteria) -> Result<Self, HostError> {
        let model = episodes.model;
        let universes = model
            .dims
            .iter()
            .enumerate()
            .map(|(k, d)| deploy::universe_in::<f64, UNIVERSE_CAPACITY>(d, k))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| HostError::core("rebuilding the model's universes", e))?;
        let all = vec![episodes.plant.max_steps; episodes.starts.len()];
        let rules = model.rules();
        let runs = episodes.run(&episodes.bytes(&rules)?, &all)?;
        for (start, r) in episodes.starts.iter().zip(&runs) {
            if !r.success || r.reward <= criteria.reward_above {
                return Err(HostError::Usage(format!(
                    "the model itself does not pass from the start {start:?}: {} after {} steps, reward {} (acceptable: above {})",
                    if r.success { "goal" } else { "no success" },
                    r.steps,
                    r.reward,
                    criteria.reward_above
                )));
            }
        }
        Ok(Self {
            episodes,
            criteria,
            limits: runs.iter().map(|r| r.steps).collect(),
            previous: runs.iter().map(|r| r.reward).collect(),
            universes,
            seen: HashMap::new(),
            evaluations: 0,
        })
    }
}

impl Judge for ModelJudge<'_> {
    fn accept(&mut self, candidate: &[RuleRow]) -> Result<bool, HostError> {
        if candidate.is_empty() {
            return Ok(false);
        }
        let bytes = self.episodes.bytes(candidate)?;
        let runs = match self.seen.get(&bytes) {
            Some(runs) => runs.clone(),
            None => {
                if self.evaluations >= self.criteria.most_evaluations {
                    return Ok(false);
                }
                self.evaluations += 1;
                let runs = self.episodes.run(&bytes, &self.limits)?;
                self.seen.insert(bytes, runs.clone());
                runs
            }
        };
        let ok = passes(&self.criteria, &self.limits, &self.previous, &runs);
        if ok {
            self.previous = runs.iter().map(|r| r.reward).collect();
        }
        Ok(ok)
    }

    fn ve(&self, rule: &RuleRow) -> Vec<f64> {
        rule.antecedents
            .iter()
            .zip(&self.universes)
            .enumerate()
            .map(|(k, (&x, u))| {
                if rule.dont_care.contains(k) {
                    f64::NAN
                } else {
                    u.index(x, k as u8).map_or(x, |i| u.ve_at(i))
                }
            })
            .collect()
    }
}

/// Whether `runs` pass: from each start a success, a reward above the threshold, no more steps
/// than `limits` and a reward within the tolerance of `previous` (or better, if allowed).
fn passes(c: &Criteria, limits: &[u32], previous: &[f64], runs: &[Run]) -> bool {
    runs.len() == limits.len()
        && runs
            .iter()
            .zip(limits)
            .zip(previous)
            .all(|((r, &limit), &before)| {
                r.success
                    && r.reward > c.reward_above
                    && r.steps <= limit
                    && ((r.reward - before).abs() <= c.tolerance
                        || (c.allow_better && r.reward >= before))
            })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_passes_within_the_tolerance_or_better_if_allowed_and_never_slower() {
        let mut c = Criteria {
            reward_above: -5000.0,
            tolerance: 1500.0,
            allow_better: false,
            most_evaluations: 10,
        };
        let run = |steps, reward| Run {
            steps,
            reward,
            success: true,
        };
        let ok = |c: &Criteria, runs: &[Run]| passes(c, &[400, 400], &[-3000.0, -3000.0], runs);
        assert!(ok(&c, &[run(400, -4500.0), run(10, -1500.0)]));
        assert!(!ok(&c, &[run(401, -3000.0), run(400, -3000.0)]), "slower");
        assert!(
            !ok(&c, &[run(400, -4501.0), run(400, -3000.0)]),
            "beyond the tolerance"
        );
        assert!(
            !ok(&c, &[run(400, -1000.0), run(400, -3000.0)]),
            "better beyond it"
        );
        c.allow_better = true;
        assert!(ok(&c, &[run(400, -1000.0), run(400, -3000.0)]));
        c.tolerance = 5000.0;
        assert!(
            !ok(&c, &[run(400, -5000.0), run(400, -3000.0)]),
            "not above -5000"
        );
        let failed = Run {
            success: false,
            ..run(300, -2000.0)
        };
        assert!(!ok(&c, &[failed, run(400, -3000.0)]), "no success");
        assert!(!ok(&c, &[run(400, -3000.0)]), "a run missing");
    }
}
