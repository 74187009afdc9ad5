//! `friq eval`, keep-best training and the tuned profile, end to end.

use std::path::{Path, PathBuf};

use crate::support::friq_text as friq;

fn scratch() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("friq-eval-cli-")
        .tempdir()
        .unwrap()
}

fn reference_model() -> String {
    format!(
        "{}/../fixtures/models/reference-f64.friq",
        env!("CARGO_MANIFEST_DIR")
    )
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The value of `key` in a `key: value` line of `out`.
fn line<'a>(out: &'a str, key: &str) -> &'a str {
    out.lines()
        .find_map(|l| l.strip_prefix(key))
        .unwrap_or_else(|| panic!("no `{key}` line in {out}"))
}

/// `friq run`'s steps and outcome from `start`.
fn run_from(model: &str, profile: &[&str], start: &str) -> (u32, bool) {
    let mut args = vec!["run", "--model", model, "--start", start];
    args.extend_from_slice(profile);
    let (ok, out, err) = friq(&args);
    assert!(ok, "{err}");
    (
        line(&out, "steps: ").parse().unwrap(),
        line(&out, "outcome: ") == "goal",
    )
}

/// A `key=value` field of the summary line.
fn summary_field(out: &str, key: &str) -> String {
    let summary = line(out, "summary: ");
    summary
        .split_whitespace()
        .find_map(|kv| kv.strip_prefix(&format!("{key}=")))
        .unwrap_or_else(|| panic!("no {key} in {summary}"))
        .to_string()
}

#[test]
fn every_row_of_the_csv_is_what_friq_run_does_from_that_start() {
    let dir = scratch();
    let csv = dir.path().join("eval.csv");
    let plot = dir.path().join("eval.svg");
    let model = reference_model();
    let (ok, out, err) = friq(&[
        "eval",
        &model,
        "--starts",
        "grid:4x3",
        "--csv",
        s(&csv),
        "--plot",
        s(&plot),
    ]);
    assert!(ok, "{err}");
    assert_eq!(line(&out, "starts: "), "12 (grid:4x3)");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("position,velocity,steps,return,outcome"));
    let mut goals = 0;
    let mut rows = 0;
    for row in lines {
        let f: Vec<&str> = row.split(',').collect();
        let (steps, goal) = run_from(&model, &[], &format!("{},{}", f[0], f[1]));
        assert_eq!(f[2], steps.to_string(), "{row}");
        assert_eq!(f[4] == "goal", goal, "{row}");
        goals += usize::from(goal);
        rows += 1;
    }
    assert_eq!(rows, 12);
    assert!(
        line(&out, "success rate: ").ends_with(&format!("({goals}/12)")),
        "{out}"
    );
    assert!(std::fs::read_to_string(&plot).unwrap().starts_with("<svg"));
}

#[test]
fn gym_starts_repeat_with_their_seed_and_lie_in_gymnasiums_range() {
    let dir = scratch();
    let csv = |seed: &str| {
        let path = dir.path().join(format!("gym-{seed}.csv"));
        let (ok, _, err) = friq(&[
            "eval",
            &reference_model(),
            "--starts",
            "gym:8",
            "--seed",
            seed,
            "--csv",
            s(&path),
        ]);
        assert!(ok, "{err}");
        std::fs::read_to_string(path).unwrap()
    };
    let a = csv("3");
    assert_eq!(a, csv("3"));
    assert_ne!(a, csv("4"));
    for row in a.lines().skip(1) {
        let f: Vec<f64> = row.split(',').take(2).map(|x| x.parse().unwrap()).collect();
        assert!((-0.6..=-0.4).contains(&f[0]) && f[1] == 0.0, "{row}");
    }
}

