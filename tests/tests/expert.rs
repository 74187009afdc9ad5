//! Expert rule files and the merge (paper §4, Tables 2–9).

use friq_core::rule::Provenance;
use friq_host::config::Profile;
use friq_host::error::HostError;
use friq_host::expert::{ChangeTracker, ExpertFile, ValidationReport};
use friq_host::train::{train, TrainOptions};

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../fixtures/expert");

fn paper() -> Profile {
    Profile::builtin("paper").unwrap()
}

fn load(name: &str) -> ExpertFile {
    ExpertFile::load(
        std::path::Path::new(&format!("{FIXTURES}/{name}.toml")),
        &paper(),
    )
    .unwrap()
}

#[test]
fn initial_rule_counts_of_the_paper() {
    for (name, experts, total) in [
        ("proper", 17, 25),
        ("fragment", 10, 18),
        ("partially_incorrect", 17, 25),
        ("random", 17, 25),
    ] {
        let file = load(name);
        assert_eq!(file.rules.len(), experts, "{name}");
        let (rows, summary) = file.merged(&paper(), 0.75).unwrap();
        assert_eq!(rows.len(), total, "{name}");
        assert_eq!(summary.corners_replaced, 0, "{name}");
        // Table 3's order: the experts first, in file order, then the 8 corners.
        for (k, r) in rows.iter().enumerate().take(experts) {
            assert_eq!(r.provenance, Provenance::Expert(k as u16));
            assert_eq!(r.antecedents[..2], file.rules[k].state[..]);
            assert_eq!(r.antecedents[2], file.rules[k].action);
        }
        assert!(rows[experts..]
            .iter()
            .all(|r| r.provenance == Provenance::Corner && r.q == 0.0));
    }
}

#[test]
fn table_2_and_7_literal_values() {
    let proper = load("proper");
    let r = |f: &ExpertFile, n: usize| {
        (
            f.rules[n - 1].state[0],
            f.rules[n - 1].state[1],
            f.rules[n - 1].action,
        )
    };
    assert_eq!(r(&proper, 1), (-0.5, 0.0, -1.0));
    assert_eq!(r(&proper, 15), (-0.65, 0.042, 0.0));
    assert_eq!(r(&proper, 17), (0.14, -0.014, 0.0));
    let fragment = load("fragment");
    for n in 1..=10 {
        assert_eq!(r(&fragment, n), r(&proper, n));
    }
    let pi = load("partially_incorrect");
    assert_eq!(r(&pi, 1), (-0.5, 0.0, 0.0));
    assert_eq!(r(&pi, 2), r(&proper, 2));
    assert_eq!(r(&pi, 3), (0.475, -0.014, -1.0));
    assert_eq!(r(&pi, 15), (-0.68, 0.042, 0.0));
    assert_eq!(r(&pi, 16), (-1.09, 0.042, 0.0));
    assert_eq!(r(&pi, 17), (0.14, -0.014, 1.0));
    for n in 4..=14 {
        assert_eq!(r(&pi, n), r(&proper, n));
    }
    let random = load("random");
    assert!(random.allow_duplicates);
    assert_eq!(r(&random, 1), r(&random, 9));
    assert_eq!(r(&random, 5), r(&random, 7));
    assert_eq!(r(&random, 15), (0.885, 0.042, 1.0));
}

#[test]
fn q_init_of_table_4_through_the_merge() {
    let file = load("proper");
    for (eta, want) in [
        (1.0, 10000.0),
        (0.75, 7500.0),
        (0.6, 6000.0),
        (0.37, 3700.0),
        (0.075, 750.0),
        (0.00015, 1.5),
    ] {
        let (rows, _) = file.merged(&paper(), eta).unwrap();
        for r in &rows[..17] {
            assert!(((r.q - want) / want).abs() < 1e-9, "eta {eta}: {}", r.q);
        }
    }
}

#[test]
fn gamma_one_needs_an_explicit_q_init() {
    let reference = Profile::builtin("reference").unwrap();
    let text = "[[rule]]\nposition = -0.5\nvelocity = 0.0\naction = 1.0\n";
    let file = ExpertFile::parse(text, "x.toml", &reference).unwrap();
    let e = file.merged(&reference, 0.75).unwrap_err();
    assert!(matches!(e, HostError::Config { line: 1, .. }), "{e:?}");
    assert!(
        e.to_string().contains("x.toml:1:1: rule 1: no `q_init`")
            && e.to_string().contains("gamma = 1.0 >= 1"),
        "{e}"
    );
    let given = ExpertFile::parse(&format!("{text}q_init = 12.5\n"), "x.toml", &reference).unwrap();
    let (rows, _) = given.merged(&reference, 0.75).unwrap();
    assert_eq!(rows[0].q, 12.5);
}

