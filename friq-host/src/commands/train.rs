//! `friq train`: construct a rule base and report it.

use super::{write_file, ProfileArgs};
use clap::Args;
use friq_host::config::PolicyKind;
use friq_host::error::HostError;
use friq_host::train::{train, EpisodeRow, TrainOptions};
use friq_host::tsv;
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `friq train`.
#[derive(Args, Debug, Default)]
pub struct TrainArgs {
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Seed of the random number generator (only ε-greedy draws from it).
    #[arg(long)]
    seed: Option<u64>,
    /// Write the per-episode log (TSV: episode, steps, total_reward, rules).
    #[arg(long, value_name = "FILE")]
    episodes_out: Option<PathBuf>,
    /// Write the final rule base (TSV: antecedents, q, origin; shortest round-trip floats).
    #[arg(long, value_name = "FILE")]
    rules_out: Option<PathBuf>,
    /// Draw the learning curve (total reward and rules per episode) to this .svg or .png file.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Write the final rule base as a `.friq` model file (see `--scalar`).
    #[arg(long, value_name = "FILE")]
    model_out: Option<PathBuf>,
    /// What the exported controller computes in (training is always f64).
    #[arg(long, value_enum, default_value_t = friq_host::deploy::ScalarType::F64)]
    scalar: friq_host::deploy::ScalarType,
    /// Print only the summary line.
    #[arg(long, short)]
    quiet: bool,
    /// Merge these expert rules (TOML, one `[[rule]]` table per rule) into the initial rule base and
    /// print the expert validation report after learning.
    #[arg(long, value_name = "FILE")]
    expert: Option<PathBuf>,
    /// η of Q_init = η·g_max/(1−γ) for expert rules without their own q_init.
    #[arg(long, value_name = "X", default_value_t = friq_host::expert::DEFAULT_ETA, requires = "expert", allow_negative_numbers = true)]
    eta: f64,
    /// Follow the expert rules' actions at their states (heuristic policy, eq. (9)).
    #[arg(long, requires = "expert")]
    heuristic: bool,
    /// With --heuristic: follow the expert through a bias ξ on its action's value
    /// (`argmax Q + ξ·[a = expert's]`), which learning can overcome, instead of always (eq. (9)).
    #[arg(
        long,
        value_name = "XI",
        requires = "heuristic",
        allow_negative_numbers = true
    )]
    heuristic_bias: Option<f64>,
    /// Write the expert validation report (.csv or .json by extension).
    #[arg(long, value_name = "FILE", requires = "expert")]
    report: Option<PathBuf>,
    /// Evaluate the greedy controller every K episodes and keep the best rule base (the
    /// profile's `run.eval_every`; 0: never). `--model-out` and `--rules-out` then write the best.
    #[arg(long, value_name = "K")]
    eval_every: Option<u32>,
    /// The evaluation's starts, as `friq eval --starts` (the profile's `run.eval_starts`).
    #[arg(long, value_name = "SET")]
    eval_starts: Option<String>,
    /// Stop when the evaluation has not improved for P episodes (`run.patience`; 0: never).
    #[arg(long, value_name = "P")]
    patience: Option<u32>,
}

/// The evaluation's command-line settings over the profile's `[run]`, checked as the profile's.
fn override_run(
    args: &TrainArgs,
    profile: &mut friq_host::config::Profile,
) -> Result<(), HostError> {
    if let Some(k) = args.eval_every {
        profile.run.eval_every = k;
    }
    if let Some(p) = args.patience {
        profile.run.patience = p;
    }
    if let Some(set) = &args.eval_starts {
        friq_host::starts::StartSet::parse(set, "--eval-starts")?;
        profile.run.eval_starts.clone_from(set);
    }
    Ok(())
}

/// Every option that can be refused is refused here, before the expert file is merged and the
/// training starts: output paths, the plot's and the report's extensions, a model file for a
/// plant the format cannot hold. Returns the report's format.
fn check(
    args: &TrainArgs,
    profile: &friq_host::config::Profile,
) -> Result<Option<super::expert::ReportFormat>, HostError> {
    let outputs = [
        &args.episodes_out,
        &args.rules_out,
        &args.plot,
        &args.model_out,
        &args.report,
    ];
    for path in outputs.into_iter().flatten() {
        friq_host::output::check(path)?;
    }
    if let Some(path) = &args.plot {
        friq_host::plots::check_extension(path)?;
    }
    if args.model_out.is_some() {
        friq_host::deploy::exportable(profile)?;
    }
    if profile.learning.policy == PolicyKind::Heuristic && args.expert.is_none() {
        // Without expert rules eq. (9) has nothing to obey and would silently run greedily.
        return Err(profile.invalid(
            "learning.policy",
            "\"heuristic\" follows expert rules: give them with --expert FILE, or choose \"greedy\"",
        ));
    }
    args.report
        .as_deref()
        .map(super::expert::ReportFormat::of)
        .transpose()
}