#[test]
fn a_csv_of_starts_is_read_by_its_header() {
    let dir = scratch();
    let starts = dir.path().join("starts.csv");
    std::fs::write(&starts, "position,velocity\n-0.5,0\n-1.0,0.01\n").unwrap();
    let csv = dir.path().join("out.csv");
    let (ok, out, err) = friq(&[
        "eval",
        &reference_model(),
        "--starts",
        s(&starts),
        "--csv",
        s(&csv),
    ]);
    assert!(ok, "{err}");
    assert_eq!(line(&out, "starts: "), format!("2 ({})", s(&starts)));
    let text = std::fs::read_to_string(&csv).unwrap();
    let (steps, _) = run_from(&reference_model(), &[], "-1.0,0.01");
    assert!(text.contains(&format!("-1,0.01,{steps},")), "{text}");
}

#[test]
fn bad_input_is_one_line_naming_the_option_and_the_value() {
    let dir = scratch();
    let header = dir.path().join("header.csv");
    std::fs::write(&header, "velocity,position\n0,-0.5\n").unwrap();
    let outside = dir.path().join("outside.csv");
    std::fs::write(&outside, "position,velocity\n-0.5,0\n-0.5,0.5\n").unwrap();
    let model = reference_model();
    let cases: Vec<(Vec<&str>, Vec<String>)> = vec![
        (
            vec!["--starts", "grid:0x3"],
            vec!["--starts `grid:0x3`".into()],
        ),
        (
            vec!["--starts", "grid:5"],
            vec!["1 counts for 2 state dimensions".into()],
        ),
        (
            vec!["--starts", "random:many"],
            vec!["--starts `random:many`".into()],
        ),
        (
            vec!["--starts", s(&header)],
            vec![format!("{}:1", s(&header)), "velocity,position".into()],
        ),
        (vec!["--starts", s(&outside)], vec!["-0.5,0.5".into()]),
        (vec!["--plot", "eval.txt"], vec!["eval.txt".into()]),
        (
            vec!["--csv", "/no/such/dir/x.csv"],
            vec!["/no/such/dir/x.csv".into()],
        ),
    ];
    for (extra, wanted) in cases {
        let mut args = vec!["eval", model.as_str()];
        args.extend_from_slice(&extra);
        let (ok, _, err) = friq(&args);
        assert!(!ok, "{extra:?} was accepted");
        assert_eq!(err.lines().count(), 1, "{extra:?}: {err}");
        for w in wanted {
            assert!(err.contains(&w), "{extra:?}: {err} lacks {w}");
        }
    }
    let (ok, _, err) = friq(&["eval", "no-such-model.friq"]);
    assert!(!ok && err.contains("no-such-model.friq"), "{err}");
}

#[test]
fn keep_best_writes_the_evaluated_rule_base_and_leaves_the_learning_as_it_was() {
    let dir = scratch();
    let plain = dir.path().join("plain.tsv");
    let kept = dir.path().join("kept.tsv");
    let model = dir.path().join("best.friq");
    let (ok, _, err) = friq(&["train", "--quiet", "--episodes-out", s(&plain)]);
    assert!(ok, "{err}");
    let (ok, out, err) = friq(&[
        "train",
        "--quiet",
        "--eval-every",
        "3",
        "--episodes-out",
        s(&kept),
        "--model-out",
        s(&model),
    ]);
    assert!(ok, "{err}");
    // Evaluating between episodes runs the plant but neither learns nor draws a random number.
    assert_eq!(
        std::fs::read_to_string(&plain).unwrap(),
        std::fs::read_to_string(&kept).unwrap()
    );
    let episode = summary_field(&out, "best_episode");
    assert!(
        err.contains(&format!("kept the best rule base: episode {episode} ")),
        "{err}"
    );
    let best: f64 = summary_field(&out, "best_mean_steps").parse().unwrap();
    let (steps, goal) = run_from(s(&model), &[], "-0.5,0");
    assert!(goal);
    assert_eq!(f64::from(steps), best);
}

