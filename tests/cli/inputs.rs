//! Hostile inputs (issue 30): files over their size caps, absurd counts on the command line,
//! expert files as large as the rule capacity (parsed in linear time, their errors blamed on
//! them), control characters in names and terms (escaped in errors and in `inspect`), and
//! options refused before any training starts.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The compiled rule capacity, the most rules of an expert file or a rules TSV.
const RULE_CAPACITY: usize = 16384;

fn fixture(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../fixtures")
        .join(rel)
}

fn scratch() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("friq-cli-inputs-")
        .tempdir()
        .unwrap()
}

fn friq(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_friq"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

fn arg(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The single stderr line of a run that must fail with status 2 (and print nothing on stdout:
/// nothing ran), or a panic naming what went wrong.
fn refused(out: &Output, what: &str) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(2), "{what}: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "{what}: {stderr:?}");
    assert!(!stderr.contains("panicked"), "{what}: {stderr}");
    assert!(stdout.is_empty(), "{what}: ran before refusing: {stdout}");
    stderr.trim_end().to_string()
}

/// `text` followed by comment or blank padding up to `len` bytes.
fn padded(dir: &Path, name: &str, text: &str, pad: u8, len: usize) -> PathBuf {
    let mut bytes = text.as_bytes().to_vec();
    if pad == b'#' {
        bytes.push(b'#');
    }
    bytes.resize(len, pad);
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(fixture(rel)).unwrap()
}

/// An expert file of `rules` valid mountain-car rules of the `paper` profile that may share
/// universe points, on `positions` positions 0.05 apart from `first`. From -1.5 over 37
/// positions they sit on every corner rule's point too; from -1.4 over 30 on none.
fn expert_file(dir: &Path, rules: usize, first: f64, positions: usize) -> PathBuf {
    let mut text = String::from("allow_duplicates = true\n");
    for k in 0..rules {
        let position = first + (k % positions) as f64 * 0.05;
        let velocity = -0.07 + (k % 29) as f64 * 0.005;
        let action = [-1.0, 0.0, 1.0][k % 3];
        text.push_str(&format!(
            "[[rule]]\nposition = {position:?}\nvelocity = {velocity:?}\naction = {action:?}\n"
        ));
    }
    let path = dir.join(format!("expert-{rules}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// The 1-based line of the `n`-th (1-based) `[[rule]]` of an [`expert_file`].
fn rule_line(n: usize) -> usize {
    2 + 4 * (n - 1)
}

#[test]
fn every_input_file_over_its_cap_is_refused_before_it_is_read() {
    let dir = scratch();
    let d = dir.path();
    let profile = padded(
        d,
        "big.toml",
        &read("profiles/reference.toml"),
        b'#',
        (1 << 20) + 1,
    );
    let expert = padded(
        d,
        "big-expert.toml",
        &read("expert/proper.toml"),
        b'#',
        (4 << 20) + 1,
    );
    let rules = d.join("rules.tsv");
    let out = friq(d, &["train", "--quiet", "--rules-out", arg(&rules)]);
    assert!(out.status.success());
    let tsv = std::fs::read_to_string(&rules).unwrap();
    let tsv = padded(d, "big.tsv", &tsv, b'\n', (4 << 20) + 1);
    let model = std::fs::read(fixture("models/reference-f64.friq")).unwrap();
    let big_model = d.join("big.friq");
    let mut bytes = model.clone();
    bytes.resize((4 << 20) + 1, 0);
    std::fs::write(&big_model, bytes).unwrap();
    let cases: [(&str, Vec<&str>, &Path, usize); 5] = [
        (
            "profile",
            vec!["train", "--config", arg(&profile)],
            &profile,
            1 << 20,
        ),
        (
            "expert",
            vec!["train", "--profile", "paper", "--expert", arg(&expert)],
            &expert,
            4 << 20,
        ),
        (
            "rules TSV",
            vec!["export", arg(&tsv), "--out", "m.friq"],
            &tsv,
            4 << 20,
        ),
        (
            "model (inspect)",
            vec!["inspect", arg(&big_model)],
            &big_model,
            4 << 20,
        ),
        (
            "model (run)",
            vec!["run", "--model", arg(&big_model)],
            &big_model,
            4 << 20,
        ),
    ];
    for (what, args, path, cap) in cases {
        let line = refused(&friq(d, &args), what);
        let want = format!(
            "error: {}: {} bytes exceeds the limit of {cap} bytes",
            path.display(),
            cap + 1
        );
        assert!(line.starts_with(&want), "{what}: {line}");
    }
    assert!(!d.join("m.friq").exists());
}

#[test]
fn files_over_their_row_caps_are_refused_at_the_first_row_too_many() {
    let dir = scratch();
    let d = dir.path();
    let expert = expert_file(d, RULE_CAPACITY + 1, -1.5, 37);
    let line = refused(
        &friq(
            d,
            &["train", "--profile", "paper", "--expert", arg(&expert)],
        ),
        "expert rows",
    );
    let at = format!(
        "error: {}:{}:1: ",
        expert.display(),
        rule_line(RULE_CAPACITY + 1)
    );
    assert!(line.starts_with(&at), "{line}");
    assert!(line.contains("at most 16384 rules"), "{line}");

    let rules = d.join("rules.tsv");
    assert!(friq(d, &["train", "--quiet", "--rules-out", arg(&rules)])
        .status
        .success());
    let tsv = std::fs::read_to_string(&rules).unwrap();
    let row = tsv.lines().nth(1).unwrap();
    let mut text = tsv.lines().next().unwrap().to_string() + "\n";
    for _ in 0..=RULE_CAPACITY {
        text.push_str(row);
        text.push('\n');
    }
    std::fs::write(&rules, text).unwrap();
    let line = refused(
        &friq(d, &["export", arg(&rules), "--out", "m.friq"]),
        "TSV rows",
    );
    let at = format!("error: {}:{}:1: ", rules.display(), RULE_CAPACITY + 2);
    assert!(line.starts_with(&at), "{line}");
    assert!(line.contains("more than 16384 rules"), "{line}");
}

#[test]
fn absurd_counts_on_the_command_line_are_refused_at_once() {
    let dir = scratch();
    let d = dir.path();
    for (args, mentions) in [
        (
            &["study", "--runs", "1000000000", "--out", "s"][..],
            "--runs 1000000000",
        ),
        (
            &["study", "--runs", "18446744073709551615", "--out", "s"][..],
            "--runs",
        ),
        (
            &["study", "--runs", "1", "--jobs", "100000", "--out", "s"][..],
            "--jobs 100000",
        ),
        (&["bench", "--runs", "1000000000"][..], "--runs 1000000000"),
    ] {
        let line = refused(&friq(d, args), mentions);
        assert!(line.contains(mentions), "{line}");
    }
    assert!(!d.join("s").exists());
}

#[test]
fn an_expert_file_at_the_rule_capacity_parses_in_linear_time() {
    // Locating each rule used to re-scan the file from its start: this run took 13 s, and
    // takes under one now. Its rules replace the 8 corner rules, so they fill the rule base.
    let dir = scratch();
    let expert = expert_file(dir.path(), RULE_CAPACITY, -1.5, 37);
    let began = Instant::now();
    let out = friq(
        dir.path(),
        &[
            "train",
            "--quiet",
            "--profile",
            "paper",
            "--expert",
            arg(&expert),
        ],
    );
    let took = began.elapsed();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("16384 initial rules"), "{}", &stdout[..200]);
    assert!(took < Duration::from_secs(5), "{took:?}");
}

#[test]
fn duplicates_among_many_distinct_expert_rules_are_found_in_linear_time() {
    // The core compares every pair of rules: on universes of 1001 points, checking these 16384
    // rules took 4.5 s; the host's map takes milliseconds.
    let dir = scratch();
    let d = dir.path();
    let wide = read("profiles/paper.toml")
        .replacen(
            "universe_points = 41\nuniverse_step = 0.1\nterms = [\"LEFT8\"",
            "universe_points = 1001\nuniverse_step = 0.004\nterms = [\"LEFT8\"",
            1,
        )
        .replacen(
            "universe_points = 41\nuniverse_step = 0.005",
            "universe_points = 1001\nuniverse_step = 0.0002",
            1,
        );
    let profile = d.join("wide.toml");
    std::fs::write(&profile, wide).unwrap();
    let rule = |k: usize| {
        let position = -1.5 + (k % 400) as f64 * 0.004;
        let velocity = -0.05 + (k / 400) as f64 * 0.0002;
        format!("[[rule]]\nposition = {position:?}\nvelocity = {velocity:?}\naction = -1.0\n")
    };
    let mut text: String = (0..RULE_CAPACITY - 1).map(rule).collect();
    text.push_str(&rule(0));
    let expert = d.join("distinct.toml");
    std::fs::write(&expert, text).unwrap();
    let began = Instant::now();
    let out = friq(
        d,
        &["train", "--config", arg(&profile), "--expert", arg(&expert)],
    );
    let took = began.elapsed();
    let line = refused(&out, "late duplicate");
    let at = format!("error: {}:{}:1: ", expert.display(), 4 * RULE_CAPACITY - 3);
    assert!(line.starts_with(&at), "{line}");
    assert!(
        line.contains("rule 16384: lies on the same universe point"),
        "{line}"
    );
    assert!(line.contains("as rule 1 (line 1)"), "{line}");
    assert!(took < Duration::from_secs(2), "{took:?}");
}

#[test]
fn an_expert_file_that_overflows_the_rule_base_is_blamed_not_the_profile() {
    // 16380 expert rules off the corners and the 8 corner rules exceed the compiled capacity.
    let dir = scratch();
    let expert = expert_file(dir.path(), RULE_CAPACITY - 4, -1.4, 30);
    let line = refused(
        &friq(
            dir.path(),
            &["train", "--profile", "paper", "--expert", arg(&expert)],
        ),
        "overflow",
    );
    let at = format!(
        "error: {}:{}:1: ",
        expert.display(),
        rule_line(RULE_CAPACITY - 4)
    );
    assert!(line.starts_with(&at), "{line}");
    assert!(line.contains("16388 rules"), "{line}");
}

#[test]
fn control_characters_are_escaped_in_errors_and_in_inspect() {
    let dir = scratch();
    let d = dir.path();
    let expert = d.join("forged.toml");
    std::fs::write(
        &expert,
        "[[rule]]\nposition = -0.5\nvelocity = 0.0\naction = -1.0\n\"x\\u001b[2J\\nerror: forged\\u0085\" = 1\n",
    )
    .unwrap();
    let line = refused(
        &friq(
            d,
            &["train", "--profile", "paper", "--expert", arg(&expert)],
        ),
        "forged key",
    );
    assert!(
        line.contains("`x\\u{1b}[2J\\nerror: forged\\u{85}`"),
        "{line}"
    );

    let text = read("profiles/reference.toml").replacen(
        "\"LEFT8\"",
        "\"LEFT\\u001b[2J\\nerror: forged\"",
        1,
    );
    let profile = d.join("terms.toml");
    std::fs::write(&profile, text).unwrap();
    let model = d.join("terms.friq");
    let out = friq(
        d,
        &[
            "train",
            "--quiet",
            "--config",
            arg(&profile),
            "--model-out",
            arg(&model),
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = friq(d, &["inspect", arg(&model)]);
    assert!(out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(!stdout.contains('\u{1b}'), "{stdout}");
    assert!(!stdout.lines().any(|l| l.starts_with("error")), "{stdout}");
    assert!(
        stdout.contains("LEFT\\u{1b}[2J\\nerror: forged"),
        "{stdout}"
    );
}

#[test]
fn control_characters_in_paths_are_escaped_on_stdout() {
    // A file name may hold a newline and an escape sequence; echoed raw, it would forge lines.
    let dir = scratch();
    let d = dir.path();
    let expert = d.join("e\u{1b}[2J\nexpert: forged.toml");
    std::fs::copy(fixture("expert/proper.toml"), &expert).unwrap();
    let model = d.join("m\nsummary: forged.friq");
    let out = friq(
        d,
        &[
            "train",
            "--quiet",
            "--profile",
            "paper",
            "--expert",
            arg(&expert),
            "--model-out",
            arg(&model),
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(!stdout.contains('\u{1b}'), "{stdout}");
    assert!(
        !stdout.lines().any(|l| l.starts_with("expert: forged")),
        "{stdout}"
    );
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("summary:")).count(),
        1,
        "{stdout}"
    );
    assert!(
        stdout.contains("e\\u{1b}[2J\\nexpert: forged.toml"),
        "{stdout}"
    );
    assert!(stdout.contains("m\\nsummary: forged.friq"), "{stdout}");
}

#[test]
fn inspect_shows_names_and_terms_of_any_length() {
    // A formatting width above 65535 panics, and the table's widths come from the terms.
    let dir = scratch();
    let d = dir.path();
    let long = "L".repeat(70_000);
    let text = read("profiles/reference.toml")
        .replacen("\"LEFT8\"", &format!("\"{long}\""), 1)
        .replacen("name = \"velocity\"", &format!("name = \"{long}\""), 1);
    let profile = d.join("long.toml");
    std::fs::write(&profile, text).unwrap();
    let model = d.join("long.friq");
    let out = friq(
        d,
        &[
            "train",
            "--quiet",
            "--config",
            arg(&profile),
            "--model-out",
            arg(&model),
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = friq(d, &["inspect", arg(&model)]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(String::from_utf8_lossy(&out.stdout).contains(&long));
}

#[test]
fn train_refuses_every_option_before_training() {
    let dir = scratch();
    let d = dir.path();
    let expert = fixture("expert/proper.toml");
    for (args, mentions) in [
        (&["train", "--plot", "curve.txt"][..], "curve.txt"),
        (
            &["train", "--episodes-out", "no-such-dir/e.tsv"][..],
            "no-such-dir",
        ),
        (&["train", "--rules-out", "."][..], "is a directory"),
        (
            &[
                "train",
                "--profile",
                "paper",
                "--expert",
                arg(&expert),
                "--report",
                "r.txt",
            ][..],
            "r.txt",
        ),
    ] {
        let line = refused(&friq(d, args), mentions);
        assert!(line.contains(mentions), "{line}");
    }
}

#[test]
fn a_start_state_follows_the_profiles_rules_everywhere() {
    let dir = scratch();
    let d = dir.path();
    let model = fixture("models/reference-f64.friq");
    let starts = [
        ("nan,0", "component 0 (`position`)"),
        ("-0.5,inf", "component 1 (`velocity`)"),
        ("-0.5", "has 1 components"),
        (
            "-0.5,0.09",
            "0.09 lies outside the plant's limits [-0.07, 0.07]",
        ),
        ("-1.6,0", "mountain_car.min_position"),
        ("3,0", "3 lies outside the universe [-2, 2]"),
    ];
    for (start, mentions) in starts {
        for args in [
            &["run", "--model", arg(&model), "--start", start][..],
            &["inspect", arg(&model), "--usage", "--start", start][..],
        ] {
            let line = refused(&friq(d, args), start);
            assert!(line.starts_with("error: --start "), "{line}");
            assert!(line.contains(mentions), "{line}");
        }
    }
    let text =
        read("profiles/reference.toml").replacen("start = [-0.5, 0.0]", "start = [3.0, 0.0]", 1);
    let profile = d.join("start.toml");
    std::fs::write(&profile, text).unwrap();
    let line = refused(
        &friq(d, &["train", "--config", arg(&profile)]),
        "profile start",
    );
    let at = format!("error: {}:41:1: `run.start`: ", profile.display());
    assert!(line.starts_with(&at), "{line}");
    assert!(line.contains("outside the universe"), "{line}");
}
