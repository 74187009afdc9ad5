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
    assert!(study::summary_md(&profile, &config, &results, None).contains("NA)"));
}

#[test]
fn statistics() {
    let s = study::stats(&[1.0, 2.0, 3.0, 4.0]).unwrap();
    assert_eq!((s.n, s.mean, s.median), (4, 2.5, 2.5));
    // sd = 1.2909944, t(3) = 3.182: half width 2.054
    assert!((s.ci - 3.182 * 1.290_994_448_735_805_6 / 2.0).abs() < 1e-12);
    assert!(study::stats(&[]).is_none());
    assert!(study::stats(&[5.0]).unwrap().ci.is_nan());
    assert!((study::t975(1000) - 1.962_339).abs() < 1e-4);
}
