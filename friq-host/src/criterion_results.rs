//! The FIVE micro-benchmarks' results as criterion leaves them (`cargo bench -p friq-core --bench
//! five`), read back for `friq bench --criterion`: a table of the cost per call and of the
//! throughput at each rule count, and the data of the cost-versus-rules plot
//! ([`crate::plots::cost_vs_rules`]).
//!
//! Criterion writes, per benchmark, `<group>/<function>/<value>/new/benchmark.json` (its ids and
//! throughput) and `…/new/estimates.json` (its statistics, in nanoseconds per iteration) under
//! `target/criterion`. Only the five-bench's groups (`f64/conclusion`, `f32/best_action`, …) are
//! read; other groups in the same directory are left alone.

use crate::error::HostError;
use serde::Deserialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The scalar types the five-bench measures, in the order they are reported.
pub const SCALARS: [&str; 2] = ["f64", "f32"];

/// The calls the five-bench measures and the points it measures them at, in report order.
pub const CALLS: [(&str, &str); 5] = [
    ("conclusion", "exact"),
    ("conclusion", "interpolated"),
    ("weights", "interpolated"),
    ("best_action", "exact"),
    ("best_action", "interpolated"),
];

/// One benchmark's result.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// `f64` or `f32`.
    pub scalar: String,
    /// `conclusion`, `weights` or `best_action`.
    pub call: String,
    /// `exact` (every evaluation an exact hit) or `interpolated`.
    pub point: String,
    /// Rules in the rule base.
    pub rules: u64,
    /// Criterion's throughput elements: the rule distances an interpolated call evaluates (rules
    /// × actions). An exact hit evaluates none; its count is the same, for the same rule base.
    pub distances: u64,
    /// Median time of one call, in nanoseconds.
    pub median_ns: f64,
    /// Lower end of the median's confidence interval, nanoseconds.
    pub low_ns: f64,
    /// Upper end of the median's confidence interval, nanoseconds.
    pub high_ns: f64,
}

impl Measurement {
    /// Rule distances per second, in units of 10⁹, at the median.
    pub fn giga_distances_per_s(&self) -> f64 {
        self.distances as f64 / self.median_ns
    }

    /// The series this point belongs to, as the plot's legend and the table's rows name it.
    pub fn series(&self) -> String {
        format!("{} {}, {}", self.scalar, self.call, self.point)
    }

    /// Its series' place in the report: the positions of its scalar in [`SCALARS`] and of its
    /// call and point in [`CALLS`] (`usize::MAX` for one not listed there).
    pub fn order(&self) -> (usize, usize) {
        let scalar = SCALARS.iter().position(|&s| s == self.scalar);
        let call = CALLS
            .iter()
            .position(|&(c, p)| c == self.call && p == self.point);
        (scalar.unwrap_or(usize::MAX), call.unwrap_or(usize::MAX))
    }
}

/// `results` grouped by series, each group in the order of `results`, the groups in the order
/// their series first appear (for [`read`]'s results: report order, rule counts rising).
pub fn by_series(results: &[Measurement]) -> Vec<Vec<&Measurement>> {
    let mut groups: Vec<Vec<&Measurement>> = Vec::new();
    for m in results {
        let same = |g: &&mut Vec<&Measurement>| g.first().is_some_and(|f| f.order() == m.order());
        match groups.iter_mut().find(same) {
            Some(g) => g.push(m),
            None => groups.push(vec![m]),
        }
    }
    groups
}

#[derive(Deserialize)]
struct BenchmarkJson {
    group_id: String,
    function_id: Option<String>,
    value_str: Option<String>,
    /// `{"Elements": n}`, or another unit (`Bytes`, …) that the five-bench does not use.
    throughput: Option<serde_json::Value>,
}

#[derive(Deserialize)]
struct EstimatesJson {
    median: EstimateJson,
}

#[derive(Deserialize)]
struct EstimateJson {
    point_estimate: f64,
    confidence_interval: IntervalJson,
}

#[derive(Deserialize)]
struct IntervalJson {
    lower_bound: f64,
    upper_bound: f64,
}

/// A JSON file's text and its value.
fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<(String, T), HostError> {
    let text = std::fs::read_to_string(path).map_err(|e| HostError::io(path, &e))?;
    let value = serde_json::from_str(&text).map_err(|e| HostError::Config {
        file: path.display().to_string(),
        line: e.line(),
        col: e.column(),
        message: e.to_string(),
    })?;
    Ok((text, value))
}

/// An error about `field` of the JSON file `path`, located at the field's key in `text` (at its
/// start if the key is absent).
fn field_error(path: &Path, text: &str, field: &str, message: String) -> HostError {
    let at = text.find(&format!("\"{field}\"")).unwrap_or(0);
    let (line, col) = crate::error::line_col(text, at);
    HostError::Config {
        file: path.display().to_string(),
        line,
        col,
        message,
    }
}