/// `friq train`.
pub fn run(args: &TrainArgs) -> Result<(), HostError> {
    let mut profile = args.profile.load()?;
    override_run(args, &mut profile)?;
    let mut options = TrainOptions {
        seed: args.seed,
        ..TrainOptions::default()
    };
    let report_format = check(args, &profile)?;
    if let Some(bias) = args.heuristic_bias {
        if !(bias.is_finite() && bias >= 0.0) {
            return Err(HostError::Usage(format!(
                "--heuristic-bias {bias}: must be a finite number >= 0"
            )));
        }
        profile.learning.heuristic_bias = Some(bias);
    }
    let expert = match &args.expert {
        Some(path) => Some(super::expert::prepare(
            &mut profile,
            &mut options,
            path,
            args.eta,
            args.heuristic,
        )?),
        None => None,
    };
    let mut tracker = expert
        .as_ref()
        .map(|e| friq_host::expert::ChangeTracker::new(&e.initial));
    let stdout = std::io::stdout();
    // Progress stops at the first failed write (a closed pipe); the run and its files go on, and
    // the summary line then ends the program quietly (see `super::out`).
    let mut printing = !args.quiet;
    let mut progress = |row: &EpisodeRow| {
        if printing {
            let mut out = stdout.lock();
            printing = writeln!(
                out,
                "episode {:>4}  steps {:>5}  reward {:>12.3}  rules {:>6}{}{}",
                row.episode,
                row.steps,
                row.total_reward,
                row.rules,
                if row.success { "  goal" } else { "" },
                if row.converged { "  converged" } else { "" },
            )
            .is_ok();
        }
    };
    let run = match tracker.as_mut() {
        Some(t) => train(
            &profile,
            &options,
            &mut progress,
            Some(&mut |s: &friq_host::train::StepInfo<'_>| t.step(s)),
        )?,
        None => train(&profile, &options, &mut progress, None)?,
    };
    if let Some(path) = &args.plot {
        let title = format!(
            "{}: {} episodes, {} rules",
            profile.name,
            run.episodes.len(),
            run.rules.len()
        );
        friq_host::plots::episode_curve(path, &title, &run.episodes)?;
    }
    if let Some(path) = &args.episodes_out {
        write_file(path, &tsv::episodes(&run.episodes))?;
    }
    if let Some(path) = &args.rules_out {
        let mut names: Vec<String> = profile.state.iter().map(|s| s.name.clone()).collect();
        names.push("action".into());
        write_file(path, &tsv::rules(&names, run.kept_rules()))?;
    }
    if let (Some(e), Some(t)) = (&expert, &tracker) {
        super::expert::report(
            &profile,
            e,
            run.kept_rules(),
            t,
            args.report.as_deref(),
            report_format,
        )?;
    }
    if let Some(path) = &args.model_out {
        super::export::write_model(&profile, run.kept_rules(), args.scalar, path)?;
    }
    if profile.learning.policy == PolicyKind::Heuristic && !run.episodes.iter().any(|e| e.success) {
        let start = options.start.as_deref().unwrap_or(&profile.run.start);
        let seen = friq_host::heuristic::obedience(&profile, &run.rules, start)?;
        warn_never_succeeded(run.episodes.len(), &profile, &seen);
    }
    if let Some(b) = &run.best {
        note_best(b, run.stopped_early);
    }
    let last_steps = run.outcome.last.map_or(0, |l| l.steps);
    let best = run.best.as_ref().map_or(String::new(), |b| {
        format!(
            " best_episode={} best_rules={} best_success={}/{} best_mean_steps={:.2}",
            b.best.episode,
            b.rules.len(),
            b.best.score.successes,
            b.best.score.runs,
            b.best.score.mean_steps()
        )
    });
    super::out(format_args!(
        "summary: episodes={} steps={} rules={} last_steps={} wall_ms={:.3}{best}\n",
        run.outcome.episodes,
        run.outcome.steps,
        run.rules.len(),
        last_steps,
        run.wall.as_secs_f64() * 1e3
    ));
    Ok(())
}

/// One line on stderr: which rule base the outputs hold.
fn note_best(b: &friq_host::train::BestRules, stopped_early: bool) {
    let _ = writeln!(
        std::io::stderr().lock(),
        "kept the best rule base: episode {} ({} rules; evaluation: {}/{} starts reached the goal, \
         mean {:.2} steps){}",
        b.best.episode,
        b.rules.len(),
        b.best.score.successes,
        b.best.score.runs,
        b.best.score.mean_steps(),
        if stopped_early {
            "; stopped early, no improvement within the patience"
        } else {
            ""
        }
    );
}

/// One line on stderr: a heuristic run that never reached the goal is more likely the expert
/// rules' doing (eq. (9) obeys them wherever the state lies on one) than the learner's; when
/// they decide whole episodes, learning cannot change them at all.
fn warn_never_succeeded(
    episodes: usize,
    profile: &friq_host::config::Profile,
    seen: &friq_host::heuristic::Obedience,
) {
    let rules: Vec<String> = seen
        .by_rule
        .iter()
        .map(|(k, n)| format!("{} ({n})", k + 1))
        .collect();
    let why = if seen.trapped {
        format!(
            "from the start the expert rules decide every step of the episode ({} of {}; steps per expert rule, numbered in file order: {}), so learning never gets a say",
            seen.decided,
            profile.run.max_steps,
            rules.join(", ")
        )
    } else {
        let first = match seen.decided {
            0 => String::new(),
            n => format!(" (from the start, the first {n} steps)"),
        };
        format!("it takes the expert's action wherever the state lies on an expert rule{first}, so these rules may hold the plant back")
    };
    let _ = writeln!(
        std::io::stderr().lock(),
        "warning: the heuristic policy never reached the goal in {episodes} episodes: {why}; try --heuristic-bias XI (the expert as a bias learning can overcome) or no --heuristic"
    );
}
