//! The paper's mountain-car study (section 5): expert-knowledge cases as in Table 11 and an η
//! sweep as in Table 4, as independent runs from per-run start positions; `runs.csv`,
//! `summary.md` (side by side with the paper's numbers), the plots and, on request, every run's
//! final model.
//!
//! | file | holds |
//! |---|---|
//! | `cases.rs` | the paper's cases and published rows, cases from expert files |
//! | `summary.rs` | `runs.csv` and `summary.md` |
//! | `stats.rs` | bootstrap intervals |
//! | `survival.rs` | Kaplan–Meier estimates of censored episode counts |

use crate::config::Profile;
use crate::deploy::{export, ScalarType};
use crate::error::HostError;
use crate::train::{train, RuleRow, TrainOptions};
use rand_core::{RngCore, SeedableRng};
use std::path::PathBuf;
use survival::Observation;

pub mod cases;
pub mod stats;
mod summary;
pub mod survival;

pub use cases::{Case, PaperCase, StudyCase, CASES, CASE_ETA, PAPER_TABLE_4};
pub use summary::{runs_csv, summary_md};

/// Settings of a study.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyConfig {
    /// Independent runs per configuration.
    pub runs: usize,
    /// Seed of the start positions.
    pub seed: u64,
    /// Start positions are drawn uniformly from this range (velocity 0).
    pub start_range: (f64, f64),
    /// The cases of Table 11 by name, in this order; `None` for the paper's five, then every
    /// case of `experts`.
    pub cases: Option<Vec<String>>,
    /// η of the sweep (with the proper rules); empty for no sweep.
    pub etas: Vec<f64>,
    /// Expert files of additional cases, each named after its file's stem.
    pub experts: Vec<PathBuf>,
    /// Keep every run's final rule base as a model file (f64).
    pub models: bool,
}

impl Default for StudyConfig {
    fn default() -> Self {
        Self {
            runs: 10,
            seed: 1,
            start_range: (-0.6, -0.4),
            cases: None,
            etas: PAPER_TABLE_4.iter().map(|&(eta, _)| eta).collect(),
            experts: Vec::new(),
            models: false,
        }
    }
}

/// A study ready to run: its settings and its cases, expert files parsed and checked against
/// the profile.
#[derive(Clone, Debug)]
pub struct Study {
    /// The settings.
    pub config: StudyConfig,
    /// Every case a job refers to (by index): Table 11's, then the proper case if only the
    /// sweep needs it.
    pub cases: Vec<StudyCase>,
    /// Indices of Table 11's cases in `cases`, in table order.
    pub table: Vec<usize>,
    /// Index of the sweep's case (the proper rules) in `cases`, if there is a sweep.
    pub sweep: Option<usize>,
}

/// One configuration × run of the study.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Job {
    /// Index of the case in [`Study::cases`].
    pub case: usize,
    /// η (`None` for a case without expert rules).
    pub eta: Option<f64>,
    /// 1-based run number.
    pub run: usize,
    /// Start position of the run (the same for every case).
    pub start_position: f64,
}

/// The result of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    /// What was run.
    pub job: Job,
    /// 1-based episode of the first success.
    pub first_success: Option<u32>,
    /// Episodes until the stop criterion fired.
    pub convergence: Option<u32>,
    /// Rules at the end of the run (at convergence, or at the episode cap when censored).
    pub rules: usize,
    /// Steps of the final episode.
    pub final_steps: u32,
    /// Episodes run.
    pub episodes: u32,
    /// Steps of every episode.
    pub steps: Vec<u32>,
    /// The final rule base as a model file (f64), when the study keeps models.
    pub model: Option<Vec<u8>>,
}

fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The start position of run `k` (1-based): uniform in `range`, drawn from `(seed, k)` alone.
pub fn start_position(seed: u64, k: usize, range: (f64, f64)) -> f64 {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(splitmix(seed ^ splitmix(k as u64)));
    let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    range.0 + (range.1 - range.0) * u
}

/// Stack of a worker thread, as [`crate::train::RUN_STACK`]: an unoptimised build needs several
/// MiB.
pub const WORKER_STACK: usize = 64 << 20;