/// Every `new/benchmark.json` under `dir`, in a stable order.
fn benchmark_files(dir: &Path, found: &mut Vec<PathBuf>) -> Result<(), HostError> {
    let entries = std::fs::read_dir(dir).map_err(|e| HostError::io(dir, &e))?;
    let mut subdirs = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| HostError::io(dir, &e))?;
        let path = entry.path();
        if path.is_dir() {
            subdirs.push(path);
        }
    }
    subdirs.sort();
    for sub in subdirs {
        // `base/` and `change/` hold an older run and its comparison; only `new/` is this one.
        if sub.file_name().is_some_and(|n| n == "new") {
            let file = sub.join("benchmark.json");
            if file.is_file() {
                found.push(file);
            }
        } else if !sub
            .file_name()
            .is_some_and(|n| n == "base" || n == "change")
        {
            benchmark_files(&sub, found)?;
        }
    }
    Ok(())
}

/// Reads the five-bench's results under `dir` (criterion's output directory, usually
/// `target/criterion`), sorted by scalar, call, point and rule count.
///
/// # Errors
/// [`HostError::Io`] if `dir` or a file cannot be read; [`HostError::Config`] naming the file,
/// line and column of malformed JSON, or of the field of a benchmark without a rule count, an
/// element throughput or a positive median; [`HostError::Usage`] for a directory that holds none
/// of the five-bench's results.
pub fn read(dir: &Path) -> Result<Vec<Measurement>, HostError> {
    let mut files = Vec::new();
    benchmark_files(dir, &mut files)?;
    let mut out = Vec::new();
    for file in &files {
        let (text, bench): (_, BenchmarkJson) = read_json(file)?;
        let Some((scalar, call)) = bench.group_id.split_once('/') else {
            continue;
        };
        let point = bench.function_id.unwrap_or_default();
        let known = SCALARS.contains(&scalar) && CALLS.contains(&(call, point.as_str()));
        if !known {
            continue;
        }
        let value = bench.value_str.unwrap_or_default();
        let rules: u64 = value.parse().map_err(|_| {
            field_error(
                file,
                &text,
                "value_str",
                format!(
                    "`value_str` {value:?} of `{}/{point}` is not a rule count",
                    bench.group_id
                ),
            )
        })?;
        let elements = bench.throughput.as_ref().and_then(|t| t.get("Elements"));
        let distances = match elements.and_then(serde_json::Value::as_u64) {
            Some(n) if n > 0 => n,
            _ => {
                return Err(field_error(
                    file,
                    &text,
                    "throughput",
                    format!(
                        "`{}/{point}/{rules}` has no positive element throughput (rule distances)",
                        bench.group_id
                    ),
                ))
            }
        };
        let estimates_file = file.with_file_name("estimates.json");
        let (text, estimates): (_, EstimatesJson) = read_json(&estimates_file)?;
        let m = estimates.median;
        if !(m.point_estimate.is_finite() && m.point_estimate > 0.0) {
            return Err(field_error(
                &estimates_file,
                &text,
                "median",
                format!(
                    "the median time of `{}/{point}/{rules}` is {} ns, not a positive time",
                    bench.group_id, m.point_estimate
                ),
            ));
        }
        out.push(Measurement {
            scalar: scalar.to_string(),
            call: call.to_string(),
            point,
            rules,
            distances,
            median_ns: m.point_estimate,
            low_ns: m.confidence_interval.lower_bound,
            high_ns: m.confidence_interval.upper_bound,
        });
    }
    if out.is_empty() {
        return Err(HostError::Usage(format!(
            "{}: no results of the FIVE benchmarks here (run `cargo bench -p friq-core --bench \
             five` first; criterion writes them to target/criterion)",
            dir.display()
        )));
    }
    out.sort_by_key(|m| (m.order(), m.rules));
    Ok(out)
}

/// A time in ns with a unit that keeps three significant digits readable.
fn time(ns: f64) -> String {
    if ns < 1e3 {
        format!("{ns:.1} ns")
    } else if ns < 1e6 {
        format!("{:.2} µs", ns / 1e3)
    } else {
        format!("{:.2} ms", ns / 1e6)
    }
}

