//! `friq export`: turn a rules TSV (from `friq train --rules-out`) into a `.friq` model file.

use super::ProfileArgs;
use clap::Args;
use friq_host::deploy::{self, ScalarType};
use friq_host::error::HostError;
use friq_host::escape::escape;
use friq_host::input;
use std::path::PathBuf;

/// Arguments of `friq export`.
#[derive(Args, Debug)]
pub struct ExportArgs {
    /// The rules TSV (columns: the state names, `action`, `q`, `origin`).
    #[arg(value_name = "RULES")]
    rules: PathBuf,
    /// The profile the rules were trained with (universes, grids, terms, Shepard power).
    #[command(flatten)]
    profile: ProfileArgs,
    /// The model file to write.
    #[arg(long, short, value_name = "FILE")]
    out: PathBuf,
    /// What the exported controller computes in.
    #[arg(long, value_enum, default_value_t = ScalarType::F64)]
    scalar: ScalarType,
}

/// `friq export`.
pub fn run(args: &ExportArgs) -> Result<(), HostError> {
    let profile = args.profile.load()?;
    let text = input::read_text(&args.rules, input::RULES_TSV)?;
    let rows = deploy::parse_rules(&text, &args.rules.display().to_string(), &profile)?;
    write_model(&profile, &rows, args.scalar, &args.out)
}

/// Exports `rows` and writes the model file, printing a summary line and the type alias of the
/// smallest device controller that loads it.
pub fn write_model(
    profile: &friq_host::config::Profile,
    rows: &[friq_host::train::RuleRow],
    scalar: ScalarType,
    out: &std::path::Path,
) -> Result<(), HostError> {
    let origin = out.display().to_string();
    let (bytes, model) = deploy::export_loaded(profile, rows, scalar, &origin)?;
    friq_host::output::write(out, &bytes)?;
    outln!(
        "model: {} ({} bytes, {} rules, scalar {})",
        escape(&origin),
        bytes.len(),
        rows.len(),
        scalar.name()
    );
    outln!("{}", model.controller_alias());
    Ok(())
}
