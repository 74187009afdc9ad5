//! The paper's mountain-car study (section 5): the five expert-knowledge cases of Table 11 and the
//! η sweep of Table 4, as independent runs from per-run start positions; `runs.csv`,
//! `summary.md` (side by side with the paper's numbers) and the plots.

use crate::config::Profile;
use crate::error::HostError;
use crate::expert::ExpertFile;
use crate::train::{train, RuleRow, TrainOptions};
use rand_core::{RngCore, SeedableRng};
use stats::{sample, Sample};
use std::fmt::Write as _;
use survival::{time_to_event, Observation, TimeToEvent};

pub mod stats;
pub mod survival;

/// The expert-knowledge cases of the paper's Table 11.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Case {
    /// Corner rules only (Table 1).
    Empty,
    /// Table 2's 17 proper rules (Table 5).
    Proper,
    /// 10 of the proper rules (Table 6).
    Fragment,
    /// Table 7's partially incorrect rules (Table 8).
    PartiallyIncorrect,
    /// Table 9's random rules (Table 10).
    Random,
}

/// The five cases in the order of Table 11.
pub const CASES: [Case; 5] = [
    Case::Empty,
    Case::Proper,
    Case::Fragment,
    Case::PartiallyIncorrect,
    Case::Random,
];

/// η of the five cases (the paper: 0.75–1 is best).
pub const CASE_ETA: f64 = 0.75;

/// The η values of Table 4, with the paper's convergence rate (episodes).
pub const PAPER_TABLE_4: [(f64, f64); 6] = [
    (1.0, 23.0),
    (0.75, 23.0),
    (0.6, 30.0),
    (0.37, 29.0),
    (0.075, 25.0),
    (0.00015, 27.0),
];

/// The paper's per-run rows (convergence rate, rule-base size) and its stated averages.
#[derive(Clone, Copy, Debug)]
pub struct PaperCase {
    /// Table number.
    pub table: u8,
    /// Convergence rate of runs 1–10.
    pub convergence: [f64; 10],
    /// Rule-base size of runs 1–10.
    pub rules: [f64; 10],
    /// The average the paper states for the convergence rate.
    pub stated_convergence: f64,
    /// The average the paper states for the rule-base size.
    pub stated_rules: f64,
}

impl Case {
    /// Name in files (`runs.csv`'s `case` column).
    pub fn name(self) -> &'static str {
        match self {
            Case::Empty => "empty",
            Case::Proper => "proper",
            Case::Fragment => "fragment",
            Case::PartiallyIncorrect => "partially_incorrect",
            Case::Random => "random",
        }
    }

    /// The expert file compiled into the binary (`fixtures/expert/NAME.toml`).
    pub fn expert_text(self) -> Option<&'static str> {
        match self {
            Case::Empty => None,
            Case::Proper => Some(include_str!("../../fixtures/expert/proper.toml")),
            Case::Fragment => Some(include_str!("../../fixtures/expert/fragment.toml")),
            Case::PartiallyIncorrect => Some(include_str!(
                "../../fixtures/expert/partially_incorrect.toml"
            )),
            Case::Random => Some(include_str!("../../fixtures/expert/random.toml")),
        }
    }

    /// The paper's results for this case (Tables 1, 5, 6, 8, 10).
    pub fn paper(self) -> PaperCase {
        match self {
            Case::Empty => PaperCase {
                table: 1,
                convergence: [23., 36., 34., 35., 20., 34., 25., 26., 29., 21.],
                rules: [80., 85., 82., 96., 105., 90., 89., 98., 99., 93.],
                stated_convergence: 28.3,
                stated_rules: 91.7,
            },
            Case::Proper => PaperCase {
                table: 5,
                convergence: [10., 20., 17., 7., 11., 10., 6., 5., 6., 8.],
                rules: [108., 125., 139., 109., 135., 129., 107., 124., 133., 134.],
                stated_convergence: 10.0,
                stated_rules: 124.3,
            },
            Case::Fragment => PaperCase {
                table: 6,
                convergence: [20., 13., 10., 7., 7., 15., 29., 15., 22., 6.],
                rules: [107., 85., 102., 85., 98., 96., 111., 107., 110., 98.],
                stated_convergence: 14.4,
                stated_rules: 114.3,
            },
            Case::PartiallyIncorrect => PaperCase {
                table: 8,
                convergence: [8., 16., 8., 13., 7., 16., 10., 15., 16., 7.],
                rules: [115., 134., 126., 133., 135., 126., 123., 135., 147., 127.],
                stated_convergence: 11.7,
                stated_rules: 120.1,
            },
            Case::Random => PaperCase {
                table: 10,
                convergence: [29., 56., 19., 16., 24., 18., 37., 29., 20., 17.],
                rules: [122., 127., 118., 124., 131., 120., 130., 124., 127., 121.],
                stated_convergence: 26.6,
                stated_rules: 124.4,
            },
        }
    }
}

