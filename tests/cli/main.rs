//! The `friq` binary's end-to-end suites, one test binary with a module per suite. friq-host
//! declares it (`[[test]] cli`), so that it gets the binary as `CARGO_BIN_EXE_friq`.

mod bounds;
mod commands;
mod deploy;
mod errors;
mod eval;
mod gym;
mod heuristic;
mod inputs;
mod instruction_budget;
mod outputs;
mod reduce;
mod stdout;
mod study_dir;
mod study_options;
mod support;
mod usage_distill;

/// The binary's test is declared by path, so a new file here runs only once it is declared
/// above; this test says so instead of letting it sit.
#[test]
fn every_file_of_the_folder_is_a_module_here() {
    let root = include_str!("main.rs");
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/cli");
    for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.expect("directory entry").path();
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        assert!(
            stem == "main" || root.contains(&format!("mod {stem};")),
            "{} is not a module of tests/cli/main.rs",
            path.display()
        );
    }
}
