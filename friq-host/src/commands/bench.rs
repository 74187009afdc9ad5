//! `friq bench`: times the reference construction against the simple baseline, side by side.

use super::ProfileArgs;
use clap::Args;
use friq_host::bench::bench;
use friq_host::error::HostError;
use friq_host::escape::escape;
use friq_host::train::RUN_STACK;

/// Arguments of `friq bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Runs of each implementation (interleaved); the median is reported.
    #[arg(long, default_value_t = 21)]
    pub runs: usize,
}

/// The most `--runs`: each is a whole construction by both implementations, and their times
/// are kept for the median; 1000 are hours of CPU time.
pub const MOST_RUNS: usize = 1000;

/// `friq bench`.
pub fn run(args: &BenchArgs) -> Result<(), HostError> {
    if args.runs == 0 {
        return Err(HostError::Usage("--runs must be at least 1".into()));
    }
    if args.runs > MOST_RUNS {
        return Err(HostError::Usage(format!(
            "--runs {}: at most {MOST_RUNS}",
            args.runs
        )));
    }
    let profile = args.profile.load()?;
    let runs = args.runs;
    let report = std::thread::scope(|s| {
        std::thread::Builder::new()
            .stack_size(RUN_STACK)
            .spawn_scoped(s, || bench(&profile, runs))
            .map_err(|e| HostError::Usage(format!("cannot start the bench thread: {e}")))?
            .join()
            .unwrap_or_else(|p| std::panic::resume_unwind(p))
    })?;
    let ours = report.friq_median().as_secs_f64();
    let base = report.baseline_median().as_secs_f64();
    let w = report.work;
    outln!(
        "profile `{}`: {} runs of each, interleaved; thread CPU time of the construction",
        escape(&profile.name),
        runs
    );
    outln!("friq      median {:>9.3} ms", ours * 1e3);
    outln!(
        "baseline  median {:>9.3} ms   (scan every rule, recompute every distance)",
        base * 1e3
    );
    outln!("ratio baseline/friq: {:.1}", base / ours);
    outln!("steps: {}   steps/s: {:.0}", w.steps, w.steps as f64 / ours);
    outln!(
        "FIVE evaluations: {} conclusions + {} weightings   FIVE evaluations/s: {:.0}",
        w.conclusions,
        w.weightings,
        (w.conclusions + w.weightings) as f64 / ours
    );
    outln!(
        "rule distances: {}   rule distances/s (same work): {:.3e}",
        w.distances,
        w.distances as f64 / ours
    );
    Ok(())
}
