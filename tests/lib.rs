//! Shared helpers of friq's end-to-end tests: fixture paths, TSV readers, the `friq` binary; and
//! the fuzz targets' entry points ([`fuzzing`]), kept out of the shipped host library.

pub mod fuzzing;

use std::path::PathBuf;

/// The workspace root.
pub fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(PathBuf::from)
        .unwrap_or_default()
}

/// A file under `fixtures/`.
pub fn fixture(relative: &str) -> PathBuf {
    workspace().join("fixtures").join(relative)
}

/// Reads a fixture as text, panicking with the path on failure (tests only).
pub fn read_fixture(relative: &str) -> String {
    let path = fixture(relative);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// One row of a reference episode log.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeLine {
    /// 1-based episode.
    pub episode: u32,
    /// Steps.
    pub steps: u32,
    /// Total reward as printed (six decimals).
    pub total_reward: f64,
    /// Rules after the episode.
    pub rules: usize,
}

/// Parses an episode log (`episode steps total_reward rules …`, header first; extra columns are
/// ignored).
pub fn parse_episodes(text: &str) -> Vec<EpisodeLine> {
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            EpisodeLine {
                episode: f[0].parse().expect("episode"),
                steps: f[1].parse().expect("steps"),
                total_reward: f[2].parse().expect("total_reward"),
                rules: f[3].parse().expect("rules"),
            }
        })
        .collect()
}

/// The `friq` binary of this build (built by `cargo test` because friq-host has an integration
/// test), next to the test executables' `deps/` folder.
pub fn friq_binary() -> PathBuf {
    let exe = std::env::current_exe().expect("current_exe");
    let dir = exe
        .parent()
        .and_then(|d| {
            if d.ends_with("deps") {
                d.parent()
            } else {
                Some(d)
            }
        })
        .expect("target dir");
    let bin = dir.join(format!("friq{}", std::env::consts::EXE_SUFFIX));
    assert!(bin.exists(), "{} not built", bin.display());
    bin
}

/// Parses a C99 hexadecimal float such as `-0x1.3ff23cf0aff6bp+2` or `0x0p+0` exactly.
pub fn hexf(s: &str) -> f64 {
    let s = s.trim();
    let (neg, rest) = match s.strip_prefix('-') {
        Some(r) => (true, r),
        None => (false, s.strip_prefix('+').unwrap_or(s)),
    };
    let rest = rest
        .strip_prefix("0x")
        .unwrap_or_else(|| panic!("not a hex float: {s}"));
    let (mant, exp) = rest.split_once('p').unwrap_or((rest, "0"));
    let (int, frac) = mant.split_once('.').unwrap_or((mant, ""));
    let mut m: u64 = u64::from_str_radix(int, 16).expect("hex integer part");
    for c in frac.chars() {
        m = m * 16 + u64::from(c.to_digit(16).expect("hex digit"));
    }
    let e: i32 = exp.parse::<i32>().expect("exponent") - 4 * frac.len() as i32;
    let v = (m as f64) * 2f64.powi(e);
    if neg {
        -v
    } else {
        v
    }
}

/// The repository's `fixtures/` directory.
pub fn fixtures() -> PathBuf {
    workspace().join("fixtures")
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
    parse_episodes(&read_fixture(&format!("reference/{name}")))
        .into_iter()
        .map(|e| RefEpisode {
            episode: e.episode,
            steps: e.steps,
            total: e.total_reward,
            rules: e.rules,
        })
        .collect()
}

/// Panics unless every `.rs` file in `dir` (except those named in `roots`) is declared as a
/// module (`mod NAME;`) in `root_source`: test folders built as one binary need it.
pub fn assert_every_file_declared(dir: &std::path::Path, root_source: &str, roots: &[&str]) {
    for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.expect("directory entry").path();
        let Some(stem) = path.file_stem().and_then(|s| s.to_str()) else {
            continue;
        };
        if path.extension().is_some_and(|e| e == "rs") && !roots.contains(&stem) {
            assert!(
                root_source.contains(&format!("mod {stem};")),
                "{} is not a module of the test binary (add `mod {stem};` to its root)",
                path.display()
            );
        }
    }
}
