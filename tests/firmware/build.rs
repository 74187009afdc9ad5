//! Puts the target's memory layout on the linker's search path as `memory.x` (memory-m4f.x for
//! the Cortex-M4F, memory-m0.x for the Cortex-M0), names the model of the build's plant and scalar
//! features in `FRIQ_FIRMWARE_MODEL` (for `include_bytes!`) and rebuilds when either changes.

use std::env;
use std::fs;
use std::path::PathBuf;

/// The first of `names` whose feature is on, else `default` (the same precedence as the
/// `cfg`s of `src/scalar.rs` and `src/plant.rs`).
fn feature(names: &[&'static str], default: &'static str) -> &'static str {
    let on = |n: &str| env::var_os(format!("CARGO_FEATURE_{}", n.to_uppercase())).is_some();
    names.iter().copied().find(|n| on(n)).unwrap_or(default)
}

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let target = env::var("TARGET").expect("cargo sets TARGET");
    let layout = match target.as_str() {
        "thumbv7em-none-eabihf" => "memory-m4f.x",
        "thumbv6m-none-eabi" => "memory-m0.x",
        other => panic!("tests/firmware: no memory layout for target {other}"),
    };
    fs::copy(layout, out.join("memory.x")).expect("the memory layout is readable");
    println!("cargo:rustc-link-search={}", out.display());

    let plant = feature(&["cartpole", "acrobot", "tuned"], "reference");
    let scalar = feature(&["f64", "i16f16", "i32f32"], "f32");
    let dir = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let model = dir.join(format!("../../fixtures/models/{plant}-{scalar}.friq"));
    println!("cargo:rustc-env=FRIQ_FIRMWARE_MODEL={}", model.display());
    println!("cargo:rerun-if-changed=memory-m4f.x");
    println!("cargo:rerun-if-changed=memory-m0.x");
    println!("cargo:rerun-if-changed=../../fixtures/models");
}
