//! `friq bench`: the reference construction timed side by side with a deliberately simple
//! implementation of the same arithmetic (every FIVE evaluation scans every rule, recomputes
//! every distance and finds exact hits by a zero distance, as FRIRL-C's scalar path does).
//!
//! The baseline is also an independent check: it must produce the very same episode log.

use crate::config::{Profile, TrigSource};
use crate::error::HostError;
use crate::setup;
use crate::train::{train_here, TrainOptions};
use crate::StdTrig;
use friq_core::env::mountain_car::MountainCar;
use friq_core::env::{Environment, LibmTrig, Quantizer, Trig};
use friq_core::learner::Grid;
use friq_core::Scalar;
use std::time::Duration;

/// Work counters of a baseline run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Work {
    /// Environment steps.
    pub steps: u64,
    /// FIVE conclusions (each greedy action counts one per action, as in FRIRL-C).
    pub conclusions: u64,
    /// Weight computations of updates.
    pub weightings: u64,
    /// Rule-distance evaluations.
    pub distances: u64,
}

/// One episode of a baseline run: steps, total reward, rules after it.
pub type EpisodeLine = (u32, f64, usize);

struct Naive<'a> {
    profile: &'a Profile,
    power: u32,
    exact_power: bool,
    universes: Vec<(Vec<f64>, Vec<f64>, f64)>,
    grids: Vec<Grid<f64, { crate::UNIVERSE_CAPACITY }>>,
    actions: Vec<f64>,
    rules: Vec<(Vec<f64>, Vec<f64>, f64)>,
    inserted: bool,
    work: Work,
}

impl Naive<'_> {
    fn ve_of(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(&self.universes)
            .map(|(&v, (u, ve, div))| {
                let l = u.len();
                let low = ((v - u[0]) / div) as i64;
                let i = if low < 0 {
                    0
                } else if low as usize >= l - 1 {
                    l - 1
                } else {
                    let low = low as usize;
                    if (u[low] - v).abs() <= (u[low + 1] - v).abs() {
                        low
                    } else {
                        low + 1
                    }
                };
                ve[i]
            })
            .collect()
    }

    fn weight(&self, d: f64) -> f64 {
        1.0 / if self.exact_power {
            d.powi_exact(self.power)
        } else {
            d.powi_chain(self.power)
        }
    }

    /// Scan every rule; the first zero distance is an exact hit.
    fn conclusion(&mut self, x: &[f64]) -> (f64, Option<usize>) {
        self.work.conclusions += 1;
        let q = self.ve_of(x);
        let (mut num, mut den) = (0.0, 0.0);
        for (r, (_, ve, value)) in self.rules.iter().enumerate() {
            self.work.distances += 1;
            let mut s = 0.0;
            for (a, b) in ve.iter().zip(&q) {
                let d = a - b;
                s += d * d;
            }
            if s == 0.0 {
                return (*value, Some(r));
            }
            let w = self.weight(s.sqrt());
            num += w * value;
            den += w;
        }
        (num / den, None)
    }

    fn greedy(&mut self, state: &[f64]) -> (usize, f64) {
        let mut best = (0, f64::NEG_INFINITY);
        for a in 0..self.actions.len() {
            let mut x = state.to_vec();
            x.push(self.actions[a]);
            let (v, _) = self.conclusion(&x);
            if a == 0 || best.1 < v {
                best = (a, v);
            }
        }
        best
    }

    fn update(&mut self, prev: &[f64], reward: f64, next: &[f64]) {
        let l = &self.profile.learning;
        let (q_p, _) = self.conclusion(next);
        let (q_now, hit) = self.conclusion(prev);
        let dq = l.alpha * ((reward + l.gamma * q_p) - q_now);
        if dq > l.insert_above || dq < l.insert_below {
            let cand: Vec<f64> = prev
                .iter()
                .zip(self.grids.iter_mut())
                .enumerate()
                .map(|(k, (&o, g))| g.snap(o, k as u8).unwrap_or(o))
                .collect();
            let (q_c, hc) = self.conclusion(&cand);
            if hc.is_none() && self.rules.len() < self.profile.run.capacity {
                let ve = self.ve_of(&cand);
                self.rules.push((cand, ve, q_c + dq));
                self.inserted = true;
                return;
            }
            self.inserted = false;
        }
        let n = self.rules.len();
        let limit = if l.exclude_newest && self.inserted {
            n - 1
        } else {
            n
        };
        if let Some(h) = hit {
            if h < limit {
                self.rules[h].2 = q_now + dq;
            }
            return;
        }
        self.work.weightings += 1;
        let q = self.ve_of(prev);
        let w: Vec<f64> = self
            .rules
            .iter()
            .map(|(_, ve, _)| {
                let s: f64 = ve
                    .iter()
                    .zip(&q)
                    .fold(0.0, |s, (a, b)| s + (a - b) * (a - b));
                self.weight(s.sqrt())
            })
            .collect();
        self.work.distances += n as u64;
        let den: f64 = w.iter().fold(0.0, |s, x| s + x);
        for (r, wr) in w.iter().enumerate().take(limit) {
            let weight = wr / den;
            if weight > l.weight_threshold {
                self.rules[r].2 = q_now + dq * weight;
            }
        }
    }
}

