//! `runs.csv` and `summary.md`: the study's results next to the paper's.

use super::stats::{self, sample, Sample};
use super::survival::{time_to_event, TimeToEvent};
use super::{observations, select, RunResult, Study, CASE_ETA, PAPER_TABLE_4};
use crate::config::Profile;
use crate::train::{train, TrainOptions};
use std::fmt::Write as _;

fn opt(v: Option<u32>) -> String {
    v.map_or_else(|| "NA".into(), |x| x.to_string())
}

/// `runs.csv`: a row per run in job order.
pub fn runs_csv(study: &Study, results: &[RunResult]) -> String {
    let mut out = String::from(
        "case,eta,run,start_position,episodes_to_first_success,episodes_to_convergence,rules,final_steps\n",
    );
    for r in results {
        let _ = writeln!(
            out,
            "{},{},{},{:?},{},{},{},{}",
            study.case_name(&r.job),
            r.job.eta.map_or_else(|| "NA".into(), |e| format!("{e:?}")),
            r.job.run,
            r.job.start_position,
            opt(r.first_success),
            opt(r.convergence),
            r.rules,
            r.final_steps
        );
    }
    out
}

/// One decimal, or `∞` for a statistic that is not reached.
fn num(v: f64) -> String {
    if v.is_infinite() {
        "∞".into()
    } else {
        format!("{v:.1}")
    }
}

/// An interval after a space, `[lo, ∞)` when its upper end is not reached, `(> last, ∞)` when
/// neither is; nothing when there is none (fewer than 2 runs).
fn interval(i: Option<(f64, f64)>, last: u32) -> String {
    match i {
        None => String::new(),
        Some((lo, _)) if lo.is_infinite() => format!(" (> {last}, ∞)"),
        Some((lo, hi)) if hi.is_infinite() => format!(" [{}, ∞)", num(lo)),
        Some((lo, hi)) => format!(" [{}, {}]", num(lo), num(hi)),
    }
}

/// `mean [interval] / median`, or `–` for no values.
fn fmt_sample(s: Option<Sample>) -> String {
    s.map_or_else(
        || "–".into(),
        |s| {
            format!(
                "{}{} / {}",
                num(s.mean),
                // A mean is always reached: `last` is never printed.
                interval(s.interval, 0),
                num(s.median)
            )
        },
    )
}

/// The three cells of an event: Kaplan–Meier median [interval]; censored count; the
/// uncensored runs' mean [interval] / median (their count).
fn fmt_event(t: Option<TimeToEvent>) -> String {
    let Some(t) = t else {
        return "– | – | –".into();
    };
    let median = t.median.map_or_else(|| format!("> {}", t.last), num);
    let uncensored = match t.uncensored {
        Some(u) => format!("{} ({} runs)", fmt_sample(Some(u)), u.n),
        None => "–".into(),
    };
    format!(
        "{median}{} | {} of {} | {uncensored}",
        interval(t.interval, t.last),
        t.censored,
        t.n
    )
}

fn event(runs: &[&RunResult], f: impl Fn(&RunResult) -> Option<u32>) -> Option<TimeToEvent> {
    time_to_event(&observations(runs, f))
}

fn rules(runs: &[&RunResult]) -> Option<Sample> {
    sample(&runs.iter().map(|r| r.rules as f64).collect::<Vec<_>>())
}

/// `summary.md`: our Table 11 and Table 4 next to the paper's.
pub fn summary_md(
    study: &Study,
    profile: &Profile,
    results: &[RunResult],
    wall_seconds: Option<f64>,
) -> String {
    let mut out = String::new();
    header(&mut out, study, profile, wall_seconds);
    if !study.table.is_empty() {
        table_11(&mut out, study, results);
    }
    if let Some(case) = study.sweep {
        table_4(&mut out, study, profile, results, case);
    }
    reference_note(&mut out);
    let _ = writeln!(
        out,
        "\nPlots: `learning_curves.{{svg,png}}` (median steps per episode, interquartile band; a run that stopped keeps its last episode's steps; each panel names its runs censored at the cap, without convergence), `eta_sweep.{{svg,png}}` (the paper's Figure 2: Kaplan–Meier median and quartiles of the episodes to convergence, censored runs included, a bar reaching the top where a quartile is not reached)."
    );
    out
}

