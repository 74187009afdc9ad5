//! Standard output that cannot be written: a full disk is the one line `error: stdout: …` with
//! status 2, a closed pipe ends the command quietly with status 0, for every command.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn workspace(path: &str) -> String {
    format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"))
}

/// Every command that prints, with the arguments that make it print (and write its files into
/// `dir`).
fn commands(dir: &Path, rules: &Path) -> Vec<Vec<String>> {
    let model = workspace("fixtures/models/reference-f64.friq");
    let file = |name: &str| dir.join(name).display().to_string();
    let strings = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let mut all = vec![
        strings(&["--help"]),
        strings(&["--version"]),
        strings(&["profiles"]),
        strings(&["train"]),
        strings(&["train", "--quiet"]),
        strings(&["bench", "--runs", "1"]),
        strings(&["inspect", &model]),
        strings(&["run", "--model", &model, "--actions"]),
    ];
    all.push(strings(&[
        "train",
        "--quiet",
        "--model-out",
        &file("m.friq"),
    ]));
    let expert = workspace("fixtures/expert/proper.toml");
    all.push(strings(&[
        "train",
        "--quiet",
        "--profile",
        "paper",
        "--expert",
        &expert,
    ]));
    all.push(strings(&[
        "export",
        &rules.display().to_string(),
        "--out",
        &file("e.friq"),
    ]));
    all.push(strings(&["study", "--runs", "1", "--out", &file("study")]));
    all
}

/// A rules TSV to export, from a training run.
fn rules_tsv(dir: &Path) -> PathBuf {
    let rules = dir.join("rules.tsv");
    let out = Command::new(env!("CARGO_BIN_EXE_friq"))
        .args(["train", "--quiet", "--rules-out"])
        .arg(&rules)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    rules
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_on_stdout_is_one_error_line_and_status_2() {
    let scratch = tempfile::tempdir().unwrap();
    let rules = rules_tsv(scratch.path());
    for args in commands(scratch.path(), &rules) {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_friq"))
            .args(&args)
            .stdout(full)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.starts_with("error: stdout: "), "{args:?}: {stderr}");
    }
}

#[test]
fn a_closed_pipe_on_stdout_ends_quietly_with_status_0() {
    let scratch = tempfile::tempdir().unwrap();
    let rules = rules_tsv(scratch.path());
    for args in commands(scratch.path(), &rules) {
        // The reading end is closed before the command starts, so its first write fails.
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let out = Command::new(env!("CARGO_BIN_EXE_friq"))
            .args(&args)
            .stdin(Stdio::null())
            .stdout(writer)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
        assert_eq!(stderr, "", "{args:?}");
    }
}

/// `print!` and `println!` panic when standard output fails; the binary prints through
/// `commands::out` (the `outln!`/`outp!` macros) instead.
#[test]
fn the_binary_has_no_print_macro_that_can_panic() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut dirs = vec![src];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path);
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            for (n, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                for call in ["print!(", "println!(", "eprint!(", "eprintln!("] {
                    let found = code.match_indices(call).any(|(at, _)| {
                        !code[..at].ends_with(|c: char| c.is_alphanumeric() || c == '_')
                    });
                    assert!(!found, "{}:{}: {line}", path.display(), n + 1);
                }
            }
        }
    }
}
