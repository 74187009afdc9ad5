//! The CLI error suite: every bad input exits with status 2 and prints exactly one line on
//! stderr, `error: FILE:LINE:COL: what is wrong` for errors in a file, `error: FILE: …` for a file
//! that cannot be read or written, `error: …` for bad arguments; no stderr ever contains
//! `panicked`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn friq() -> Command {
    Command::new(env!("CARGO_BIN_EXE_friq"))
}

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn fixture(rel: &str) -> PathBuf {
    workspace().join("fixtures").join(rel)
}

/// A scratch directory of its own, removed when the test ends.
fn scratch() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("friq-cli-errors-")
        .tempdir()
        .unwrap()
}

/// Writes `text` to `name` in `dir`.
fn file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// The reference profile with `from` replaced by `to` (which must occur).
fn profile_with(dir: &Path, name: &str, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(fixture("profiles/reference.toml")).unwrap();
    assert!(text.contains(from), "`{from}` not in reference.toml");
    file(dir, name, &text.replacen(from, to, 1))
}

/// The paper profile with `from` replaced by `to`.
fn paper_with(dir: &Path, name: &str, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(fixture("profiles/paper.toml")).unwrap();
    assert!(text.contains(from), "`{from}` not in paper.toml");
    file(dir, name, &text.replacen(from, to, 1))
}

