//! `friq reduce`: a smaller rule base that still solves the model's task (issue 32's strategies).

use super::ProfileArgs;
use clap::Args;
use friq_core::model::{PlantSpec, Recorded};
use friq_host::config::{Profile, TrigSource};
use friq_host::deploy;
use friq_host::error::HostError;
use friq_host::eval::{self, EvalPlant};
use friq_host::reduce::all::{self, Outcome};
use friq_host::reduce::judge::{Criteria, Episodes};
use friq_host::reduce::{self, Context, STRATEGIES};
use friq_host::starts::StartSet;
use friq_host::{input, output};
use std::path::{Path, PathBuf};

/// Arguments of `friq reduce`.
#[derive(Args, Debug)]
pub struct ReduceArgs {
    /// The model file of the constructed rule base.
    model: PathBuf,
    /// The strategy (`min-q`, `max-q`, `half-group`, …; see docs/reduction.md), or `all`.
    #[arg(long)]
    strategy: String,
    /// The reduced model file; for `--strategy all` a directory (made if missing) that gets
    /// `<strategy>.friq` per strategy, `comparison.md` and `comparison.csv`.
    #[arg(long, value_name = "FILE|DIR")]
    out: PathBuf,
    /// For a model of format version 1, which records no plant: the plant, start, step limit
    /// and acceptable reward from this profile (default: the reference profile).
    #[command(flatten)]
    profile: ProfileArgs,
    /// The starts every candidate must solve (the sets of `friq eval --starts`); default the
    /// model's start.
    #[arg(long, value_name = "SET", default_value = "start")]
    starts: String,
    /// Seed of k-means and of `random:K` / `gym:K` starts.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Acceptable reward: every run's total reward must be above it. Default: `run.stop_reward_above`
    /// of the built-in profile of the model's plant (`reference`: −5000; `cartpole`, `acrobot`: 0).
    #[arg(long, value_name = "R", allow_hyphen_values = true)]
    reward_above: Option<f64>,
    /// Largest |Δreward| of a run from the last accepted base's.
    #[arg(long, value_name = "R", default_value_t = 1500.0)]
    tolerance: f64,
    /// Accept a better reward beyond the tolerance too.
    #[arg(long)]
    allow_better: bool,
    /// Rules nearer than this (state VE distance, same action) are similar (`similar-*`);
    /// `antecedent-redundancy` takes a rule's neighbours within it (any action) along.
    #[arg(long, value_name = "D", default_value_t = 0.1)]
    rule_distance: f64,
    /// With `--strategy antecedent-redundancy`: a `dedup-*` or `similar-*` strategy (6–13) run
    /// on its result with the same judge, to remove the rules that became alike.
    #[arg(long, value_name = "NAME")]
    secondary: Option<String>,
    /// Candidates evaluated at most per strategy; then every further candidate fails.
    #[arg(long, value_name = "N", default_value_t = 10_000)]
    most_evaluations: u32,
    /// The plant's `sin`/`cos`: `libm` (what a device runs) or `std` (the platform's).
    #[arg(long, value_enum, default_value_t = TrigSource::Libm)]
    trig: TrigSource,
}

