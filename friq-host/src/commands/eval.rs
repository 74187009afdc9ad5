//! `friq eval`: a model's greedy closed loop from many starts (no learning).

use super::ProfileArgs;
use clap::Args;
use friq_host::config::Profile;
use friq_host::config::TrigSource;
use friq_host::deploy::LoadedModel;
use friq_host::error::HostError;
use friq_host::eval::{self, EvalPlant, Summary};
use friq_host::starts::StartSet;
use friq_host::{deploy, input};
use std::path::PathBuf;

/// Arguments of `friq eval`.
#[derive(Args, Debug)]
pub struct EvalArgs {
    /// The model file.
    model: PathBuf,
    /// For a model of format version 1, which records no plant: the plant, start and step limit
    /// from this profile (default: the reference profile).
    #[command(flatten)]
    profile: ProfileArgs,
    /// The plant's `sin`/`cos`: `libm` (what a device runs) or `std` (the platform's).
    #[arg(long, value_enum, default_value_t = TrigSource::Libm)]
    trig: TrigSource,
    /// The starts: `grid:N1xN2` (evenly over the plant's state box, ends included),
    /// `random:K` (uniform over the box), `gym:K` (Gymnasium's start distribution),
    /// `gym-seeds:K` (Gymnasium's `reset(seed=s)` for K seeds from `--seed` on), `start` (the
    /// profile's), a CSV file with a header of the state names, or sets joined by `+`.
    #[arg(long, value_name = "SET", default_value = "grid:21x15")]
    starts: String,
    /// Seed of `random:K` and `gym:K`; the first seed of `gym-seeds:K`.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write one row per start (state, steps, return, outcome).
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Draw steps per start (a heat map over two state dimensions), .svg or .png.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
}

/// `friq eval`.
pub fn run(args: &EvalArgs) -> Result<(), HostError> {
    let set = StartSet::parse(&args.starts, "--starts")?;
    for path in [&args.csv, &args.plot].into_iter().flatten() {
        friq_host::output::check(path)?;
    }
    if let Some(path) = &args.plot {
        friq_host::plots::check_extension(path)?;
    }
    let profile = args.profile.load()?;
    let bytes = input::read_bytes(&args.model, input::MODEL)?;
    let model = deploy::load(&bytes, &args.model.display().to_string())?;
    let plant = eval::plant_for(&model, &profile, args.trig)?;
    let starts = starts(&model, &profile, &plant, (&set, &args.starts), args.seed)?;
    let rows = eval::run_all(&model, &plant, &starts)?;
    if let Some(path) = &args.csv {
        super::write_file(path, &eval::csv(&plant.space.names, &rows))?;
    }
    if let Some(path) = &args.plot {
        let grid = match &set {
            StartSet::Grid(counts) => Some(counts.as_slice()),
            _ => None,
        };
        let title = format!("{} over {}", args.model.display(), args.starts);
        friq_host::plots::eval_map(
            path,
            &friq_host::plots::eval_map::EvalPlot {
                title: &title,
                rows: &rows,
                names: &plant.space.names,
                state_box: &plant.space.state_box,
                max_steps: plant.max_steps,
                grid,
            },
        )?;
    }
    print_summary(&args.starts, &eval::summarize(&rows));
    Ok(())
}

/// The starts of `set` (given as `text` to `--starts`) for `model` on `plant`, each checked as a
/// start of the model (of `profile` for a version-1 model).
///
/// # Errors
/// [`HostError::Usage`] naming `--starts` and the first start that cannot start an episode.
pub fn starts(
    model: &LoadedModel,
    profile: &Profile,
    plant: &EvalPlant,
    (set, text): (&StartSet, &str),
    seed: u64,
) -> Result<Vec<Vec<f64>>, HostError> {
    let starts = plant.space.generate(set, seed, "--starts")?;
    for s in &starts {
        let problem = match model.info.recorded {
            Some(_) => super::run::model_start_problem(model, s),
            None => profile.start_problem(s),
        };
        if let Some(problem) = problem {
            let values: Vec<String> = s.iter().map(f64::to_string).collect();
            return Err(HostError::Usage(format!(
                "--starts {text}: start {} {problem}",
                values.join(",")
            )));
        }
    }
    Ok(starts)
}

fn print_summary(set: &str, s: &Summary) {
    let rate = if s.runs == 0 {
        0.0
    } else {
        s.successes as f64 / s.runs as f64
    };
    outln!("starts: {} ({set})", s.runs);
    outln!("success rate: {rate:.4} ({}/{})", s.successes, s.runs);
    outln!(
        "steps: mean {:.2} median {:.1} worst {:.0}",
        s.steps.mean,
        s.steps.median,
        s.steps.worst
    );
    outln!(
        "return: mean {:.2} median {:.1} worst {:.0}",
        s.total_reward.mean,
        s.total_reward.median,
        s.total_reward.worst
    );
}
