//! The `--expert` options of `friq train`: load and merge an expert file, report after learning.

use super::write_file;
use friq_host::config::{PolicyKind, Profile};
use friq_host::error::HostError;
use friq_host::escape::escape;
use friq_host::expert::{ChangeTracker, ExpertFile, ValidationReport};
use friq_host::train::{RuleRow, TrainOptions};
use std::path::Path;

/// An expert file merged into a run's initial rule base.
pub struct Prepared {
    /// The parsed file.
    pub file: ExpertFile,
    /// The merged initial rule base.
    pub initial: Vec<RuleRow>,
}

/// Output format of `--report`.
#[derive(Clone, Copy, Debug)]
pub enum ReportFormat {
    /// `.csv`
    Csv,
    /// `.json`
    Json,
}

impl ReportFormat {
    /// The format named by a file's extension.
    pub fn of(path: &Path) -> Result<Self, HostError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("csv") => Ok(Self::Csv),
            Some("json") => Ok(Self::Json),
            _ => Err(HostError::Usage(format!(
                "--report {}: the file name must end in .csv or .json",
                path.display()
            ))),
        }
    }
}

/// Loads `path`, merges it into `options.initial` and, with `heuristic`, switches the profile's
/// policy to the heuristic policy.
pub fn prepare(
    profile: &mut Profile,
    options: &mut TrainOptions,
    path: &Path,
    eta: f64,
    heuristic: bool,
) -> Result<Prepared, HostError> {
    if !(eta.is_finite() && (0.0..=1.0).contains(&eta)) {
        return Err(HostError::Usage(format!(
            "--eta {eta}: must be a finite number in [0, 1]"
        )));
    }
    let file = ExpertFile::load(path, profile)?;
    let (initial, summary) = file.merged(profile, eta)?;
    outln!(
        "expert: {} rules from {} merged with {} corner rules ({} replaced): {} initial rules{}",
        summary.experts,
        escape(&path.display().to_string()),
        summary.corners_kept,
        summary.corners_replaced,
        summary.total(),
        match (heuristic, profile.learning.heuristic_bias) {
            (false, _) => String::new(),
            (true, None) => ", heuristic policy".into(),
            (true, Some(bias)) => format!(", heuristic policy with bias {bias}"),
        }
    );
    if heuristic {
        profile.learning.policy = PolicyKind::Heuristic;
    }
    options.initial = Some(initial.clone());
    Ok(Prepared { file, initial })
}

/// Prints the validation report and writes it to `out`.
pub fn report(
    profile: &Profile,
    prepared: &Prepared,
    rules: &[RuleRow],
    tracker: &ChangeTracker,
    out: Option<&Path>,
    format: Option<ReportFormat>,
) -> Result<(), HostError> {
    let report =
        ValidationReport::build(profile, &prepared.file, &prepared.initial, rules, tracker)?;
    outp!("{}", report.text());
    if let (Some(path), Some(format)) = (out, format) {
        let text = match format {
            ReportFormat::Csv => report.csv(),
            ReportFormat::Json => report.json(),
        };
        write_file(path, &text)?;
    }
    Ok(())
}
