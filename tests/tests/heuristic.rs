//! The heuristic policy of eq. (9) with the paper's expert rules: which episodes the expert rules
//! decide whole, and the biased heuristic that learning can overcome.

use friq_host::config::Profile;
use friq_host::expert::ExpertFile;
use friq_host::heuristic::obedience;
use friq_host::train::{train, EpisodeRow, RuleRow, TrainOptions};

fn merged(profile: &Profile, case: &str) -> Vec<RuleRow> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fixtures/expert")
        .join(format!("{case}.toml"));
    let file = ExpertFile::load(&path, profile).unwrap();
    file.merged(profile, 0.75).unwrap().0
}

#[test]
fn the_proper_rules_decide_every_step_from_the_reference_start() {
    let profile = Profile::builtin("paper").unwrap();
    let seen = obedience(&profile, &merged(&profile, "proper"), &[-0.5, 0.0]).unwrap();
    assert!(seen.trapped && !seen.success, "{seen:?}");
    assert_eq!(seen.decided, profile.run.max_steps);
    // Table 2's R2–R5: push right at (−0.475 | −0.27, ±0.014), whichever way the car moves.
    let rules: Vec<u16> = seen.by_rule.iter().map(|&(k, _)| k).collect();
    assert_eq!(rules, [1, 2, 3, 4], "{seen:?}");
}

/// Of 101 starts evenly over the study's [−0.6, −0.4] (velocity 0), those whose whole episode
/// the expert rules of `case` decide.
fn trapped_starts(case: &str) -> usize {
    let profile = Profile::builtin("paper").unwrap();
    let rules = merged(&profile, case);
    (0..=100)
        .filter(|k| {
            let start = [-0.6 + 0.2 * f64::from(*k) / 100.0, 0.0];
            obedience(&profile, &rules, &start).unwrap().trapped
        })
        .count()
}

#[test]
fn most_study_starts_are_trapped_by_the_proper_and_fragment_rules() {
    // An independent simulation of the plant and quantizer (docs/reproduction.md) counts 89 of
    // 101 for both, and none for the partially incorrect and random rules.
    assert_eq!(trapped_starts("proper"), 89);
    assert_eq!(trapped_starts("fragment"), 89);
    assert_eq!(trapped_starts("partially_incorrect"), 0);
    assert_eq!(trapped_starts("random"), 0);
}

fn run(profile: &Profile, rules: &[RuleRow]) -> Vec<EpisodeRow> {
    let options = TrainOptions {
        initial: Some(rules.to_vec()),
        ..TrainOptions::default()
    };
    train(profile, &options, &mut |_| {}, None)
        .unwrap()
        .episodes
}

#[test]
fn a_zero_bias_is_the_greedy_policy_and_a_small_one_reaches_the_goal() {
    let greedy = Profile::builtin("paper").unwrap();
    let rules = merged(&greedy, "proper");
    let mut biased = greedy.clone();
    biased.learning.policy = friq_host::config::PolicyKind::Heuristic;
    biased.learning.heuristic_bias = Some(0.0);
    assert_eq!(run(&biased, &rules), run(&greedy, &rules));
    biased.learning.heuristic_bias = Some(10.0);
    let episodes = run(&biased, &rules);
    assert!(episodes.iter().any(|e| e.success), "never reached the goal");
    let mut strict = biased.clone();
    strict.learning.heuristic_bias = None;
    assert!(!run(&strict, &rules).iter().any(|e| e.success));
}
