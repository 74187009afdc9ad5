//! `friq bench --process`: whole training processes timed from outside, the way the speed goal
//! is stated (user + system CPU time of `friq train --profile NAME --quiet`, median of
//! interleaved runs), beside a trivial process of the same binary (`friq profiles`), which shows
//! what every process costs before and after its work.
//!
//! A child's figures are the kernel's own accounting of it: the growth of this process's
//! `RUSAGE_CHILDREN` totals across the child's run. The totals take in a child when it is waited
//! for, so the figures are exact while no other child of this process is reaped meanwhile:
//! [`run_measured`] runs one child at a time (concurrent calls wait for each other), and a
//! program that reaps children of its own elsewhere must not do so while it measures.

use crate::error::HostError;
use nix::sys::resource::{getrusage, Usage, UsageWho};
use nix::sys::time::TimeValLike;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::Duration;

/// Held while a child is measured: another child reaped inside the window would count as part
/// of it.
static MEASURING: Mutex<()> = Mutex::new(());

/// What one finished child process used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChildUsage {
    /// User plus system CPU time.
    pub cpu: Duration,
    /// Minor page faults (pages the kernel mapped without reading a file from disk).
    pub minor_faults: u64,
}

/// A command of the binary under test: its arguments and how the report names it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Subject {
    /// How the report names it.
    pub label: String,
    /// Arguments after the program.
    pub args: Vec<OsString>,
}

/// The runs of one [`Subject`], in the order they ran.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// What ran.
    pub subject: Subject,
    /// Each counted run's usage.
    pub runs: Vec<ChildUsage>,
}

impl Series {
    /// The `q`-quantile of the CPU times (nearest rank; `q = 0.5` is the median, the mean of the
    /// two middle runs for an even count). `None` without runs.
    pub fn cpu_quantile(&self, q: f64) -> Option<Duration> {
        let mut cpu: Vec<Duration> = self.runs.iter().map(|r| r.cpu).collect();
        cpu.sort_unstable();
        quantile(&cpu, q)
    }

    /// The median of the minor page faults.
    pub fn median_faults(&self) -> Option<u64> {
        let mut faults: Vec<u64> = self.runs.iter().map(|r| r.minor_faults).collect();
        faults.sort_unstable();
        middle(&faults).map(|(a, b)| (a + b) / 2)
    }
}

/// What [`process_bench`] measured: a series per subject, run in turn.
#[derive(Clone, Debug, PartialEq)]
pub struct ProcessReport {
    /// The binary every subject ran.
    pub program: PathBuf,
    /// One series per subject, in the order given.
    pub series: Vec<Series>,
}

impl ProcessReport {
    /// The median, over the rounds, of series `a`'s CPU time minus series `b`'s in the same
    /// round: what `a` costs above `b`, robust to the machine's drift between rounds. `None` if
    /// either series is missing or empty, or if the median is negative.
    pub fn median_difference(&self, a: usize, b: usize) -> Option<Duration> {
        let (a, b) = (self.series.get(a)?, self.series.get(b)?);
        let mut diffs: Vec<f64> = a
            .runs
            .iter()
            .zip(&b.runs)
            .map(|(x, y)| x.cpu.as_secs_f64() - y.cpu.as_secs_f64())
            .collect();
        diffs.sort_unstable_by(f64::total_cmp);
        let (a, b) = middle(&diffs)?;
        Duration::try_from_secs_f64((a + b) / 2.0).ok()
    }
}

/// The middle value of `sorted` twice for an odd count, the middle two for an even one.
fn middle<T: Copy>(sorted: &[T]) -> Option<(T, T)> {
    let n = sorted.len().checked_sub(1)?;
    Some((*sorted.get(n / 2)?, *sorted.get(n.div_ceil(2))?))
}

/// The `q`-quantile of sorted `values` by nearest rank, the median of an even count being the
/// mean of the middle two.
fn quantile(sorted: &[Duration], q: f64) -> Option<Duration> {
    let n = sorted.len();
    if n == 0 || !(0.0..=1.0).contains(&q) {
        return None;
    }
    if q == 0.5 {
        return middle(sorted).map(|(a, b)| (a + b) / 2);
    }
    let rank = ((q * n as f64).ceil() as usize).clamp(1, n);
    sorted.get(rank - 1).copied()
}

/// This process's totals of its waited-for children.
fn children_usage() -> Result<Usage, HostError> {
    getrusage(UsageWho::RUSAGE_CHILDREN)
        .map_err(|e| HostError::Usage(format!("getrusage(RUSAGE_CHILDREN) failed: {e}")))
}

fn cpu_of(usage: &Usage) -> i64 {
    usage.user_time().num_microseconds() + usage.system_time().num_microseconds()
}

