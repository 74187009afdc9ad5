//! `friq eval`: a model's greedy closed loop from many starts, in parallel over the starts, and
//! what the runs add up to (success rate; mean, median and worst steps and return; each rule's
//! usage).

use crate::config::start::{gym_box_of, state_box_of, StartDim};
use crate::config::{universe_range, Profile, TrigSource};
use crate::deploy::{self, LoadedModel, Usage};
use crate::error::HostError;
use crate::starts::StartSpace;
use friq_core::model::PlantSpec;
use rayon::prelude::*;

/// The plant a model is evaluated on, its step limit and where its starts lie.
#[derive(Clone, Debug)]
pub struct EvalPlant {
    /// The plant and its constants.
    pub plant: PlantSpec,
    /// Its `sin`/`cos`.
    pub trig: TrigSource,
    /// Steps per run.
    pub max_steps: u32,
    /// State names, box, Gymnasium's box and the default start.
    pub space: StartSpace,
}

/// The plant `model` is evaluated on: the one place that says where it comes from. A model of
/// format version 2 records its plant, start and step limit; for a version-1 model they are
/// `profile`'s (as `friq run` takes them), after checking that the model's state names are the
/// profile's.
///
/// # Errors
/// [`HostError::Usage`] for a model whose plant is external (nothing to simulate) or, for a
/// version-1 model, whose state names differ from the profile's; [`HostError::Config`] for a
/// profile without a plant the format holds.
pub fn plant_for(
    model: &LoadedModel,
    profile: &Profile,
    trig: TrigSource,
) -> Result<EvalPlant, HostError> {
    let names = model.names();
    let names = names
        .get(..names.len().saturating_sub(1))
        .unwrap_or_default();
    let Some(r) = model.info.recorded else {
        return profile_plant(names, profile, trig);
    };
    if r.plant == PlantSpec::External {
        return Err(HostError::Usage(
            "the model's plant is external: friq cannot simulate it".into(),
        ));
    }
    let dims: Vec<StartDim<'_>> = model
        .dims
        .iter()
        .zip(names)
        .map(|(d, name)| StartDim {
            name,
            universe: universe_range(usize::from(d.universe_points), d.universe_step),
        })
        .collect();
    let space = StartSpace {
        names: names.to_vec(),
        state_box: state_box_of(Some(&r.plant), &dims),
        gym_box: gym_box_of(Some(&r.plant), dims.len()),
        start: r.start().to_vec(),
    };
    Ok(EvalPlant {
        plant: r.plant,
        trig,
        max_steps: r.max_steps,
        space,
    })
}

/// A version-1 model's plant: `profile`'s, if the state names agree.
fn profile_plant(
    names: &[String],
    profile: &Profile,
    trig: TrigSource,
) -> Result<EvalPlant, HostError> {
    let ours: Vec<String> = profile.state.iter().map(|d| d.name.clone()).collect();
    if names != ours.as_slice() {
        return Err(HostError::Usage(format!(
            "the model's states ({}) are not the profile {}'s ({})",
            names.join(", "),
            profile.origin,
            ours.join(", ")
        )));
    }
    Ok(EvalPlant {
        plant: deploy::plant_spec(profile)?,
        trig,
        max_steps: profile.run.max_steps,
        space: crate::train::plan::start_space(profile, &profile.run.start),
    })
}

/// One run of an evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct EvalRow {
    /// The raw start state.
    pub start: Vec<f64>,
    /// Steps taken.
    pub steps: u32,
    /// Total reward.
    pub total_reward: f64,
    /// Succeeded: reached the goal, or for a plant kept up rather than driven to a goal
    /// (cart-pole) lasted to the step limit without failing.
    pub success: bool,
    /// `goal`, `failure` or `timeout` (the step limit).
    pub outcome: &'static str,
}

/// Runs `model` greedily from every start, in parallel; the rows are in the starts' order and
/// the same on any number of threads.
///
/// # Errors
/// The first failed run's [`HostError::Core`] (e.g. a start outside a universe).
pub fn run_all(
    model: &LoadedModel,
    plant: &EvalPlant,
    starts: &[Vec<f64>],
) -> Result<Vec<EvalRow>, HostError> {
    starts
        .par_iter()
        .map(|start| run_one(model, plant, start, None))
        .collect()
}

