//! Fuzz target `five_eval`: see [`friq_tests::fuzzing::five_eval`] (the seed corpus in
//! `fixtures/fuzz/five_eval/` is replayed through the same function by `tests/tests/fuzz_corpus.rs`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| friq_tests::fuzzing::five_eval(data));
