//! End-to-end tests of the `friq` command line.

use std::process::{Command, Output};

fn friq() -> Command {
    Command::new(env!("CARGO_BIN_EXE_friq"))
}

fn workspace() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Fails the test unless the command exited 0, showing `context` and the command's stderr.
fn assert_succeeded(out: &Output, context: &str) {
    assert!(
        out.status.success(),
        "{context}{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn last_line(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes)
        .lines()
        .last()
        .unwrap_or("")
        .to_string()
}

#[test]
fn no_arguments_trains_the_reference_and_ends_with_the_summary() {
    let out = friq().output().unwrap();
    assert_succeeded(&out, "");
    let last = last_line(&out.stdout);
    assert!(
        last.starts_with("summary: episodes=29 steps=15548 rules=110 last_steps=472 wall_ms="),
        "{last}"
    );
    // Progress is one line per episode before the summary.
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 30);
}

/// `friq train` runs on a thread with a stack of its own, so a small stack limit of the process
/// does not overflow it.
#[test]
#[cfg(target_os = "linux")]
fn small_stack_limits_do_not_overflow_a_run() {
    for (limit_kib, profile, summary) in [
        (
            1024,
            "cartpole",
            "summary: episodes=58 steps=33002 rules=182 last_steps=1000",
        ),
        (
            8192,
            "cartpole",
            "summary: episodes=58 steps=33002 rules=182 last_steps=1000",
        ),
        (
            512,
            "reference",
            "summary: episodes=29 steps=15548 rules=110 last_steps=472",
        ),
    ] {
        let out = Command::new("sh")
            .arg("-c")
            .arg(format!(
                "ulimit -s {limit_kib} && exec \"$0\" train --profile {profile} --quiet"
            ))
            .arg(env!("CARGO_BIN_EXE_friq"))
            .output()
            .unwrap();
        assert_succeeded(&out, &format!("stack limit {limit_kib} KiB, {profile}: "));
        let last = last_line(&out.stdout);
        assert!(
            last.starts_with(summary),
            "{limit_kib} KiB, {profile}: {last}"
        );
    }
}

#[test]
fn quiet_train_writes_the_reference_log_and_round_tripping_rules() {
    let scratch = tempfile::Builder::new()
        .prefix("friq-cli-")
        .tempdir()
        .unwrap();
    let dir = scratch.path();
    let episodes = dir.join("episodes.tsv");
    let rules = dir.join("rules.tsv");
    let out = friq()
        .args([
            "train",
            "--profile",
            "reference",
            "--quiet",
            "--episodes-out",
        ])
        .arg(&episodes)
        .arg("--rules-out")
        .arg(&rules)
        .current_dir(std::env::temp_dir())
        .output()
        .unwrap();
    assert_succeeded(&out, "");
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 1);
    let reference = std::fs::read_to_string(
        workspace().join("fixtures/reference/mountaincar-reference-episodes.tsv"),
    )
    .unwrap();
    assert_eq!(std::fs::read_to_string(&episodes).unwrap(), reference);
    let text = std::fs::read_to_string(&rules).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("position\tvelocity\taction\tq\torigin"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split('\t').collect()).collect();
    assert_eq!(rows.len(), 110);
    assert_eq!(&rows[0][..3], ["-1.5", "-0.07", "-1.0"]);
    assert_eq!(rows[0][4], "corner");
    assert_eq!(&rows[8][..3], ["-0.475", "0.014", "-1.0"]);
    assert_eq!(rows[8][4], "learned");
    for row in &rows {
        let q: f64 = row[3].parse().unwrap();
        assert_eq!(format!("{q:?}"), row[3], "shortest round-trip form");
    }
}

#[test]
fn bad_profiles_exit_2_with_file_line_column() {
    let scratch = tempfile::Builder::new()
        .prefix("friq-cli-bad-")
        .tempdir()
        .unwrap();
    let dir = scratch.path();
    let good =
        std::fs::read_to_string(workspace().join("fixtures/profiles/reference.toml")).unwrap();
    let cases = [
        (
            "unknown key",
            good.replace("alpha = 0.5", "alpha = 0.5\nbeta = 1"),
            "unknown field `beta`",
        ),
        (
            "wrong type",
            good.replace("alpha = 0.5", "alpha = \"half\""),
            "invalid type",
        ),
        (
            "out of range",
            good.replace("alpha = 0.5", "alpha = 1.5"),
            "`learning.alpha`",
        ),
        (
            "capacity",
            good.replace("capacity = 16384", "capacity = 20000"),
            "compiled capacity",
        ),
        (
            "unsorted grid",
            good.replace("-1.295, -1.09", "-1.09, -1.295"),
            "`state[0].grid`",
        ),
    ];
    for (what, text, needle) in cases {
        let path = dir.join("bad.toml");
        std::fs::write(&path, &text).unwrap();
        let out = friq()
            .args(["train", "--quiet", "--config"])
            .arg(&path)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{what}: {stderr}");
        assert!(!stderr.contains("panicked"), "{what}: {stderr}");
        let line = stderr.lines().next().unwrap_or("");
        let prefix = format!("error: {}:", path.display());
        assert!(line.starts_with(&prefix), "{what}: {line}");
        let rest = &line[prefix.len()..];
        let mut parts = rest.splitn(3, ':');
        let (l, c) = (parts.next().unwrap(), parts.next().unwrap());
        assert!(
            l.parse::<usize>().is_ok() && c.parse::<usize>().is_ok(),
            "{what}: {line}"
        );
        assert!(line.contains(needle), "{what}: {line}");
    }
    let out = friq()
        .args(["train", "--config", "/nonexistent/profile.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).starts_with("error: /nonexistent/profile.toml: "));
}

/// Each subcommand's help opens with the line `friq --help` lists for it (not its arguments
/// struct's doc comment), and lists its options.
#[test]
fn every_subcommand_help_opens_with_its_listed_description() {
    let top = friq().arg("--help").output().unwrap();
    assert!(top.status.success());
    let top = String::from_utf8(top.stdout).unwrap();
    let listed: Vec<(String, String)> = top
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| {
            let (name, about) = l.trim().split_once(char::is_whitespace)?;
            Some((name.to_string(), about.trim().to_string()))
        })
        .filter(|(name, _)| name != "help")
        .collect();
    assert_eq!(listed.len(), 10, "{top}");
    for (name, about) in &listed {
        let out = friq().args([name.as_str(), "--help"]).output().unwrap();
        assert!(out.status.success(), "{name}");
        let help = String::from_utf8(out.stdout).unwrap();
        assert_eq!(help.lines().next(), Some(about.as_str()), "{name}:\n{help}");
        assert!(help.contains("Options:"), "{name}:\n{help}");
    }
    let train = friq().args(["train", "--help"]).output().unwrap();
    let train = String::from_utf8(train.stdout).unwrap();
    for option in [
        "--profile",
        "--config",
        "--expert",
        "--heuristic",
        "--quiet",
    ] {
        assert!(train.contains(option), "{option}:\n{train}");
    }
}