/// How the single error line must start.
enum Expect {
    /// `error: FILE:LINE:COL: ` with this line and column, and the message containing the text.
    At(PathBuf, usize, usize, &'static str),
    /// `error: FILE: ` and the text.
    File(PathBuf, &'static str),
    /// `error: ` and the text.
    Plain(&'static str),
}

struct Case {
    name: &'static str,
    args: Vec<String>,
    expect: Expect,
}

fn args(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

fn path_arg(p: &Path) -> String {
    p.display().to_string()
}

fn run(case: &Case, dir: &Path) -> Output {
    friq()
        .args(&case.args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

fn cases(dir: &Path) -> Vec<Case> {
    let missing = dir.join("no-such-profile.toml");
    let malformed = file(
        dir,
        "malformed.toml",
        "name = \"x\"\n[learning\nalpha = 0.5\n",
    );
    let unknown = profile_with(
        dir,
        "unknown.toml",
        "[learning]\n",
        "[learning]\nlearning_rate = 0.5\n",
    );
    let wrong_type = profile_with(
        dir,
        "wrong-type.toml",
        "max_steps = ",
        "max_steps = \"many\" #",
    );
    let out_of_range = profile_with(dir, "alpha.toml", "alpha = ", "alpha = 1.5 #");
    let subnormal_step = profile_with(
        dir,
        "subnormal-step.toml",
        "universe_step = 0.1",
        "universe_step = 5e-324 #",
    );
    let bad_enum = profile_with(
        dir,
        "enum.toml",
        "environment = \"mountain_car\"",
        "environment = \"pendulum\"",
    );
    let dup = file(
        dir,
        "duplicate.toml",
        "[[rule]]\nposition = -0.5\nvelocity = 0.0\naction = -1.0\n\n[[rule]]\nposition = -0.5\nvelocity = 0.0\naction = -1.0\n",
    );
    let expert_malformed = file(dir, "expert-malformed.toml", "[[rule]\nposition = 1\n");
    let expert_unknown = file(
        dir,
        "expert-unknown.toml",
        "[[rule]]\nposition = -0.5\nvelocity = 0.0\naction = -1.0\nspeed = 3\n",
    );
    let expert_action = file(
        dir,
        "expert-action.toml",
        "[[rule]]\nposition = -0.5\nvelocity = 0.0\naction = 0.5\n",
    );
    let expert_range = file(
        dir,
        "expert-range.toml",
        "[[rule]]\nposition = -9.5\nvelocity = 0.0\naction = 1.0\n",
    );
    let expert_missing_field = file(
        dir,
        "expert-missing.toml",
        "[[rule]]\nposition = -0.5\naction = 1.0\n",
    );
    let expert_type = file(
        dir,
        "expert-type.toml",
        "[[rule]]\nposition = \"left\"\nvelocity = 0.0\naction = 1.0\n",
    );
    let expert_empty = file(dir, "expert-empty.toml", "# nothing\n");
    let expert_good = fixture("expert/proper.toml");
    let missing_expert = dir.join("no-such-expert.toml");
    let no_dir = dir.join("no-such-dir").join("out.tsv");
    let study_cartpole = fixture("profiles/cartpole.toml");
    let paper_gamma = paper_with(dir, "paper-gamma.toml", "\ngamma = ", "\ngamma = 1.0 #");
    vec![
        Case {
            name: "missing profile file",
            args: args(&["train", "--config", &path_arg(&missing)]),
            expect: Expect::File(missing.clone(), "No such file"),
        },
        Case {
            name: "malformed TOML",
            args: args(&["train", "--config", &path_arg(&malformed)]),
            expect: Expect::At(malformed.clone(), 2, 10, ""),
        },
        Case {
            name: "unknown key",
            args: args(&["train", "--config", &path_arg(&unknown)]),
            expect: Expect::At(unknown.clone(), 0, 0, "learning_rate"),
        },
        Case {
            name: "wrong type",
            args: args(&["train", "--config", &path_arg(&wrong_type)]),
            expect: Expect::At(wrong_type.clone(), 0, 0, "\"many\""),
        },
        Case {
            name: "out-of-range value",
            args: args(&["train", "--config", &path_arg(&out_of_range)]),
            expect: Expect::At(out_of_range.clone(), 0, 0, "learning.alpha"),
        },
        Case {
            name: "subnormal universe step",
            args: args(&["train", "--config", &path_arg(&subnormal_step)]),
            expect: Expect::At(
                subnormal_step.clone(),
                0,
                0,
                "universe_step`: 5e-324 is subnormal",
            ),
        },
        Case {
            name: "unknown variant",
            args: args(&["train", "--config", &path_arg(&bad_enum)]),
            expect: Expect::At(bad_enum.clone(), 0, 0, "pendulum"),
        },
        Case {
            name: "unknown built-in profile",
            args: args(&["train", "--profile", "nosuch"]),
            expect: Expect::Plain("unknown profile `nosuch`"),
        },
        Case {
            name: "duplicate expert rule without allow_duplicates",
            args: args(&["train", "--profile", "paper", "--expert", &path_arg(&dup)]),
            expect: Expect::At(dup.clone(), 6, 1, "rule 2"),
        },
        Case {
            name: "malformed expert file",
            args: args(&[
                "train",
                "--profile",
                "paper",
                "--expert",
                &path_arg(&expert_malformed),
            ]),
            expect: Expect::At(expert_malformed.clone(), 1, 0, ""),
        },
        Case {
            name: "unknown expert field",
            args: args(&[
                "train",
                "--profile",
                "paper",
                "--expert",
                &path_arg(&expert_unknown),
            ]),
            expect: Expect::At(expert_unknown.clone(), 5, 1, "speed"),
        },
        Case {
            name: "expert action not in the action set",
            args: args(&[
                "train",
                "--profile",
                "paper",
                "--expert",
                &path_arg(&expert_action),
            ]),
            expect: Expect::At(expert_action.clone(), 4, 10, "action"),
        },
        Case {
            name: "expert state outside the universe",
            args: args(&[
                "train",
                "--profile",
                "paper",
                "--expert",
                &path_arg(&expert_range),
            ]),
            expect: Expect::At(expert_range.clone(), 2, 12, "outside the universe"),
        },
        Case {
            name: "expert rule missing a field",
            args: args(&[
                "train",
                "--profile",
                "paper",
                "--expert",
                &path_arg(&expert_missing_field),
            ]),
            expect: Expect::At(expert_missing_field.clone(), 0, 0, "velocity"),
        },
        Case {
            name: "expert field of the wrong type",
            args: args(&[
                "train",
                "--profile",
                "paper",
                "--expert",
                &path_arg(&expert_type),
            ]),
            expect: Expect::At(expert_type.clone(), 2, 12, "position"),
        },
        Case {
            name: "expert file without rules",
            args: args(&[
                "train",
                "--profile",
                "paper",
                "--expert",
                &path_arg(&expert_empty),
            ]),
            expect: Expect::At(expert_empty.clone(), 1, 1, "no [[rule]]"),
        },
        Case {
            name: "missing expert file",
            args: args(&[
                "train",
                "--profile",
                "paper",
                "--expert",
                &path_arg(&missing_expert),
            ]),
            expect: Expect::File(missing_expert.clone(), "No such file"),
        },
        Case {
            name: "expert rules with γ = 1 and no q_init",
            args: args(&[
                "train",
                "--config",
                &path_arg(&paper_gamma),
                "--expert",
                &path_arg(&expert_good),
            ]),
            expect: Expect::At(expert_good.clone(), 0, 0, "gamma"),
        },
        Case {
            name: "negative eta",
            args: args(&[
                "train",
                "--profile",
                "paper",
                "--expert",
                &path_arg(&expert_good),
                "--eta",
                "-1",
            ]),
            expect: Expect::Plain("--eta"),
        },
        Case {
            name: "non-finite eta",
            args: args(&[
                "train",
                "--profile",
                "paper",
                "--expert",
                &path_arg(&expert_good),
                "--eta",
                "NaN",
            ]),
            expect: Expect::Plain("--eta"),
        },
        Case {
            name: "report with an unknown extension",
            args: args(&[
                "train",
                "--profile",
                "paper",
                "--expert",
                &path_arg(&expert_good),
                "--report",
                "report.txt",
            ]),
            expect: Expect::Plain("report.txt"),
        },
        Case {
            name: "unwritable output file",
            args: args(&["train", "--quiet", "--episodes-out", &path_arg(&no_dir)]),
            expect: Expect::File(no_dir.clone(), ""),
        },
        Case {
            name: "train: unknown option",
            args: args(&["train", "--episodes", "3"]),
            expect: Expect::Plain("--episodes"),
        },
        Case {
            name: "train: seed not a number",
            args: args(&["train", "--seed", "x"]),
            expect: Expect::Plain("--seed"),
        },
        Case {
            name: "bench: zero runs",
            args: args(&["bench", "--runs", "0"]),
            expect: Expect::Plain("--runs must be at least 1"),
        },
        Case {
            name: "study: zero runs",
            args: args(&["study", "--runs", "0", "--out", "study-out"]),
            expect: Expect::Plain("--runs"),
        },
        Case {
            name: "study: runs not a number",
            args: args(&["study", "--runs", "ten"]),
            expect: Expect::Plain("--runs"),
        },
        Case {
            name: "study: start range reversed",
            args: args(&[
                "study",
                "--runs",
                "1",
                "--start-min",
                "-0.4",
                "--start-max",
                "-0.6",
                "--out",
                "study-out",
            ]),
            expect: Expect::Plain("--start-min"),
        },
        Case {
            name: "study: non-finite start",
            args: args(&[
                "study",
                "--runs",
                "1",
                "--start-min",
                "nan",
                "--out",
                "study-out",
            ]),
            expect: Expect::Plain("--start-min"),
        },
        Case {
            name: "study: start outside the position universe",
            args: args(&[
                "study",
                "--runs",
                "1",
                "--start-min",
                "-9",
                "--start-max",
                "-8",
                "--out",
                "study-out",
            ]),
            expect: Expect::Plain("--start-min"),
        },
        Case {
            name: "study: zero jobs",
            args: args(&["study", "--runs", "1", "--jobs", "0", "--out", "study-out"]),
            expect: Expect::Plain("--jobs"),
        },
        Case {
            name: "study: missing profile",
            args: args(&[
                "study",
                "--runs",
                "1",
                "--config",
                &path_arg(&missing),
                "--out",
                "study-out",
            ]),
            expect: Expect::File(missing.clone(), "No such file"),
        },
        Case {
            name: "study: not a mountain-car profile",
            args: args(&[
                "study",
                "--runs",
                "1",
                "--config",
                &path_arg(&study_cartpole),
                "--out",
                "study-out",
            ]),
            expect: Expect::At(study_cartpole.clone(), 0, 0, "mountain"),
        },
        Case {
            name: "unknown subcommand",
            args: args(&["fly"]),
            expect: Expect::Plain("fly"),
        },
    ]
}

/// Checks one case; returns what is wrong, if anything.
fn check(case: &Case, out: &Output) -> Option<String> {
    let stderr = String::from_utf8_lossy(&out.stderr);
    let mut problems = Vec::new();
    if stderr.contains("panicked") {
        problems.push("stderr contains `panicked`".to_string());
    }
    if out.status.code() != Some(2) {
        problems.push(format!("exit status {:?}, not 2", out.status.code()));
    }
    let lines: Vec<&str> = stderr.lines().collect();
    if lines.len() != 1 {
        problems.push(format!("{} stderr lines, not 1", lines.len()));
    }
    let line = lines.first().copied().unwrap_or("");
    match &case.expect {
        Expect::At(path, l, c, text) => {
            let prefix = format!("error: {}:", path.display());
            match line.strip_prefix(&prefix) {
                None => problems.push(format!("does not start with `{prefix}`")),
                Some(rest) => {
                    let mut parts = rest.splitn(3, ':');
                    let line_no = parts.next().and_then(|s| s.parse::<usize>().ok());
                    let col_no = parts.next().and_then(|s| s.parse::<usize>().ok());
                    let message = parts.next().unwrap_or("");
                    match (line_no, col_no) {
                        (Some(ln), Some(cn)) if ln >= 1 && cn >= 1 => {
                            if *l != 0 && ln != *l {
                                problems.push(format!("line {ln}, expected {l}"));
                            }
                            if *c != 0 && cn != *c {
                                problems.push(format!("column {cn}, expected {c}"));
                            }
                        }
                        _ => problems.push("no LINE:COL after the file".into()),
                    }
                    if !message.starts_with(' ') || message.trim().is_empty() {
                        problems.push("no message after FILE:LINE:COL:".into());
                    }
                    if !message.contains(text) {
                        problems.push(format!("message does not mention `{text}`"));
                    }
                }
            }
        }
        Expect::File(path, text) => {
            let prefix = format!("error: {}: ", path.display());
            if !line.starts_with(&prefix) {
                problems.push(format!("does not start with `{prefix}`"));
            } else if !line.contains(text) {
                problems.push(format!("does not mention `{text}`"));
            }
        }
        Expect::Plain(text) => {
            if !line.starts_with("error: ") {
                problems.push("does not start with `error: `".into());
            }
            if !line.contains(text) {
                problems.push(format!("does not mention `{text}`"));
            }
        }
    }
    (!problems.is_empty()).then(|| {
        format!(
            "{}: friq {}\n  {}\n  stderr: {stderr:?}",
            case.name,
            case.args.join(" "),
            problems.join("; ")
        )
    })
}

#[test]
fn every_bad_input_exits_2_with_one_error_line_and_never_panics() {
    let dir = scratch();
    let failures: Vec<String> = cases(dir.path())
        .iter()
        .filter_map(|case| check(case, &run(case, dir.path())))
        .collect();
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn a_closed_stdout_pipe_ends_quietly() {
    // `friq train | head -0`: the reader is gone before the first line, so every write to
    // stdout (the progress lines, then the summary) fails with a broken pipe.
    let mut child = friq()
        .args(["train"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.is_empty(), "{stderr}");
    assert_eq!(out.status.code(), Some(0), "{stderr}");
}
