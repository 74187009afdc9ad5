//! `friq inspect`: header, sizes and a humanized rule table of a model file.

use super::ProfileArgs;
use clap::Args;
use friq_core::model::KindName;
use friq_host::deploy::{self, LoadedModel, Usage};
use friq_host::error::HostError;
use friq_host::escape::escape;
use friq_host::eval::{self, EvalRow};
use friq_host::input;
use friq_host::starts::StartSet;
use rules::RuleView;
use std::fmt::Write as _;
use std::path::PathBuf;

mod rules;

/// Arguments of `friq inspect`.
#[derive(Args, Debug)]
pub struct InspectArgs {
    /// The model file.
    #[arg(value_name = "FILE")]
    model: PathBuf,
    /// Take linguistic terms from this profile instead of the model (and, for a model of
    /// format version 1, the plant of `--usage`; default: the reference profile).
    #[command(flatten)]
    profile: ProfileArgs,
    /// Run the model greedily (its plant and step limit; from its start, `--start` or each of
    /// `--starts`) and show per rule how often it decided and its accumulated normalised FIVE
    /// weight, absolute, as a share of all and labelled.
    #[arg(long)]
    usage: bool,
    /// Start state of the `--usage` episode, one value per state dimension (default: the
    /// model's).
    #[arg(
        long,
        value_name = "X,...",
        value_delimiter = ',',
        allow_hyphen_values = true,
        num_args = 1,
        conflicts_with = "starts"
    )]
    start: Option<Vec<f64>>,
    /// Tally `--usage` over these starts, as `friq eval --starts` takes them (`grid:21x15`,
    /// `random:K`, `gym:K`, `gym-seeds:K`, `start`, a CSV file, or sets joined by `+`).
    #[arg(long, value_name = "SET", requires = "usage")]
    starts: Option<String>,
    /// Seed of `--starts random:K` and `gym:K`; the first seed of `gym-seeds:K`.
    #[arg(long, default_value_t = 0, requires = "starts")]
    seed: u64,
    /// Show each rule as a sentence: `IF position is LEFT3 AND … THEN Q = … (label)`.
    #[arg(long)]
    rules: bool,
    /// The plant's `sin`/`cos` in the `--usage` runs.
    #[arg(long, value_enum, default_value_t = friq_host::config::TrigSource::Libm)]
    trig: friq_host::config::TrigSource,
}

/// The label of `q` relative to `max |q|` of the rule base.
pub fn q_label(q: f64, max_abs: f64) -> &'static str {
    let r = if max_abs > 0.0 { q / max_abs } else { 0.0 };
    if r < -0.6 {
        "very bad"
    } else if r < -0.2 {
        "bad"
    } else if r <= 0.2 {
        "neutral"
    } else if r <= 0.6 {
        "good"
    } else {
        "very good"
    }
}

/// Renders the report of `friq inspect`: the header, then the rules as a table or as sentences.
pub fn report(model: &LoadedModel, file: &str, rules: &RuleView<'_>, shown: Shown<'_>) -> String {
    let mut o = String::new();
    header(&mut o, model, file);
    let _ = writeln!(o, "rules: {}", model.info.rules);
    if shown.sentences {
        rules.sentences(&mut o);
    } else {
        rules.table(&mut o);
    }
    if let Some((runs, set, usage)) = shown.usage {
        let _ = writeln!(o, "{}", usage_line(runs, set, usage));
    }
    o
}

/// How `friq inspect` shows the rules: as sentences or a table, and the usage's runs.
#[derive(Clone, Copy)]
pub struct Shown<'a> {
    /// One sentence per rule (`--rules`).
    pub sentences: bool,
    /// The greedy runs the usage was tallied over, the start set's text, and the usage.
    pub usage: Option<(&'a [EvalRow], &'a str, &'a Usage)>,
}

/// The last line of `--usage`: over what the rules' usage was tallied.
fn usage_line(runs: &[EvalRow], set: &str, usage: &Usage) -> String {
    let used = usage.rules_deciding();
    let weighted = usage.rules_weighted();
    if let [run] = runs {
        return format!(
            "usage: one greedy episode, steps: {}, outcome: {}, rules used: {used}, rules weighted: {weighted}",
            run.steps, run.outcome
        );
    }
    let s = eval::summarize(runs);
    format!(
        "usage: {} greedy episodes ({}), successes: {}, mean steps: {:.2}, rules used: {used}, rules weighted: {weighted}",
        s.runs,
        escape(set),
        s.successes,
        s.steps.mean
    )
}

