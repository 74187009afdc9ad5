//! `friq`: train, study, inspect and export FRIQ-learning rule bases.

use clap::{Args, Parser, Subcommand};
use friq_host::config::Profile;
use friq_host::error::HostError;
use friq_host::train::{train, EpisodeRow, TrainOptions};
use friq_host::tsv;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(name = "friq", version, about = "FRIQ-learning: fuzzy rule interpolation based Q-learning")]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Construct a rule base by FRIQ-learning (the default command).
    Train(TrainArgs),
    /// List the profiles compiled into the binary.
    Profiles,
}

#[derive(Args, Debug, Default)]
struct ProfileArgs {
    /// A profile compiled into the binary (see `friq profiles`).
    #[arg(long, conflicts_with = "config")]
    profile: Option<String>,
    /// A profile file (TOML).
    #[arg(long)]
    config: Option<PathBuf>,
}

impl ProfileArgs {
    fn load(&self) -> Result<Profile, HostError> {
        match (&self.profile, &self.config) {
            (_, Some(path)) => Profile::load(path),
            (Some(name), None) => Profile::builtin(name),
            (None, None) => Profile::builtin("reference"),
        }
    }
}

#[derive(Args, Debug, Default)]
struct TrainArgs {
    #[command(flatten)]
    profile: ProfileArgs,
    /// Seed of the random number generator (only ε-greedy draws from it).
    #[arg(long)]
    seed: Option<u64>,
    /// Write the per-episode log (TSV: episode, steps, total_reward, rules).
    #[arg(long, value_name = "FILE")]
    episodes_out: Option<PathBuf>,
    /// Write the final rule base (TSV: antecedents, q, origin; shortest round-trip floats).
    #[arg(long, value_name = "FILE")]
    rules_out: Option<PathBuf>,
    /// Print only the summary line.
    #[arg(long, short)]
    quiet: bool,
}

fn write_file(path: &Path, text: &str) -> Result<(), HostError> {
    std::fs::write(path, text).map_err(|e| HostError::io(path, &e))
}

fn cmd_train(args: &TrainArgs) -> Result<(), HostError> {
    let profile = args.profile.load()?;
    let options = TrainOptions {
        seed: args.seed,
        ..TrainOptions::default()
    };
    let stdout = std::io::stdout();
    let quiet = args.quiet;
    let mut progress = |row: &EpisodeRow| {
        if !quiet {
            let mut out = stdout.lock();
            let _ = writeln!(
                out,
                "episode {:>4}  steps {:>5}  reward {:>12.3}  rules {:>6}{}{}",
                row.episode,
                row.steps,
                row.total_reward,
                row.rules,
                if row.success { "  goal" } else { "" },
                if row.converged { "  converged" } else { "" },
            );
        }
    };
    let run = train(&profile, &options, &mut progress, None)?;
    if let Some(path) = &args.episodes_out {
        write_file(path, &tsv::episodes(&run.episodes))?;
    }
    if let Some(path) = &args.rules_out {
        let mut names: Vec<String> = profile.state.iter().map(|s| s.name.clone()).collect();
        names.push("action".into());
        write_file(path, &tsv::rules(&names, &run.rules))?;
    }
    let last_steps = run.outcome.last.map_or(0, |l| l.steps);
    println!(
        "summary: episodes={} steps={} rules={} last_steps={} wall_ms={:.3}",
        run.outcome.episodes,
        run.outcome.steps,
        run.rules.len(),
        last_steps,
        run.wall.as_secs_f64() * 1e3
    );
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => cmd_train(&TrainArgs::default()),
        Some(Command::Train(args)) => cmd_train(&args),
        Some(Command::Profiles) => {
            for (name, _) in friq_host::config::BUILTIN_PROFILES {
                println!("{name}");
            }
            Ok(())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}
