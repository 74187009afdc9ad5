//! Expert rule files (TOML), their merge with the corner rules (through
//! [`friq_core::expert`]), and the expert validation report of the paper's conclusion.
//!
//! ```toml
//! # One [[rule]] per expert production rule "If position is .. And velocity is .. Then a = ..".
//! allow_duplicates = false   # optional; true keeps rules on the same universe point
//!
//! [[rule]]
//! position = -0.5            # state fields are named after the profile's [[state]] names
//! velocity = 0.0
//! action = -1.0              # one of the profile's action values
//! q_init = 7500.0            # optional: the expert's own Q value (wins over eta)
//! note = "R1 of Table 2"     # optional
//! ```
//!
//! Every error names the file, the line and column, the rule and the field.

use crate::config::{universe_range, Profile};
use crate::error::{HostError, LineIndex};
use crate::input;
use crate::setup;
use crate::train::{RuleRow, StepInfo};
use friq_core::error::{Error, ExpertProblem};
use friq_core::expert::{self as core_expert, ExpertRule, MergeSummary, QInit};
use friq_core::five::Five;
use friq_core::rule::Provenance;
use friq_core::space::Space;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;
use toml::de::{DeTable, DeValue};

/// η of eq. (12) when none is given: the paper found 0.75–1 best (Table 4) and uses 0.75.
pub const DEFAULT_ETA: f64 = 0.75;

/// One expert production rule as read from a file.
#[derive(Clone, Debug, PartialEq)]
pub struct ExpertEntry {
    /// State values, in the profile's dimension order.
    pub state: Vec<f64>,
    /// The expert's action value.
    pub action: f64,
    /// The expert's own initial Q value.
    pub q_init: Option<f64>,
    /// Free text.
    pub note: Option<String>,
    /// 1-based line of the rule's `[[rule]]` table.
    pub line: usize,
    /// 1-based column.
    pub col: usize,
}

/// An expert rule file.
#[derive(Clone, Debug, PartialEq)]
pub struct ExpertFile {
    /// File name (or other origin) for messages.
    pub origin: String,
    /// `allow_duplicates = true` at the top.
    pub allow_duplicates: bool,
    /// The rules in file order (expert `k` is `rules[k]`).
    pub rules: Vec<ExpertEntry>,
}

fn config_error(origin: &str, lines: &LineIndex<'_>, offset: usize, message: String) -> HostError {
    let (line, col) = lines.line_col(offset);
    HostError::Config {
        file: origin.to_string(),
        line,
        col,
        message,
    }
}

fn number(v: &DeValue<'_>) -> Option<f64> {
    match v {
        DeValue::Float(f) => f.as_str().replace('_', "").parse::<f64>().ok(),
        DeValue::Integer(i) => i64::from_str_radix(&i.as_str().replace('_', ""), i.radix())
            .ok()
            .map(|n| n as f64),
        _ => None,
    }
}