/// Runs `program` with `args` to its end (standard output discarded, as the goal's measurement
/// does) and returns what it used.
///
/// # Errors
/// [`HostError::Usage`] if it cannot be started, or if it fails: the command, its exit status
/// and the last line of its standard error.
pub fn run_measured(program: &Path, args: &[OsString]) -> Result<ChildUsage, HostError> {
    let shown = || {
        let mut s = program.display().to_string();
        for a in args {
            s.push(' ');
            s.push_str(&a.to_string_lossy());
        }
        s
    };
    // A panic elsewhere while holding it leaves nothing half-done here.
    let _one_at_a_time = MEASURING.lock().unwrap_or_else(|p| p.into_inner());
    let before = children_usage()?;
    let out = Command::new(program)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .map_err(|e| HostError::Usage(format!("cannot start `{}`: {e}", shown())))?;
    let after = children_usage()?;
    if !out.status.success() {
        let stderr = String::from_utf8_lossy(&out.stderr);
        let last = stderr.lines().rev().find(|l| !l.trim().is_empty());
        return Err(HostError::Usage(format!(
            "`{}` failed ({}){}",
            shown(),
            out.status,
            last.map(|l| format!(": {}", l.trim())).unwrap_or_default()
        )));
    }
    let micros = (cpu_of(&after) - cpu_of(&before)).max(0);
    let faults = after.minor_page_faults() - before.minor_page_faults();
    Ok(ChildUsage {
        cpu: Duration::from_micros(micros.unsigned_abs()),
        minor_faults: faults.max(0).unsigned_abs(),
    })
}

/// Runs each subject of `subjects` with `program`, one after the other, for `warmup` rounds not
/// counted and then `runs` rounds counted (A B A B …, so that a drift of the machine's speed
/// falls on all of them alike).
///
/// # Errors
/// [`HostError::Usage`] for no runs, or from [`run_measured`].
pub fn process_bench(
    program: &Path,
    subjects: &[Subject],
    runs: usize,
    warmup: usize,
) -> Result<ProcessReport, HostError> {
    if runs == 0 {
        return Err(HostError::Usage("--runs must be at least 1".into()));
    }
    let mut series: Vec<Series> = subjects
        .iter()
        .map(|s| Series {
            subject: s.clone(),
            runs: Vec::with_capacity(runs),
        })
        .collect();
    for round in 0..warmup + runs {
        for s in &mut series {
            let usage = run_measured(program, &s.subject.args)?;
            if round >= warmup {
                s.runs.push(usage);
            }
        }
    }
    Ok(ProcessReport {
        program: program.to_path_buf(),
        series,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(x: u64) -> Duration {
        Duration::from_micros(x * 1000)
    }

    fn series(cpu_ms: &[u64]) -> Series {
        Series {
            subject: Subject {
                label: "x".into(),
                args: vec![],
            },
            runs: cpu_ms
                .iter()
                .map(|&c| ChildUsage {
                    cpu: ms(c),
                    minor_faults: c,
                })
                .collect(),
        }
    }

    #[test]
    fn quantiles_by_nearest_rank_and_the_even_median_as_a_mean() {
        let odd = series(&[5, 1, 4, 2, 3]);
        assert_eq!(odd.cpu_quantile(0.5), Some(ms(3)));
        assert_eq!(odd.cpu_quantile(0.25), Some(ms(2)));
        assert_eq!(odd.cpu_quantile(0.0), Some(ms(1)));
        assert_eq!(odd.cpu_quantile(1.0), Some(ms(5)));
        assert_eq!(odd.median_faults(), Some(3));
        let even = series(&[4, 1, 3, 2]);
        assert_eq!(even.cpu_quantile(0.5), Some(Duration::from_micros(2500)));
        assert_eq!(even.median_faults(), Some(2));
        assert_eq!(series(&[]).cpu_quantile(0.5), None);
        assert_eq!(series(&[1]).cpu_quantile(1.5), None);
    }

    #[test]
    fn the_difference_is_the_median_of_the_rounds_differences() {
        let report = ProcessReport {
            program: PathBuf::from("friq"),
            // Rounds' differences 9, 1, 2: median 2 (the medians' difference would be 5 − 1).
            series: vec![series(&[10, 2, 5]), series(&[1, 1, 3])],
        };
        assert_eq!(report.median_difference(0, 1), Some(ms(2)));
        assert_eq!(report.median_difference(1, 0), None);
        assert_eq!(report.median_difference(0, 2), None);
    }

    #[test]
    fn a_child_that_fails_is_an_error_naming_it_and_its_stderr() {
        let err = run_measured(
            Path::new("/bin/sh"),
            &["-c".into(), "echo 'bad input' >&2; exit 3".into()],
        )
        .unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("/bin/sh -c"), "{msg}");
        assert!(msg.contains("exit status: 3"), "{msg}");
        assert!(msg.ends_with(": bad input"), "{msg}");
        let err = run_measured(Path::new("/nonexistent/friq"), &[]).unwrap_err();
        assert!(
            err.to_string()
                .starts_with("cannot start `/nonexistent/friq`"),
            "{err}"
        );
    }

    #[test]
    fn a_child_s_cpu_time_is_its_own() {
        // A busy child of at least 20 ms of CPU: its figure must hold that much, and a trivial
        // child measured after it must not inherit it.
        let busy = run_measured(
            Path::new("/bin/sh"),
            &[
                "-c".into(),
                "i=0; while [ $i -lt 100000 ]; do i=$((i+1)); done".into(),
            ],
        )
        .unwrap();
        let trivial = run_measured(Path::new("/bin/sh"), &["-c".into(), "exit 0".into()]).unwrap();
        assert!(busy.cpu >= ms(20), "{busy:?}");
        assert!(trivial.cpu < busy.cpu, "{trivial:?} after {busy:?}");
        assert!(trivial.minor_faults > 0, "{trivial:?}");
        let report = process_bench(
            Path::new("/bin/sh"),
            &[Subject {
                label: "true".into(),
                args: vec!["-c".into(), "exit 0".into()],
            }],
            3,
            1,
        )
        .unwrap();
        assert_eq!(report.series[0].runs.len(), 3);
        assert!(process_bench(Path::new("/bin/sh"), &[], 0, 0).is_err());
    }
}