#[test]
fn patience_stops_a_run_that_no_longer_improves() {
    let (ok, out, err) = friq(&["train", "--quiet", "--profile", "tuned", "--patience", "20"]);
    assert!(ok, "{err}");
    let episodes: u32 = summary_field(&out, "episodes").parse().unwrap();
    let best: u32 = summary_field(&out, "best_episode").parse().unwrap();
    assert_eq!(episodes, best + 20, "{out}");
    assert!(err.contains("stopped early"), "{err}");
}

#[test]
fn bad_plan_settings_name_their_key() {
    let dir = scratch();
    let tuned = format!(
        "{}/../fixtures/profiles/tuned.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(tuned).unwrap();
    for (from, to, key) in [
        (
            "eval_starts = \"start\"",
            "eval_starts = \"grid:0\"",
            "run.eval_starts",
        ),
        ("start_share = 0.3", "start_share = 1.5", "run.start_share"),
        (
            "epsilon_decay = 1.0",
            "epsilon_decay = 0.0",
            "learning.epsilon_decay",
        ),
        ("stop = \"none\"", "stop = \"never\"", "`never`"),
    ] {
        let path: PathBuf = dir.path().join("bad.toml");
        std::fs::write(&path, text.replace(from, to)).unwrap();
        let (ok, _, err) = friq(&["train", "--quiet", "--config", s(&path)]);
        assert!(!ok, "{to} was accepted");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(key) && err.contains("bad.toml"), "{to}: {err}");
    }
    let (ok, _, err) = friq(&["train", "--eval-starts", "gym:x"]);
    assert!(!ok && err.contains("--eval-starts `gym:x`"), "{err}");
}

#[test]
fn the_tuned_profile_meets_its_goal_and_repeats_byte_for_byte() {
    let dir = scratch();
    let a = dir.path().join("a.friq");
    let b = dir.path().join("b.friq");
    let (ok, out, err) = friq(&[
        "train",
        "--quiet",
        "--profile",
        "tuned",
        "--model-out",
        s(&a),
    ]);
    assert!(ok, "{err}");
    let (ok, _, err) = friq(&[
        "train",
        "--quiet",
        "--profile",
        "tuned",
        "--model-out",
        s(&b),
    ]);
    assert!(ok, "{err}");
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let episodes: u32 = summary_field(&out, "episodes").parse().unwrap();
    let rules: u32 = summary_field(&out, "best_rules").parse().unwrap();
    assert!(episodes <= 500 && rules <= 300, "{out}");
    let (steps, goal) = run_from(s(&a), &["--profile", "tuned"], "-0.5,0");
    assert!(goal && steps <= 125, "{steps} steps");
    // Another seed, another model.
    let c = dir.path().join("c.friq");
    let (ok, _, err) = friq(&[
        "train",
        "--quiet",
        "--profile",
        "tuned",
        "--seed",
        "2",
        "--model-out",
        s(&c),
    ]);
    assert!(ok, "{err}");
    assert_ne!(std::fs::read(&a).unwrap(), std::fs::read(&c).unwrap());
}

#[test]
fn eval_takes_the_plant_from_the_model_and_counts_a_balanced_pole_as_a_success() {
    let dir = tempfile::tempdir().unwrap();
    let models = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/models");
    for (model, outcome) in [
        ("cartpole-f32.friq", "timeout"),
        ("acrobot-f32.friq", "goal"),
    ] {
        let csv = dir.path().join(format!("{model}.csv"));
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_friq"))
            .arg("eval")
            .arg(models.join(model))
            .args(["--starts", "start", "--csv"])
            .arg(&csv)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{model}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            stdout.contains("success rate: 1.0000 (1/1)"),
            "{model}: {stdout}"
        );
        let text = std::fs::read_to_string(&csv).unwrap();
        let row = text.lines().nth(1).unwrap();
        assert!(row.ends_with(&format!(",{outcome}")), "{model}: {row}");
    }
}
