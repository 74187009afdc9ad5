//! `friq distill`: a model's rule base as expert production rules (an expert TOML file).

use super::ProfileArgs;
use clap::Args;
use friq_host::distill;
use friq_host::error::HostError;
use friq_host::escape::escape;
use friq_host::{deploy, input};
use std::path::PathBuf;

/// Arguments of `friq distill`.
#[derive(Args, Debug)]
pub struct DistillArgs {
    /// The model file.
    #[arg(value_name = "FILE")]
    model: PathBuf,
    /// Name the states after this profile's instead of the model's.
    #[command(flatten)]
    profile: ProfileArgs,
    /// The expert file to write (TOML).
    #[arg(long, short, value_name = "FILE")]
    out: PathBuf,
    /// Each rule's `q_init`: `model` (its Q value in the model) or `eta` (none written, so a
    /// run starts it at `Q_init = η · g_max / (1 − γ)` of its own profile, as the paper's expert
    /// rules).
    #[arg(long, value_enum, default_value_t = QInit::Model)]
    q_init: QInit,
}

/// Where a distilled rule's initial Q value comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum QInit {
    /// The model's Q value at the rule's state and action.
    Model,
    /// The run's `η · g_max / (1 − γ)`.
    Eta,
}

/// `friq distill`.
pub fn run(args: &DistillArgs) -> Result<(), HostError> {
    friq_host::output::check(&args.out)?;
    let file = args.model.display().to_string();
    let bytes = input::read_bytes(&args.model, input::MODEL)?;
    let model = deploy::load(&bytes, &file)?;
    let names = state_names(args, &model, &file)?;
    let distilled = distill::distill(&model, &bytes, &file)?;
    let text = distill::expert_toml(
        &model,
        &names,
        &distilled,
        (&file, args.q_init == QInit::Model),
    );
    super::write_file(&args.out, &text)?;
    outln!(
        "expert: {} ({} rules from {} rules of {})",
        escape(&args.out.display().to_string()),
        distilled.len(),
        model.info.rules,
        escape(&file)
    );
    Ok(())
}

/// The state names of the expert file: the profile's if one is given, else the model's, which
/// must all be there.
fn state_names(
    args: &DistillArgs,
    model: &deploy::LoadedModel,
    file: &str,
) -> Result<Vec<String>, HostError> {
    let states = usize::from(model.info.states);
    if args.profile.profile.is_some() || args.profile.config.is_some() {
        let profile = args.profile.load()?;
        let names: Vec<String> = profile.state.iter().map(|d| d.name.clone()).collect();
        if names.len() != states {
            return Err(HostError::Usage(format!(
                "the profile {} has {} state dimensions, the model {file} {states}",
                profile.origin,
                names.len()
            )));
        }
        return Ok(names);
    }
    let names: Vec<String> = model.names().into_iter().take(states).collect();
    match names.iter().position(String::is_empty) {
        Some(k) => Err(HostError::Usage(format!(
            "{file}: state dimension {k} has no name, which an expert file needs: name the states with --profile or --config"
        ))),
        None => Ok(names),
    }
}
