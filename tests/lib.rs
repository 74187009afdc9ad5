//! Shared helpers of the end-to-end tests.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository's `fixtures/` directory.
pub fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures")
}

/// One line of a reference episode log (`episode steps total_reward rules`).
#[derive(Clone, Debug, PartialEq)]
pub struct RefEpisode {
    /// 1-based episode.
    pub episode: u32,
    /// Steps.
    pub steps: u32,
    /// Total reward as printed (six decimals).
    pub total: f64,
    /// Rules after the episode.
    pub rules: usize,
}

/// Reads `fixtures/reference/<name>`, a per-episode log with a header line.
///
/// # Panics
/// If the file is missing or malformed (tests only).
pub fn reference_episodes(name: &str) -> Vec<RefEpisode> {
    let path = fixtures().join("reference").join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            assert!(f.len() >= 4, "{}: short line {l:?}", path.display());
            RefEpisode {
                episode: f[0].parse().unwrap(),
                steps: f[1].parse().unwrap(),
                total: f[2].parse().unwrap(),
                rules: f[3].parse().unwrap(),
            }
        })
        .collect()
}

/// The `friq` binary of this build, built if needed.
///
/// Cargo only exposes `CARGO_BIN_EXE_friq` to friq-host's own tests, so this locates the target
/// directory from the test executable (`<target>/<profile>/deps/<test>`) and runs
/// `cargo build -p friq-host --bin friq` for the same profile and target directory first: the
/// binary is then never stale, and the build is a no-op when it is current.
///
/// # Panics
/// If the layout is unexpected or the build fails (tests only).
pub fn friq_binary() -> PathBuf {
    let exe = std::env::current_exe().expect("current_exe");
    let deps = exe.parent().expect("test executable has a directory");
    let profile_dir = deps.parent().expect("deps has a parent");
    let target_dir = profile_dir
        .parent()
        .expect("profile directory has a parent");
    let profile = profile_dir
        .file_name()
        .and_then(|n| n.to_str())
        .expect("profile name");
    let mut build = Command::new(env!("CARGO"));
    build
        .args([
            "build",
            "--quiet",
            "-p",
            "friq-host",
            "--bin",
            "friq",
            "--target-dir",
        ])
        .arg(target_dir)
        .current_dir(env!("CARGO_MANIFEST_DIR"));
    match profile {
        "debug" => {}
        "release" => {
            build.arg("--release");
        }
        other => {
            build.args(["--profile", other]);
        }
    }
    let status = build.status().expect("running cargo build");
    assert!(status.success(), "cargo build of the friq binary failed");
    let bin = profile_dir.join(format!("friq{}", std::env::consts::EXE_SUFFIX));
    assert!(bin.is_file(), "{} was not built", bin.display());
    bin
}

/// Parses a C99 hexadecimal float literal such as `-0x1.921fb54442d18p+0` (exactly; normal
/// numbers with up to 13 hex digits after the point).
///
/// # Panics
/// On a malformed literal (tests only).
pub fn hexf(s: &str) -> f64 {
    let (neg, rest) = match s.strip_prefix('-') {
        Some(r) => (true, r),
        None => (false, s),
    };
    let rest = rest.strip_prefix("0x").expect("0x prefix");
    let (mant, exp) = rest.split_once('p').expect("p exponent");
    let (int, frac) = mant.split_once('.').unwrap_or((mant, ""));
    let mut m = u64::from_str_radix(int, 16).expect("hex digits");
    for c in frac.chars() {
        m = m * 16 + u64::from(c.to_digit(16).expect("hex digit"));
    }
    let e: i32 = exp.parse::<i32>().expect("exponent") - 4 * frac.len() as i32;
    // m < 2^53, so both the conversion and the power-of-two scaling are exact.
    let v = (m as f64) * 2f64.powi(e);
    if neg {
        -v
    } else {
        v
    }
}
