//! Cart-pole and acrobot reproduce FRIRL-C's reference runs (docs/reference/
//! frirl-cartpole-acrobot-spec.md, §B.9–B.10 and §C.6–C.7): every episode's steps and rules, the
//! total reward to 1e-6, the stop after the same episode, and the worked examples' exact values.

#![allow(clippy::approx_constant)] // the C source's truncated π/4 and π/2 literals, on purpose

use friq_core::learner::{Large, UpdateKind};
use friq_host::config::Profile;
use friq_host::train::{train, StepInfo, TrainOptions, TrainOutcome};
use friq_tests::{fixtures, friq_binary, reference_episodes};
use std::collections::HashMap;
use std::process::Command;

/// What the tests keep of one step.
#[derive(Clone, Debug)]
struct Step {
    prev: Vec<f64>,
    next: Vec<f64>,
    reward: f64,
    q_now: f64,
    q_next: f64,
    delta_q: f64,
    kind: UpdateKind,
    large: Option<Large>,
    weighted: Vec<usize>,
}

/// Trains a built-in profile, keeping the steps listed in `keep` as (episode, step).
fn run(name: &str, keep: &[(u32, u32)]) -> (TrainOutcome, HashMap<(u32, u32), Step>) {
    let profile = Profile::builtin(name).unwrap();
    let mut kept = HashMap::new();
    let mut observe = |s: &StepInfo<'_>| {
        if keep.contains(&(s.episode, s.step)) {
            kept.insert(
                (s.episode, s.step),
                Step {
                    prev: s.prev.to_vec(),
                    next: s.next.to_vec(),
                    reward: s.reward,
                    q_now: s.update.q_now,
                    q_next: s.update.q_next,
                    delta_q: s.update.delta_q,
                    kind: s.update.kind,
                    large: s.update.large,
                    weighted: s.weighted.to_vec(),
                },
            );
        }
    };
    let outcome = train(
        &profile,
        &TrainOptions::default(),
        &mut |_| {},
        Some(&mut observe),
    )
    .unwrap();
    (outcome, kept)
}

fn assert_matches_reference(outcome: &TrainOutcome, file: &str) {
    let reference = reference_episodes(file);
    assert_eq!(outcome.episodes.len(), reference.len(), "episode count");
    for (got, want) in outcome.episodes.iter().zip(&reference) {
        assert_eq!(got.episode, want.episode);
        assert_eq!(got.steps, want.steps, "steps of episode {}", want.episode);
        assert_eq!(
            got.rules, want.rules,
            "rules after episode {}",
            want.episode
        );
        assert!(
            (got.total_reward - want.total).abs() <= 1e-6,
            "total reward of episode {}: {} against {}",
            want.episode,
            got.total_reward,
            want.total
        );
    }
    let last = outcome.episodes.last().unwrap();
    assert!(
        last.converged,
        "the stop criterion fires after the last episode"
    );
    assert!(outcome.episodes[..outcome.episodes.len() - 1]
        .iter()
        .all(|e| !e.converged));
    assert!(outcome.outcome.converged);
    assert_eq!(outcome.rules.len(), last.rules);
}

#[test]
fn cartpole_reproduces_the_reference_run_and_its_worked_example() {
    let keep = [(1, 1), (1, 2), (1, 3), (1, 32), (2, 1)];
    let (outcome, steps) = run("cartpole", &keep);
    assert_matches_reference(&outcome, "cartpole-reference-episodes.tsv");
    assert_eq!(outcome.outcome.steps, 33_002);
    assert_eq!(outcome.rules.len(), 182);
    assert_eq!(
        outcome.episodes.last().unwrap().total_reward.to_bits(),
        0x40b392933d94354b,
        "the exact total of episode 58 (0x1.392933d94354bp+12)"
    );

    // §B.10 step 1: from the raw default (1, 0, 0, 0) with a = −1.
    let s = &steps[&(1, 1)];
    assert_eq!(s.prev, [1.0, 0.0, 0.0, 0.0, -1.0]);
    assert_eq!(s.reward, 2.073170731707317);
    assert_eq!(s.next, [1.0, -0.0, 0.0, 1.0, -1.0]);
    assert_eq!((s.q_now, s.q_next), (0.0, 0.0));
    assert_eq!(s.delta_q, 0.6219512195121951);
    assert_eq!(s.weighted, [16, 18, 20, 22, 24, 26, 28, 30]);
    // Step 2.
    let s = &steps[&(1, 2)];
    assert_eq!(s.reward, -0.8684116597263536);
    assert_eq!(s.q_now, 0.027972946702195165);
    assert_eq!(s.q_next, 0.027972946702195165);
    assert_eq!(s.delta_q, -0.2605234979179061);
    assert_eq!(s.weighted, [2, 6, 10, 14, 16, 18, 20, 22, 24, 26, 28, 30]);
    // Step 3: ẋ quantizes to −1 and the greedy action becomes −0.9.
    let s = &steps[&(1, 3)];
    assert_eq!(s.reward, -4.0487211043891485);
    assert_eq!(s.next, [1.0, -1.0, 0.0, 1.0, -0.9]);
    assert_eq!(s.q_now, 0.007528460947099607);
    assert_eq!(s.q_next, 0.007529722756262057);
    assert_eq!(s.delta_q, -1.214615952773996);
    // Step 32: the pole falls; the first insertion, at the snapped grid literal 0.2094. The
    // spec's prose lists the action as 0.2, but that is a′ (qa′ has a′ = 0.19999999999999996):
    // its own Q_now ≠ Q_p at the same quantized state shows that the previous action, which the
    // rule is placed at, is 0.
    let s = &steps[&(1, 32)];
    assert_eq!(s.reward, -10119.032830972212);
    assert_eq!(s.prev, [1.0, -1.0, std::f64::consts::PI / 15.0, 1.0, 0.0]);
    assert_eq!(
        s.next,
        [
            1.0,
            -1.0,
            std::f64::consts::PI / 15.0,
            1.0,
            0.19999999999999996
        ]
    );
    assert_eq!(s.q_now, -28.393446195260537);
    assert_eq!(s.q_next, -26.303648666952515);
    assert_eq!(s.delta_q, -3035.0829100331707);
    assert_eq!(s.kind, UpdateKind::Inserted(32));
    assert_eq!(outcome.rules[32].antecedents, [1.0, -1.0, 0.2094, 1.0, 0.0]);
    // Episode 2, step 1: the raw default's θ̇ = 0 snaps to +1 (tie to the upper neighbour).
    let s = &steps[&(2, 1)];
    assert_eq!(s.prev, [1.0, 0.0, 0.0, 0.0, 1.0]);
    assert_eq!(s.delta_q, 2.3762928988861716);
    assert_eq!(s.large, Some(Large::Inserted(33)));
    assert_eq!(outcome.rules[33].antecedents, [1.0, 0.0, 0.0, 1.0, 1.0]);
}

