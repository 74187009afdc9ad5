//! The study: determinism across thread counts, start positions, censoring, the choice of
//! cases and η values.

use friq_host::config::Profile;
use friq_host::study::{self, Case, Study, StudyConfig};

fn study(profile: &Profile, config: StudyConfig) -> Study {
    Study::new(profile, config).unwrap()
}

#[test]
fn runs_csv_is_identical_for_any_thread_count() {
    let profile = Profile::builtin("paper").unwrap();
    let config = StudyConfig {
        runs: 2,
        seed: 7,
        ..StudyConfig::default()
    };
    let s = study(&profile, config.clone());
    let one = s.run_all(&profile, Some(1), &|| {}).unwrap();
    let two = s.run_all(&profile, Some(2), &|| {}).unwrap();
    let three = s.run_all(&profile, Some(3), &|| {}).unwrap();
    let csv = study::runs_csv(&s, &one);
    assert_eq!(csv, study::runs_csv(&s, &two));
    assert_eq!(csv, study::runs_csv(&s, &three));
    // 5 cases + 5 further eta values, 2 runs each, plus the header.
    assert_eq!(csv.lines().count(), 1 + 10 * 2);
    assert!(csv.starts_with(
        "case,eta,run,start_position,episodes_to_first_success,episodes_to_convergence,rules,final_steps\n"
    ));
    assert_eq!(
        study::summary_md(&s, &profile, &one, None),
        study::summary_md(&s, &profile, &two, None)
    );
    // A different seed moves the start positions.
    let other = StudyConfig {
        seed: 8,
        ..config.clone()
    };
    assert_ne!(
        s.jobs()[0].start_position,
        study(&profile, other).jobs()[0].start_position
    );
}

#[test]
fn every_case_of_run_k_starts_at_the_same_position() {
    let profile = Profile::builtin("paper").unwrap();
    let config = StudyConfig::default();
    let s = study(&profile, config.clone());
    let jobs = s.jobs();
    assert_eq!(jobs.len(), 100);
    let case = |j: &study::Job| s.cases[j.case].builtin;
    for j in &jobs {
        assert_eq!(
            j.start_position,
            study::start_position(config.seed, j.run, config.start_range)
        );
        assert!((-0.6..-0.4).contains(&j.start_position));
        assert_eq!(j.eta.is_none(), case(j) == Some(Case::Empty));
    }
    // The proper case at eta 0.75 appears once.
    assert_eq!(
        jobs.iter()
            .filter(|j| case(j) == Some(Case::Proper) && j.eta == Some(0.75))
            .count(),
        10
    );
}

#[test]
fn censored_runs_write_na() {
    let mut profile = Profile::builtin("paper").unwrap();
    profile.run.max_episodes = 2;
    let config = StudyConfig {
        runs: 1,
        ..StudyConfig::default()
    };
    let s = study(&profile, config);
    let results = s.run_all(&profile, Some(1), &|| {}).unwrap();
    let csv = study::runs_csv(&s, &results);
    let empty = csv.lines().nth(1).unwrap();
    assert!(empty.starts_with("empty,NA,1,"), "{empty}");
    assert!(empty.split(',').nth(5) == Some("NA"), "{empty}");
    // In the summary the censored run is counted, and the median it hides is not reached.
    let summary = study::summary_md(&s, &profile, &results, None);
    let row = summary
        .lines()
        .find(|l| l.starts_with("| empty |"))
        .unwrap();
    let cells: Vec<&str> = row.split(" | ").collect();
    assert_eq!(cells[4], "> 2", "{row}");
    assert_eq!(cells[5], "1 of 1", "{row}");
}

/// Every interval in the tables of `summary_md`: `[lo, hi]`, or `[lo, ∞)` for an upper end not
/// reached.
fn intervals(summary: &str) -> Vec<(f64, f64)> {
    summary
        .lines()
        .filter(|l| l.starts_with('|'))
        .flat_map(|l| l.split('[').skip(1))
        .filter_map(|rest| {
            let end = rest.find([']', ')'])?;
            let (lo, hi) = rest[..end].split_once(", ")?;
            let hi = if hi == "∞" {
                f64::INFINITY
            } else {
                hi.parse().ok()?
            };
            Some((lo.parse().ok()?, hi))
        })
        .collect()
}

#[test]
fn no_interval_of_the_summary_reaches_below_one() {
    // Profile `paper`, seed 1, 10 runs: the empty case's convergence had the Student-t
    // interval [-33.6, 275.8].
    let profile = Profile::builtin("paper").unwrap();
    let s = study(&profile, StudyConfig::default());
    let results = s.run_all(&profile, None, &|| {}).unwrap();
    let summary = study::summary_md(&s, &profile, &results, None);
    let found = intervals(&summary);
    // 11 configurations: two events with two intervals each, and the rules' interval.
    assert_eq!(found.len(), 11 * 5, "{summary}");
    for (lo, hi) in found {
        assert!(1.0 <= lo && lo <= hi, "[{lo}, {hi}] in\n{summary}");
    }
    let empty = summary
        .lines()
        .find(|l| l.starts_with("| empty |"))
        .unwrap();
    // Kaplan–Meier median [interval] | censored | uncensored mean [interval] / median (count).
    assert!(
        empty.contains("| 53.0 [35.0, 79.0] | 0 of 10 | 121.1 [43.0, 260.1] / 53.0 (10 runs) |"),
        "{empty}"
    );
}

