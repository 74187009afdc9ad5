//! `friq inspect --usage` (decisions and FIVE weights per rule), `inspect --rules` (rules as
//! sentences) and `friq distill` (a rule base as expert rules) on the committed models.

use crate::support::{fixture, friq_in, friq_text};

fn model(name: &str) -> String {
    fixture(&format!("models/{name}")).display().to_string()
}

/// The rule rows of `inspect`'s table: the cells of each line after the header row (cells are
/// two or more spaces apart; a label such as `very good` has one inside).
fn table_rows(out: &str) -> Vec<Vec<String>> {
    let mut lines = out.lines().skip_while(|l| !l.starts_with("rules: "));
    lines.next();
    lines
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .map(|l| {
            l.split("  ")
                .map(str::trim)
                .filter(|c| !c.is_empty())
                .map(String::from)
                .collect()
        })
        .collect()
}

#[test]
fn usage_decisions_and_weights_add_up_to_the_episode() {
    let m = model("reference-f64.friq");
    let (ok, out, err) = friq_text(&["inspect", &m, "--usage"]);
    assert!(ok, "{err}");
    let rows = table_rows(&out);
    assert_eq!(rows.len(), 110, "{out}");
    // # position velocity force q label origin used weight share usage
    let used: u64 = rows.iter().map(|r| r[7].parse::<u64>().unwrap()).sum();
    let weight: f64 = rows.iter().map(|r| r[8].parse::<f64>().unwrap()).sum();
    let (_, run, _) = friq_text(&["run", &m]);
    let steps: u64 = run
        .lines()
        .find_map(|l| l.strip_prefix("steps: "))
        .unwrap()
        .parse()
        .unwrap();
    // One deciding rule per step; a weight of 1 per action per step (three actions), shown to
    // three decimals per rule.
    assert_eq!(used, steps);
    assert!(
        (weight - 3.0 * steps as f64).abs() < 110.0 * 0.0005,
        "{weight}"
    );
    for r in &rows {
        let w: f64 = r[8].parse().unwrap();
        assert_eq!(r[10] == "zero", w == 0.0, "{r:?}");
    }
    let last = out.lines().last().unwrap();
    assert!(
        last.starts_with(&format!(
            "usage: one greedy episode, steps: {steps}, outcome: goal"
        )),
        "{last}"
    );
}

#[test]
fn usage_over_a_start_set_counts_every_episode() {
    let m = model("tuned-f32.friq");
    let (ok, out, err) = friq_text(&["inspect", &m, "--usage", "--starts", "grid:3x3"]);
    assert!(ok, "{err}");
    let (_, eval, _) = friq_text(&["eval", &m, "--starts", "grid:3x3"]);
    let mean = eval
        .lines()
        .find_map(|l| l.strip_prefix("steps: mean "))
        .and_then(|l| l.split_whitespace().next())
        .unwrap()
        .to_string();
    let last = out.lines().last().unwrap();
    assert!(
        last.starts_with(&format!(
            "usage: 9 greedy episodes (grid:3x3), successes: 9, mean steps: {mean},"
        )),
        "{last}\n{eval}"
    );
    let shares: f64 = table_rows(&out)
        .iter()
        .map(|r| r[9].trim_end_matches('%').parse::<f64>().unwrap())
        .sum();
    assert!((shares - 100.0).abs() < 171.0 * 0.005, "{shares}");
}

#[test]
fn rules_as_sentences_name_the_table_s_terms() {
    let m = model("reference-f64.friq");
    let (ok, table, err) = friq_text(&["inspect", &m]);
    assert!(ok, "{err}");
    let (ok, sentences, err) = friq_text(&["inspect", &m, "--rules"]);
    assert!(ok, "{err}");
    let lines: Vec<&str> = sentences.lines().filter(|l| l.starts_with("  #")).collect();
    let rows = table_rows(&table);
    assert_eq!(lines.len(), rows.len());
    for (line, row) in lines.iter().zip(&rows) {
        let expected = format!(
            "  #{}: IF position is {} AND velocity is {} AND force is {} THEN Q = {} ({}",
            row[0], row[1], row[2], row[3], row[4], row[5]
        );
        assert!(line.starts_with(&expected), "{line}\n{expected}");
    }
}