#[test]
fn acrobot_reproduces_the_reference_run_and_its_worked_example() {
    let keep = [(1, 1), (1, 2), (1, 3), (1, 69), (2, 2)];
    let (outcome, steps) = run("acrobot", &keep);
    assert_matches_reference(&outcome, "acrobot-reference-episodes.tsv");
    assert_eq!(outcome.outcome.steps, 21_207);
    assert_eq!(outcome.rules.len(), 367);

    // §C.7 step 1: no weight exceeds 0.05, nothing changes.
    let s = &steps[&(1, 1)];
    assert_eq!(s.prev, [0.0, 0.0, 0.0, 0.0, -1.0]);
    assert_eq!(s.next, [0.0, 0.0, 0.0, 0.0, -1.0]);
    assert_eq!(s.reward, -10.0);
    assert_eq!((s.q_now, s.q_next, s.delta_q), (0.0, 0.0, -5.0));
    assert!(s.weighted.is_empty());
    assert!(matches!(s.kind, UpdateKind::Weighted { updated: 0, .. }));
    // Step 2: θ̇2 quantizes to −π/4′, still nothing above 0.05.
    let s = &steps[&(1, 2)];
    assert_eq!(s.next[3], -0.785398163397448);
    assert_eq!(s.delta_q, -5.0);
    assert!(s.weighted.is_empty());
    // Step 3: the eight corners with θ̇2 = −π/4′ and a = −1.
    let s = &steps[&(1, 3)];
    assert_eq!(s.prev, [0.0, 0.0, 0.0, -0.785398163397448, -1.0]);
    assert_eq!(s.weighted, [0, 4, 8, 12, 16, 20, 24, 28]);
    // Step 69: success and rule 32.
    let s = &steps[&(1, 69)];
    assert_eq!(s.reward, 1000.0);
    assert_eq!(
        s.prev,
        [
            0.0,
            1.570796326794897,
            0.785398163397448,
            -0.785398163397448,
            -1.0
        ]
    );
    assert_eq!(s.q_now, -7.312182201040038);
    assert_eq!(s.q_next, -8.881605754196851);
    assert_eq!(s.delta_q, 499.2152882234216);
    assert_eq!(s.kind, UpdateKind::Inserted(32));
    assert_eq!(outcome.rules[32].antecedents, s.prev);
    // Episode 2, step 2: rule 33 at the origin.
    let s = &steps[&(2, 2)];
    assert_eq!(s.kind, UpdateKind::Inserted(33));
    assert_eq!(outcome.rules[33].antecedents, [0.0, 0.0, 0.0, 0.0, -1.0]);
}

/// `friq train --profile NAME --episodes-out F` writes the reference log byte for byte.
fn binary_reproduces(name: &str) {
    let dir = tempfile::Builder::new()
        .prefix(&format!("friq-benchmarks-{name}-"))
        .tempdir()
        .unwrap();
    let out = dir.path().join("episodes.tsv");
    let status = Command::new(friq_binary())
        .args(["train", "--quiet", "--profile", name, "--episodes-out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success(), "friq train --profile {name} failed");
    let got = std::fs::read_to_string(&out).unwrap();
    let want = std::fs::read_to_string(
        fixtures().join(format!("reference/{name}-reference-episodes.tsv")),
    )
    .unwrap();
    assert_eq!(got, want, "episode log of {name}");
}

#[test]
fn the_binary_reproduces_the_cartpole_log() {
    binary_reproduces("cartpole");
}

#[test]
fn the_binary_reproduces_the_acrobot_log() {
    binary_reproduces("acrobot");
}

#[test]
fn acrobot_with_libm_trig_keeps_the_reference_log() {
    // Spec §F: the pure-Rust libm (a musl port) rounds some sin/cos differently from glibc; the
    // chaotic plant then takes other quantized states for a stretch of episode 29, which changes
    // Q values in the third decimal but no episode's steps, total or rules.
    let mut profile = Profile::builtin("acrobot").unwrap();
    profile.trig = friq_host::config::TrigSource::Libm;
    let outcome = train(&profile, &TrainOptions::default(), &mut |_| {}, None).unwrap();
    assert_matches_reference(&outcome, "acrobot-reference-episodes.tsv");
}
