//! `friq study`: the paper's mountain-car study, in parallel.

use super::{write_file, ProfileArgs};
use clap::Args;
use friq_host::config::universe_range;
use friq_host::error::HostError;
use friq_host::escape::escape;
use friq_host::output::dir::Staged;
use friq_host::study::{self, Study, StudyConfig};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::time::Instant;

/// What a study writes into `--out` (and all that directory may hold: it is replaced whole).
const FILES: [&str; 6] = [
    "runs.csv",
    "summary.md",
    "learning_curves.svg",
    "learning_curves.png",
    "eta_sweep.svg",
    "eta_sweep.png",
];

/// Arguments of `friq study`.
#[derive(Args, Debug)]
pub struct StudyArgs {
    /// Independent runs per configuration (the paper: 10).
    #[arg(long, default_value_t = 10)]
    runs: usize,
    /// Seed of the per-run start positions.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output directory (runs.csv, summary.md, plots).
    #[arg(long, value_name = "DIR", default_value = "study")]
    out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "J")]
    jobs: Option<usize>,
    /// Lowest start position.
    #[arg(long, default_value_t = -0.6, allow_negative_numbers = true)]
    start_min: f64,
    /// Highest start position.
    #[arg(long, default_value_t = -0.4, allow_negative_numbers = true)]
    start_max: f64,
    #[command(flatten)]
    profile: ProfileArgs,
    /// Table 11's cases, comma-separated, in this order (`empty`, `proper`, `fragment`,
    /// `partially_incorrect`, `random` and the cases of `--expert`), or `none` (default: all).
    #[arg(long, value_name = "LIST")]
    cases: Option<String>,
    /// η values of the sweep with the proper rules, comma-separated, or `none` (default: Table
    /// 4's 1, 0.75, 0.6, 0.37, 0.075, 0.00015).
    #[arg(long, value_name = "LIST")]
    eta: Option<String>,
    /// An expert file (TOML) as an additional case, named after the file (repeatable).
    #[arg(long, value_name = "FILE")]
    expert: Vec<PathBuf>,
    /// Write every run's final rule base as an f64 model file into this directory.
    #[arg(long, value_name = "DIR")]
    models: Option<PathBuf>,
}

/// The most `--runs`: a hundred times the paper's 10. The study holds every run's job and
/// per-episode steps in memory until it writes its files (about 4 KB a run at 999 episodes, 10
/// configurations a run number), and 1000 runs are already days of CPU time.
pub const MOST_RUNS: usize = 1000;

/// The most `--jobs`: each worker thread reserves a stack of [`study::WORKER_STACK`], and more
/// threads than cores only share them.
pub const MOST_JOBS: usize = 256;

/// `friq study`.
pub fn run(args: &StudyArgs) -> Result<(), HostError> {
    check_args(args)?;
    let profile = args.profile.load_or("paper")?;
    check_starts(args, &profile)?;
    let study = Study::new(&profile, config(args)?)?;
    let jobs = study.jobs();
    let total = jobs.len();
    // Before the runs, so that a second study on the same `--out` fails at once.
    let staged = Staged::begin(&args.out, &FILES)?;
    let models = stage_models(args, &study, &jobs)?;
    let bar = progress(total);
    let began = Instant::now();
    let results = study.run_all(&profile, args.jobs, &|| bar.inc(1));
    bar.finish_and_clear();
    let results = results?;
    let wall = began.elapsed().as_secs_f64();
    write_file(
        &staged.path().join("runs.csv"),
        &study::runs_csv(&study, &results),
    )?;
    let summary = study::summary_md(&study, &profile, &results, Some(wall));
    write_file(&staged.path().join("summary.md"), &summary)?;
    friq_host::plots::write_all(staged.path(), &study, &results)?;
    if let Some((_, stage)) = &models {
        for r in &results {
            let bytes = r.model.as_deref().unwrap_or_default();
            friq_host::output::write(&stage.path().join(study.model_name(&r.job)), bytes)?;
        }
    }
    staged.commit()?;
    if let Some((_, stage)) = models {
        stage.commit()?;
    }
    outp!("{summary}");
    outln!(
        "study: {} runs in {wall:.1} s on {} threads; wrote {}/{{{}}}",
        results.len(),
        args.jobs.unwrap_or_else(rayon::current_num_threads),
        escape(&args.out.display().to_string()),
        FILES.join(",")
    );
    if let Some(dir) = &args.models {
        outln!(
            "study: wrote {} models into {}",
            results.len(),
            escape(&dir.display().to_string())
        );
    }
    Ok(())
}