/// [`run_all`] with every rule's usage tallied over all the runs, added up in the starts' order
/// (so the sums are the same on any number of threads).
///
/// # Errors
/// As [`run_all`].
pub fn usage_all(
    model: &LoadedModel,
    plant: &EvalPlant,
    starts: &[Vec<f64>],
) -> Result<(Vec<EvalRow>, Usage), HostError> {
    let rules = model.rules().len();
    let runs: Vec<(EvalRow, Usage)> = starts
        .par_iter()
        .map(|start| {
            let mut usage = Usage::new(rules);
            run_one(model, plant, start, Some(&mut usage)).map(|row| (row, usage))
        })
        .collect::<Result<_, _>>()?;
    let mut total = Usage::new(rules);
    let rows = runs
        .into_iter()
        .map(|(row, usage)| {
            total.add(&usage);
            row
        })
        .collect();
    Ok((rows, total))
}

fn run_one(
    model: &LoadedModel,
    plant: &EvalPlant,
    start: &[f64],
    usage: Option<&mut Usage>,
) -> Result<EvalRow, HostError> {
    let r = model.run_tallied(plant.plant, plant.trig, start, plant.max_steps, usage)?;
    let kept_up = matches!(plant.plant, PlantSpec::CartPole(_)) && !r.ended;
    Ok(EvalRow {
        start: start.to_vec(),
        steps: r.steps,
        total_reward: r.total_reward,
        success: r.success || kept_up,
        outcome: r.outcome(),
    })
}

/// Mean, median and worst of one quantity over the runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    /// Mean.
    pub mean: f64,
    /// Median (the mean of the middle two of an even count).
    pub median: f64,
    /// Worst: most steps, least return.
    pub worst: f64,
}

/// What an evaluation adds up to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Runs that reached the goal.
    pub successes: usize,
    /// Runs.
    pub runs: usize,
    /// Steps (a timeout counts the steps it ran).
    pub steps: Spread,
    /// Total reward.
    pub total_reward: Spread,
}

fn spread(mut v: Vec<f64>, worst_is_max: bool) -> Spread {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        return Spread {
            mean: 0.0,
            median: 0.0,
            worst: 0.0,
        };
    }
    let median = if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    };
    Spread {
        mean: v.iter().sum::<f64>() / n as f64,
        median,
        worst: if worst_is_max { v[n - 1] } else { v[0] },
    }
}

/// The summary of `rows`.
///
/// ```
/// use friq_host::eval::{summarize, EvalRow};
/// let row = |steps, success| EvalRow {
///     start: vec![], steps, total_reward: -f64::from(steps), success, outcome: "goal",
/// };
/// let s = summarize(&[row(100, true), row(200, true), row(1000, false)]);
/// assert_eq!((s.successes, s.runs), (2, 3));
/// assert_eq!((s.steps.median, s.steps.worst, s.total_reward.worst), (200.0, 1000.0, -1000.0));
/// ```
pub fn summarize(rows: &[EvalRow]) -> Summary {
    Summary {
        successes: rows.iter().filter(|r| r.success).count(),
        runs: rows.len(),
        steps: spread(rows.iter().map(|r| f64::from(r.steps)).collect(), true),
        total_reward: spread(rows.iter().map(|r| r.total_reward).collect(), false),
    }
}

/// The CSV of an evaluation: the state names, `steps`, `return`, `outcome`; one row per start.
pub fn csv(names: &[String], rows: &[EvalRow]) -> String {
    let mut out = names.join(",");
    out.push_str(",steps,return,outcome\n");
    for r in rows {
        for x in &r.start {
            out.push_str(&format!("{x},"));
        }
        out.push_str(&format!("{},{},{}\n", r.steps, r.total_reward, r.outcome));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_csv_has_a_row_per_start_and_the_median_of_an_even_count_is_the_middle_mean() {
        let rows = vec![
            EvalRow {
                start: vec![-0.5, 0.0],
                steps: 110,
                total_reward: -90.0,
                success: true,
                outcome: "goal",
            },
            EvalRow {
                start: vec![-1.2, 0.01],
                steps: 1000,
                total_reward: -10000.0,
                success: false,
                outcome: "timeout",
            },
        ];
        let text = csv(&["position".into(), "velocity".into()], &rows);
        assert_eq!(
            text,
            "position,velocity,steps,return,outcome\n-0.5,0,110,-90,goal\n-1.2,0.01,1000,-10000,timeout\n"
        );
        assert_eq!(summarize(&rows).steps.median, 555.0);
    }
}
