//! Output files are written whole or not at all: a write that fails halfway leaves the previous
//! file as it was, and an output path that is a symbolic link is refused, naming it.

use std::path::Path;
use std::process::{Command, Output};

fn workspace(path: &str) -> String {
    format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"))
}

fn friq(args: &[String]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_friq"))
        .args(args)
        .output()
        .unwrap()
}

/// `friq args…` with the size of the files it may write limited to 512 bytes (`ulimit -f 1`:
/// one block of 512 or 1024 bytes, by the shell), so that writing a larger output fails halfway.
fn friq_with_small_files(args: &[String]) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg("ulimit -f 1 && exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_friq"))
        .args(args)
        .output()
        .unwrap()
}

/// Each output option, as the arguments that write `out` (the output's path); every output is
/// larger than 1024 bytes.
fn writers(dir: &Path, out: &Path) -> Vec<Vec<String>> {
    let out = out.display().to_string();
    let rules = dir.join("rules.tsv").display().to_string();
    let expert = workspace("fixtures/expert/proper.toml");
    let strings = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    vec![
        strings(&["train", "-q", "--rules-out", &out]),
        // Cart-pole's episode log: the mountain car's is under 1024 bytes.
        strings(&[
            "train",
            "-q",
            "--profile",
            "cartpole",
            "--episodes-out",
            &out,
        ]),
        strings(&["train", "-q", "--model-out", &out]),
        strings(&["train", "-q", "--plot", &format!("{out}.png")]),
        strings(&["train", "-q", "--plot", &format!("{out}.svg")]),
        strings(&[
            "train",
            "-q",
            "--profile",
            "paper",
            "--expert",
            &expert,
            "--report",
            &format!("{out}.json"),
        ]),
        strings(&[
            "train",
            "-q",
            "--profile",
            "paper",
            "--expert",
            &expert,
            "--report",
            &format!("{out}.csv"),
        ]),
        strings(&["export", &rules, "--out", &out]),
    ]
}

/// The path `args` write (the last argument).
fn written(args: &[String]) -> &Path {
    Path::new(args.last().map_or("", String::as_str))
}

fn rules_tsv(dir: &Path) {
    let out = friq(&[
        "train".into(),
        "-q".into(),
        "--rules-out".into(),
        dir.join("rules.tsv").display().to_string(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[cfg(unix)]
#[test]
fn a_write_that_fails_halfway_leaves_the_previous_file() {
    let scratch = tempfile::tempdir().unwrap();
    rules_tsv(scratch.path());
    for args in writers(scratch.path(), &scratch.path().join("out")) {
        let path = written(&args);
        let out = friq(&args);
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let good = std::fs::read(path).unwrap();
        assert!(good.len() > 1024, "{args:?}: {} bytes", good.len());
        let out = friq_with_small_files(&args);
        assert!(
            !out.status.success(),
            "{args:?}: the size limit did not stop it"
        );
        assert!(
            std::fs::read(path).unwrap() == good,
            "{args:?}: the previous file was changed"
        );
        std::fs::remove_file(path).unwrap();
    }
}

#[cfg(unix)]
#[test]
fn a_symbolic_link_as_output_is_refused_naming_it() {
    let scratch = tempfile::tempdir().unwrap();
    rules_tsv(scratch.path());
    let real = scratch.path().join("real");
    let link = scratch.path().join("link");
    for args in writers(scratch.path(), &link) {
        let link = written(&args);
        std::fs::write(&real, "precious").unwrap();
        std::os::unix::fs::symlink(&real, link).unwrap();
        let out = friq(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        let line = format!("error: {}: is a symbolic link", link.display());
        assert!(stderr.starts_with(&line), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert_eq!(
            std::fs::read_to_string(&real).unwrap(),
            "precious",
            "{args:?}"
        );
        assert!(link.is_symlink(), "{args:?}");
        std::fs::remove_file(link).unwrap();
    }
    // The study's directory too.
    let dir = scratch.path().join("dir");
    std::fs::create_dir(&dir).unwrap();
    std::os::unix::fs::symlink(&dir, &link).unwrap();
    let out = friq(&[
        "study".into(),
        "--runs".into(),
        "1".into(),
        "--out".into(),
        link.display().to_string(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("is a symbolic link"), "{stderr}");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}
