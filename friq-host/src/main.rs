//! `friq`: train, study, inspect and export FRIQ-learning rule bases.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "friq",
    version,
    about = "FRIQ-learning: fuzzy rule interpolation based Q-learning"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

mod commands;

#[derive(Subcommand, Debug)]
enum Command {
    /// Construct a rule base by FRIQ-learning (the default command).
    Train(commands::train::TrainArgs),
    /// List the profiles compiled into the binary.
    Profiles,
    /// Time the construction against a simple scan-everything baseline.
    Bench(commands::bench::BenchArgs),
    /// Run the paper's expert-heuristic study (Table 11 cases and the Table 4 eta sweep).
    Study(commands::study::StudyArgs),
    /// Write a `.friq` model file from a rules TSV.
    Export(commands::export::ExportArgs),
    /// Show a model file: header, sizes, rules with linguistic terms.
    Inspect(commands::inspect::InspectArgs),
    /// Run a model file greedily for one episode (no learning).
    Run(commands::run::RunArgs),
    /// Run a model file greedily from many starts: success rate, steps and return.
    Eval(commands::eval::EvalArgs),
    /// Turn a model's rule base into expert production rules (an expert TOML file).
    Distill(commands::distill::DistillArgs),
    /// Reduce a model's rule base: fewer rules that still solve its task.
    Reduce(commands::reduce::ReduceArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return commands::clap_error(&e),
    };
    let result = match cli.command {
        None => commands::train::run(&commands::train::TrainArgs::default()),
        Some(Command::Train(args)) => commands::train::run(&args),
        Some(Command::Bench(args)) => commands::bench::run(&args),
        Some(Command::Study(args)) => commands::study::run(&args),
        Some(Command::Export(args)) => commands::export::run(&args),
        Some(Command::Inspect(args)) => commands::inspect::run(&args),
        Some(Command::Run(args)) => commands::run::run(&args),
        Some(Command::Eval(args)) => commands::eval::run(&args),
        Some(Command::Distill(args)) => commands::distill::run(&args),
        Some(Command::Reduce(args)) => commands::reduce::run(&args),
        Some(Command::Profiles) => {
            for (name, _) in friq_host::config::BUILTIN_PROFILES {
                commands::out(format_args!("{name}\n"));
            }
            Ok(())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            commands::report(&e);
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    #[test]
    fn the_command_line_is_well_formed() {
        // Builds every subcommand and checks clap's rules on them.
        super::Cli::command().debug_assert();
    }
}
