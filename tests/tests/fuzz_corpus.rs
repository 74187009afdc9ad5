//! Replays the fuzz seed corpus (`fixtures/fuzz/<target>/`) through the fuzz targets' own entry
//! points ([`friq_tests::fuzzing`]) on the stable toolchain: every file must run without a panic
//! (each entry point asserts its invariants). Crash inputs the fuzzer found are kept there as
//! regression inputs.

use friq_tests::fuzzing::TARGETS;

#[test]
fn every_target_has_a_seed_corpus_and_every_seed_replays_cleanly() {
    let root = friq_tests::fixtures().join("fuzz");
    for (name, entry) in TARGETS {
        let dir = root.join(name);
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.expect("directory entry").path())
            .collect();
        files.sort();
        assert!(files.len() >= 3, "{name}: only {} seed files", files.len());
        for file in files {
            let data = std::fs::read(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
            let outcome = std::panic::catch_unwind(|| entry(&data));
            assert!(outcome.is_ok(), "{name}: {} panicked", file.display());
        }
    }
}

#[test]
fn every_fuzz_target_file_has_an_entry_point_and_a_corpus() {
    // ci/fuzz.sh runs every file in fuzz/fuzz_targets/; each must be one of TARGETS.
    let dir = friq_tests::workspace().join("fuzz").join("fuzz_targets");
    for e in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = e.expect("directory entry").path();
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        assert!(
            TARGETS.iter().any(|(n, _)| *n == stem),
            "fuzz target {stem} has no entry in friq_tests::fuzzing::TARGETS"
        );
        let text = std::fs::read_to_string(&path).expect("target source");
        assert!(
            text.contains(&format!("friq_tests::fuzzing::{stem}(")),
            "{}: does not call friq_tests::fuzzing::{stem}",
            path.display()
        );
    }
}
