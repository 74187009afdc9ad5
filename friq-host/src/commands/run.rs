//! `friq run`: one greedy closed-loop episode of a model file (no learning).

use super::ProfileArgs;
use clap::Args;
use friq_host::deploy;
use friq_host::error::HostError;
use friq_host::input;
use std::path::PathBuf;

/// Arguments of `friq run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// The model file.
    #[arg(long, value_name = "FILE")]
    model: PathBuf,
    /// The plant (and its default start state and step limit) from this profile.
    #[command(flatten)]
    profile: ProfileArgs,
    /// Raw start state, comma-separated (e.g. `-0.5,0`); default: the profile's.
    #[arg(
        long,
        value_name = "P,V",
        value_delimiter = ',',
        allow_hyphen_values = true,
        num_args = 1
    )]
    pub start: Option<Vec<f64>>,
    /// Print the action sequence and its checksum.
    #[arg(long)]
    actions: bool,
}

/// `friq run`.
pub fn run(args: &RunArgs) -> Result<(), HostError> {
    let profile = args.profile.load()?;
    let start = super::start_state(&profile, args.start.as_deref())?;
    let bytes = input::read_bytes(&args.model, input::MODEL)?;
    let model = deploy::load(&bytes, &args.model.display().to_string())?;
    let r = model.run(
        deploy::mountain_car_params(&profile)?,
        profile.trig,
        &start,
        profile.run.max_steps,
    )?;
    outln!("steps: {}", r.steps);
    outln!("outcome: {}", if r.success { "goal" } else { "timeout" });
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
