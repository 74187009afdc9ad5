//! `friq reduce`, end to end on the committed reference-trained mountain-car model: a reduced
//! base still solves the task (`friq run`, `friq eval`), the same bytes every time and on any
//! number of threads, the model's scalar type kept.

use crate::support::{fixture, friq_text as friq};
use std::path::Path;
use std::process::Command;

fn scratch() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("friq-reduce-cli-")
        .tempdir()
        .unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn model(name: &str) -> String {
    fixture(&format!("models/{name}.friq"))
        .to_str()
        .unwrap()
        .to_string()
}

/// The value of `key` in a `key: value` line of `out`.
fn line<'a>(out: &'a str, key: &str) -> &'a str {
    out.lines()
        .find_map(|l| l.strip_prefix(key))
        .unwrap_or_else(|| panic!("no `{key}` line in {out}"))
}

/// Rules of a model file, as `friq inspect` counts them.
fn rules(path: &str) -> usize {
    let (ok, out, err) = friq(&["inspect", path]);
    assert!(ok, "{err}");
    line(&out, "rules: ").trim().parse().unwrap()
}

#[test]
fn min_q_leaves_fewer_rules_that_still_reach_the_goal_and_the_same_bytes_twice() {
    let dir = scratch();
    let (a, b) = (dir.path().join("a.friq"), dir.path().join("b.friq"));
    let input = model("reference-f64");
    for out in [&a, &b] {
        let (ok, text, err) = friq(&["reduce", &input, "--strategy", "min-q", "--out", s(out)]);
        assert!(ok, "{err}");
        assert_eq!(line(&text, "solved: "), "1/1");
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let left = rules(s(&a));
    assert!(left > 0 && left < rules(&input) / 2, "{left} rules");
    let (ok, out, err) = friq(&["run", s(&a)]);
    assert!(ok, "{err}");
    assert_eq!(line(&out, "outcome: "), "goal");
    let steps: u32 = line(&out, "steps: ").parse().unwrap();
    let (_, constructed, _) = friq(&["run", &input]);
    assert!(steps <= line(&constructed, "steps: ").parse::<u32>().unwrap());
}

#[test]
fn a_base_reduced_over_a_start_set_solves_every_start_of_it_and_keeps_its_scalar() {
    let dir = scratch();
    let out = dir.path().join("grid.friq");
    let input = model("reference-i16f16");
    let (ok, _, err) = friq(&[
        "reduce",
        &input,
        "--strategy",
        "half-group",
        "--starts",
        "grid:3x3",
        "--out",
        s(&out),
    ]);
    assert!(ok, "{err}");
    let (ok, text, err) = friq(&["eval", s(&out), "--starts", "grid:3x3"]);
    assert!(ok, "{err}");
    assert_eq!(line(&text, "success rate: "), "1.0000 (9/9)");
    let (_, info, _) = friq(&["inspect", s(&out)]);
    assert!(line(&info, "format: ").contains("scalar i16f16"), "{info}");
    assert!(rules(s(&out)) < rules(&input));
}

#[test]
fn all_writes_every_strategy_and_the_table_the_same_on_one_thread_and_on_two() {
    let dir = scratch();
    let input = model("reference-f64");
    let mut dirs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("t{threads}"));
        let status = Command::new(env!("CARGO_BIN_EXE_friq"))
            .args(["reduce", &input, "--strategy", "all", "--out", s(&out)])
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(
            status.status.success(),
            "{}",
            String::from_utf8_lossy(&status.stderr)
        );
        dirs.push(out);
    }
    let md = std::fs::read_to_string(dirs[0].join("comparison.md")).unwrap();
    let csv = std::fs::read_to_string(dirs[0].join("comparison.csv")).unwrap();
    // Header, rule, the constructed base and 21 strategies.
    assert_eq!(md.lines().count(), 25, "{md}");
    assert_eq!(csv.lines().count(), 24, "{csv}");
    for row in csv.lines().skip(2) {
        let name = row.split(',').next().unwrap();
        let file = format!("{name}.friq");
        let one = std::fs::read(dirs[0].join(&file)).unwrap();
        assert_eq!(one, std::fs::read(dirs[1].join(&file)).unwrap(), "{file}");
        let (ok, out, err) = friq(&["run", s(&dirs[0].join(&file))]);
        assert!(ok, "{file}: {err}");
        assert_eq!(line(&out, "outcome: "), "goal", "{file}");
        assert!(md.contains(&format!("| {name} | ")), "{name}");
    }
}

#[test]
fn bad_options_and_a_model_that_does_not_pass_are_one_line_errors() {
    let dir = scratch();
    let out = dir.path().join("x.friq");
    let input = model("reference-f64");
    let (ok, _, err) = friq(&["reduce", &input, "--strategy", "min_q", "--out", s(&out)]);
    assert!(
        !ok && err.contains("--strategy `min_q`: not a strategy"),
        "{err}"
    );
    let (ok, _, err) = friq(&[
        "reduce",
        &input,
        "--strategy",
        "min-q",
        "--reward-above",
        "0",
        "--out",
        s(&out),
    ]);
    assert!(
        !ok && err.contains("the model itself does not pass"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(!out.exists());
}

/// Strategy 5 on the reference base: antecedents become don't cares (a version-3 model) and the
/// base still reaches the goal; `--secondary dedup-first` then merges rules that became alike;
/// `--secondary` is refused without strategy 5 or with a strategy outside 6–13.
#[test]
fn antecedent_redundancy_leaves_dont_cares_and_a_secondary_strategy_fewer_rules() {
    let dir = scratch();
    let input = model("reference-f64");
    let (plain, merged) = (dir.path().join("ar.friq"), dir.path().join("ar-dedup.friq"));
    let (ok, text, err) = friq(&[
        "reduce",
        &input,
        "--strategy",
        "antecedent-redundancy",
        "--out",
        s(&plain),
    ]);
    assert!(ok, "{err}");
    assert_eq!(line(&text, "solved: "), "1/1");
    let bytes = std::fs::read(&plain).unwrap();
    assert_eq!(
        u16::from_le_bytes([bytes[4], bytes[5]]),
        3,
        "no don't care made"
    );
    let (ok, out, err) = friq(&["inspect", s(&plain)]);
    assert!(ok, "{err}");
    assert!(out.lines().any(|l| l.contains(" * ")), "{out}");
    let (ok, out, err) = friq(&["run", s(&plain)]);
    assert!(ok, "{err}");
    assert_eq!(line(&out, "outcome: "), "goal");

    let (ok, text, err) = friq(&[
        "reduce",
        &input,
        "--strategy",
        "antecedent-redundancy",
        "--secondary",
        "dedup-first",
        "--out",
        s(&merged),
    ]);
    assert!(ok, "{err}");
    assert_eq!(line(&text, "solved: "), "1/1");
    assert!(rules(s(&merged)) <= rules(s(&plain)));

    for (strategy, secondary, says) in [
        (
            "min-q",
            "dedup-first",
            "only with --strategy antecedent-redundancy",
        ),
        ("antecedent-redundancy", "min-q", "dedup-* or similar-*"),
    ] {
        let (ok, _, err) = friq(&[
            "reduce",
            &input,
            "--strategy",
            strategy,
            "--secondary",
            secondary,
            "--out",
            s(&merged),
        ]);
        assert!(!ok && err.contains(says), "{err}");
    }
}
