//! The `friq` binary's end-to-end suites, one test binary with a module per suite (declared by
//! friq-host, whose integration tests get the binary as `CARGO_BIN_EXE_friq`).

mod cli;
mod cli_errors;
#[path = "../friq-host/tests/deploy_cli.rs"]
mod deploy_cli;
mod instruction_budget;

/// friq-host's test discovery is off (`autotests = false`), so a new file in `friq-host/tests/`
/// runs only once it is declared above; this test says so instead of letting it sit.
#[test]
fn every_file_of_friq_host_tests_is_a_module_here() {
    let root = include_str!("friq_cli.rs");
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.expect("directory entry").path();
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        assert!(
            root.contains(&format!("mod {stem};")),
            "{} is not a module of tests/friq_cli.rs",
            path.display()
        );
    }
}