/// The numbers of the command line, before anything is read.
fn check_args(args: &StudyArgs) -> Result<(), HostError> {
    if !(1..=MOST_RUNS).contains(&args.runs) {
        return Err(HostError::Usage(format!(
            "--runs {}: must be between 1 and {MOST_RUNS}",
            args.runs
        )));
    }
    if args.jobs.is_some_and(|j| j > MOST_JOBS) {
        return Err(HostError::Usage(format!(
            "--jobs {}: at most {MOST_JOBS} worker threads",
            args.jobs.unwrap_or(0)
        )));
    }
    if !(args.start_min.is_finite()
        && args.start_max.is_finite()
        && args.start_min <= args.start_max)
    {
        return Err(HostError::Usage(format!(
            "--start-min {} / --start-max {}: need finite values with min <= max",
            args.start_min, args.start_max
        )));
    }
    Ok(())
}

/// The progress bar of `total` runs.
fn progress(total: usize) -> ProgressBar {
    let bar = ProgressBar::new(total as u64);
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} runs ({eta} left)")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar
}

/// The study's settings from the command line.
fn config(args: &StudyArgs) -> Result<StudyConfig, HostError> {
    Ok(StudyConfig {
        runs: args.runs,
        seed: args.seed,
        start_range: (args.start_min, args.start_max),
        cases: args.cases.as_deref().map(parse_cases),
        etas: match &args.eta {
            Some(list) => parse_etas(list)?,
            None => StudyConfig::default().etas,
        },
        experts: args.expert.clone(),
        models: args.models.is_some(),
    })
}

/// The stage of `--models`, locked before the runs as `--out` is, for one file per job.
fn stage_models<'a>(
    args: &'a StudyArgs,
    study: &Study,
    jobs: &[study::Job],
) -> Result<Option<(&'a PathBuf, Staged)>, HostError> {
    let Some(dir) = &args.models else {
        return Ok(None);
    };
    if dir == &args.out {
        return Err(HostError::Usage(format!(
            "--models {}: must differ from --out",
            escape(&dir.display().to_string())
        )));
    }
    let names: Vec<String> = jobs.iter().map(|j| study.model_name(j)).collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    Ok(Some((dir, Staged::begin(dir, &names)?)))
}

/// The start positions must lie in the position universe (checked here, before any run, so
/// the error is a usage error and not a failed run).
fn check_starts(args: &StudyArgs, profile: &friq_host::config::Profile) -> Result<(), HostError> {
    if let Some(dim) = profile.state.first() {
        let (lo, hi) = universe_range(dim.universe_points, dim.universe_step);
        if args.start_min < lo || args.start_max > hi {
            return Err(HostError::Usage(format!(
                "--start-min {} / --start-max {}: outside the `{}` universe [{lo}, {hi}] of {}",
                args.start_min, args.start_max, dim.name, profile.origin
            )));
        }
    }
    Ok(())
}

/// `--cases`: names separated by commas, or `none`.
fn parse_cases(list: &str) -> Vec<String> {
    if list.trim() == "none" {
        return Vec::new();
    }
    list.split(',').map(|n| n.trim().to_string()).collect()
}

/// `--eta`: numbers separated by commas, or `none`; each checked as `friq train --eta` is.
fn parse_etas(list: &str) -> Result<Vec<f64>, HostError> {
    if list.trim() == "none" {
        return Ok(Vec::new());
    }
    let mut etas = Vec::new();
    for item in list.split(',').map(str::trim) {
        let eta: f64 = item.parse().map_err(|_| {
            HostError::Usage(format!("--eta {}: `{item}` is not a number", escape(list)))
        })?;
        study::check_eta(eta)?;
        if etas.contains(&eta) {
            return Err(HostError::Usage(format!("--eta: {eta} is given twice")));
        }
        etas.push(eta);
    }
    Ok(etas)
}