impl ExpertFile {
    /// Parses and checks an expert file against `profile`: the state fields are the profile's
    /// state names, `action` must be one of its action values, the values finite and inside the
    /// universes, and — unless `allow_duplicates = true` — no two rules on the same universe point
    /// in every antecedent (state and action).
    ///
    /// # Errors
    /// [`HostError::Config`] with file, line, column, rule and field.
    pub fn parse(text: &str, origin: &str, profile: &Profile) -> Result<Self, HostError> {
        let doc = DeTable::parse(text).map_err(|e| HostError::from_toml(origin, text, &e))?;
        let lines = LineIndex::new(text);
        let err = |offset: usize, m: String| config_error(origin, &lines, offset, m);
        let mut allow_duplicates = false;
        let mut tables = None;
        for (key, value) in doc.get_ref().iter() {
            match key.get_ref().as_ref() {
                "allow_duplicates" => match value.get_ref() {
                    DeValue::Boolean(b) => allow_duplicates = *b,
                    other => {
                        return Err(err(
                            value.span().start,
                            format!("`allow_duplicates`: expected true or false, found a {}", other.type_str()),
                        ))
                    }
                },
                "rule" => match value.get_ref() {
                    DeValue::Array(a) => tables = Some(a),
                    other => {
                        return Err(err(
                            value.span().start,
                            format!("`rule`: expected [[rule]] tables, found a {}", other.type_str()),
                        ))
                    }
                },
                other => {
                    return Err(err(
                        key.span().start,
                        format!("unknown top-level field `{other}` (expected `allow_duplicates` or [[rule]] tables)"),
                    ))
                }
            }
        }
        let Some(tables) = tables else {
            return Err(err(
                0,
                "no [[rule]] tables: an expert file needs at least one rule".into(),
            ));
        };
        if let Some(extra) = tables.get(input::EXPERT_RULES) {
            return Err(err(
                extra.span().start,
                format!(
                    "rule {}: an expert file holds at most {} rules (the compiled rule capacity), this one {}",
                    input::EXPERT_RULES + 1,
                    input::EXPERT_RULES,
                    tables.len()
                ),
            ));
        }
        let names: Vec<&str> = profile.state.iter().map(|s| s.name.as_str()).collect();
        let actions = profile.actions();
        let ranges: Vec<(f64, f64)> = profile
            .state
            .iter()
            .map(|d| universe_range(d.universe_points, d.universe_step))
            .collect();
        let mut rules = Vec::with_capacity(tables.len());
        for (k, item) in tables.iter().enumerate() {
            let n = k + 1;
            let DeValue::Table(t) = item.get_ref() else {
                return Err(err(
                    item.span().start,
                    format!("rule {n}: expected a [[rule]] table"),
                ));
            };
            let mut state: Vec<Option<f64>> = vec![None; names.len()];
            let mut action = None;
            let mut q_init = None;
            let mut note = None;
            for (key, value) in t.iter() {
                let field = key.get_ref().as_ref();
                let at = value.span().start;
                let num = |what: &str| -> Result<f64, HostError> {
                    let x = number(value.get_ref()).ok_or_else(|| {
                        err(
                            at,
                            format!(
                                "rule {n}, field `{field}`: expected {what}, found a {}",
                                value.get_ref().type_str()
                            ),
                        )
                    })?;
                    if x.is_finite() {
                        Ok(x)
                    } else {
                        Err(err(
                            at,
                            format!("rule {n}, field `{field}`: {x} is not a finite number"),
                        ))
                    }
                };
                if let Some(d) = names.iter().position(|&s| s == field) {
                    let x = num("a number")?;
                    let (lo, hi) = ranges[d];
                    if x < lo || x > hi {
                        return Err(err(
                            at,
                            format!("rule {n}, field `{field}`: {x} lies outside the universe [{lo}, {hi}]"),
                        ));
                    }
                    state[d] = Some(x);
                    continue;
                }
                match field {
                    "action" => {
                        let x = num("an action value")?;
                        if !actions.contains(&x) {
                            return Err(err(
                                at,
                                format!("rule {n}, field `action`: {x} is not one of the profile's actions {actions:?}"),
                            ));
                        }
                        action = Some(x);
                    }
                    "q_init" => q_init = Some(num("a number")?),
                    "note" => match value.get_ref() {
                        DeValue::String(s) => note = Some(s.to_string()),
                        other => {
                            return Err(err(
                                at,
                                format!("rule {n}, field `note`: expected a string, found a {}", other.type_str()),
                            ))
                        }
                    },
                    other => {
                        return Err(err(
                            key.span().start,
                            format!(
                                "rule {n}: unknown field `{other}` (expected {}, `action`, `q_init` or `note`)",
                                names.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", ")
                            ),
                        ))
                    }
                }
            }
            let start = item.span().start;
            let mut values = Vec::with_capacity(names.len());
            for (d, v) in state.iter().enumerate() {
                match v {
                    Some(x) => values.push(*x),
                    None => {
                        return Err(err(
                            start,
                            format!("rule {n}: missing field `{}`", names[d]),
                        ));
                    }
                }
            }
            let Some(action) = action else {
                return Err(err(start, format!("rule {n}: missing field `action`")));
            };
            let (line, col) = lines.line_col(start);
            rules.push(ExpertEntry {
                state: values,
                action,
                q_init,
                note,
                line,
                col,
            });
        }
        let file = ExpertFile {
            origin: origin.to_string(),
            allow_duplicates,
            rules,
        };
        // Duplicates (and anything else the core refuses) are checked on the profile's space.
        file.check(profile)?;
        Ok(file)
    }

    /// Reads and parses an expert file.
    ///
    /// # Errors
    /// [`HostError::Io`] if it cannot be read or exceeds [`input::EXPERT`], otherwise as
    /// [`ExpertFile::parse`].
    pub fn load(path: &Path, profile: &Profile) -> Result<Self, HostError> {
        let text = input::read_text(path, input::EXPERT)?;
        Self::parse(&text, &path.display().to_string(), profile)
    }

    /// The merged initial rule base of the paper's Table 3 for `profile` at `eta`: the expert
    /// rules first (`q_init` or `Q_init = η·g_max/(1−γ)` with γ the profile's and g_max its goal
    /// reward), then the corner rules not replaced by an expert rule on their universe point.
    ///
    /// # Errors
    /// [`HostError::Config`] naming the rule's line for a rule the core refuses (duplicates)
    /// and for a merged rule base over the compiled rule capacity; [`HostError::Core`] for
    /// γ ≥ 1 without `q_init` or a bad η.
    pub fn merged(
        &self,
        profile: &Profile,
        eta: f64,
    ) -> Result<(Vec<RuleRow>, MergeSummary), HostError> {
        let merged = match profile.antecedents() {
            2 => self.merged_d::<2>(profile, eta),
            3 => self.merged_d::<3>(profile, eta),
            4 => self.merged_d::<4>(profile, eta),
            5 => self.merged_d::<5>(profile, eta),
            6 => self.merged_d::<6>(profile, eta),
            7 => self.merged_d::<7>(profile, eta),
            n => Err(profile.invalid(
                "state",
                format!(
                    "expert rules for {} state dimensions are not supported by this build",
                    n - 1
                ),
            )),
        }?;
        self.fits(&merged.1)?;
        Ok(merged)
    }

    /// The merged rule base fits the compiled capacity; if not, the error names this file at
    /// the first rule that does not fit (the last expert rule when the corner rules overflow).
    fn fits(&self, summary: &MergeSummary) -> Result<(), HostError> {
        let total = summary.total();
        if total <= crate::RULE_CAPACITY {
            return Ok(());
        }
        let k = crate::RULE_CAPACITY.min(self.rules.len().saturating_sub(1));
        let (line, col) = self.rules.get(k).map_or((1, 1), |r| (r.line, r.col));
        Err(HostError::Config {
            file: self.origin.clone(),
            line,
            col,
            message: format!(
                "rule {}: the merged initial rule base would hold {total} rules ({} expert and {} corner rules), more than the compiled capacity of {}",
                k + 1,
                summary.experts,
                summary.corners_kept,
                crate::RULE_CAPACITY
            ),
        })
    }

    fn check(&self, profile: &Profile) -> Result<(), HostError> {
        match profile.antecedents() {
            2 => self.check_d::<2>(profile),
            3 => self.check_d::<3>(profile),
            4 => self.check_d::<4>(profile),
            5 => self.check_d::<5>(profile),
            6 => self.check_d::<6>(profile),
            7 => self.check_d::<7>(profile),
            n => Err(profile.invalid(
                "state",
                format!(
                    "expert rules for {} state dimensions are not supported by this build",
                    n - 1
                ),
            )),
        }
    }

    /// The core's check, with its errors in its order, in linear time: the core compares every
    /// pair of rules (it has no memory to spare), so each rule is checked alone and duplicates
    /// are found with a map from universe point to the first rule on it.
    fn check_d<const D: usize>(&self, profile: &Profile) -> Result<(), HostError> {
        let space = setup::space::<D>(profile)?;
        self.check_on(&space, &self.experts::<D>())
    }

    /// [`Self::check_d`] on a space and expert list already built.
    fn check_on<const D: usize>(
        &self,
        space: &Space<f64, D, { crate::UNIVERSE_CAPACITY }>,
        experts: &[ExpertRule<f64, D>],
    ) -> Result<(), HostError> {
        if experts.len() > usize::from(u16::MAX) {
            return core_expert::check(space, experts, self.allow_duplicates)
                .map_err(|e| self.core_error(e));
        }
        let mut first: HashMap<[u16; D], u16> = HashMap::with_capacity(experts.len());
        for (r, k) in experts.iter().zip(0u16..) {
            let renumbered = |e: Error| match e {
                Error::InvalidExpertRule { problem, .. } => {
                    Error::InvalidExpertRule { rule: k, problem }
                }
                e => e,
            };
            core_expert::check(space, std::slice::from_ref(r), true)
                .map_err(|e| self.core_error(renumbered(e)))?;
            if self.allow_duplicates {
                continue;
            }
            let point = space
                .locate(&r.antecedents)
                .map_err(|e| self.core_error(e))?
                .index;
            if let Some(&of) = first.get(&point) {
                return Err(self.core_error(Error::InvalidExpertRule {
                    rule: k,
                    problem: ExpertProblem::Duplicate { of },
                }));
            }
            first.insert(point, k);
        }
        Ok(())
    }

    /// The rules in the core's shape: states then the action value.
    fn experts<const D: usize>(&self) -> Vec<ExpertRule<f64, D>> {
        self.rules
            .iter()
            .map(|r| {
                let mut antecedents = [0.0; D];
                for (slot, &x) in antecedents
                    .iter_mut()
                    .zip(r.state.iter().chain(std::iter::once(&r.action)))
                {
                    *slot = x;
                }
                ExpertRule {
                    antecedents,
                    q_init: r.q_init,
                }
            })
            .collect()
    }

    fn merged_d<const D: usize>(
        &self,
        profile: &Profile,
        eta: f64,
    ) -> Result<(Vec<RuleRow>, MergeSummary), HostError> {
        let space = setup::space::<D>(profile)?;
        let experts = self.experts::<D>();
        // Checked here in linear time, so the core's merge need not compare every pair again.
        self.check_on(&space, &experts)?;
        let q = QInit {
            eta,
            g_max: goal_reward(profile),
            gamma: profile.learning.gamma,
        };
        let mut rows = Vec::new();
        let summary = core_expert::merge(
            &space,
            &experts,
            &setup::corner_rules::<D>(profile),
            &q,
            true,
            |r| {
                rows.push(RuleRow {
                    antecedents: r.antecedents.to_vec(),
                    dont_care: friq_core::rule::DontCare::NONE,
                    q: r.q,
                    provenance: r.provenance,
                });
                Ok(())
            },
        )
        .map_err(|e| self.core_error(e))?;
        Ok((rows, summary))
    }

    fn core_error(&self, e: Error) -> HostError {
        if let Error::InvalidExpertRule { rule, problem } = e {
            if let Some(r) = self.rules.get(usize::from(rule)) {
                let n = u32::from(rule) + 1;
                let message = match problem {
                    ExpertProblem::Duplicate { of } => format!(
                        "rule {n}: lies on the same universe point in every antecedent (state and action) as rule {} (line {}); set `allow_duplicates = true` at the top to keep both",
                        u32::from(of) + 1,
                        self.rules.get(usize::from(of)).map_or(0, |f| f.line)
                    ),
                    ExpertProblem::MissingQInit { gamma } => format!(
                        "rule {n}: no `q_init`, and Q_init = eta*g_max/(1-gamma) is undefined for the profile's gamma = {gamma:?} >= 1; give `q_init` or use a profile with gamma < 1"
                    ),
                    other => format!("rule {n}: {other}"),
                };
                return HostError::Config {
                    file: self.origin.clone(),
                    line: r.line,
                    col: r.col,
                    message,
                };
            }
        }
        HostError::core(format!("merging the expert rules of {}", self.origin), e)
    }
}

