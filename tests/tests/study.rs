//! The study: determinism across thread counts, start positions, censoring.

use friq_host::config::Profile;
use friq_host::study::{self, Case, StudyConfig};

#[test]
fn runs_csv_is_identical_for_any_thread_count() {
    let profile = Profile::builtin("paper").unwrap();
    let config = StudyConfig {
        runs: 2,
        seed: 7,
        ..StudyConfig::default()
    };
    let one = study::run_all(&profile, &config, Some(1), &|| {}).unwrap();
    let two = study::run_all(&profile, &config, Some(2), &|| {}).unwrap();
    let three = study::run_all(&profile, &config, Some(3), &|| {}).unwrap();
    let csv = study::runs_csv(&one);
    assert_eq!(csv, study::runs_csv(&two));
    assert_eq!(csv, study::runs_csv(&three));
    // 5 cases + 5 further eta values, 2 runs each, plus the header.
    assert_eq!(csv.lines().count(), 1 + 10 * 2);
    assert!(csv.starts_with(
        "case,eta,run,start_position,episodes_to_first_success,episodes_to_convergence,rules,final_steps\n"
    ));
    assert_eq!(
        study::summary_md(&profile, &config, &one, None),
        study::summary_md(&profile, &config, &two, None)
    );
    // A different seed moves the start positions.
    let other = StudyConfig {
        seed: 8,
        ..config.clone()
    };
    assert_ne!(
        study::jobs(&config)[0].start_position,
        study::jobs(&other)[0].start_position
    );
}

#[test]
fn every_case_of_run_k_starts_at_the_same_position() {
    let config = StudyConfig::default();
    let jobs = study::jobs(&config);
    assert_eq!(jobs.len(), 100);
    for j in &jobs {
        assert_eq!(
            j.start_position,
            study::start_position(config.seed, j.run, config.start_range)
        );
        assert!((-0.6..-0.4).contains(&j.start_position));
        assert_eq!(j.eta.is_none(), j.case == Case::Empty);
    }
    // The proper case at eta 0.75 appears once.
    assert_eq!(
        jobs.iter()
            .filter(|j| j.case == Case::Proper && j.eta == Some(0.75))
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
    let results = study::run_all(&profile, &config, Some(1), &|| {}).unwrap();
    let csv = study::runs_csv(&results);
    let empty = csv.lines().nth(1).unwrap();
    assert!(empty.starts_with("empty,NA,1,"), "{empty}");
    assert!(empty.split(',').nth(5) == Some("NA"), "{empty}");
    // In the summary the censored run is counted, and the median it hides is not reached.
    let summary = study::summary_md(&profile, &config, &results, None);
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
    let config = StudyConfig::default();
    let results = study::run_all(&profile, &config, None, &|| {}).unwrap();
    let summary = study::summary_md(&profile, &config, &results, None);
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
    let run = |convergence: Option<u32>| study::RunResult {
        job: study::jobs(&StudyConfig::default())[0],
        first_success: Some(3),
        convergence,
        rules: 100,
        final_steps: 200,
        episodes: convergence.unwrap_or(999),
        steps: vec![],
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
