//! Bounds end to end: a profile value past its bound is refused before anything is written, a
//! fixed-point model whose universe the type cannot hold is refused at export, and a model the
//! profile checks would refuse is refused at load.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn friq(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_friq"))
        .args(args)
        .output()
        .expect("friq runs")
}

fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fixtures")
        .join(rel)
}

/// A scratch directory of the test's own, removed when it ends.
fn scratch() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("friq-bounds-cli-")
        .tempdir()
        .unwrap()
}

/// The reference profile with `from` replaced by `to`, written into `dir`.
fn reference_with(dir: &Path, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(fixture("profiles/reference.toml")).unwrap();
    assert!(text.contains(from), "`{from}` is not in reference.toml");
    let path = dir.join("profile.toml");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path
}

/// A rules TSV of the reference profile's four corner rules.
fn corner_rules(dir: &Path) -> PathBuf {
    let mut text = String::from("position\tvelocity\taction\tq\torigin\n");
    for x in ["-1.5", "0.345"] {
        for v in ["-0.07", "0.07"] {
            text.push_str(&format!("{x}\t{v}\t-1.0\t0\tcorner\n"));
        }
    }
    let path = dir.join("rules.tsv");
    std::fs::write(&path, text).unwrap();
    path
}

/// `friq export` of the corner rules with `profile`, in `scalar`.
fn export(dir: &Path, profile: &Path, scalar: &str) -> (Output, PathBuf) {
    let out = dir.join("model.friq");
    let rules = corner_rules(dir);
    let output = friq(&[
        "export",
        rules.to_str().unwrap(),
        "--config",
        profile.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--scalar",
        scalar,
    ]);
    (output, out)
}

fn refused(output: &Output, message: &str) {
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{err}");
    assert!(err.contains(message), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}

#[test]
fn a_shepard_power_past_its_bound_is_refused_before_export() {
    let dir = scratch();
    let profile = reference_with(
        dir.path(),
        "shepard_power = 3",
        "shepard_power = 4294967295",
    );
    let (output, out) = export(dir.path(), &profile, "f64");
    refused(
        &output,
        "`learning.shepard_power`: 4294967295 is outside 0..=64",
    );
    assert!(!out.exists());
    // The same profile with its own power exports.
    let good = reference_with(dir.path(), "shepard_power = 3", "shepard_power = 3");
    let (output, out) = export(dir.path(), &good, "f64");
    assert!(output.status.success(), "{output:?}");
    assert!(out.exists());
}

#[test]
fn a_universe_too_wide_for_fixed_point_is_refused_at_export() {
    let dir = scratch();
    // 40 steps of 1000 make 40000, beyond i16f16's 32768; f32 holds it.
    let profile = reference_with(
        dir.path(),
        "universe_step = 0.005",
        "universe_step = 1000.0",
    );
    let (output, out) = export(dir.path(), &profile, "i16f16");
    refused(
        &output,
        "universe width of dimension 1 (40000.0) cannot be represented in the model's scalar type",
    );
    assert!(!out.exists());
    let (output, _) = export(dir.path(), &profile, "f32");
    assert!(output.status.success(), "{output:?}");
}

#[test]
fn a_model_with_a_power_past_its_bound_is_refused_at_load() {
    let dir = scratch();
    let mut bytes = std::fs::read(fixture("models/reference-f64.friq")).unwrap();
    // Byte 15 is the Shepard power (3), a one-byte varint up to 127; the CRC is resealed.
    assert_eq!(bytes[15], 3);
    bytes[15] = 65;
    let n = bytes.len() - 4;
    let crc = friq_core::model::crc32(&bytes[..n]);
    bytes[n..].copy_from_slice(&crc.to_le_bytes());
    let model = dir.path().join("power.friq");
    std::fs::write(&model, &bytes).unwrap();
    for command in ["inspect", "run"] {
        let args = match command {
            "inspect" => vec!["inspect", model.to_str().unwrap()],
            _ => vec!["run", "--model", model.to_str().unwrap()],
        };
        refused(
            &friq(&args),
            "power.friq: `shepard_power`: 65 is outside 0..=64",
        );
    }
}