/// g_max of eq. (12): the profile's goal reward.
pub fn goal_reward(profile: &Profile) -> f64 {
    profile.mountain_car.as_ref().map_or(0.0, |m| m.goal_reward)
}

/// Follows the consequents of the expert rules step by step during a run (an observer for
/// [`crate::train::train`]).
#[derive(Clone, Debug)]
pub struct ChangeTracker {
    /// `(expert k, rule index)` of every expert rule of the initial rule base.
    slots: Vec<(u16, usize)>,
    last: Vec<f64>,
    largest: Vec<f64>,
}

impl ChangeTracker {
    /// Tracks the expert rules of an initial rule base.
    pub fn new(initial: &[RuleRow]) -> Self {
        let mut slots = Vec::new();
        let mut last = Vec::new();
        for (i, r) in initial.iter().enumerate() {
            if let Provenance::Expert(k) = r.provenance {
                slots.push((k, i));
                last.push(r.q);
            }
        }
        let largest = vec![0.0; slots.len()];
        Self {
            slots,
            last,
            largest,
        }
    }

    /// Records one learning step.
    pub fn step(&mut self, info: &StepInfo<'_>) {
        for ((&(_, i), last), largest) in self
            .slots
            .iter()
            .zip(self.last.iter_mut())
            .zip(self.largest.iter_mut())
        {
            if let Some(&q) = info.q.get(i) {
                let d = q - *last;
                if d.abs() > largest.abs() {
                    *largest = d;
                }
                *last = q;
            }
        }
    }

