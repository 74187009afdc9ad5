//! Puts the target's memory layout on the linker's search path as `memory.x` (memory-m4f.x for
//! the Cortex-M4F, memory-m0.x for the Cortex-M0) and rebuilds when it or a model changes.

use std::env;
use std::fs;
use std::path::PathBuf;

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
    println!("cargo:rerun-if-changed=memory-m4f.x");
    println!("cargo:rerun-if-changed=memory-m0.x");
    println!("cargo:rerun-if-changed=../../fixtures/models");
}