#[test]
fn distill_gives_one_expert_rule_per_rule_state_that_training_takes() {
    let dir = tempfile::tempdir().unwrap();
    let out = friq_in(
        dir.path(),
        &[
            "train",
            "--quiet",
            "--rules-out",
            "rules.tsv",
            "--model-out",
            "m.friq",
        ],
    );
    assert!(out.status.success());
    let out = friq_in(dir.path(), &["distill", "m.friq", "--out", "expert.toml"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The rule states in the order they first appear in the rules TSV.
    let tsv = std::fs::read_to_string(dir.path().join("rules.tsv")).unwrap();
    let mut states: Vec<(String, String)> = Vec::new();
    for line in tsv.lines().skip(1) {
        let cells: Vec<&str> = line.split('\t').collect();
        let s = (cells[0].to_string(), cells[1].to_string());
        if !states.contains(&s) {
            states.push(s);
        }
    }
    let toml = std::fs::read_to_string(dir.path().join("expert.toml")).unwrap();
    let written: Vec<(String, String)> = toml
        .split("[[rule]]")
        .skip(1)
        .map(|t| {
            let field = |k: &str| {
                t.lines()
                    .find_map(|l| l.strip_prefix(&format!("{k} = ")))
                    .unwrap()
                    .parse::<f64>()
                    .unwrap()
                    .to_string()
            };
            (field("position"), field("velocity"))
        })
        .collect();
    assert_eq!(written, states);
    let out = friq_in(
        dir.path(),
        &[
            "train",
            "--quiet",
            "--profile",
            "paper",
            "--expert",
            "expert.toml",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(
        report.contains(&format!("of {} expert rules confirmed", states.len())),
        "{report}"
    );
}

#[test]
fn distill_leaves_q_init_to_eta_when_asked() {
    let dir = tempfile::tempdir().unwrap();
    let m = model("reference-f64.friq");
    let with_q = dir.path().join("q.toml");
    let without = dir.path().join("eta.toml");
    for (path, q_init) in [(&with_q, "model"), (&without, "eta")] {
        let (ok, _, err) = friq_text(&[
            "distill",
            &m,
            "--q-init",
            q_init,
            "--out",
            path.to_str().unwrap(),
        ]);
        assert!(ok, "{err}");
    }
    let with_q = std::fs::read_to_string(with_q).unwrap();
    let without = std::fs::read_to_string(without).unwrap();
    let rules = with_q.matches("[[rule]]").count();
    assert_eq!(with_q.matches("\nq_init = ").count(), rules);
    assert_eq!(without.matches("[[rule]]").count(), rules);
    assert!(!without.contains("\nq_init"), "{without}");
    // Otherwise the same rules.
    let strip = |t: &str| -> Vec<String> {
        t.lines()
            .filter(|l| !l.starts_with('#') && !l.starts_with("q_init"))
            .map(String::from)
            .collect()
    };
    assert_eq!(strip(&with_q), strip(&without));
}

#[test]
fn distill_refuses_what_it_cannot_write() {
    let m = model("reference-f64.friq");
    let (ok, _, err) = friq_text(&["distill", &m, "--out", "/nonexistent-dir/x.toml"]);
    assert!(!ok);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("/nonexistent-dir/x.toml"), "{err}");
    let (ok, _, err) = friq_text(&[
        "distill",
        &m,
        "--profile",
        "cartpole",
        "--out",
        "/tmp/x.toml",
    ]);
    assert!(!ok);
    assert!(err.contains("4 state dimensions, the model"), "{err}");
}
