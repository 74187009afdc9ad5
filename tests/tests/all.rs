//! friq's cross-crate and end-to-end tests, one test binary with a module per suite: one binary
//! links once, where a binary per file linked the whole workspace once per file. Only
//! `untouched_capacity.rs`, which counts this process's page faults, is a binary of its own
//! (friq-host's).

mod benchmark_profiles;
mod benchmark_universes;
mod benchmarks;
mod deploy;
mod expert;
mod firmware;
mod fuzz_corpus;
mod gym_mountain_car;
mod heuristic;
mod reference;
mod stack_need;
mod stop_rule;
mod study;

/// Cargo's test discovery is off for this crate (`autotests = false`), so a new file in
/// `tests/tests/` runs only once it is declared above (or in friq-host's Cargo.toml); this test
/// says so instead of letting it sit.
#[test]
fn every_file_of_the_folder_is_a_module_here() {
    let dir = friq_tests::workspace().join("tests/tests");
    friq_tests::assert_every_file_declared(
        &dir,
        include_str!("all.rs"),
        &["all", "untouched_capacity"],
    );
}
