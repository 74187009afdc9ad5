//! Converts the compiled-in profiles (`fixtures/profiles/*.toml`) to JSON once, at build time,
//! and gives a static x86-64 Linux build its linker's function order (`hot-symbols.txt`).
//!
//! A run of a built-in profile then deserializes JSON instead of parsing TOML: the TOML parser
//! took 0.14–0.16 ms of a 3 ms reference run, with its cold code and its allocations, and the
//! JSON decoder takes 0.04–0.07 ms (docs/performance-log.md, item 24). The TOML text stays the
//! source, and stays in the binary to locate keys in error messages; a unit test checks, for
//! every built-in profile, that both give the same `Profile`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn main() {
    builtin_profiles();
    hot_symbols_first();
}

/// The package's directory, as cargo gives it to this run of the script.
///
/// Read at run time, not with `env!`: cargo reuses a compiled build script for a checkout at
/// another path that shares the target directory (its hash does not include the path), and
/// `env!` would have it read the first checkout's files, or fail where that one is gone.
fn manifest_dir() -> PathBuf {
    PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"))
}

/// Writes `builtin_json`, the built-in profiles' JSON forms, to `OUT_DIR`.
fn builtin_profiles() {
    let dir = manifest_dir().join("../fixtures/profiles");
    println!("cargo::rerun-if-changed={}", dir.display());
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|entry| {
            let path = entry.ok()?.path();
            (path.extension()? == "toml").then(|| path.file_stem()?.to_str().map(str::to_owned))?
        })
        .collect();
    names.sort();
    let mut arms = String::new();
    for name in &names {
        let path = dir.join(format!("{name}.toml"));
        let text =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let value: toml::Value =
            toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        if !has_json_form(&value) {
            // Such a profile is parsed from its TOML at run time, as profile files are.
            continue;
        }
        let json =
            serde_json::to_string(&value).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        writeln!(arms, "        {name:?} => Some({json:?}),").unwrap();
    }
    let code = format!(
        "/// The JSON form of the built-in profile `name`, converted from its TOML at build time.\n\
         fn builtin_json(name: &str) -> Option<&'static str> {{\n    match name {{\n{arms}        _ => None,\n    }}\n}}\n"
    );
    let out = Path::new(&std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"))
        .join("builtin_json.rs");
    std::fs::write(&out, code).unwrap_or_else(|e| panic!("{}: {e}", out.display()));
}

/// Has the linker place the functions that runs execute (`hot-symbols.txt`, made by
/// `ci/hot-symbols.sh`) side by side, in the static CLI that `cargo build-static` links.
///
/// A process faults each 64 KiB window of its code in at its first touch, and about 3 MiB of
/// code lie between a run's first and last instruction in the linker's own order: a reference
/// run faulted 31 times on code, and 8–9 with the order (docs/performance-log.md, item 25). Only for
/// a static x86-64 Linux build by Rust's own `rust-lld`, the default linker there since Rust
/// 1.90: GNU ld has no `--symbol-ordering-file`, so an older compiler, a configured linker, or
/// flags that choose one, get the linker's own order. Names the binary lacks are skipped.
fn hot_symbols_first() {
    let var = |name: &str| std::env::var(name).unwrap_or_default();
    let list = manifest_dir().join("hot-symbols.txt");
    println!("cargo::rerun-if-changed={}", list.display());
    println!("cargo::rerun-if-env-changed=RUSTC_LINKER");
    let static_x86_64_linux = var("TARGET") == "x86_64-unknown-linux-gnu"
        && var("CARGO_CFG_TARGET_FEATURE")
            .split(',')
            .any(|f| f == "crt-static");
    // A linker configured for the target (cargo's `RUSTC_LINKER`) or chosen by flags may not be
    // `rust-lld`.
    let own_linker = std::env::var_os("RUSTC_LINKER").is_none()
        && !var("CARGO_ENCODED_RUSTFLAGS").split('\x1f').any(|flag| {
            ["linker", "link-self-contained", "fuse-ld"]
                .iter()
                .any(|f| flag.contains(f))
        });
    if static_x86_64_linux && own_linker && rust_lld_is_default() && list.is_file() {
        // `-Xlinker` rather than `-Wl,`, which would split a path at its commas.
        for arg in [
            format!("--symbol-ordering-file={}", list.display()),
            "--no-warn-symbol-ordering".to_owned(),
        ] {
            println!("cargo::rustc-link-arg-bins=-Xlinker");
            println!("cargo::rustc-link-arg-bins={arg}");
        }
    }
}

/// Whether the compiler is Rust 1.90 or later, whose x86-64 Linux builds link with `rust-lld`.
fn rust_lld_is_default() -> bool {
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let Ok(out) = std::process::Command::new(rustc).arg("-V").output() else {
        return false;
    };
    // "rustc 1.95.0 (59807616e 2026-04-14)"
    let version = String::from_utf8_lossy(&out.stdout);
    let mut parts = version
        .split_whitespace()
        .nth(1)
        .unwrap_or("")
        .split('.')
        .map(|p| p.parse::<u32>().ok());
    matches!((parts.next(), parts.next()), (Some(Some(1)), Some(Some(minor))) if minor >= 90)
}

/// Whether JSON can carry `value` unchanged: it has no NaN or infinity (serde_json writes `null`)
/// and no datetime (a table in JSON).
fn has_json_form(value: &toml::Value) -> bool {
    match value {
        toml::Value::Float(f) => f.is_finite(),
        toml::Value::Datetime(_) => false,
        toml::Value::Array(items) => items.iter().all(has_json_form),
        toml::Value::Table(table) => table.values().all(has_json_form),
        _ => true,
    }
}
