//! Fuzz target `learn`: see [`friq_tests::fuzzing::learn`] (the seed corpus in
//! `fixtures/fuzz/learn/` is replayed through the same function by `tests/tests/fuzz_corpus.rs`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| friq_tests::fuzzing::learn(data));
