//! `friq train --model-out`, `friq export`, `friq inspect` and `friq run` end to end.

use std::process::Command;

fn friq(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_friq"))
        .args(args)
        .output()
        .expect("friq runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A scratch directory of the test's own, removed when it ends.
fn scratch() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("friq-deploy-cli-")
        .tempdir()
        .unwrap()
}

fn fixture(name: &str) -> String {
    format!("{}/../fixtures/models/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn train_export_inspect_run() {
    let dir = scratch();
    let rules = dir.path().join("rules.tsv");
    let trained = dir.path().join("trained-f32.friq");
    let (ok, _, err) = friq(&[
        "train",
        "--quiet",
        "--rules-out",
        rules.to_str().unwrap(),
        "--model-out",
        trained.to_str().unwrap(),
        "--scalar",
        "f32",
    ]);
    assert!(ok, "{err}");
    // `friq export` from the rules TSV writes the same bytes as `train --model-out`.
    let exported = dir.path().join("exported-f32.friq");
    let (ok, out, err) = friq(&[
        "export",
        rules.to_str().unwrap(),
        "--out",
        exported.to_str().unwrap(),
        "--scalar",
        "f32",
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("110 rules"), "{out}");
    // The smallest device controller for the file: 3 antecedents, 110 rules (128 slots), 41
    // points per universe.
    assert!(
        out.lines()
            .any(|l| l == "type Ctl = friq_core::model::Controller<f32, 3, 128, 41>;"),
        "{out}"
    );
    let a = std::fs::read(&trained).unwrap();
    assert_eq!(a, std::fs::read(&exported).unwrap());
    assert_eq!(a, std::fs::read(fixture("reference-f32.friq")).unwrap());

    let (ok, out, err) = friq(&["inspect", exported.to_str().unwrap(), "--usage"]);
    assert!(ok, "{err}");
    assert!(out.lines().any(|l| l == "rules: 110"), "{out}");
    assert!(out.contains("scalar f32"), "{out}");
    assert!(
        out.contains("LEFT8") && out.contains("RIGHT3") && out.contains("STOPPED"),
        "{out}"
    );
    assert!(
        out.contains("very good") || out.contains("very bad"),
        "{out}"
    );
    assert!(out.contains("usage: one greedy episode"), "{out}");

    let (ok, out, err) = friq(&[
        "run",
        "--model",
        exported.to_str().unwrap(),
        "--start",
        "-0.5,0",
    ]);
    assert!(ok, "{err}");
    let steps: u32 = out
        .lines()
        .find_map(|l| l.strip_prefix("steps: "))
        .expect("a steps line")
        .parse()
        .unwrap();
    assert!(steps > 0 && steps <= 1000);
    assert!(
        out.lines()
            .any(|l| l == "outcome: goal" || l == "outcome: timeout"),
        "{out}"
    );
}

#[test]
fn bad_model_files_are_named_errors() {
    let dir = scratch();
    let broken = dir.path().join("broken.friq");
    let mut bytes = std::fs::read(fixture("reference-i16f16.friq")).unwrap();
    let n = bytes.len();
    bytes[n / 2] ^= 1;
    std::fs::write(&broken, &bytes).unwrap();
    let (ok, _, err) = friq(&["run", "--model", broken.to_str().unwrap()]);
    assert!(!ok);
    assert!(
        err.contains("broken.friq") && err.contains("CRC-32"),
        "{err}"
    );
    std::fs::write(&broken, &bytes[..40]).unwrap();
    let (ok, _, err) = friq(&["inspect", broken.to_str().unwrap()]);
    assert!(!ok);
    assert!(err.contains("truncated"), "{err}");
}

#[test]
fn bad_rules_tsv_names_line_and_column() {
    let dir = scratch();
    let rules = dir.path().join("bad-rules.tsv");
    std::fs::write(
        &rules,
        "position\tvelocity\taction\tq\torigin\n-1.5\t-0.07\t-1.0\tzero\tcorner\n",
    )
    .unwrap();
    let out = dir.path().join("never.friq");
    let (ok, _, err) = friq(&[
        "export",
        rules.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        err.contains("bad-rules.tsv:2:") && err.contains("zero"),
        "{err}"
    );
}
