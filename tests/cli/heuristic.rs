//! The heuristic policy (eq. (9)) on the command line: refused without expert rules to obey, and
//! a warning when a heuristic run never reaches the goal.

use crate::support::{fixture, friq_in as friq};
use std::path::Path;

#[test]
fn a_heuristic_policy_without_expert_rules_is_refused_at_its_key() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(fixture("profiles/paper.toml")).unwrap();
    let line = text
        .lines()
        .position(|l| l.starts_with("policy = "))
        .expect("paper.toml sets the policy")
        + 1;
    let profile = dir.path().join("heuristic.toml");
    std::fs::write(
        &profile,
        text.replacen("policy = \"greedy\"", "policy = \"heuristic\"", 1),
    )
    .unwrap();
    let out = friq(
        dir.path(),
        &["train", "--quiet", "--config", profile.to_str().unwrap()],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains(&format!("heuristic.toml:{line}:"))
            && stderr.contains("learning.policy")
            && stderr.contains("--expert"),
        "{stderr}"
    );
    assert!(out.stdout.is_empty(), "it trained");
}

/// Whether a run reached the goal, from its episode log, and its warnings.
fn run(dir: &Path, extra: &[&str]) -> (bool, String) {
    let log = dir.join("episodes.tsv");
    let mut args = vec!["train", "--quiet", "--profile", "paper", "--episodes-out"];
    args.push(log.to_str().unwrap());
    args.extend_from_slice(extra);
    let out = friq(dir, &args);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "{stderr}");
    let tsv = std::fs::read_to_string(&log).unwrap();
    // steps below the cap mean the goal was reached (the TSV has no success column).
    let succeeded = tsv
        .lines()
        .skip(1)
        .any(|l| l.split('\t').nth(1).is_some_and(|s| s != "1000"));
    (succeeded, stderr)
}

#[test]
fn a_heuristic_run_warns_exactly_when_it_never_reaches_the_goal() {
    let dir = tempfile::tempdir().unwrap();
    let proper = fixture("expert/proper.toml");
    let proper = proper.to_str().unwrap();
    for extra in [
        vec!["--expert", proper, "--heuristic"],
        vec!["--expert", proper],
        vec!["--expert", proper, "--heuristic", "--heuristic-bias", "10"],
    ] {
        let heuristic = extra.contains(&"--heuristic");
        let (succeeded, stderr) = run(dir.path(), &extra);
        let warned = stderr.contains("warning: the heuristic policy never reached the goal");
        assert_eq!(warned, heuristic && !succeeded, "{extra:?}: {stderr}");
        assert!(stderr.lines().count() <= 1, "{stderr}");
        if extra.len() == 3 {
            // Eq. (9) with the proper rules: R2–R5 decide every step from (−0.5, 0).
            assert!(
                stderr.contains("decide every step of the episode (1000 of 1000")
                    && stderr.contains("2 (271), 3 (268), 4 (235), 5 (226)"),
                "{stderr}"
            );
        }
        if extra.len() == 5 {
            assert!(succeeded, "the biased heuristic never reached the goal");
        }
    }
}

#[test]
fn a_heuristic_bias_needs_the_heuristic_and_a_number_at_least_zero() {
    let dir = tempfile::tempdir().unwrap();
    let proper = fixture("expert/proper.toml");
    let proper = proper.to_str().unwrap();
    let base = ["train", "--quiet", "--profile", "paper", "--expert", proper];
    let out = friq(
        dir.path(),
        &[&base[..], &["--heuristic-bias", "10"]].concat(),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--heuristic"));
    let out = friq(
        dir.path(),
        &[&base[..], &["--heuristic", "--heuristic-bias", "-1"]].concat(),
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(
        stderr.trim(),
        "error: --heuristic-bias -1: must be a finite number >= 0"
    );
}

#[test]
fn a_profile_bias_is_checked_at_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(fixture("profiles/paper.toml")).unwrap();
    for (policy, bias, problem) in [
        ("greedy", "5.0", "applies only to `policy = \"heuristic\"`"),
        ("heuristic", "-2.0", "-2: must be a finite number >= 0"),
    ] {
        let edited = text.replacen(
            "policy = \"greedy\"",
            &format!("policy = \"{policy}\"\nheuristic_bias = {bias}"),
            1,
        );
        let line = edited
            .lines()
            .position(|l| l.starts_with("heuristic_bias"))
            .unwrap()
            + 1;
        let profile = dir.path().join("biased.toml");
        std::fs::write(&profile, edited).unwrap();
        let proper = fixture("expert/proper.toml");
        let out = friq(
            dir.path(),
            &[
                "train",
                "--quiet",
                "--config",
                profile.to_str().unwrap(),
                "--expert",
                proper.to_str().unwrap(),
            ],
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.contains(&format!("biased.toml:{line}:"))
                && stderr.contains("learning.heuristic_bias")
                && stderr.contains(problem),
            "{stderr}"
        );
    }
}
