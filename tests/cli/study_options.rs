//! `friq study`'s choices: cases, η values, expert files, profiles and every run's model.

use crate::support::friq_in as friq;
use std::path::Path;

/// The one line of a refused command (status 2, nothing written).
fn refused(dir: &Path, args: &[&str]) -> String {
    let out = friq(dir, args);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(!dir.join("study").exists() && !dir.join("models").exists());
    stderr
}

#[test]
fn chosen_cases_write_their_rows_and_a_model_per_run() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "study",
        "--runs",
        "1",
        "--jobs",
        "1",
        "--cases",
        "empty,proper",
        "--eta",
        "none",
        "--out",
        "study",
        "--models",
        "models",
    ];
    let out = friq(dir.path(), &args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.path().join("study/runs.csv")).unwrap();
    let cases: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| &l[..l.find(',').unwrap()])
        .collect();
    assert_eq!(cases, ["empty", "proper"]);
    // No sweep: no sweep plot, and no Table 4 in the summary.
    assert!(!dir.path().join("study/eta_sweep.svg").exists());
    assert!(dir.path().join("study/learning_curves.svg").exists());
    let summary = std::fs::read_to_string(dir.path().join("study/summary.md")).unwrap();
    assert!(!summary.contains("Table 4"), "{summary}");
    let mut models: Vec<String> = std::fs::read_dir(dir.path().join("models"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    models.sort();
    assert_eq!(models, ["empty-run-1.friq", "proper-eta-0.75-run-1.friq"]);
    // Each model holds the run's final rule base: as many rules as runs.csv says.
    for (row, name) in csv
        .lines()
        .skip(1)
        .zip(["empty-run-1.friq", "proper-eta-0.75-run-1.friq"])
    {
        let rules = row.split(',').nth(6).unwrap();
        let bytes = std::fs::read(dir.path().join("models").join(name)).unwrap();
        let model = friq_host::deploy::load(&bytes, name).unwrap();
        assert_eq!(model.info.rules.to_string(), rules, "{name}: {row}");
    }
}

#[test]
fn bad_choices_are_refused_before_any_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let e = refused(d, &["study", "--eta", "0.5,abc"]);
    assert!(e.contains("--eta 0.5,abc: `abc` is not a number"), "{e}");
    let e = refused(d, &["study", "--eta", "2"]);
    assert!(
        e.contains("--eta 2: must be a finite number in [0, 1]"),
        "{e}"
    );
    let e = refused(d, &["study", "--cases", "empty,bogus"]);
    assert!(e.contains("unknown case `bogus`"), "{e}");
    let e = refused(d, &["study", "--cases", "none", "--eta", "none"]);
    assert!(e.contains("nothing to run"), "{e}");
    let e = refused(d, &["study", "--out", "study", "--models", "study"]);
    assert!(e.contains("--models study: must differ from --out"), "{e}");
    let e = refused(d, &["study", "--profile", "cartpole"]);
    assert!(e.contains("mountain-car profile"), "{e}");
    let e = refused(d, &["study", "--expert", "missing.toml"]);
    assert!(e.contains("missing.toml"), "{e}");
    std::fs::write(d.join("bad name.toml"), "").unwrap();
    let e = refused(d, &["study", "--expert", "bad name.toml"]);
    assert!(e.contains("ASCII letters"), "{e}");
}