/// Settings of a study.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyConfig {
    /// Independent runs per configuration.
    pub runs: usize,
    /// Seed of the start positions.
    pub seed: u64,
    /// Start positions are drawn uniformly from this range (velocity 0).
    pub start_range: (f64, f64),
}

impl Default for StudyConfig {
    fn default() -> Self {
        Self {
            runs: 10,
            seed: 1,
            start_range: (-0.6, -0.4),
        }
    }
}

/// One configuration × run of the study.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Job {
    /// The case.
    pub case: Case,
    /// η (`None` for the empty case).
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

/// Every job of a study, in the order of `runs.csv`: the five cases at η 0.75 (the empty case
/// has no η), then the η sweep of Table 4 with the proper rules (η 0.75 only once); runs 1..=N
/// within each.
pub fn jobs(config: &StudyConfig) -> Vec<Job> {
    let mut configs: Vec<(Case, Option<f64>)> = CASES
        .iter()
        .map(|&c| {
            (
                c,
                if c == Case::Empty {
                    None
                } else {
                    Some(CASE_ETA)
                },
            )
        })
        .collect();
    for (eta, _) in PAPER_TABLE_4 {
        if eta != CASE_ETA {
            configs.push((Case::Proper, Some(eta)));
        }
    }
    let mut out = Vec::new();
    for (case, eta) in configs {
        for run in 1..=config.runs {
            out.push(Job {
                case,
                eta,
                run,
                start_position: start_position(config.seed, run, config.start_range),
            });
        }
    }
    out
}

/// The parsed expert files of the four expert cases, checked against `profile`.
///
/// # Errors
/// As [`ExpertFile::parse`].
pub fn expert_files(profile: &Profile) -> Result<Vec<(Case, ExpertFile)>, HostError> {
    CASES
        .iter()
        .filter_map(|&c| c.expert_text().map(|t| (c, t)))
        .map(|(c, t)| {
            Ok((
                c,
                ExpertFile::parse(t, &format!("builtin:expert/{}.toml", c.name()), profile)?,
            ))
        })
        .collect()
}

/// Runs one job.
///
/// # Errors
/// As [`train`] and [`ExpertFile::merged`].
pub fn run_job(
    profile: &Profile,
    experts: &[(Case, ExpertFile)],
    job: &Job,
    seed: u64,
) -> Result<RunResult, HostError> {
    let initial: Option<Vec<RuleRow>> = match (job.case, job.eta) {
        (Case::Empty, _) => None,
        (case, eta) => {
            let file = experts
                .iter()
                .find(|(c, _)| *c == case)
                .map(|(_, f)| f)
                .ok_or_else(|| {
                    HostError::Usage(format!("no expert file for case {}", case.name()))
                })?;
            Some(file.merged(profile, eta.unwrap_or(CASE_ETA))?.0)
        }
    };
    let options = TrainOptions {
        seed: Some(splitmix(seed ^ job.run as u64)),
        start: Some(vec![job.start_position, 0.0]),
        initial,
    };
    let mut steps = Vec::new();
    let out = train(profile, &options, &mut |row| steps.push(row.steps), None)?;
    Ok(RunResult {
        job: *job,
        first_success: out.outcome.first_success,
        convergence: out.outcome.converged.then_some(out.outcome.episodes),
        rules: out.rules.len(),
        final_steps: out.outcome.last.map_or(0, |l| l.steps),
        episodes: out.outcome.episodes,
        steps,
    })
}

/// Stack of a worker thread, as [`crate::train::RUN_STACK`]: an unoptimised build needs several
/// MiB.
pub const WORKER_STACK: usize = 64 << 20;

/// Runs every job of `config` on `threads` worker threads (all cores if `None`), calling
/// `on_done` after each run. The results come back in job order, whatever the thread count, so
/// the files written from them are identical for every `threads`.
///
/// # Errors
/// [`HostError::Usage`] for zero threads or if the threads cannot start; the first failing run's
/// error otherwise.
pub fn run_all(
    profile: &Profile,
    config: &StudyConfig,
    threads: Option<usize>,
    on_done: &(dyn Fn() + Sync),
) -> Result<Vec<RunResult>, HostError> {
    use rayon::prelude::*;
    if profile.mountain_car.is_none() || profile.state.len() != 2 {
        return Err(profile.invalid(
            "environment",
            "the study reproduces the paper's mountain car: it needs a mountain-car profile (position, velocity)",
        ));
    }
    let experts = expert_files(profile)?;
    let jobs = jobs(config);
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
                let r = run_job(profile, &experts, job, config.seed);
                on_done();
                r
            })
            .collect()
    })
}

