//! The reference profile against the C program's run (docs/reference/frirl-mountain-car-spec.md):
//! the episode log, the universes and VE values, the worked example of §4.15, every update event
//! of `mountaincar-reference-events.tsv`, and the rule antecedents in order.

use friq_core::learner::{Large, UpdateKind};
use friq_host::config::{PowerKind, Profile, TrigSource};
use friq_host::train::{train, TrainOptions, TrainOutcome};
use friq_tests::{hexf, parse_episodes, read_fixture};

fn reference() -> Profile {
    Profile::builtin("reference").expect("built-in reference profile")
}

fn run(profile: &Profile) -> TrainOutcome {
    train(profile, &TrainOptions::default(), &mut |_| {}, None).expect("reference run")
}

fn assert_log_matches(outcome: &TrainOutcome, what: &str) {
    let expected = parse_episodes(&read_fixture(
        "reference/mountaincar-reference-episodes.tsv",
    ));
    assert_eq!(
        outcome.episodes.len(),
        expected.len(),
        "{what}: episode count"
    );
    for (ours, theirs) in outcome.episodes.iter().zip(&expected) {
        assert_eq!(ours.episode, theirs.episode, "{what}");
        assert_eq!(
            ours.steps, theirs.steps,
            "{what}: steps of episode {}",
            theirs.episode
        );
        assert_eq!(
            ours.total_reward, theirs.total_reward,
            "{what}: reward of episode {}",
            theirs.episode
        );
        assert_eq!(
            ours.rules, theirs.rules,
            "{what}: rules after episode {}",
            theirs.episode
        );
    }
    assert!(
        outcome.outcome.converged,
        "{what}: the stop criterion must fire"
    );
    assert_eq!(outcome.outcome.steps, 15_548, "{what}: total steps");
    assert_eq!(outcome.rules.len(), 110, "{what}: final rules");
}

#[test]
fn episode_log_is_the_reference_with_every_trig_and_power() {
    for trig in [TrigSource::Std, TrigSource::Libm] {
        for power in [PowerKind::Multiplied, PowerKind::Exact] {
            let mut p = reference();
            p.trig = trig;
            p.learning.power = power;
            assert_log_matches(&run(&p), &format!("trig {trig:?}, power {power:?}"));
        }
    }
}

/// The reference's antecedents in rule order: the 8 corners of the universes dump, then every
/// inserted rule of the event log.
fn reference_antecedents() -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    for line in read_fixture("reference/mountaincar-reference-universes.txt").lines() {
        if let Some(rest) = line.strip_prefix("# initial rule ") {
            let ant = rest
                .split("ant=")
                .nth(1)
                .unwrap()
                .split(' ')
                .next()
                .unwrap();
            let v: Vec<f64> = ant.split(',').map(hexf).collect();
            out.push([v[0], v[1], v[2]]);
        }
    }
    assert_eq!(out.len(), 8);
    for line in read_fixture("reference/mountaincar-reference-events.tsv").lines() {
        if line.starts_with('#') {
            continue;
        }
        for token in line.split('\t').nth(6).unwrap().split(' ') {
            if let Some(ins) = token.strip_prefix('I') {
                let (_, values) = ins.split_once('=').unwrap();
                let v: Vec<f64> = values.split(',').map(|x| x.parse().unwrap()).collect();
                out.push([v[0], v[1], v[2]]);
            }
        }
    }
    out
}

#[test]
fn rule_antecedents_are_the_reference_in_order_and_q_agrees_across_powers() {
    let expected = reference_antecedents();
    let mut exact_profile = reference();
    exact_profile.learning.power = PowerKind::Exact;
    let plain = run(&reference());
    let exact = run(&exact_profile);
    assert_eq!(plain.rules.len(), expected.len());
    let mut worst: f64 = 0.0;
    for (i, ((p, e), want)) in plain
        .rules
        .iter()
        .zip(&exact.rules)
        .zip(&expected)
        .enumerate()
    {
        assert_eq!(p.antecedents, want.to_vec(), "antecedents of rule {i}");
        assert_eq!(
            e.antecedents,
            want.to_vec(),
            "antecedents of rule {i} (exact power)"
        );
        let rel = (p.q - e.q).abs() / e.q.abs().max(f64::MIN_POSITIVE);
        worst = worst.max(rel);
    }
    // The spec measured at most 3.4e-13 between the plain and the x87 cube.
    assert!(
        worst <= 1e-9,
        "plain vs exact cube: worst relative Q difference {worst:e}"
    );
}

