//! A model's rules as `friq inspect` shows them: a table with linguistic terms, or one sentence
//! per rule (`--rules`), each with its usage when `--usage` tallied it.

use super::q_label;
use friq_host::deploy::{LoadedModel, Usage};
use friq_host::escape::escape;
use friq_host::train::RuleRow;
use std::fmt::Write as _;

/// What the rules are shown with: the terms per dimension and the usage, if tallied.
pub struct RuleView<'a> {
    model: &'a LoadedModel,
    terms: &'a [Vec<String>],
    usage: Option<&'a Usage>,
    // Where each dimension's terms sit: the grid points, the action values last.
    points: Vec<Vec<f64>>,
}

impl<'a> RuleView<'a> {
    /// The rules of `model` with `terms` per dimension (the action last, from the model or a
    /// profile) and their `usage`, if tallied.
    pub fn new(model: &'a LoadedModel, terms: &'a [Vec<String>], usage: Option<&'a Usage>) -> Self {
        let mut points: Vec<Vec<f64>> = model.grids().into_iter().map(|(g, _)| g).collect();
        points.push(model.actions());
        Self {
            model,
            terms,
            usage,
            points,
        }
    }

    /// Each antecedent of `rule` as its term (or value), in dimension order; a don't care as
    /// `*`.
    fn antecedent_terms(&self, rule: &RuleRow) -> Vec<String> {
        rule.antecedents
            .iter()
            .enumerate()
            .map(|(k, &a)| {
                if rule.dont_care.contains(k) {
                    return friq_host::tsv::DONT_CARE.to_string();
                }
                let points = self.points.get(k).map_or(&[][..], Vec::as_slice);
                let terms = self.terms.get(k).map_or(&[][..], Vec::as_slice);
                term(a, points, terms)
            })
            .collect()
    }

    /// The dimension names, escaped; an unnamed dimension is `s1`, `s2`, … or `action`.
    fn names(&self) -> Vec<String> {
        let names = self.model.names();
        let last = names.len().saturating_sub(1);
        names
            .iter()
            .enumerate()
            .map(|(k, n)| match (n.is_empty(), k == last) {
                (false, _) => escape(n).into_owned(),
                (true, true) => "action".into(),
                (true, false) => format!("s{}", k + 1),
            })
            .collect()
    }

    /// The rules as a table, one row per rule, with the usage columns if tallied.
    pub fn table(&self, o: &mut String) {
        let rules = self.model.rules();
        let max_abs = rules.iter().map(|r| r.q.abs()).fold(0.0, f64::max);
        let mut header = self.names();
        header.insert(0, "#".into());
        header.extend(["q".into(), "label".into(), "origin".into()]);
        if self.usage.is_some() {
            header.extend(["used", "weight", "share", "usage"].map(String::from));
        }
        let mut table = vec![header];
        for (n, r) in rules.iter().enumerate() {
            let mut row = vec![n.to_string()];
            row.extend(self.antecedent_terms(r));
            row.push(format!("{:.3}", r.q));
            row.push(q_label(r.q, max_abs).into());
            row.push(friq_host::tsv::provenance_name(r.provenance));
            if let Some(u) = self.usage {
                row.push(u.decided.get(n).copied().unwrap_or(0).to_string());
                row.push(format!("{:.3}", u.weight.get(n).copied().unwrap_or(0.0)));
                row.push(format!("{:.2}%", 100.0 * u.share(n)));
                row.push(u.label(n).into());
            }
            table.push(row);
        }
        write_table(o, &table);
    }

    /// The rules as sentences: `IF position is LEFT3 AND velocity is STOPPED AND action is
    /// RIGHT THEN Q = -12.345 (bad)`, with the usage after a semicolon if tallied.
    pub fn sentences(&self, o: &mut String) {
        let rules = self.model.rules();
        let max_abs = rules.iter().map(|r| r.q.abs()).fold(0.0, f64::max);
        let names = self.names();
        for (n, r) in rules.iter().enumerate() {
            // A don't care is no condition: the sentence leaves it out.
            let parts: Vec<String> = names
                .iter()
                .zip(self.antecedent_terms(r))
                .enumerate()
                .filter(|&(k, _)| !r.dont_care.contains(k))
                .map(|(_, (name, t))| format!("{name} is {t}"))
                .collect();
            let _ = write!(
                o,
                "  #{n}: IF {} THEN Q = {:.3} ({})",
                parts.join(" AND "),
                r.q,
                q_label(r.q, max_abs)
            );
            if let Some(u) = self.usage {
                let _ = write!(
                    o,
                    "; decided {}, weight {:.3} ({:.2}%, {})",
                    u.decided.get(n).copied().unwrap_or(0),
                    u.weight.get(n).copied().unwrap_or(0.0),
                    100.0 * u.share(n),
                    u.label(n)
                );
            }
            o.push('\n');
        }
    }
}

/// `table` with its columns padded to their widest cell, two spaces apart, indented by two.
fn write_table(o: &mut String, table: &[Vec<String>]) {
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
    for row in table {
        let line: Vec<String> = row.iter().zip(&widths).map(|(s, &w)| pad(s, w)).collect();
        let _ = writeln!(o, "  {}", line.join("  ").trim_end());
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