impl Study {
    /// Checks `config` against `profile` and builds its cases.
    ///
    /// # Errors
    /// [`HostError::Config`] for a profile that is not a mountain car; [`HostError::Usage`] for
    /// an unknown or repeated case name, an η outside [0, 1], or neither a case nor a sweep;
    /// as [`StudyCase::builtin`] and [`StudyCase::from_file`] for the expert files.
    pub fn new(profile: &Profile, config: StudyConfig) -> Result<Self, HostError> {
        if profile.mountain_car.is_none() || profile.state.len() != 2 {
            return Err(profile.invalid(
                "environment",
                "the study reproduces the paper's mountain car: it needs a mountain-car profile (position, velocity)",
            ));
        }
        for &eta in &config.etas {
            check_eta(eta)?;
        }
        let mut known = Vec::new();
        for case in CASES {
            known.push(StudyCase::builtin(case, profile)?);
        }
        for path in &config.experts {
            let case = StudyCase::from_file(path, profile)?;
            if known.iter().any(|k| k.name == case.name) {
                return Err(HostError::Usage(format!(
                    "--expert {}: a case named `{}` is already given",
                    path.display(),
                    case.name
                )));
            }
            known.push(case);
        }
        let names: Vec<String> = match &config.cases {
            Some(names) => names.clone(),
            None => known.iter().map(|k| k.name.clone()).collect(),
        };
        let mut cases = Vec::new();
        for name in &names {
            let Some(case) = known.iter().find(|k| &k.name == name) else {
                let all: Vec<&str> = known.iter().map(|k| k.name.as_str()).collect();
                return Err(HostError::Usage(format!(
                    "--cases: unknown case `{name}` (the cases are {})",
                    all.join(", ")
                )));
            };
            if cases.iter().any(|c: &StudyCase| &c.name == name) {
                return Err(HostError::Usage(format!(
                    "--cases: `{name}` is given twice"
                )));
            }
            cases.push(case.clone());
        }
        let table = (0..cases.len()).collect();
        let sweep = (!config.etas.is_empty()).then(|| {
            cases
                .iter()
                .position(|c| c.builtin == Some(Case::Proper))
                .unwrap_or_else(|| {
                    let proper = known.iter().find(|k| k.builtin == Some(Case::Proper));
                    cases.extend(proper.cloned());
                    cases.len() - 1
                })
        });
        if cases.is_empty() {
            return Err(HostError::Usage(
                "--cases none and --eta none: the study has nothing to run".into(),
            ));
        }
        Ok(Self {
            config,
            cases,
            table,
            sweep,
        })
    }

    /// η of case `case` in Table 11.
    pub fn table_eta(&self, case: usize) -> Option<f64> {
        self.cases.get(case).and_then(StudyCase::table_eta)
    }

    /// Every job, in the order of `runs.csv`: Table 11's cases (η 0.75 with expert rules),
    /// then the sweep's η values not already run with its case; runs 1..=N within each.
    pub fn jobs(&self) -> Vec<Job> {
        let mut configs: Vec<(usize, Option<f64>)> =
            self.table.iter().map(|&c| (c, self.table_eta(c))).collect();
        if let Some(s) = self.sweep {
            for &eta in &self.config.etas {
                if !configs.contains(&(s, Some(eta))) {
                    configs.push((s, Some(eta)));
                }
            }
        }
        let c = &self.config;
        configs
            .into_iter()
            .flat_map(|(case, eta)| {
                (1..=c.runs).map(move |run| Job {
                    case,
                    eta,
                    run,
                    start_position: start_position(c.seed, run, c.start_range),
                })
            })
            .collect()
    }

    /// The name of a job's case.
    pub fn case_name(&self, job: &Job) -> &str {
        self.cases.get(job.case).map_or("?", |c| c.name.as_str())
    }

    /// The file name of a job's model in `--models`: `CASE-run-K.friq`, with `-eta-X` after
    /// the case when it has one.
    pub fn model_name(&self, job: &Job) -> String {
        match job.eta {
            Some(eta) => format!("{}-eta-{eta:?}-run-{}.friq", self.case_name(job), job.run),
            None => format!("{}-run-{}.friq", self.case_name(job), job.run),
        }
    }