fn opt(v: Option<u32>) -> String {
    v.map_or_else(|| "NA".into(), |x| x.to_string())
}

/// `runs.csv`: a row per run in job order.
pub fn runs_csv(results: &[RunResult]) -> String {
    let mut out = String::from(
        "case,eta,run,start_position,episodes_to_first_success,episodes_to_convergence,rules,final_steps\n",
    );
    for r in results {
        let _ = writeln!(
            out,
            "{},{},{},{:?},{},{},{},{}",
            r.job.case.name(),
            r.job.eta.map_or_else(|| "NA".into(), |e| format!("{e:?}")),
            r.job.run,
            r.job.start_position,
            opt(r.first_success),
            opt(r.convergence),
            r.rules,
            r.final_steps
        );
    }
    out
}

/// One decimal, or `∞` for a statistic that is not reached.
fn num(v: f64) -> String {
    if v.is_infinite() {
        "∞".into()
    } else {
        format!("{v:.1}")
    }
}

/// An interval after a space, `[lo, ∞)` when its upper end is not reached, `(> last, ∞)` when
/// neither is; nothing when there is none (fewer than 2 runs).
fn interval(i: Option<(f64, f64)>, last: u32) -> String {
    match i {
        None => String::new(),
        Some((lo, _)) if lo.is_infinite() => format!(" (> {last}, ∞)"),
        Some((lo, hi)) if hi.is_infinite() => format!(" [{}, ∞)", num(lo)),
        Some((lo, hi)) => format!(" [{}, {}]", num(lo), num(hi)),
    }
}

/// `mean [interval] / median`, or `–` for no values.
fn fmt_sample(s: Option<Sample>) -> String {
    s.map_or_else(
        || "–".into(),
        |s| {
            format!(
                "{}{} / {}",
                num(s.mean),
                // A mean is always reached: `last` is never printed.
                interval(s.interval, 0),
                num(s.median)
            )
        },
    )
}

/// The three cells of an event: Kaplan–Meier median [interval]; censored count; the
/// uncensored runs' mean [interval] / median (their count).
fn fmt_event(t: Option<TimeToEvent>) -> String {
    let Some(t) = t else {
        return "– | – | –".into();
    };
    let median = t.median.map_or_else(|| format!("> {}", t.last), num);
    let uncensored = match t.uncensored {
        Some(u) => format!("{} ({} runs)", fmt_sample(Some(u)), u.n),
        None => "–".into(),
    };
    format!(
        "{median}{} | {} of {} | {uncensored}",
        interval(t.interval, t.last),
        t.censored,
        t.n
    )
}