/// `friq reduce`.
pub fn run(args: &ReduceArgs) -> Result<(), HostError> {
    let chosen = match args.strategy.as_str() {
        "all" => None,
        name => Some(reduce::strategy(name)?),
    };
    let secondary = match &args.secondary {
        None => None,
        Some(name) => Some(reduce::secondary(name, chosen)?),
    };
    if chosen.is_some() {
        output::check(&args.out)?;
    } else if args.out.exists() && !args.out.is_dir() {
        return Err(HostError::Io {
            path: args.out.display().to_string(),
            message: "is not a directory (`--strategy all` writes one)".into(),
        });
    }
    for (value, option) in [
        (args.tolerance, "--tolerance"),
        (args.rule_distance, "--rule-distance"),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            return Err(HostError::Usage(format!(
                "{option} {value}: expected a finite value ≥ 0"
            )));
        }
    }
    let set = StartSet::parse(&args.starts, "--starts")?;
    let bytes = input::read_bytes(&args.model, input::MODEL)?;
    let model = deploy::load(&bytes, &args.model.display().to_string())?;
    let profile = match model.info.recorded {
        Some(_) => None,
        None => Some(args.profile.load()?),
    };
    let fallback = fallback(profile.as_ref())?;
    let plant = eval::plant_for(&model, &fallback, args.trig)?;
    let starts = super::eval::starts(&model, &fallback, &plant, (&set, &args.starts), args.seed)?;
    let criteria = Criteria {
        reward_above: match args.reward_above {
            Some(r) => r,
            None => default_reward_above(&plant, profile.as_ref())?,
        },
        tolerance: args.tolerance,
        allow_better: args.allow_better,
        most_evaluations: args.most_evaluations,
    };
    let ctx = Context {
        rule_distance: args.rule_distance,
        seed: args.seed,
        actions: model.actions(),
    };
    let recorded = model
        .info
        .recorded
        .unwrap_or_else(|| Recorded::new(plant.plant, &plant.space.start, plant.max_steps));
    let mut episodes = Episodes {
        model: &model,
        recorded,
        plant,
        starts,
        parallel: chosen.is_some(),
    };
    match chosen {
        Some(strategy) => {
            let o = all::reduce_one(&episodes, criteria, &ctx, strategy, secondary)?;
            output::write(&args.out, &o.bytes)?;
            print_outcome(model.info.rules, &o);
        }
        None => {
            let t = std::time::Instant::now();
            let outcomes = all::reduce_all(&episodes, criteria, &ctx, STRATEGIES)?;
            episodes.parallel = true;
            let constructed = all::finish(&episodes, "constructed", model.rules())?;
            write_all(&args.out, &constructed, &outcomes)?;
            outln!("{}", all::comparison_md(&constructed, &outcomes).trim_end());
            outln!("wall time: {:.3} s", t.elapsed().as_secs_f64());
        }
    }
    Ok(())
}

/// A profile for [`eval::plant_for`], which reads one only for a version-1 model.
fn fallback(profile: Option<&Profile>) -> Result<Profile, HostError> {
    match profile {
        Some(p) => Ok(p.clone()),
        None => Profile::builtin("reference"),
    }
}

/// `run.stop_reward_above` of the built-in profile of the plant (a version-1 model's profile's):
/// a model does not record its stop criterion, and the built-in profile of its plant is the
/// criterion its reference training stopped at.
fn default_reward_above(plant: &EvalPlant, profile: Option<&Profile>) -> Result<f64, HostError> {
    if let Some(p) = profile {
        return Ok(p.run.stop_reward_above);
    }
    let name = match plant.plant {
        PlantSpec::MountainCar(_) | PlantSpec::External => "reference",
        PlantSpec::CartPole(_) => "cartpole",
        PlantSpec::Acrobot(_) => "acrobot",
        PlantSpec::GymMountainCar(_) => "gym_mountain_car",
    };
    Ok(Profile::builtin(name)?.run.stop_reward_above)
}

fn write_all(dir: &Path, constructed: &Outcome, outcomes: &[Outcome]) -> Result<(), HostError> {
    if !dir.is_dir() {
        std::fs::create_dir(dir).map_err(|e| HostError::io(dir, &e))?;
    }
    for o in outcomes {
        output::write(&dir.join(format!("{}.friq", o.name)), &o.bytes)?;
    }
    let md = all::comparison_md(constructed, outcomes);
    output::write(&dir.join("comparison.md"), md.as_bytes())?;
    let csv = all::comparison_csv(constructed, outcomes);
    output::write(&dir.join("comparison.csv"), csv.as_bytes())
}

fn print_outcome(before: u32, o: &Outcome) {
    let n = o.runs.len().max(1) as f64;
    let solved = o.runs.iter().filter(|r| r.success).count();
    outln!("strategy: {}", o.name);
    outln!("rules: {before} -> {}", o.rules.len());
    outln!("solved: {solved}/{}", o.runs.len());
    outln!(
        "steps: mean {:.1}",
        o.runs.iter().map(|r| f64::from(r.steps)).sum::<f64>() / n
    );
    outln!(
        "reward: mean {:.2}",
        o.runs.iter().map(|r| r.reward).sum::<f64>() / n
    );
    outln!("evaluations: {}", o.evaluations);
}
