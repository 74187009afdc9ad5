//! Running strategies: one ([`reduce_one`]) or several in parallel ([`reduce_all`], `--strategy
//! all`), and the comparison table of their results (`comparison.md`, `comparison.csv`).

use super::judge::{Criteria, Episodes, ModelJudge, Run};
use super::{Context, Strategy};
use crate::error::HostError;
use crate::train::RuleRow;
use rayon::prelude::*;

/// What a strategy made.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The strategy's name (`constructed` for the input).
    pub name: &'static str,
    /// The reduced rules.
    pub rules: Vec<RuleRow>,
    /// The reduced model file.
    pub bytes: Vec<u8>,
    /// Its greedy runs from the starts, to the plant's step limit.
    pub runs: Vec<Run>,
    /// Candidates evaluated.
    pub evaluations: u32,
    /// CPU seconds of the reduction.
    pub cpu_seconds: f64,
}

/// Runs `strategy` on the model of `episodes`, then `secondary` (if any) on its result with the
/// same judge.
///
/// # Errors
/// As [`ModelJudge::new`] and the strategies' judge.
pub fn reduce_one(
    episodes: &Episodes<'_>,
    criteria: Criteria,
    ctx: &Context,
    strategy: &Strategy,
    secondary: Option<&Strategy>,
) -> Result<Outcome, HostError> {
    // Starts run in parallel would escape the thread's clock.
    let process = cpu_time::ProcessTime::now();
    let thread = cpu_time::ThreadTime::now();
    let mut judge = ModelJudge::new(episodes, criteria)?;
    let mut rules = (strategy.run)(&episodes.model.rules(), ctx, &mut judge)?;
    if let Some(s) = secondary {
        rules = (s.run)(&rules, ctx, &mut judge)?;
    }
    let mut outcome = finish(episodes, strategy.name, rules)?;
    outcome.evaluations = judge.evaluations;
    let cpu = if episodes.parallel {
        process.elapsed()
    } else {
        thread.elapsed()
    };
    outcome.cpu_seconds = cpu.as_secs_f64();
    Ok(outcome)
}

/// The outcome of `rules` as they are: the file and its runs to the step limit.
///
/// # Errors
/// As [`Episodes::bytes`] and [`Episodes::run`].
pub fn finish(
    episodes: &Episodes<'_>,
    name: &'static str,
    rules: Vec<RuleRow>,
) -> Result<Outcome, HostError> {
    let bytes = episodes.bytes(&rules)?;
    let limits = vec![episodes.plant.max_steps; episodes.starts.len()];
    let runs = episodes.run(&bytes, &limits)?;
    Ok(Outcome {
        name,
        rules,
        bytes,
        runs,
        evaluations: 0,
        cpu_seconds: 0.0,
    })
}

/// Runs every strategy of `strategies` on the same model, in parallel; the outcomes are in
/// the strategies' order and, but for the CPU times, the same on any number of threads.
///
/// # Errors
/// The first strategy's error, in order.
pub fn reduce_all(
    episodes: &Episodes<'_>,
    criteria: Criteria,
    ctx: &Context,
    strategies: &[Strategy],
) -> Result<Vec<Outcome>, HostError> {
    strategies
        .par_iter()
        .map(|s| reduce_one(episodes, criteria, ctx, s, None))
        .collect()
}

/// Rules, mean steps, mean reward, successes of the runs.
fn columns(o: &Outcome) -> (usize, f64, f64, usize, usize) {
    let n = o.runs.len().max(1) as f64;
    (
        o.rules.len(),
        o.runs.iter().map(|r| f64::from(r.steps)).sum::<f64>() / n,
        o.runs.iter().map(|r| r.reward).sum::<f64>() / n,
        o.runs.iter().filter(|r| r.success).count(),
        o.runs.len(),
    )
}

/// The comparison as a Markdown table: the constructed base, then one row per outcome.
pub fn comparison_md(constructed: &Outcome, outcomes: &[Outcome]) -> String {
    let mut out = String::from(
        "| strategy | rules | steps | reward | solved | evaluations | CPU s |\n|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for o in std::iter::once(constructed).chain(outcomes) {
        let (rules, steps, reward, ok, n) = columns(o);
        out.push_str(&format!(
            "| {} | {rules} | {steps:.1} | {reward:.2} | {ok}/{n} | {} | {:.3} |\n",
            o.name, o.evaluations, o.cpu_seconds
        ));
    }
    out
}

/// The comparison as CSV, the columns of [`comparison_md`].
pub fn comparison_csv(constructed: &Outcome, outcomes: &[Outcome]) -> String {
    let mut out =
        String::from("strategy,rules,steps,reward,successes,runs,evaluations,cpu_seconds\n");
    for o in std::iter::once(constructed).chain(outcomes) {
        let (rules, steps, reward, ok, n) = columns(o);
        out.push_str(&format!(
            "{},{rules},{steps},{reward},{ok},{n},{},{}\n",
            o.name, o.evaluations, o.cpu_seconds
        ));
    }
    out
}
