//! What several suites of this binary share: running `friq` and finding fixtures.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs `friq args` in `dir`.
pub fn friq_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_friq"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("friq runs")
}

/// Runs `friq args`: whether it succeeded, its stdout and its stderr.
pub fn friq_text(args: &[&str]) -> (bool, String, String) {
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

/// `fixtures/REL` of the workspace.
pub fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fixtures")
        .join(rel)
}