/// Runs of one configuration.
pub fn select(results: &[RunResult], case: Case, eta: Option<f64>) -> Vec<&RunResult> {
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

fn event(runs: &[&RunResult], f: impl Fn(&RunResult) -> Option<u32>) -> Option<TimeToEvent> {
    time_to_event(&observations(runs, f))
}

fn rules(runs: &[&RunResult]) -> Option<Sample> {
    sample(&runs.iter().map(|r| r.rules as f64).collect::<Vec<_>>())
}

/// `summary.md`: our Table 11 and Table 4 next to the paper's.
pub fn summary_md(
    profile: &Profile,
    config: &StudyConfig,
    results: &[RunResult],
    wall_seconds: Option<f64>,
) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# friq study: expert heuristic on the mountain car\n");
    let _ = writeln!(
        out,
        "Profile `{}` (γ {}, g_max {}, step reward {}; the paper gives no step reward, −10 is FRIRL's), {} runs per configuration, seed {}, start positions uniform in [{}, {}] with velocity 0 (run k starts at the same position in every configuration).{}\n\nEpisodes to an event (first success; convergence, the stop criterion) are right-censored: a run without the event within the episode cap (`run.max_episodes` = {}; `NA` in `runs.csv`) counts as censored at its last episode, not dropped. Per event, three columns: the Kaplan–Meier median (`> T`: not reached, more than half the runs censored before it) with its 95 % percentile-bootstrap interval over the runs ({} resamples, fixed seed {:#x}; `∞`: not reached in the upper resamples); `censored`: runs without the event; `uncensored`: mean [95 % bootstrap interval] / median of the runs that had it, and their count (biased low when runs are censored; what the paper's means compare with). Rules at the end: mean [95 % bootstrap interval] / median of every run. Bootstrap intervals lie within the range of the data, so never below 1 episode.\n",
        profile.name,
        profile.learning.gamma,
        crate::expert::goal_reward(profile),
        profile.mountain_car.as_ref().map_or(f64::NAN, |m| m.step_reward),
        config.runs,
        config.seed,
        config.start_range.0,
        config.start_range.1,
        wall_seconds.map_or(String::new(), |w| format!(" Wall time {w:.1} s.")),
        profile.run.max_episodes,
        stats::RESAMPLES,
        stats::BOOTSTRAP_SEED
    );
    let _ = writeln!(
        out,
        "## Table 11: expert rule-base quality (η = {CASE_ETA})\n"
    );
    let _ = writeln!(
        out,
        "| case | first success: KM median [95 %] | censored | uncensored: mean [95 %] / median | convergence (stop criterion): KM median [95 %] | censored | uncensored: mean [95 %] / median | rules at the end: mean [95 %] / median | paper: convergence stated / row mean | paper: rules stated / row mean |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|");
    for case in CASES {
        let eta = if case == Case::Empty {
            None
        } else {
            Some(CASE_ETA)
        };
        let runs = select(results, case, eta);
        let fs = event(&runs, |r| r.first_success);
        let cv = event(&runs, |r| r.convergence);
        let p = case.paper();
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {:.1} / {:.1} (Table {}) | {:.1} / {:.1} |",
            case.name(),
            fmt_event(fs),
            fmt_event(cv),
            fmt_sample(rules(&runs)),
            p.stated_convergence,
            mean(&p.convergence),
            p.table,
            p.stated_rules,
            mean(&p.rules)
        );
    }
    let _ = writeln!(
        out,
        "\nThe paper's stated averages and the means of its own per-run rows disagree for Table 6 (rules 114.3 vs 99.9), Table 8 (11.7 vs 11.6, rules 120.1 vs 130.1) and Table 10 (26.6 vs 26.5).\n"
    );
    let _ = writeln!(out, "## Table 4: η sweep (proper rules)\n");
    let _ = writeln!(
        out,
        "| η | Q_init | first success: KM median [95 %] | censored | uncensored: mean [95 %] / median | convergence: KM median [95 %] | censored | uncensored: mean [95 %] / median | rules: mean [95 %] / median | paper: convergence |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|");
    for (eta, paper) in PAPER_TABLE_4 {
        let runs = select(results, Case::Proper, Some(eta));
        let fs = event(&runs, |r| r.first_success);
        let cv = event(&runs, |r| r.convergence);
        let _ = writeln!(
            out,
            "| {eta} | {:.1} | {} | {} | {} | {paper} |",
            friq_core::expert::q_init(&friq_core::expert::QInit {
                eta,
                g_max: crate::expert::goal_reward(profile),
                gamma: profile.learning.gamma,
            })
            .unwrap_or(f64::NAN),
            fmt_event(fs),
            fmt_event(cv),
            fmt_sample(rules(&runs))
        );
    }
    if let Ok(reference) = Profile::builtin("reference") {
        if let Ok(run) = train(&reference, &TrainOptions::default(), &mut |_| {}, None) {
            let _ = writeln!(
                out,
                "\nFor comparison, the reference run (profile `reference`: γ 1, goal reward 1000, start −0.5, 8 corner rules) has its first success at episode {} and meets the stop criterion after {} episodes with {} rules; the paper's Table 1 average (28.3 episodes) is close to the stop criterion, not to the first success.",
                opt(run.outcome.first_success),
                if run.outcome.converged { run.outcome.episodes.to_string() } else { "NA".into() },
                run.rules.len()
            );
        }
    }
    let _ = writeln!(
        out,
        "\nPlots: `learning_curves.{{svg,png}}` (median steps per episode, interquartile band; a run that stopped keeps its last episode's steps; each panel names its runs censored at the cap, without convergence), `eta_sweep.{{svg,png}}` (the paper's Figure 2: Kaplan–Meier median and quartiles of the episodes to convergence, censored runs included, a bar reaching the top where a quartile is not reached)."
    );
    out
}

/// Steps of run `r` at episode `e` (1-based), its last episode's steps carried forward after it
/// stopped.
pub fn steps_at(r: &RunResult, e: usize) -> Option<f64> {
    r.steps
        .get(e - 1)
        .or_else(|| r.steps.last())
        .map(|&s| f64::from(s))
}
