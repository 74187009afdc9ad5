//! Fuzz target `expert_parse`: see [`friq_tests::fuzzing::expert_parse`] (the seed corpus in
//! `fixtures/fuzz/expert_parse/` is replayed through the same function by `tests/tests/fuzz_corpus.rs`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| friq_tests::fuzzing::expert_parse(data));