#[test]
fn universes_and_vague_environments_are_bit_exact() {
    let p = reference();
    let space = friq_host::setup::space::<3>(&p).unwrap();
    let mut seen = 0;
    for line in read_fixture("reference/mountaincar-reference-universes.txt").lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        if line.starts_with("# action ") {
            let a: usize = f[2].parse().unwrap();
            let value = hexf(f[3].trim_start_matches("value="));
            let ve = hexf(f[4].trim_start_matches("ve="));
            assert_eq!(space.actions()[a], value);
            assert_eq!(space.action_ves()[a], ve, "VE of action {a}");
            continue;
        }
        if line.starts_with('#') || f.len() < 4 {
            continue;
        }
        let (dim, j): (usize, usize) = (f[0].parse().unwrap(), f[1].parse().unwrap());
        let u = hexf(f[2].trim_start_matches("u="));
        let ve = hexf(f[3].trim_start_matches("ve="));
        let universe = space.universe(dim).unwrap();
        assert_eq!(universe.points()[j], u, "u[{dim}][{j}]");
        assert_eq!(universe.ve()[j], ve, "VE[{dim}][{j}]");
        seen += 1;
    }
    assert_eq!(seen, 3 * 41);
    // Spec §4.4: the indices of the grids, the actions and the default state.
    let idx = |k: usize, x: f64| space.universe(k).unwrap().index(x, k as u8).unwrap();
    let pos: Vec<u16> = p.grid(0).iter().map(|&x| idx(0, x)).collect();
    assert_eq!(pos, [5, 7, 9, 11, 13, 15, 17, 19, 21, 23]);
    let vel: Vec<u16> = p.grid(1).iter().map(|&x| idx(1, x)).collect();
    assert_eq!(vel, [6, 12, 17, 23, 28, 34]);
    assert_eq!(space.action_indices(), &[10, 20, 30]);
    assert_eq!((idx(0, -0.5), idx(1, 0.0)), (15, 20));
}

struct Step {
    q_now: f64,
    q_next: f64,
    delta_q: f64,
    kind: UpdateKind,
    large: Option<Large>,
}

fn first_steps(profile: &Profile, n: u32) -> Vec<Step> {
    let mut out = Vec::new();
    let mut p = profile.clone();
    p.run.max_episodes = 1;
    let mut obs = |s: &friq_host::train::StepInfo<'_>| {
        if s.episode == 1 && s.step <= n {
            out.push(Step {
                q_now: s.update.q_now,
                q_next: s.update.q_next,
                delta_q: s.update.delta_q,
                kind: s.update.kind,
                large: s.update.large,
            });
        }
    };
    train(&p, &TrainOptions::default(), &mut |_| {}, Some(&mut obs)).unwrap();
    out
}

