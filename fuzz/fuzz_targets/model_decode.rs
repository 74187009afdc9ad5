//! Fuzz target `model_decode`: see [`friq_tests::fuzzing::model_decode`] (the seed corpus in
//! `fixtures/fuzz/model_decode/` is replayed through the same function by `tests/tests/fuzz_corpus.rs`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| friq_tests::fuzzing::model_decode(data));
