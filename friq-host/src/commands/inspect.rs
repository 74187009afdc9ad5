//! `friq inspect`: header, sizes and a humanized rule table of a model file.

use super::ProfileArgs;
use clap::Args;
use friq_core::model::KindName;
use friq_host::deploy::{self, LoadedModel};
use friq_host::error::HostError;
use friq_host::escape::escape;
use friq_host::input;
use std::fmt::Write as _;
use std::path::PathBuf;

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
    /// Run one greedy episode (the model's plant, start and step limit) and count how often
    /// each rule decided.
    #[arg(long)]
    usage: bool,
    /// Start state of the `--usage` episode, one value per state dimension (default: the
    /// model's).
    #[arg(
        long,
        value_name = "X,...",
        value_delimiter = ',',
        allow_hyphen_values = true,
        num_args = 1
    )]
    start: Option<Vec<f64>>,
    /// The plant's `sin`/`cos` in the `--usage` episode.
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

/// The term of `value` on a grid: the term of the grid point it sits on (within a thousandth
/// of the smallest grid spacing, which absorbs the rounding of f32 and fixed-point models), the
/// nearest point's term marked `~` with the value otherwise, or the value when there are no
/// terms. Terms come from a file, so they are escaped.
fn term(value: f64, grid: &[f64], terms: &[String]) -> String {
    let spacing = grid
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(f64::INFINITY, f64::min);
    let tolerance = if spacing.is_finite() {
        spacing / 1000.0
    } else {
        0.0
    };
    let nearest = grid
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - value).abs().total_cmp(&(b.1 - value).abs()));
    match nearest.and_then(|(i, &g)| terms.get(i).map(|t| (t, g))) {
        Some((t, g)) if (g - value).abs() <= tolerance => escape(t).into_owned(),
        Some((t, _)) => format!("~{}({value})", escape(t)),
        None => format!("{value}"),
    }
}

/// `cell` padded with spaces to `width` characters. By hand, not with a formatting width:
/// those are limited to 16 bits and panic beyond, and a name or term can be longer.
fn pad(cell: &str, width: usize) -> String {
    let mut out = String::with_capacity(width.max(cell.len()));
    out.push_str(cell);
    out.extend(std::iter::repeat_n(
        ' ',
        width.saturating_sub(cell.chars().count()),
    ));
    out
}

/// Renders the report of `friq inspect`.
pub fn report(
    model: &LoadedModel,
    file: &str,
    terms: &[Vec<String>],
    usage: Option<&deploy::GreedyRun>,
) -> String {
    let mut o = String::new();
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
    let actions = model.actions();
    let _ = writeln!(
        o,
        "states: {}, actions: {} {:?}, Shepard power {} ({:?})",
        i.states, i.actions, actions, i.shepard.power, i.shepard.mode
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
    let rules = model.rules();
    let _ = writeln!(o, "rules: {}", rules.len());
    let max_abs = rules.iter().map(|r| r.q.abs()).fold(0.0, f64::max);
    let mut header: Vec<String> = names.iter().map(|n| escape(n).into_owned()).collect();
    header.insert(0, "#".into());
    header.extend(["q".into(), "label".into(), "origin".into()]);
    if usage.is_some() {
        header.push("used".into());
    }
    let mut table = vec![header];
    for (n, r) in rules.iter().enumerate() {
        let mut row = vec![n.to_string()];
        for (k, &a) in r.antecedents.iter().enumerate() {
            if r.dont_care.contains(k) {
                row.push(friq_host::tsv::DONT_CARE.into());
                continue;
            }
            let empty = Vec::new();
            let t = terms.get(k).unwrap_or(&empty);
            let grid = grids
                .get(k)
                .map_or(actions.as_slice(), |(g, _)| g.as_slice());
            row.push(term(a, grid, t));
        }
        row.push(format!("{:.3}", r.q));
        row.push(q_label(r.q, max_abs).into());
        row.push(friq_host::tsv::provenance_name(r.provenance));
        if let Some(u) = usage {
            row.push(u.usage.get(n).copied().unwrap_or(0).to_string());
        }
        table.push(row);
    }
    let cols = table.first().map_or(0, Vec::len);
    let widths: Vec<usize> = (0..cols)
        .map(|c| {
            table
                .iter()
                .map(|r| r.get(c).map_or(0, |s| s.chars().count()))
                .max()
                .unwrap_or(0)
        })
        .collect();
    for row in &table {
        let line: Vec<String> = row.iter().zip(&widths).map(|(s, &w)| pad(s, w)).collect();
        let _ = writeln!(o, "  {}", line.join("  ").trim_end());
    }
    if let Some(u) = usage {
        let _ = writeln!(
            o,
            "usage: one greedy episode, steps: {}, outcome: {}, rules used: {}",
            u.steps,
            u.outcome(),
            u.usage.iter().filter(|&&c| c > 0).count()
        );
    }
    o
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
    let usage = if args.usage {
        Some(super::run::episode(
            &model,
            &file,
            &args.profile,
            args.start.as_deref(),
            args.trig,
        )?)
    } else {
        None
    };
    outp!("{}", report(&model, &file, &terms, usage.as_ref()));
    Ok(())
}