    /// Largest single-step change (signed) of expert `k`'s consequent, if it is tracked.
    pub fn largest(&self, k: u16) -> Option<f64> {
        self.slots
            .iter()
            .position(|&(e, _)| e == k)
            .and_then(|p| self.largest.get(p).copied())
    }
}

/// One line of the expert validation report.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidationRow {
    /// 1-based rule number in the expert's file.
    pub rule: usize,
    /// The expert's note.
    pub note: Option<String>,
    /// The rule's state.
    pub state: Vec<f64>,
    /// The expert's action.
    pub expert_action: f64,
    /// Consequent at the start of learning.
    pub initial_q: f64,
    /// Consequent after learning.
    pub final_q: f64,
    /// Largest change of the consequent in a single learning step (signed).
    pub largest_change: f64,
    /// The greedy action (eq. (7)) at the rule's state after learning.
    pub greedy_action: f64,
    /// The greedy action is the expert's.
    pub confirmed: bool,
}

/// The expert validation report of the paper's conclusion.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidationReport {
    /// State dimension names.
    pub state_names: Vec<String>,
    /// One row per expert rule, in file order.
    pub rows: Vec<ValidationRow>,
}

impl ValidationReport {
    /// Fetches the expert rules back from the final rule base `rules` (by provenance) and compares
    /// them with the initial rule base and the greedy policy after learning.
    ///
    /// # Errors
    /// [`HostError::Config`]/[`HostError::Core`] if the final rule base cannot be rebuilt or
    /// evaluated.
    pub fn build(
        profile: &Profile,
        file: &ExpertFile,
        initial: &[RuleRow],
        rules: &[RuleRow],
        tracker: &ChangeTracker,
    ) -> Result<Self, HostError> {
        let greedy = greedy_actions(
            profile,
            rules,
            &file
                .rules
                .iter()
                .map(|r| r.state.clone())
                .collect::<Vec<_>>(),
        )?;
        let actions = profile.actions();
        let mut rows = Vec::with_capacity(file.rules.len());
        for (k, (entry, g)) in file.rules.iter().zip(greedy).enumerate() {
            let prov = Provenance::Expert(k as u16);
            let find = |list: &[RuleRow]| list.iter().find(|r| r.provenance == prov).map(|r| r.q);
            let initial_q = find(initial).unwrap_or(f64::NAN);
            let final_q = find(rules).unwrap_or(f64::NAN);
            let greedy_action = actions.get(g).copied().unwrap_or(f64::NAN);
            rows.push(ValidationRow {
                rule: k + 1,
                note: entry.note.clone(),
                state: entry.state.clone(),
                expert_action: entry.action,
                initial_q,
                final_q,
                largest_change: tracker.largest(k as u16).unwrap_or(0.0),
                greedy_action,
                confirmed: greedy_action == entry.action,
            });
        }
        Ok(Self {
            state_names: profile.state.iter().map(|s| s.name.clone()).collect(),
            rows,
        })
    }

