//! Converts the compiled-in profiles (`fixtures/profiles/*.toml`) to JSON once, at build time.
//!
//! A run of a built-in profile then deserializes JSON instead of parsing TOML: the TOML parser
//! took 0.14–0.16 ms of a 3 ms reference run, with its cold code and its allocations, and the
//! JSON decoder takes 0.04–0.07 ms (docs/performance.md, item 24). The TOML text stays the
//! source, and stays in the binary to locate keys in error messages; a unit test checks, for
//! every built-in profile, that both give the same `Profile`.

use std::fmt::Write as _;
use std::path::Path;

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/profiles");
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
