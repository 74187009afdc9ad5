//! `friq bench`: times the reference construction against the simple baseline, side by side; or,
//! with `--process`, whole training processes beside a trivial one; or, with `--criterion`,
//! reports the FIVE micro-benchmarks' results that `cargo bench` left.

use super::ProfileArgs;
use clap::Args;
use friq_host::bench::bench;
use friq_host::criterion_results;
use friq_host::error::HostError;
use friq_host::train::RUN_STACK;
use std::path::PathBuf;

/// Arguments of `friq bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Runs of each implementation (interleaved); the median is reported.
    #[arg(long, default_value_t = 21)]
    pub runs: usize,
    /// Instead of timing the construction in this process, time whole processes of this binary:
    /// `train --quiet` of the profile and a trivial `profiles`, interleaved, each child's user +
    /// system CPU time and page faults as the kernel accounts them.
    #[arg(long, conflicts_with = "criterion")]
    pub process: bool,
    /// With `--process`: also time another build of friq (FILE, such as a `cp` copy of an
    /// earlier binary) on the same commands, interleaved with this one, and print the ratios.
    #[arg(long, value_name = "FILE", requires = "process")]
    pub vs: Option<PathBuf>,
    /// Instead of timing the construction, print the FIVE micro-benchmarks' medians (time per
    /// call, rule distances per second) from criterion's output of `cargo bench -p friq-core
    /// --bench five` in DIR.
    #[arg(
        long,
        value_name = "DIR",
        num_args = 0..=1,
        default_missing_value = "target/criterion"
    )]
    pub criterion: Option<PathBuf>,
    /// With `--criterion`: also draw their time per call against the number of rules into FILE
    /// (.svg or .png).
    #[arg(long, value_name = "FILE", requires = "criterion")]
    pub plot: Option<PathBuf>,
}

/// `friq bench`.
pub fn run(args: &BenchArgs) -> Result<(), HostError> {
    if let Some(dir) = &args.criterion {
        let results = criterion_results::read(dir)?;
        if let Some(plot) = &args.plot {
            friq_host::plots::cost_vs_rules(plot, &results)?;
        }
        outln!(
            "FIVE micro-benchmarks, criterion medians from {}",
            dir.display()
        );
        outln!("{}", criterion_results::table(&results).trim_end());
        return Ok(());
    }
    if args.runs == 0 {
        return Err(HostError::Usage("--runs must be at least 1".into()));
    }
    let profile = args.profile.load()?;
    let runs = args.runs;
    if args.process {
        return whole_processes(args, &profile.name);
    }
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
        profile.name,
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

/// `friq bench --process`.
#[cfg(unix)]
fn whole_processes(args: &BenchArgs, name: &str) -> Result<(), HostError> {
    use friq_host::process_bench::{process_bench, Subject};
    use std::ffi::OsString;
    let this = std::env::current_exe()
        .map_err(|e| HostError::Usage(format!("cannot find this program's file: {e}")))?;
    let mut programs = vec![this];
    programs.extend(args.vs.iter().cloned());
    let mut train: Vec<OsString> = vec!["train".into()];
    train.extend(args.profile.to_args());
    train.push("--quiet".into());
    let label = |args: &[OsString]| {
        let words: Vec<_> = args.iter().map(|a| a.to_string_lossy()).collect();
        format!("friq {}", words.join(" "))
    };
    let subjects = [
        Subject {
            label: label(&train),
            args: train,
        },
        Subject {
            label: "friq profiles (a trivial process)".into(),
            args: vec!["profiles".into()],
        },
    ];
    let report = process_bench(&programs, &subjects, args.runs, 1)?;
    outln!(
        "profile `{name}`: whole processes, {} runs of each after one warm-up, interleaved; user + system CPU time and minor page faults of each child (getrusage)",
        args.runs
    );
    let letter = |p: usize| char::from(b'A' + p as u8);
    for (p, program) in programs.iter().enumerate() {
        let whose = if p == 0 { "this binary" } else { "--vs" };
        outln!("{} = {} ({whose})", letter(p), program.display());
    }
    let width = subjects.iter().map(|s| s.label.len()).max().unwrap_or(0);
    let ms = |d: Option<std::time::Duration>| d.map_or(f64::NAN, |d| d.as_secs_f64() * 1e3);
    for (i, s) in report.series.iter().enumerate() {
        outln!(
            "{} {:<width$}  median {:>7.3} ms   p25 {:>7.3}   min {:>7.3}   faults {}",
            letter(i % programs.len()),
            s.subject.label,
            ms(s.cpu_quantile(0.5)),
            ms(s.cpu_quantile(0.25)),
            ms(s.cpu_quantile(0.0)),
            s.median_faults().map_or("-".into(), |f| f.to_string()),
        );
    }
    for p in 0..programs.len() {
        let above = report
            .series_of(0, p)
            .zip(report.series_of(1, p))
            .and_then(|(train, trivial)| train.median_difference(trivial));
        match above {
            Some(d) => outln!(
                "{}: training above the trivial process: {:.3} ms (median of the rounds' differences)",
                letter(p),
                d.as_secs_f64() * 1e3
            ),
            None => outln!(
                "{}: training above the trivial process: none measured (it took less)",
                letter(p)
            ),
        }
    }
    if programs.len() == 2 {
        let ratios: Vec<String> = subjects
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let ratio = report
                    .series_of(i, 0)
                    .zip(report.series_of(i, 1))
                    .and_then(|(a, b)| a.median_ratio(b));
                format!("{} {:.3}", s.label, ratio.unwrap_or(f64::NAN))
            })
            .collect();
        outln!("A/B: {} (medians of the rounds' ratios)", ratios.join(", "));
    }
    Ok(())
}

/// `friq bench --process` needs a Unix `getrusage`.
#[cfg(not(unix))]
fn whole_processes(_: &BenchArgs, _: &str) -> Result<(), HostError> {
    Err(HostError::Usage(
        "--process needs a Unix system (the children's CPU time comes from getrusage)".into(),
    ))
}