/// The study's settings and how to read its tables.
fn header(out: &mut String, study: &Study, profile: &Profile, wall_seconds: Option<f64>) {
    let config = &study.config;
    let _ = writeln!(out, "# friq study: expert heuristic on the mountain car\n");
    let _ = writeln!(
        out,
        "Profile `{}` (γ {}, g_max {}, step reward {}; the paper gives no step reward, −10 is FRIRL's), {} runs per configuration, seed {}, start positions uniform in [{}, {}] with velocity 0 (run k starts at the same position in every configuration).{}\n\nEpisodes to an event (first success; convergence, the stop criterion) are right-censored: a run without the event within the episode cap (`run.max_episodes` = {}; `NA` in `runs.csv`) counts as censored at its last episode, not dropped. Per event, three columns: the Kaplan–Meier median (`> T`: not reached, more than half the runs censored before it) with its 95 % percentile-bootstrap interval over the runs ({} resamples, fixed seed {:#x}; `∞`: not reached in the upper resamples); `censored`: runs without the event; `uncensored`: mean [95 % bootstrap interval] / median of the runs that had it, and their count (biased low when runs are censored; what the paper's means compare with). Rules at the end: mean [95 % bootstrap interval] / median of every run. Bootstrap intervals lie within the range of the data, so never below 1 episode.\n",
        profile.name,
        profile.learning.gamma,
        crate::expert::goal_reward(profile),
        profile.mountain_car.as_ref().map_or(f64::NAN, |m| m.step_reward),
        config.runs,
        config.seed,
        config.start_range.0,
        config.start_range.1,
        wall_seconds.map_or(String::new(), |w| format!(" Wall time {w:.1} s.")),
        profile.run.max_episodes,
        stats::RESAMPLES,
        stats::BOOTSTRAP_SEED
    );
}

/// Table 11: the cases at η 0.75, next to the paper's rows where the case is the paper's.
fn table_11(out: &mut String, study: &Study, results: &[RunResult]) {
    let _ = writeln!(
        out,
        "## Table 11: expert rule-base quality (η = {CASE_ETA})\n"
    );
    let _ = writeln!(
        out,
        "| case | first success: KM median [95 %] | censored | uncensored: mean [95 %] / median | convergence (stop criterion): KM median [95 %] | censored | uncensored: mean [95 %] / median | rules at the end: mean [95 %] / median | paper: convergence stated / row mean | paper: rules stated / row mean |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|");
    for &case in &study.table {
        let runs = select(results, case, study.table_eta(case));
        let fs = event(&runs, |r| r.first_success);
        let cv = event(&runs, |r| r.convergence);
        let Some(c) = study.cases.get(case) else {
            continue;
        };
        let paper = c.builtin.map(|b| b.paper()).map_or_else(
            || "– | –".to_string(),
            |p| {
                let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
                format!(
                    "{:.1} / {:.1} (Table {}) | {:.1} / {:.1}",
                    p.stated_convergence,
                    mean(&p.convergence),
                    p.table,
                    p.stated_rules,
                    mean(&p.rules)
                )
            },
        );
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {paper} |",
            c.name,
            fmt_event(fs),
            fmt_event(cv),
            fmt_sample(rules(&runs)),
        );
    }
    let _ = writeln!(
        out,
        "\nThe paper's stated averages and the means of its own per-run rows disagree for Table 6 (rules 114.3 vs 99.9), Table 8 (11.7 vs 11.6, rules 120.1 vs 130.1) and Table 10 (26.6 vs 26.5).\n"
    );
}

/// Table 4: the sweep's η values with case `case` (the proper rules).
fn table_4(out: &mut String, study: &Study, profile: &Profile, results: &[RunResult], case: usize) {
    let _ = writeln!(out, "## Table 4: η sweep (proper rules)\n");
    let _ = writeln!(
        out,
        "| η | Q_init | first success: KM median [95 %] | censored | uncensored: mean [95 %] / median | convergence: KM median [95 %] | censored | uncensored: mean [95 %] / median | rules: mean [95 %] / median | paper: convergence |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|");
    for &eta in &study.config.etas {
        let runs = select(results, case, Some(eta));
        let fs = event(&runs, |r| r.first_success);
        let cv = event(&runs, |r| r.convergence);
        let paper = PAPER_TABLE_4
            .iter()
            .find(|p| p.0 == eta)
            .map_or_else(|| "–".into(), |p| p.1.to_string());
        let _ = writeln!(
            out,
            "| {eta} | {:.1} | {} | {} | {} | {paper} |",
            friq_core::expert::q_init(&friq_core::expert::QInit {
                eta,
                g_max: crate::expert::goal_reward(profile),
                gamma: profile.learning.gamma,
            })
            .unwrap_or(f64::NAN),
            fmt_event(fs),
            fmt_event(cv),
            fmt_sample(rules(&runs))
        );
    }
}

/// The reference run's episodes, for comparison with the paper's Table 1.
fn reference_note(out: &mut String) {
    if let Ok(reference) = Profile::builtin("reference") {
        if let Ok(run) = train(&reference, &TrainOptions::default(), &mut |_| {}, None) {
            let _ = writeln!(
                out,
                "\nFor comparison, the reference run (profile `reference`: γ 1, goal reward 1000, start −0.5, 8 corner rules) has its first success at episode {} and meets the stop criterion after {} episodes with {} rules; the paper's Table 1 average (28.3 episodes) is close to the stop criterion, not to the first success.",
                opt(run.outcome.first_success),
                if run.outcome.converged { run.outcome.episodes.to_string() } else { "NA".into() },
                run.rules.len()
            );
        }
    }
}
