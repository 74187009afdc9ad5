//! `friq run`: one greedy closed-loop episode of a model file (no learning), on the plant, from
//! the start and within the step limit the model records.

use super::ProfileArgs;
use clap::Args;
use friq_host::config::start::{start_problem_of, StartDim};
use friq_host::config::{universe_range, TrigSource};
use friq_host::deploy::{self, LoadedModel};
use friq_host::error::HostError;
use friq_host::input;
use std::path::PathBuf;

/// Arguments of `friq run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// The model file.
    #[arg(value_name = "FILE", required_unless_present = "model_flag")]
    model: Option<PathBuf>,
    /// The model file (the older spelling of the positional argument).
    #[arg(long = "model", value_name = "FILE", conflicts_with = "model")]
    model_flag: Option<PathBuf>,
    /// For a model of format version 1, which records no plant: the plant, start state and step
    /// limit from this profile (default: the reference profile).
    #[command(flatten)]
    profile: ProfileArgs,
    /// Raw start state, comma-separated, one value per state dimension (e.g. `-0.5,0`);
    /// default: the model's.
    #[arg(
        long,
        value_name = "X,...",
        value_delimiter = ',',
        allow_hyphen_values = true,
        num_args = 1
    )]
    pub start: Option<Vec<f64>>,
    /// The plant's `sin`/`cos`: `libm` (what a device runs) or `std` (the platform's).
    #[arg(long, value_enum, default_value_t = TrigSource::Libm)]
    trig: TrigSource,
    /// Print the action sequence and its checksum.
    #[arg(long)]
    actions: bool,
}

/// Why `start` cannot start an episode of `model` (one value per state dimension, finite, inside
/// the recorded plant's limits and inside the universes, as a profile's `run.start`), if it cannot.
pub fn model_start_problem(model: &LoadedModel, start: &[f64]) -> Option<String> {
    let states = usize::from(model.info.states);
    let dims: Vec<StartDim<'_>> = model
        .dims
        .iter()
        .take(states)
        .map(|d| StartDim {
            name: &d.name,
            universe: universe_range(usize::from(d.universe_points), d.universe_step),
        })
        .collect();
    let plant = model.info.recorded.map(|r| r.plant);
    start_problem_of(plant.as_ref(), &dims, start)
}

/// `--start` for `model`, refused as [`model_start_problem`] says.
pub fn model_start(
    model: &LoadedModel,
    file: &str,
    start: Option<&[f64]>,
) -> Result<(), HostError> {
    let Some(start) = start else { return Ok(()) };
    match model_start_problem(model, start) {
        None => Ok(()),
        Some(problem) => {
            let values: Vec<String> = start.iter().map(f64::to_string).collect();
            Err(HostError::Usage(format!(
                "--start {} (model {file}): {problem}",
                values.join(",")
            )))
        }
    }
}

/// The start of `model`'s greedy episode: `--start` checked against the recorded plant, or for
/// a version-1 model the profile's, else the model's (the profile's) default start.
///
/// # Errors
/// [`HostError::Usage`] naming `--start` and what is wrong with it; a profile's load errors.
pub fn one_start(
    model: &LoadedModel,
    file: &str,
    profile: &ProfileArgs,
    start: Option<&[f64]>,
) -> Result<Vec<f64>, HostError> {
    if let Some(r) = model.info.recorded {
        model_start(model, file, start)?;
        return Ok(start.unwrap_or(r.start()).to_vec());
    }
    super::start_state(&profile.load()?, start)
}

/// The greedy episode of `model`: its recorded plant, or for a version-1 model the profile's.
pub fn episode(
    model: &LoadedModel,
    file: &str,
    profile: &ProfileArgs,
    start: Option<&[f64]>,
    trig: TrigSource,
) -> Result<deploy::GreedyRun, HostError> {
    let start = one_start(model, file, profile, start)?;
    if model.info.recorded.is_some() {
        return model.run_recorded(trig, Some(&start));
    }
    let profile = profile.load()?;
    model.run(
        deploy::plant_spec(&profile)?,
        trig,
        &start,
        profile.run.max_steps,
    )
}

/// `friq run`.
pub fn run(args: &RunArgs) -> Result<(), HostError> {
    let path = args
        .model
        .as_ref()
        .or(args.model_flag.as_ref())
        .ok_or_else(|| HostError::Usage("a model file is needed".into()))?;
    let bytes = input::read_bytes(path, input::MODEL)?;
    let model = deploy::load(&bytes, &path.display().to_string())?;
    let file = path.display().to_string();
    let r = episode(
        &model,
        &file,
        &args.profile,
        args.start.as_deref(),
        args.trig,
    )?;
    outln!("steps: {}", r.steps);
    outln!("outcome: {}", r.outcome());
    outln!("total_reward: {:.6}", r.total_reward);
    if args.actions {
        let seq: String = r
            .actions
            .iter()
            .map(|a| char::from(b'0' + (*a as u8 % 10)))
            .collect();
        outln!("actions: {seq}");
        outln!("checksum: {:08x}", deploy::action_checksum(&r.actions));
    }
    Ok(())
}