    /// How many expert rules the learning confirmed (greedy action = expert's action).
    pub fn confirmed(&self) -> usize {
        self.rows.iter().filter(|r| r.confirmed).count()
    }

    /// Expert rules whose consequent no learning step changed.
    pub fn untouched(&self) -> usize {
        self.rows.iter().filter(|r| r.largest_change == 0.0).count()
    }

    /// The summary line.
    pub fn summary(&self) -> String {
        format!(
            "expert validation: {} of {} expert rules confirmed (the greedy action at their state is the expert's); {} never changed by learning; training removes no rule (`friq reduce` on the model does)",
            self.confirmed(),
            self.rows.len(),
            self.untouched()
        )
    }

    /// A fixed-width table for the terminal, with the summary line last (names escaped).
    pub fn text(&self) -> String {
        let mut out = String::new();
        let _ = write!(out, "{:>4}", "rule");
        for n in &self.state_names {
            let _ = write!(out, " {:>9}", crate::escape::escape(n));
        }
        let _ = writeln!(
            out,
            " {:>7} {:>12} {:>12} {:>12} {:>7} confirmed",
            "expert", "initial_q", "final_q", "max_change", "greedy"
        );
        for r in &self.rows {
            let _ = write!(out, "{:>4}", r.rule);
            for s in &r.state {
                let _ = write!(out, " {s:>9}");
            }
            let _ = writeln!(
                out,
                " {:>7} {:>12.3} {:>12.3} {:>12.3} {:>7} {}",
                r.expert_action,
                r.initial_q,
                r.final_q,
                r.largest_change,
                r.greedy_action,
                if r.confirmed { "yes" } else { "no" }
            );
        }
        out.push_str(&self.summary());
        out.push('\n');
        out
    }

