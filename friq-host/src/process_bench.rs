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

/// The runs of one [`Subject`] by one program, in the order they ran.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The binary that ran it.
    pub program: PathBuf,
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

    /// The median, over the rounds, of this series' CPU time minus `other`'s in the same round:
    /// what this costs above `other`, robust to the machine's drift between rounds. `None` if
    /// either series is empty, or if the median is negative.
    pub fn median_difference(&self, other: &Series) -> Option<Duration> {
        let median = median_by_round(self, other, |x, y| x - y)?;
        Duration::try_from_secs_f64(median).ok()
    }

    /// The median, over the rounds, of this series' CPU time divided by `other`'s in the same
    /// round. `None` if either series is empty, or if the median is not finite (runs of `other`
    /// that took no measurable time).
    pub fn median_ratio(&self, other: &Series) -> Option<f64> {
        median_by_round(self, other, |x, y| x / y).filter(|r| r.is_finite())
    }
}

/// What [`process_bench`] measured: a series per subject and program, subject by subject.
#[derive(Clone, Debug, PartialEq)]
pub struct ProcessReport {
    /// The programs, in the order given.
    pub programs: Vec<PathBuf>,
    /// Series `subject · programs.len() + program`.
    pub series: Vec<Series>,
}

impl ProcessReport {
    /// The series of subject `subject` (in the order given) run by program `program`.
    pub fn series_of(&self, subject: usize, program: usize) -> Option<&Series> {
        (program < self.programs.len())
            .then(|| self.series.get(subject * self.programs.len() + program))
            .flatten()
    }
}

/// The median of `f(a's CPU seconds, b's CPU seconds)` over the rounds both series ran.
fn median_by_round(a: &Series, b: &Series, f: impl Fn(f64, f64) -> f64) -> Option<f64> {
    let mut values: Vec<f64> = a
        .runs
        .iter()
        .zip(&b.runs)
        .map(|(x, y)| f(x.cpu.as_secs_f64(), y.cpu.as_secs_f64()))
        .collect();
    values.sort_unstable_by(f64::total_cmp);
    let (lo, hi) = middle(&values)?;
    Some((lo + hi) / 2.0)
}

/// The middle value of `sorted` twice for an odd count, the middle two for an even one.
fn middle<T: Copy>(sorted: &[T]) -> Option<(T, T)> {
    let n = sorted.len().checked_sub(1)?;
    Some((*sorted.get(n / 2)?, *sorted.get(n.div_ceil(2))?))
}

/// The `q`-quantile of `sorted` by nearest rank, the median of an even count being the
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

/// Runs every subject of `subjects` with every program of `programs`, for `warmup` rounds not
/// counted and then `runs` rounds counted. A round runs each subject with each program in turn
/// (A B A B …), so that a drift of the machine's speed falls on all of them alike.
///
/// # Errors
/// [`HostError::Usage`] for no runs or no program, or from [`run_measured`].
pub fn process_bench(
    programs: &[PathBuf],
    subjects: &[Subject],
    runs: usize,
    warmup: usize,
) -> Result<ProcessReport, HostError> {
    if runs == 0 {
        return Err(HostError::Usage("--runs must be at least 1".into()));
    }
    if programs.is_empty() {
        return Err(HostError::Usage("no program to time".into()));
    }
    let mut series: Vec<Series> = subjects
        .iter()
        .flat_map(|s| {
            programs.iter().map(|p| Series {
                program: p.clone(),
                subject: s.clone(),
                runs: Vec::with_capacity(runs),
            })
        })
        .collect();
    for round in 0..warmup + runs {
        for s in &mut series {
            let usage = run_measured(&s.program, &s.subject.args)?;
            if round >= warmup {
                s.runs.push(usage);
            }
        }
    }
    Ok(ProcessReport {
        programs: programs.to_vec(),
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
            program: PathBuf::from("friq"),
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
    fn differences_and_ratios_are_medians_over_the_rounds() {
        // Rounds' differences 9, 1, 2: median 2 (the medians' difference would be 5 − 1).
        let (a, b) = (series(&[10, 2, 5]), series(&[1, 1, 3]));
        assert_eq!(a.median_difference(&b), Some(ms(2)));
        assert_eq!(b.median_difference(&a), None);
        assert_eq!(a.median_difference(&series(&[])), None);
        // Rounds' ratios 10, 2, 5/3.
        assert_eq!(a.median_ratio(&b), Some(2.0));
        assert_eq!(a.median_ratio(&series(&[0, 0, 0])), None);
        let report = ProcessReport {
            programs: vec![PathBuf::from("a"), PathBuf::from("b")],
            series: vec![a.clone(), b.clone(), series(&[7]), series(&[8])],
        };
        assert_eq!(report.series_of(0, 1), Some(&b));
        assert_eq!(report.series_of(1, 0), Some(&series(&[7])));
        assert_eq!(report.series_of(0, 2), None);
        assert_eq!(report.series_of(2, 0), None);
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
        let shells = [PathBuf::from("/bin/sh"), PathBuf::from("/bin/bash")];
        let report = process_bench(
            &shells,
            &[Subject {
                label: "true".into(),
                args: vec!["-c".into(), "exit 0".into()],
            }],
            3,
            1,
        )
        .unwrap();
        for (p, shell) in shells.iter().enumerate() {
            let s = report.series_of(0, p).unwrap();
            assert_eq!((&s.program, s.runs.len()), (shell, 3));
        }
        assert!(process_bench(&shells, &[], 0, 0).is_err());
        assert!(process_bench(&[], &[], 1, 0).is_err());
    }
}