    /// Runs one job.
    ///
    /// # Errors
    /// As [`train`], [`crate::expert::ExpertFile::merged`] and [`export`].
    pub fn run_job(&self, profile: &Profile, job: &Job) -> Result<RunResult, HostError> {
        let expert = self.cases.get(job.case).and_then(|c| c.expert.as_ref());
        let initial: Option<Vec<RuleRow>> = match expert {
            None => None,
            Some(file) => Some(file.merged(profile, job.eta.unwrap_or(CASE_ETA))?.0),
        };
        let options = TrainOptions {
            seed: Some(splitmix(self.config.seed ^ job.run as u64)),
            start: Some(vec![job.start_position, 0.0]),
            initial,
        };
        let mut steps = Vec::new();
        let out = train(profile, &options, &mut |row| steps.push(row.steps), None)?;
        let model = if self.config.models {
            Some(export(
                profile,
                &out.rules,
                ScalarType::F64,
                &self.model_name(job),
            )?)
        } else {
            None
        };
        Ok(RunResult {
            job: *job,
            first_success: out.outcome.first_success,
            convergence: out.outcome.converged.then_some(out.outcome.episodes),
            rules: out.rules.len(),
            final_steps: out.outcome.last.map_or(0, |l| l.steps),
            episodes: out.outcome.episodes,
            steps,
            model,
        })
    }

    /// Runs every job on `threads` worker threads (all cores if `None`), calling `on_done`
    /// after each run. The results come back in job order, whatever the thread count, so the
    /// files written from them are identical for every `threads`.
    ///
    /// # Errors
    /// [`HostError::Usage`] for zero threads or if the threads cannot start; the first failing
    /// run's error otherwise.
    pub fn run_all(
        &self,
        profile: &Profile,
        threads: Option<usize>,
        on_done: &(dyn Fn() + Sync),
    ) -> Result<Vec<RunResult>, HostError> {
        use rayon::prelude::*;
        let jobs = self.jobs();
        let mut builder = rayon::ThreadPoolBuilder::new().stack_size(WORKER_STACK);
        if let Some(j) = threads {
            if j == 0 {
                return Err(HostError::Usage("--jobs must be at least 1".into()));
            }
            builder = builder.num_threads(j);
        }
        let pool = builder
            .build()
            .map_err(|e| HostError::Usage(format!("cannot start the worker threads: {e}")))?;
        pool.install(|| {
            jobs.par_iter()
                .map(|job| {
                    let r = self.run_job(profile, job);
                    on_done();
                    r
                })
                .collect()
        })
    }
}

/// Refuses an η outside [0, 1], as `friq train --eta` does.
///
/// # Errors
/// [`HostError::Usage`] naming the value.
pub fn check_eta(eta: f64) -> Result<(), HostError> {
    if eta.is_finite() && (0.0..=1.0).contains(&eta) {
        Ok(())
    } else {
        Err(HostError::Usage(format!(
            "--eta {eta}: must be a finite number in [0, 1]"
        )))
    }
}

/// Runs of one configuration.
pub fn select(results: &[RunResult], case: usize, eta: Option<f64>) -> Vec<&RunResult> {
    results
        .iter()
        .filter(|r| r.job.case == case && r.job.eta == eta)
        .collect()
}

/// Episodes to an event (`f`) of each run, censored at the run's last episode if it never had it.
pub fn observations(
    runs: &[&RunResult],
    f: impl Fn(&RunResult) -> Option<u32>,
) -> Vec<Observation> {
    runs.iter()
        .map(|r| Observation {
            time: f(r).unwrap_or(r.episodes),
            censored: f(r).is_none(),
        })
        .collect()
}

/// Steps of run `r` at episode `e` (1-based), its last episode's steps carried forward after it
/// stopped.
pub fn steps_at(r: &RunResult, e: usize) -> Option<f64> {
    r.steps
        .get(e - 1)
        .or_else(|| r.steps.last())
        .map(|&s| f64::from(s))
}
