//! Distillation: a Q rule base turned back into expert production rules (`friq distill`), one
//! per rule state (per universe point of the states), its action the greedy action of FIVE at that state, in the expert
//! file format (`expert.rs`) so that `friq train --expert` and `friq study --expert` take it.

use crate::deploy::{training_view, with_controller, HostController, LoadedModel};
use crate::error::HostError;
use crate::tsv::provenance_name;
use friq_core::five::argmax;
use friq_core::model::ModelScalar;
use std::fmt::Write as _;

/// One distilled production rule `state → action`.
#[derive(Clone, Debug, PartialEq)]
pub struct Distilled {
    /// The rule state, as the rules hold it.
    pub state: Vec<f64>,
    /// Index of the greedy action there.
    pub action: usize,
    /// Its Q value, `max_a Q(state, a)`.
    pub q: f64,
    /// The rule at `(state, action)` if the rule base has one (else the value is interpolated).
    pub rule: Option<usize>,
}

/// The distilled rules of `model` (read from `bytes`), in the order their states first appear
/// among the rules; of several states on one universe point (rules merged off the grid) the
/// first.
///
/// # Errors
/// [`HostError::Model`] naming `origin` if the model's space cannot be rebuilt,
/// [`HostError::Core`] if FIVE fails at a rule state, [`HostError::Usage`] for a rule with a
/// don't care (an expert rule names every state).
pub fn distill(
    model: &LoadedModel,
    bytes: &[u8],
    origin: &str,
) -> Result<Vec<Distilled>, HostError> {
    with_controller!(&model.controller, c => typed(c, model, bytes, origin))
}

fn typed<S: ModelScalar, const D: usize>(
    _: &HostController<S, D>,
    model: &LoadedModel,
    bytes: &[u8],
    origin: &str,
) -> Result<Vec<Distilled>, HostError> {
    let view = training_view::<S, D>(bytes, origin)?;
    let rules = model.rules();
    let actions = model.actions();
    let mut values = vec![S::ZERO; actions.len()];
    let mut out: Vec<Distilled> = Vec::new();
    // The universe points of the states taken: two states on one point are one expert state.
    let mut seen: Vec<[u16; D]> = Vec::new();
    for (i, rule) in rules.iter().enumerate() {
        if !rule.dont_care.is_empty() {
            return Err(HostError::Usage(format!(
                "{origin}: rule {i} has a don't care (`*`), which an expert rule cannot express"
            )));
        }
        let state = rule.antecedents.get(..D - 1).unwrap_or_default();
        let typed: Vec<S> = state.iter().map(|&x| S::from_f64(x)).collect();
        let at_rule = |e| HostError::core(format!("{origin}: FIVE at the rule state {state:?}"), e);
        let point = view.space.locate_state(&typed).map_err(at_rule)?.index;
        if seen.contains(&point) {
            continue;
        }
        seen.push(point);
        view.action_values(&typed, &mut values).map_err(at_rule)?;
        let best = argmax(&values);
        let action_value = actions.get(best.action).copied();
        let at = rules.iter().position(|r| {
            r.antecedents.get(..D - 1) == Some(state)
                && r.antecedents.last() == action_value.as_ref()
        });
        out.push(Distilled {
            state: state.to_vec(),
            action: best.action,
            q: best.value.to_f64(),
            rule: at,
        });
    }
    Ok(out)
}

/// `distilled` as an expert file (`[[rule]]` tables with the state `names`, the action's value,
/// `q_init` if `with_q` and, in `note`, where it came from), headed by a comment naming `origin`.
/// Without `q_init` a run starts the rules at eq. (12)'s `Q_init = η · g_max / (1 − γ)`.
pub fn expert_toml(
    model: &LoadedModel,
    names: &[String],
    distilled: &[Distilled],
    (origin, with_q): (&str, bool),
) -> String {
    let rules = model.rules();
    let actions = model.actions();
    let mut o = String::new();
    let _ = writeln!(
        o,
        "# Expert rules distilled by `friq distill` from\n# {}\n\
         # ({} rules, {} rule states): one rule per rule state, its action the greedy action\n\
         # of FIVE there, {}.",
        origin.replace(['\n', '\r'], " "),
        rules.len(),
        distilled.len(),
        if with_q {
            "q_init its Q value"
        } else {
            "no q_init (a run starts them at eta * g_max / (1 - gamma))"
        }
    );
    for d in distilled {
        o.push_str("\n[[rule]]\n");
        for (name, x) in names.iter().zip(&d.state) {
            let _ = writeln!(o, "{} = {x:?}", key(name));
        }
        let action = actions.get(d.action).copied().unwrap_or(f64::NAN);
        let _ = writeln!(o, "action = {action:?}");
        if with_q {
            let _ = writeln!(o, "q_init = {:?}", d.q);
        }
        let note = match d.rule.and_then(|r| rules.get(r).map(|x| (r, x))) {
            Some((r, x)) => format!("rule {r} ({})", provenance_name(x.provenance)),
            None => "interpolated".into(),
        };
        let _ = writeln!(o, "note = {}", toml::Value::String(note));
    }
    o
}

/// `name` as a TOML key: bare if it can be, quoted otherwise.
fn key(name: &str) -> String {
    let bare = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare {
        name.to_string()
    } else {
        toml::Value::String(name.to_string()).to_string()
    }
}