#[test]
fn worked_example_of_section_4_15() {
    let mut exact = reference();
    exact.learning.power = PowerKind::Exact;
    for (profile, bit_exact) in [(exact, true), (reference(), false)] {
        let steps = first_steps(&profile, 3);
        // Step 1: Q_now = Q_p = 0, ΔQ = −5, rule 8 appended.
        assert_eq!(
            (steps[0].q_now, steps[0].q_next, steps[0].delta_q),
            (0.0, 0.0, -5.0)
        );
        assert_eq!(steps[0].kind, UpdateKind::Inserted(8));
        // Step 2: the hex values of the spec (x87 cube); a weighted update changing nothing.
        let want = [
            (steps[1].q_now, hexf("-0x1.3ff23cf0aff6bp+2")),
            (steps[1].q_next, hexf("-0x1.9324c8580720ap-4")),
            (steps[1].delta_q, hexf("-0x1.465a5630b025dp+1")),
        ];
        for (got, want) in want {
            if bit_exact {
                assert_eq!(got, want, "exact power: {got:e} vs {want:e}");
            } else {
                assert!(((got - want) / want).abs() <= 1e-12, "{got:e} vs {want:e}");
            }
        }
        assert_eq!(
            steps[1].kind,
            UpdateKind::Weighted {
                limit: 8,
                updated: 0
            }
        );
        assert_eq!(steps[1].large, None);
        // Step 3 inserts rule 9.
        assert_eq!(steps[2].kind, UpdateKind::Inserted(9));
    }
}

fn fmt_vec(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:?}"))
        .collect::<Vec<_>>()
        .join(",")
}

#[test]
fn every_update_event_matches_the_reference_trace() {
    let trace = read_fixture("reference/mountaincar-reference-events.tsv");
    let expected: Vec<&str> = trace.lines().filter(|l| !l.starts_with('#')).collect();
    let mut ours: Vec<String> = Vec::new();
    let mut obs = |s: &friq_host::train::StepInfo<'_>| {
        let mut tokens = Vec::new();
        match s.update.large {
            Some(Large::Inserted(k)) => {
                // The event log prints the inserted rule's antecedents: the snapped `prev`.
                tokens.push(format!("I{k}=INSERTED"));
            }
            Some(Large::Found(k)) => tokens.push(format!("F{k}")),
            Some(Large::CapacityExceeded) => tokens.push("CAPACITY".into()),
            None => {}
        }
        match s.update.kind {
            UpdateKind::Inserted(_) => {}
            UpdateKind::Exact(k) => tokens.push(format!("E{k}")),
            UpdateKind::SkippedNewest(k) => tokens.push(format!("S{k}")),
            UpdateKind::Weighted { limit, .. } => tokens.push(format!(
                "W{limit}:{}",
                s.weighted
                    .iter()
                    .map(|r| r.to_string())
                    .collect::<Vec<_>>()
                    .join(",")
            )),
        }
        ours.push(format!(
            "{}\t{}\t{}\t{}\t{}\t{}\t{}",
            s.episode,
            s.step,
            fmt_vec(s.prev),
            fmt_vec(s.next),
            s.reward,
            s.rules_before,
            tokens.join(" ")
        ));
    };
    let outcome = train(
        &reference(),
        &TrainOptions::default(),
        &mut |_| {},
        Some(&mut obs),
    )
    .unwrap();
    // Fill in the inserted antecedents from the final rule base (rules are only appended).
    let ours: Vec<String> = ours
        .into_iter()
        .map(|line| {
            if let Some(pos) = line.find("=INSERTED") {
                let start = line[..pos].rfind('I').unwrap();
                let k: usize = line[start + 1..pos].parse().unwrap();
                let ant = fmt_vec(&outcome.rules[k].antecedents);
                format!(
                    "{}={}{}",
                    &line[..pos],
                    ant,
                    &line[pos + "=INSERTED".len()..]
                )
            } else {
                line
            }
        })
        .collect();
    for (i, (o, e)) in ours.iter().zip(&expected).enumerate() {
        assert_eq!(
            o,
            e,
            "first departure from the reference trace at line {} (step record {i})",
            i + 1
        );
    }
    assert_eq!(ours.len(), expected.len(), "number of updates");
}

#[test]
fn the_scan_everything_baseline_reproduces_the_reference_too() {
    let expected = parse_episodes(&read_fixture(
        "reference/mountaincar-reference-episodes.tsv",
    ));
    let (log, work) = friq_host::bench::baseline(&reference()).unwrap();
    let expected: Vec<(u32, f64, usize)> = expected
        .iter()
        .map(|e| (e.steps, e.total_reward, e.rules))
        .collect();
    assert_eq!(log, expected);
    assert_eq!(work.steps, 15_548);
}