#[test]
fn an_expert_on_a_corner_replaces_it() {
    let text = "[[rule]]\nposition = 0.345\nvelocity = 0.07\naction = 1.0\nq_init = 3.0\n";
    let file = ExpertFile::parse(text, "c.toml", &paper()).unwrap();
    let (rows, summary) = file.merged(&paper(), 0.75).unwrap();
    assert_eq!((summary.corners_kept, summary.corners_replaced), (7, 1));
    assert_eq!(rows.len(), 8);
    assert_eq!(rows[0].provenance, Provenance::Expert(0));
    assert_eq!(
        rows.iter()
            .filter(|r| r.antecedents == [0.345, 0.07, 1.0])
            .count(),
        1
    );
}

fn parse_err(text: &str) -> (usize, usize, String) {
    match ExpertFile::parse(text, "bad.toml", &paper()) {
        Err(HostError::Config {
            file,
            line,
            col,
            message,
        }) => {
            assert_eq!(file, "bad.toml");
            (line, col, message)
        }
        other => panic!("expected a config error, got {other:?}"),
    }
}

#[test]
fn every_parse_error_names_file_line_column_and_field() {
    let ok = "[[rule]]\nposition = -0.5\nvelocity = 0.0\naction = 1.0\n";
    // Unknown field in a rule.
    let (l, c, m) = parse_err(&format!("{ok}speed = 1.0\n"));
    assert_eq!((l, c), (5, 1));
    assert!(
        m.contains("rule 1") && m.contains("unknown field `speed`"),
        "{m}"
    );
    // Unknown top-level field.
    let (l, _, m) = parse_err(&format!("allow_dups = true\n{ok}"));
    assert_eq!(l, 1);
    assert!(m.contains("`allow_dups`"), "{m}");
    // Wrong action value.
    let (l, c, m) = parse_err("[[rule]]\nposition = -0.5\nvelocity = 0.0\naction = 0.5\n");
    assert_eq!((l, c), (4, 10));
    assert!(m.contains("field `action`") && m.contains("0.5"), "{m}");
    // Action of the wrong type.
    let (l, _, m) = parse_err("[[rule]]\nposition = -0.5\nvelocity = 0.0\naction = \"left\"\n");
    assert_eq!(l, 4);
    assert!(m.contains("field `action`") && m.contains("string"), "{m}");
    // NaN and infinity.
    let (l, _, m) = parse_err("[[rule]]\nposition = nan\nvelocity = 0.0\naction = 1.0\n");
    assert_eq!(l, 2);
    assert!(
        m.contains("field `position`") && m.contains("not a finite"),
        "{m}"
    );
    let (l, _, m) = parse_err(&format!("{ok}q_init = -inf\n"));
    assert_eq!(l, 5);
    assert!(
        m.contains("field `q_init`") && m.contains("not a finite"),
        "{m}"
    );
    // Outside the universe (velocity universe is [-0.1, 0.1]).
    let (l, c, m) = parse_err("[[rule]]\nposition = -0.5\nvelocity = 0.2\naction = 1.0\n");
    assert_eq!((l, c), (3, 12));
    assert!(
        m.contains("field `velocity`") && m.contains("outside the universe"),
        "{m}"
    );
    // Missing fields.
    let (l, _, m) = parse_err("[[rule]]\nposition = -0.5\naction = 1.0\n");
    assert_eq!(l, 1);
    assert!(m.contains("missing field `velocity`"), "{m}");
    let (_, _, m) = parse_err("[[rule]]\nposition = -0.5\nvelocity = 0.0\n");
    assert!(m.contains("missing field `action`"), "{m}");
    // Duplicates: -0.475 lies on the universe point of -0.5, in the second rule at line 6.
    let dup = format!("{ok}\n[[rule]]\nposition = -0.475\nvelocity = 0.001\naction = 1.0\n");
    let (l, _, m) = parse_err(&dup);
    assert_eq!(l, 6);
    assert!(
        m.contains("rule 2") && m.contains("rule 1 (line 1)") && m.contains("allow_duplicates"),
        "{m}"
    );
    let kept = ExpertFile::parse(
        &format!("allow_duplicates = true\n{dup}"),
        "ok.toml",
        &paper(),
    )
    .unwrap();
    assert_eq!(kept.merged(&paper(), 0.75).unwrap().0.len(), 10);
    // Same state, different action: not a duplicate.
    let other = format!("{ok}\n[[rule]]\nposition = -0.475\nvelocity = 0.001\naction = -1.0\n");
    assert!(ExpertFile::parse(&other, "ok.toml", &paper()).is_ok());
    // TOML syntax errors keep their position.
    let (l, _, _) = parse_err("[[rule]]\nposition = = 1\n");
    assert_eq!(l, 2);
    // No rules at all.
    let (_, _, m) = parse_err("allow_duplicates = false\n");
    assert!(m.contains("no [[rule]]"), "{m}");
    // allow_duplicates of the wrong type.
    let (l, _, m) = parse_err(&format!("allow_duplicates = 1\n{ok}"));
    assert_eq!(l, 1);
    assert!(m.contains("`allow_duplicates`"), "{m}");
}

