//! A training run needs little stack in release builds: no capacity-sized value (a rule base's
//! 16384 consequents, a universe's 1024 points) is built on the stack or moved through it. A stack
//! frame that large is probed page by page on every call, so it would cost a page fault per
//! 4 KiB even where almost none of it is used. Each benchmark here trains in full on a thread
//! whose stack is [`SMALL_STACK`], and so is a run from a merged expert rule base; a frame beyond
//! it overflows and aborts this test binary.

use friq_host::config::Profile;
use friq_host::expert::{ExpertFile, DEFAULT_ETA};
use friq_host::train::{train_here, TrainOptions};

/// The stack each run gets: about twice what the three needed when it was set, and less than a
/// host space, so that one built on the stack overflows it.
const SMALL_STACK: usize = 64 << 10;

#[test]
fn every_benchmark_trains_in_a_small_stack() {
    if cfg!(debug_assertions) {
        // Unoptimised builds give every temporary its own stack slot: nothing to check.
        return;
    }
    for name in ["reference", "acrobot", "cartpole"] {
        let profile = Profile::builtin(name).unwrap();
        let outcome = std::thread::Builder::new()
            .stack_size(SMALL_STACK)
            .spawn(move || {
                train_here(&profile, &TrainOptions::default(), &mut |_| {}, None)
                    .map(|o| o.episodes.len())
            })
            .unwrap()
            .join()
            .unwrap();
        let episodes = outcome.unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(episodes > 0, "{name}: no episode");
    }
}

/// The paper's proper expert rule base, parsed, merged and trained from, in the same stack.
#[test]
fn an_expert_merge_and_its_run_fit_in_a_small_stack() {
    if cfg!(debug_assertions) {
        return;
    }
    let profile = Profile::builtin("paper").unwrap();
    let text = friq_tests::read_fixture("expert/proper.toml");
    let outcome = std::thread::Builder::new()
        .stack_size(SMALL_STACK)
        .spawn(move || {
            let expert = ExpertFile::parse(&text, "proper.toml", &profile)?;
            let (initial, _) = expert.merged(&profile, DEFAULT_ETA)?;
            let options = TrainOptions {
                initial: Some(initial),
                ..TrainOptions::default()
            };
            train_here(&profile, &options, &mut |_| {}, None).map(|o| o.episodes.len())
        })
        .unwrap()
        .join()
        .unwrap();
    assert!(outcome.unwrap() > 0);
}