/// Runs the construction of a mountain-car profile with the baseline implementation.
///
/// # Errors
/// [`HostError::Config`] for profiles the baseline does not cover (not mountain car, or not the
/// reference update rule and greedy policy).
pub fn baseline(profile: &Profile) -> Result<(Vec<EpisodeLine>, Work), HostError> {
    match profile.trig {
        TrigSource::Std => baseline_with::<StdTrig>(profile),
        TrigSource::Libm => baseline_with::<LibmTrig>(profile),
    }
}

fn baseline_with<T: Trig>(profile: &Profile) -> Result<(Vec<EpisodeLine>, Work), HostError> {
    let mc = profile.mountain_car.as_ref().ok_or_else(|| {
        profile.invalid("environment", "the baseline implements mountain car only")
    })?;
    if profile.learning.update != crate::config::UpdateRule::Reference
        || profile.learning.policy != crate::config::PolicyKind::Greedy
    {
        return Err(profile.invalid(
            "learning",
            "the baseline implements the reference update and the greedy policy",
        ));
    }
    let space = setup::space::<3>(profile)?;
    let learner = setup::learner::<3>(profile)?;
    let quantizer = setup::quantizer(profile)?;
    let mut naive = Naive {
        profile,
        power: space.shepard().power,
        exact_power: profile.learning.power == crate::config::PowerKind::Exact,
        universes: space
            .universes()
            .iter()
            .map(|u| (u.points().to_vec(), u.ve().to_vec(), u.resolution()))
            .collect(),
        grids: learner.grids().to_vec(),
        actions: space.actions().to_vec(),
        rules: Vec::new(),
        inserted: false,
        work: Work::default(),
    };
    for r in setup::corner_rules::<3>(profile) {
        let ve = naive.ve_of(&r.antecedents);
        naive.rules.push((r.antecedents.to_vec(), ve, 0.0));
    }
    let mut env = MountainCar::<T>::new(*mc);
    let start = profile.run.start.clone();
    let mut log = Vec::new();
    let mut prev_ep: Option<(u32, f64)> = None;
    for _ in 0..profile.run.max_episodes {
        let n_before = naive.rules.len();
        let q_before: Vec<f64> = naive.rules.iter().map(|r| r.2).collect();
        env.reset(&start)
            .map_err(|e| HostError::core("baseline", e))?;
        let (a, _) = naive.greedy(&start);
        let mut prev = start.clone();
        prev.push(naive.actions[a]);
        let (mut steps, mut total) = (0u32, 0.0);
        let mut quantized = vec![0.0; start.len()];
        while steps < profile.run.max_steps {
            let t = env.step(prev[prev.len() - 1]);
            total += t.reward;
            quantizer
                .quantize(env.state(), &mut quantized)
                .map_err(|e| HostError::core("baseline", e))?;
            let (a, _) = naive.greedy(&quantized);
            let mut next = quantized.clone();
            next.push(naive.actions[a]);
            naive.update(&prev, t.reward, &next);
            naive.work.steps += 1;
            steps += 1;
            prev = next;
            if t.done {
                break;
            }
        }
        log.push((steps, total, naive.rules.len()));
        let stop = naive.rules.len() == n_before
            && prev_ep == Some((steps, total))
            && total > profile.run.stop_reward_above
            && naive
                .rules
                .iter()
                .zip(&q_before)
                .all(|(r, b)| (r.2 - b).abs() < profile.run.stop_q_tolerance);
        if stop {
            break;
        }
        prev_ep = Some((steps, total));
    }
    Ok((log, naive.work))
}

/// Figures of one `friq bench` call.
#[derive(Clone, Debug)]
pub struct BenchReport {
    /// Runs of each implementation.
    pub runs: usize,
    /// CPU time of each friq run.
    pub friq: Vec<Duration>,
    /// CPU time of each baseline run.
    pub baseline: Vec<Duration>,
    /// The baseline's work counts (per run).
    pub work: Work,
}

fn median(v: &[Duration]) -> Duration {
    let mut v = v.to_vec();
    v.sort();
    v[v.len() / 2]
}

impl BenchReport {
    /// Median CPU time of friq.
    pub fn friq_median(&self) -> Duration {
        median(&self.friq)
    }
    /// Median CPU time of the baseline.
    pub fn baseline_median(&self) -> Duration {
        median(&self.baseline)
    }
}

/// Times `runs` constructions of each implementation, interleaved (friq, baseline, friq, …), as
/// CPU time of this thread. Checks that both produce the profile's episode log.
///
/// # Errors
/// As [`baseline`] and [`crate::train::train`]; [`HostError::Usage`] if the two logs differ.
pub fn bench(profile: &Profile, runs: usize) -> Result<BenchReport, HostError> {
    let mut report = BenchReport {
        runs,
        friq: Vec::new(),
        baseline: Vec::new(),
        work: Work::default(),
    };
    let options = TrainOptions::default();
    for _ in 0..runs.max(1) {
        let t0 = cpu_time::ThreadTime::now();
        let ours = train_here(profile, &options, &mut |_| {}, None)?;
        report.friq.push(t0.elapsed());
        let t1 = cpu_time::ThreadTime::now();
        let (log, work) = baseline(profile)?;
        report.baseline.push(t1.elapsed());
        report.work = work;
        let ours_log: Vec<EpisodeLine> = ours
            .episodes
            .iter()
            .map(|e| (e.steps, e.total_reward, e.rules))
            .collect();
        if ours_log != log {
            return Err(HostError::Usage(
                "the baseline and friq disagree on the episode log".into(),
            ));
        }
    }
    Ok(report)
}