    /// CSV with a header; floats in shortest round-trip form.
    pub fn csv(&self) -> String {
        let mut out = String::from("rule,");
        for n in &self.state_names {
            let _ = write!(out, "{n},");
        }
        out.push_str(
            "expert_action,initial_q,final_q,largest_change,greedy_action,confirmed,note\n",
        );
        for r in &self.rows {
            let _ = write!(out, "{},", r.rule);
            for s in &r.state {
                let _ = write!(out, "{s:?},");
            }
            let note = r.note.as_deref().unwrap_or("").replace('"', "\"\"");
            let _ = writeln!(
                out,
                "{:?},{:?},{:?},{:?},{:?},{},\"{note}\"",
                r.expert_action,
                r.initial_q,
                r.final_q,
                r.largest_change,
                r.greedy_action,
                r.confirmed
            );
        }
        out
    }

    /// JSON: `{"confirmed": n, "total": n, "rules": [...]}`.
    pub fn json(&self) -> String {
        let rules: Vec<serde_json::Value> = self
            .rows
            .iter()
            .map(|r| {
                let mut state = serde_json::Map::new();
                for (n, s) in self.state_names.iter().zip(&r.state) {
                    state.insert(n.clone(), serde_json::json!(s));
                }
                serde_json::json!({
                    "rule": r.rule,
                    "note": r.note,
                    "state": state,
                    "expert_action": r.expert_action,
                    "initial_q": r.initial_q,
                    "final_q": r.final_q,
                    "largest_change": r.largest_change,
                    "greedy_action": r.greedy_action,
                    "confirmed": r.confirmed,
                })
            })
            .collect();
        let doc = serde_json::json!({
            "confirmed": self.confirmed(),
            "total": self.rows.len(),
            "rules": rules,
        });
        serde_json::to_string_pretty(&doc).unwrap_or_default() + "\n"
    }
}

/// Greedy action indices (eq. (7)) at `states` for the rule base `rules`.
///
/// # Errors
/// As [`crate::train::initial_agent`] and [`Five::best_action`].
pub fn greedy_actions(
    profile: &Profile,
    rules: &[RuleRow],
    states: &[Vec<f64>],
) -> Result<Vec<usize>, HostError> {
    match profile.antecedents() {
        3 => greedy_d::<3>(profile, rules, states),
        5 => greedy_d::<5>(profile, rules, states),
        n => Err(profile.invalid(
            "state",
            format!("{} state dimensions are not supported by this build", n - 1),
        )),
    }
}

fn greedy_d<const D: usize>(
    profile: &Profile,
    rules: &[RuleRow],
    states: &[Vec<f64>],
) -> Result<Vec<usize>, HostError> {
    let options = crate::train::TrainOptions {
        initial: Some(rules.to_vec()),
        ..Default::default()
    };
    let agent = crate::train::initial_agent::<D>(profile, &options)?;
    states
        .iter()
        .map(|s| {
            Five::new(&agent.space, &agent.rules)
                .best_action(s.as_slice())
                .map(|g| g.action)
                .map_err(|e| HostError::core(format!("greedy action at {s:?}"), e))
        })
        .collect()
}
