//! The paper's stop rule: `stop_episodes` quiet episodes in a row, without FRIRL's repeat.

use friq_host::config::{Profile, StopRule};
use friq_host::train::{train, TrainOptions};

#[test]
fn the_paper_rule_stops_after_k_episodes_in_a_row_without_a_new_rule() {
    let mut profile = Profile::builtin("paper").unwrap();
    profile.run.stop = StopRule::Paper;
    // Every episode is quiet unless it adds a rule: a tolerance no Q update reaches and a
    // reward threshold every episode passes.
    profile.run.stop_q_tolerance = 1e12;
    profile.run.stop_reward_above = -1e12;
    for k in [1u32, 3, 6] {
        profile.run.stop_episodes = k;
        let out = train(&profile, &TrainOptions::default(), &mut |_| {}, None).unwrap();
        let rules: Vec<usize> = out.episodes.iter().map(|e| e.rules).collect();
        // The first episode ending a run of k episodes that each kept the rule count.
        let mut before = 8; // the corner rules
        let mut quiet = 0;
        let expected = rules.iter().position(|&n| {
            quiet = if n == before { quiet + 1 } else { 0 };
            before = n;
            quiet >= k
        });
        assert!(out.outcome.converged, "k = {k}");
        assert_eq!(
            Some(out.outcome.episodes as usize - 1),
            expected,
            "k = {k}: {rules:?}"
        );
    }
}

#[test]
fn stop_episodes_is_checked_at_its_key() {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/profiles/paper.toml"),
    )
    .unwrap()
    .replacen("[run]\n", "[run]\nstop = \"paper\"\nstop_episodes = 0\n", 1);
    let e = Profile::parse(&text, "paper-k0.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("paper-k0.toml:") && e.contains("run.stop_episodes"),
        "{e}"
    );
}