/// Two Markdown tables, one row per series and one column per rule count: the median time of a
/// call, and rule distances per second (10⁹/s) at that median for the interpolated points (an
/// exact hit evaluates no distances, so its throughput would say nothing). A cell without a
/// result is `–`.
pub fn table(results: &[Measurement]) -> String {
    let mut counts: Vec<u64> = results.iter().map(|m| m.rules).collect();
    counts.sort_unstable();
    counts.dedup();
    let series = by_series(results);
    let mut out = String::new();
    for (title, exact_rows, cell) in [
        (
            "median time of a call",
            true,
            &(|m: &Measurement| time(m.median_ns)) as &dyn Fn(&Measurement) -> String,
        ),
        ("G rule distances/s", false, &|m: &Measurement| {
            format!("{:.3}", m.giga_distances_per_s())
        }),
    ] {
        let _ = write!(out, "| {title} |");
        for n in &counts {
            let _ = write!(out, " {n} |");
        }
        out.push_str("\n|---|");
        out.push_str(&"---|".repeat(counts.len()));
        out.push('\n');
        for group in &series {
            let Some(first) = group.first().filter(|f| exact_rows || f.point != "exact") else {
                continue;
            };
            let _ = write!(out, "| {} |", first.series());
            for &n in &counts {
                let found = group.iter().find(|m| m.rules == n);
                let _ = write!(out, " {} |", found.map_or("–".to_string(), |m| cell(m)));
            }
            out.push('\n');
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/criterion-sample")
    }

    #[test]
    fn reads_the_five_bench_and_skips_other_groups_and_older_runs() {
        let results = read(&sample()).unwrap();
        let ids: Vec<(String, u64)> = results.iter().map(|m| (m.series(), m.rules)).collect();
        assert_eq!(
            ids,
            [
                ("f64 conclusion, exact".to_string(), 8),
                ("f64 conclusion, interpolated".to_string(), 8),
                ("f64 conclusion, interpolated".to_string(), 4096),
                ("f32 best_action, interpolated".to_string(), 4096),
            ]
        );
        let f64_4096 = &results[2];
        assert_eq!(f64_4096.distances, 4096);
        assert_eq!(f64_4096.median_ns, 10240.0);
        assert_eq!((f64_4096.low_ns, f64_4096.high_ns), (10200.0, 10300.0));
        assert_eq!(f64_4096.giga_distances_per_s(), 0.4);
        // Three actions: the throughput counts rules × actions.
        assert_eq!(results[3].distances, 3 * 4096);
    }

    #[test]
    fn the_table_is_the_golden_one() {
        let table = table(&read(&sample()).unwrap());
        let golden = std::fs::read_to_string(sample().join("table.md")).unwrap();
        assert_eq!(table, golden);
    }

    #[test]
    fn a_directory_without_results_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let e = read(dir.path()).unwrap_err().to_string();
        assert!(e.contains(&dir.path().display().to_string()), "{e}");
        assert!(e.contains("cargo bench -p friq-core --bench five"), "{e}");
        let missing = dir.path().join("nowhere");
        let e = read(&missing).unwrap_err().to_string();
        assert!(e.contains("nowhere"), "{e}");
    }

    fn bench_dir(root: &Path, benchmark: &str, estimates: &str) -> PathBuf {
        let new = root.join("f64_conclusion/interpolated/8/new");
        std::fs::create_dir_all(&new).unwrap();
        std::fs::write(new.join("benchmark.json"), benchmark).unwrap();
        std::fs::write(new.join("estimates.json"), estimates).unwrap();
        new
    }

    const BENCH: &str = r#"{"group_id":"f64/conclusion","function_id":"interpolated",
        "value_str":"8","throughput":{"Elements":8}}"#;
    const ESTIMATES: &str = r#"{"median":{"point_estimate":20.0,
        "confidence_interval":{"lower_bound":19.0,"upper_bound":21.0}}}"#;

    #[test]
    fn malformed_json_names_its_file_and_line() {
        let dir = tempfile::tempdir().unwrap();
        let new = bench_dir(
            dir.path(),
            BENCH,
            "{\n\"median\": {\n  \"point_estimate\": x\n}}",
        );
        let e = read(dir.path()).unwrap_err().to_string();
        assert!(
            e.contains(&new.join("estimates.json").display().to_string()),
            "{e}"
        );
        assert!(e.contains(":3:"), "{e}");
    }

    #[test]
    fn a_benchmark_without_a_rule_count_or_throughput_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        bench_dir(dir.path(), &BENCH.replace("\"8\"", "\"eight\""), ESTIMATES);
        let e = read(dir.path()).unwrap_err().to_string();
        assert!(
            e.contains("\"eight\"") && e.contains("not a rule count"),
            "{e}"
        );
        assert!(e.contains("benchmark.json:2:9: "), "{e}");
        bench_dir(
            dir.path(),
            &BENCH.replace(r#"{"Elements":8}"#, r#"{"Bytes":8}"#),
            ESTIMATES,
        );
        let e = read(dir.path()).unwrap_err().to_string();
        assert!(e.contains("no positive element throughput"), "{e}");
        bench_dir(dir.path(), BENCH, &ESTIMATES.replace("20.0", "-1.0"));
        let e = read(dir.path()).unwrap_err().to_string();
        assert!(e.contains("-1 ns, not a positive time"), "{e}");
        assert!(e.contains("estimates.json:1:2: "), "{e}");
        bench_dir(dir.path(), BENCH, ESTIMATES);
        assert_eq!(read(dir.path()).unwrap()[0].median_ns, 20.0);
    }
}