/// The model's header: format, sizes, dimensions, what it records.
fn header(o: &mut String, model: &LoadedModel, file: &str) {
    let i = &model.info;
    let _ = writeln!(o, "model: {}", escape(file));
    let _ = writeln!(
        o,
        "format: version {}, scalar {}, CRC-32 {:#010x}",
        i.version,
        KindName(i.kind),
        model.crc
    );
    let _ = writeln!(
        o,
        "sizes: {} bytes (header {}, rules {}, CRC 4)",
        i.bytes, i.header_bytes, i.rule_bytes
    );
    let _ = writeln!(
        o,
        "states: {}, actions: {} {:?}, Shepard power {} ({:?})",
        i.states,
        i.actions,
        model.actions(),
        i.shepard.power,
        i.shepard.mode
    );
    let _ = writeln!(o, "{}", episode_line(i));
    let _ = writeln!(o, "device: {}", model.controller_alias());
    let grids = model.grids();
    let levels = model.levels();
    let names = model.names();
    for (k, (points, min, max, ve)) in model.universes().iter().enumerate() {
        let name = escape(names.get(k).map_or("", String::as_str));
        let _ = write!(
            o,
            "dimension {k} `{name}`: universe {points} points [{min}, {max}], VE extent {ve:.6}"
        );
        match grids.get(k) {
            Some((g, step)) => {
                let n = levels.get(k).map_or(0, Vec::len);
                let _ = writeln!(
                    o,
                    "; grid {} points step {step}; {n} quantization levels",
                    g.len()
                );
            }
            None => {
                let _ = writeln!(o, " (action)");
            }
        }
    }
}

/// The plant, quantizer, start state and step limit a model records.
fn episode_line(i: &friq_core::model::ModelInfo) -> String {
    let quantizer = i.quantizer.name();
    match &i.recorded {
        Some(r) => format!(
            "plant: {}, quantizer {quantizer}, start {:?}, at most {} steps",
            r.plant.name(),
            r.start(),
            r.max_steps
        ),
        None => format!("plant: not recorded (format version 1), quantizer {quantizer}"),
    }
}

/// `friq inspect`.
pub fn run(args: &InspectArgs) -> Result<(), HostError> {
    let file = args.model.display().to_string();
    let bytes = input::read_bytes(&args.model, input::MODEL)?;
    let model = deploy::load(&bytes, &file)?;
    let explicit = args.profile.profile.is_some() || args.profile.config.is_some();
    let terms: Vec<Vec<String>> = if explicit {
        let profile = args.profile.load()?;
        let mut t: Vec<Vec<String>> = profile.state.iter().map(|d| d.terms.clone()).collect();
        t.push(profile.action.terms.clone());
        t
    } else {
        model.terms()
    };
    let tallied = if args.usage {
        Some(usage(args, &model, &file)?)
    } else {
        None
    };
    let set = args.starts.as_deref().unwrap_or("start");
    let shown = Shown {
        sentences: args.rules,
        usage: tallied.as_ref().map(|(rows, u)| (rows.as_slice(), set, u)),
    };
    let view = RuleView::new(&model, &terms, tallied.as_ref().map(|(_, u)| u));
    outp!("{}", report(&model, &file, &view, shown));
    Ok(())
}

/// The greedy runs of `--usage` and the rules' usage over them.
fn usage(
    args: &InspectArgs,
    model: &LoadedModel,
    file: &str,
) -> Result<(Vec<EvalRow>, Usage), HostError> {
    let profile = args.profile.load()?;
    let plant = eval::plant_for(model, &profile, args.trig)?;
    let starts = match &args.starts {
        Some(text) => {
            let set = StartSet::parse(text, "--starts")?;
            super::eval::starts(model, &profile, &plant, (&set, text), args.seed)?
        }
        None => vec![super::run::one_start(
            model,
            file,
            &args.profile,
            args.start.as_deref(),
        )?],
    };
    eval::usage_all(model, &plant, &starts)
}
