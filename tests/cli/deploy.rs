//! `friq train --model-out`, `friq export`, `friq inspect` and `friq run` end to end.

use crate::support::friq_text as friq;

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
    // The smallest device controller for the file: 3 antecedents, 110 rules (128 slots), 10
    // quantization levels of the position (the longest list it holds).
    assert!(
        out.lines()
            .any(|l| l == "type Ctl = friq_core::model::Controller<f32, 3, 128, 10>;"),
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

/// `friq train --profile P --model-out M`, then `inspect M` and `run M` with no profile.
fn train_inspect_run(profile: &str, scalar: &str) -> (String, String) {
    let dir = scratch();
    let model = dir.path().join(format!("{profile}-{scalar}.friq"));
    let m = model.to_str().unwrap();
    let (ok, out, err) = friq(&[
        "train",
        "--quiet",
        "--profile",
        profile,
        "--model-out",
        m,
        "--scalar",
        scalar,
    ]);
    assert!(ok, "{err}");
    assert!(out.contains(", 5, "), "five antecedents: {out}");
    let committed = std::fs::read(fixture(&format!("{profile}-{scalar}.friq"))).unwrap();
    assert_eq!(std::fs::read(&model).unwrap(), committed);
    let (ok, inspect, err) = friq(&["inspect", m, "--usage"]);
    assert!(ok, "{err}");
    assert!(inspect.contains(&format!("plant: {profile}")), "{inspect}");
    assert!(inspect.contains("usage: one greedy episode"), "{inspect}");
    let (ok, run, err) = friq(&["run", m, "--actions"]);
    assert!(ok, "{err}");
    // Four state dimensions: a start of two values is refused, naming the count.
    let (ok, _, err) = friq(&["run", m, "--start", "0,0"]);
    assert!(!ok);
    assert!(
        err.contains("has 2 components") && err.contains("4 state dimensions"),
        "{err}"
    );
    (inspect, run)
}

#[test]
fn cartpole_and_acrobot_models_run_without_a_profile() {
    let (inspect, run) = train_inspect_run("cartpole", "f32");
    assert!(inspect.contains("quantizer cartpole"), "{inspect}");
    assert!(run.lines().any(|l| l == "steps: 1000"), "{run}");
    let (inspect, run) = train_inspect_run("acrobot", "i16f16");
    assert!(inspect.contains("quantizer grid"), "{inspect}");
    assert!(run.lines().any(|l| l == "outcome: goal"), "{run}");
    assert!(run.lines().any(|l| l == "checksum: 057046d3"), "{run}");
}

#[test]
fn a_model_runs_from_its_recorded_start_and_a_version_1_model_from_the_profile() {
    let (ok, out, err) = friq(&["run", &fixture("reference-f64.friq"), "--actions"]);
    assert!(ok, "{err}");
    assert!(out.lines().any(|l| l == "steps: 472"), "{out}");
    assert!(out.lines().any(|l| l == "checksum: eb340c24"), "{out}");
    // `--model` still works; a version-1 model records no plant: the reference profile's.
    let (ok, v1, err) = friq(&[
        "run",
        "--model",
        &fixture("v1/reference-f32.friq"),
        "--actions",
    ]);
    assert!(ok, "{err}");
    assert_eq!(v1, out);
    let (ok, out, err) = friq(&["inspect", &fixture("v1/reference-f32.friq")]);
    assert!(ok, "{err}");
    assert!(
        out.contains("plant: not recorded (format version 1)"),
        "{out}"
    );
}

#[test]
fn an_external_plant_is_inspected_but_not_run() {
    let golden = fixture("golden-small.friq");
    let (ok, out, err) = friq(&["inspect", &golden]);
    assert!(ok, "{err}");
    assert!(out.contains("plant: external"), "{out}");
    assert!(out.lines().any(|l| l == "rules: 4"), "{out}");
    let (ok, _, err) = friq(&["run", &golden]);
    assert!(!ok);
    assert_eq!(
        err.trim(),
        "error: the model's plant is external: friq cannot simulate it"
    );
}

/// A rules TSV with a don't care (`*`) exports to a version-3 model, which `inspect` shows with
/// the `*` and `run` drives; a `*` for the action is refused with its line and column.
#[test]
fn a_dont_care_in_a_rules_tsv_exports_inspects_and_runs() {
    let dir = scratch();
    let rules = dir.path().join("rules.tsv");
    let (ok, _, err) = friq(&["train", "--quiet", "--rules-out", rules.to_str().unwrap()]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&rules).unwrap();
    // Rule 1 (the first corner) cares no more about the velocity.
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut fields: Vec<&str> = lines[1].split('\t').collect();
    fields[1] = "*";
    lines[1] = fields.join("\t");
    let edited = dir.path().join("dont-care.tsv");
    std::fs::write(&edited, lines.join("\n") + "\n").unwrap();
    let model = dir.path().join("dont-care.friq");
    let (ok, out, err) = friq(&[
        "export",
        edited.to_str().unwrap(),
        "--out",
        model.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("110 rules"), "{out}");
    let bytes = std::fs::read(&model).unwrap();
    assert_eq!(u16::from_le_bytes([bytes[4], bytes[5]]), 3);

    let (ok, out, err) = friq(&["inspect", model.to_str().unwrap()]);
    assert!(ok, "{err}");
    let row = out
        .lines()
        .find(|l| l.trim_start().starts_with("0 "))
        .expect("rule 0's row");
    assert!(row.split_whitespace().nth(2) == Some("*"), "{row}");

    // As a sentence, the don't care is no condition.
    let (ok, out, err) = friq(&["inspect", model.to_str().unwrap(), "--rules"]);
    assert!(ok, "{err}");
    let first = out
        .lines()
        .find(|l| l.trim_start().starts_with("#0:"))
        .expect("rule 0's sentence");
    assert!(
        first.contains("IF position is") && !first.contains("velocity is"),
        "{first}"
    );

    let (ok, out, err) = friq(&["run", "--model", model.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(out.contains("steps: "), "{out}");
    let expert = dir.path().join("expert.toml");
    let (ok, _, err) = friq(&[
        "distill",
        model.to_str().unwrap(),
        "--out",
        expert.to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("don't care"), "{err}");

    let mut fields: Vec<&str> = lines[2].split('\t').collect();
    fields[2] = "*";
    lines[2] = fields.join("\t");
    std::fs::write(&edited, lines.join("\n") + "\n").unwrap();
    let (ok, _, err) = friq(&[
        "export",
        edited.to_str().unwrap(),
        "--out",
        model.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        err.contains("dont-care.tsv:3:") && err.contains("`*`"),
        "{err}"
    );
}