#[test]
fn the_sweep_plot_counts_censored_runs() {
    let profile = Profile::builtin("paper").unwrap();
    let job = study(&profile, StudyConfig::default()).jobs()[0];
    let run = |convergence: Option<u32>| study::RunResult {
        job,
        first_success: Some(3),
        convergence,
        rules: 100,
        final_steps: 200,
        episodes: convergence.unwrap_or(999),
        steps: vec![],
        model: None,
    };
    let results = [run(Some(10)), run(Some(20)), run(None), run(None)];
    let runs: Vec<&study::RunResult> = results.iter().collect();
    // Without the censored half, the median would be 15; with it, survival is 3/4 after
    // episode 10 and 1/2 after 20, and a quarter of the runs is never reached.
    assert_eq!(
        friq_host::plots::km_quartiles(&runs, |r| r.convergence),
        (15.0, 20.0, f64::INFINITY)
    );
}

#[test]
fn cases_and_etas_choose_the_jobs() {
    let profile = Profile::builtin("paper").unwrap();
    let config = StudyConfig {
        runs: 3,
        cases: Some(vec!["random".into(), "proper".into()]),
        etas: vec![0.6, 0.75],
        ..StudyConfig::default()
    };
    let s = study(&profile, config);
    let names: Vec<&str> = s.cases.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["random", "proper"]);
    let configs: Vec<(&str, Option<f64>)> = s
        .jobs()
        .iter()
        .filter(|j| j.run == 1)
        .map(|j| (s.case_name(j), j.eta))
        .collect();
    // Table 11's cases in the order given, then the sweep's η not already run (0.75 is).
    assert_eq!(
        configs,
        [
            ("random", Some(0.75)),
            ("proper", Some(0.75)),
            ("proper", Some(0.6))
        ]
    );
    assert_eq!(s.jobs().len(), 9);
}

#[test]
fn a_sweep_without_the_proper_case_in_the_table_still_runs_the_proper_rules() {
    let profile = Profile::builtin("paper").unwrap();
    let config = StudyConfig {
        runs: 1,
        cases: Some(vec!["empty".into()]),
        etas: vec![0.75],
        ..StudyConfig::default()
    };
    let s = study(&profile, config);
    assert_eq!(s.table, [0]);
    let sweep = s.sweep.unwrap();
    assert_eq!(s.cases[sweep].builtin, Some(Case::Proper));
    let jobs = s.jobs();
    assert_eq!(jobs.len(), 2);
    assert_eq!((jobs[1].case, jobs[1].eta), (sweep, Some(0.75)));
}

#[test]
fn an_expert_file_is_a_case_named_after_it_with_its_rules() {
    let profile = Profile::builtin("paper").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("distilled.toml");
    let fixtures = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures");
    std::fs::copy(fixtures.join("expert/fragment.toml"), &path).unwrap();
    let config = StudyConfig {
        runs: 1,
        cases: Some(vec!["fragment".into(), "distilled".into()]),
        etas: vec![],
        experts: vec![path],
        models: true,
        ..StudyConfig::default()
    };
    let s = study(&profile, config);
    assert!(s.sweep.is_none());
    let results = s.run_all(&profile, Some(1), &|| {}).unwrap();
    let csv = study::runs_csv(&s, &results);
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert!(rows[1].starts_with("distilled,0.75,1,"), "{csv}");
    // The same rules as the built-in fragment case give the same run, and its model.
    assert_eq!(rows[0].replacen("fragment", "distilled", 1), rows[1]);
    assert_eq!(results[0].model, results[1].model);
    let model = friq_host::deploy::load(results[1].model.as_deref().unwrap(), "distilled").unwrap();
    assert_eq!(model.info.rules as usize, results[1].rules);
    assert_eq!(
        s.model_name(&results[1].job),
        "distilled-eta-0.75-run-1.friq"
    );
    let summary = study::summary_md(&s, &profile, &results, None);
    assert!(summary.contains("| distilled | "), "{summary}");
    assert!(!summary.contains("Table 4"), "{summary}");
}

#[test]
fn bad_cases_and_etas_are_refused_by_name() {
    let profile = Profile::builtin("paper").unwrap();
    let refused = |config: StudyConfig| Study::new(&profile, config).unwrap_err().to_string();
    let unknown = refused(StudyConfig {
        cases: Some(vec!["proper".into(), "expert".into()]),
        ..StudyConfig::default()
    });
    assert!(
        unknown.contains("unknown case `expert`") && unknown.contains("partially_incorrect"),
        "{unknown}"
    );
    let twice = refused(StudyConfig {
        cases: Some(vec!["proper".into(), "proper".into()]),
        ..StudyConfig::default()
    });
    assert!(twice.contains("`proper` is given twice"), "{twice}");
    let eta = refused(StudyConfig {
        etas: vec![0.5, 1.5],
        ..StudyConfig::default()
    });
    assert!(eta.contains("--eta 1.5"), "{eta}");
    let nothing = refused(StudyConfig {
        cases: Some(vec![]),
        etas: vec![],
        ..StudyConfig::default()
    });
    assert!(nothing.contains("nothing to run"), "{nothing}");
    let dir = tempfile::tempdir().unwrap();
    let clash = dir.path().join("random.toml");
    std::fs::write(&clash, "").unwrap();
    let clash = refused(StudyConfig {
        experts: vec![clash],
        ..StudyConfig::default()
    });
    assert!(
        clash.contains("a built-in case is named `random`"),
        "{clash}"
    );
}