#[test]
fn r9_and_r15_share_a_state_point_but_are_different_rules() {
    // The fixture's header claims -0.65 goes to the universe point of -0.68 (and -0.475 to -0.5).
    let proper = load("proper");
    let text = "[[rule]]\nposition = -0.68\nvelocity = 0.042\naction = 0.0\n\n[[rule]]\nposition = -0.65\nvelocity = 0.042\naction = 0.0\n";
    let (_, _, m) = parse_err(text);
    assert!(m.contains("rule 2") && m.contains("rule 1"), "{m}");
    assert_eq!(proper.rules[8].action, -1.0);
    assert_eq!(proper.rules[14].action, 0.0);
}

#[test]
fn validation_report_fetches_the_experts_back() {
    let profile = paper();
    let file = load("proper");
    let (initial, _) = file.merged(&profile, 0.75).unwrap();
    let mut tracker = ChangeTracker::new(&initial);
    let options = TrainOptions {
        initial: Some(initial.clone()),
        ..TrainOptions::default()
    };
    let run = train(
        &profile,
        &options,
        &mut |_| {},
        Some(&mut |s| tracker.step(s)),
    )
    .unwrap();
    let report = ValidationReport::build(&profile, &file, &initial, &run.rules, &tracker).unwrap();
    assert_eq!(report.rows.len(), 17);
    for (k, row) in report.rows.iter().enumerate() {
        assert_eq!(row.initial_q, initial[k].q);
        let fetched = run
            .rules
            .iter()
            .find(|r| r.provenance == Provenance::Expert(k as u16))
            .unwrap();
        assert_eq!(row.final_q, fetched.q);
        // Every proper expert rule sits where the car passes, so learning moved each of them.
        assert!(row.largest_change.abs() > 0.0);
        assert_eq!(row.confirmed, row.greedy_action == row.expert_action);
    }
    let csv = report.csv();
    assert_eq!(csv.lines().count(), 18);
    assert!(csv.starts_with("rule,position,velocity,expert_action,initial_q,final_q,largest_change,greedy_action,confirmed,note\n"));
    let json: serde_json::Value = serde_json::from_str(&report.json()).unwrap();
    assert_eq!(json["total"], 17);
    assert_eq!(
        json["confirmed"].as_u64().unwrap() as usize,
        report.confirmed()
    );
    assert!(report
        .summary()
        .contains(&format!("{} of 17", report.confirmed())));
}

#[test]
fn heuristic_policy_follows_the_expert_at_its_states() {
    use friq_host::config::PolicyKind;
    let mut profile = paper();
    profile.learning.policy = PolicyKind::Heuristic;
    let file = load("proper");
    let (initial, _) = file.merged(&profile, 0.75).unwrap();
    let options = TrainOptions {
        initial: Some(initial.clone()),
        ..TrainOptions::default()
    };
    let mut checked = 0;
    let mut observe = |s: &friq_host::train::StepInfo<'_>| {
        // `next` = (s', a'): where s' lies on an expert state, a' is the first such expert's.
        let first = file
            .rules
            .iter()
            .position(|r| same_point(&r.state, &s.next[..2]));
        if let Some(k) = first {
            assert_eq!(s.next[2], file.rules[k].action, "state {:?}", &s.next[..2]);
            checked += 1;
        }
    };
    train(&profile, &options, &mut |_| {}, Some(&mut observe)).unwrap();
    assert!(checked > 0);
}

/// Same universe point in both state dimensions of the paper profile (0.1 and 0.005 apart).
fn same_point(a: &[f64], b: &[f64]) -> bool {
    let idx = |x: f64, step: f64, lo: f64| {
        let low = ((x - lo) / step).trunc();
        let (p, q) = (lo + low * step, lo + (low + 1.0) * step);
        if (p - x).abs() <= (q - x).abs() {
            low
        } else {
            low + 1.0
        }
    };
    idx(a[0], 0.1, -2.0) == idx(b[0], 0.1, -2.0) && idx(a[1], 0.005, -0.1) == idx(b[1], 0.005, -0.1)
}
