//! Rules TSV files read back (`friq train --rules-out` writes them; `friq export` reads them).

use crate::config::Profile;
use crate::error::HostError;
use crate::train::RuleRow;
use friq_core::rule::{DontCare, Provenance};

fn parse_provenance(s: &str) -> Option<Provenance> {
    match s {
        "corner" => Some(Provenance::Corner),
        "learned" => Some(Provenance::Learned),
        _ => {
            let k: u32 = s.strip_prefix("expert:")?.parse().ok()?;
            let k = u16::try_from(k.checked_sub(1)?).ok()?;
            Some(Provenance::Expert(k))
        }
    }
}

/// Reads a rules TSV as `friq train --rules-out` writes it: a header with the profile's state
/// names, `action` (or the action's name), `q` and `origin`, then one rule per line.
///
/// # Errors
/// [`HostError::Config`] naming `origin`, the line and the column of the first bad header name,
/// field count, number or origin, or of the first row past [`crate::input::TSV_ROWS`].
pub fn parse_rules(text: &str, origin: &str, profile: &Profile) -> Result<Vec<RuleRow>, HostError> {
    let bad = |line: usize, col: usize, message: String| HostError::Config {
        file: origin.to_string(),
        line,
        col,
        message,
    };
    let mut lines = text.lines().enumerate();
    let Some((_, header)) = lines.next() else {
        return Err(bad(
            1,
            1,
            "empty rules file (expected a header line)".into(),
        ));
    };
    let mut expected: Vec<String> = profile.state.iter().map(|s| s.name.clone()).collect();
    expected.push("action".into());
    expected.push("q".into());
    expected.push("origin".into());
    let names: Vec<&str> = header.split('\t').collect();
    let mut col = 1;
    for (i, want) in expected.iter().enumerate() {
        let got = names.get(i).copied().unwrap_or("");
        let ok = got == want || (i + 3 == expected.len() && got == profile.action.name);
        if !ok {
            return Err(bad(
                1,
                col,
                format!("column {} is `{got}`, expected `{want}`", i + 1),
            ));
        }
        col += got.chars().count() + 1;
    }
    if names.len() != expected.len() {
        return Err(bad(
            1,
            col,
            format!("{} columns, expected {}", names.len(), expected.len()),
        ));
    }
    let dims = profile.antecedents();
    let mut rows = Vec::new();
    for (n, line) in lines {
        let line_no = n + 1;
        if line.trim().is_empty() {
            continue;
        }
        if rows.len() == crate::input::TSV_ROWS {
            return Err(bad(
                line_no,
                1,
                format!(
                    "more than {} rules (the compiled rule capacity)",
                    crate::input::TSV_ROWS
                ),
            ));
        }
        let fields: Vec<&str> = line.split('\t').collect();
        if fields.len() != expected.len() {
            return Err(bad(
                line_no,
                1,
                format!("{} fields, expected {}", fields.len(), expected.len()),
            ));
        }
        let mut col = 1;
        let mut values = Vec::with_capacity(dims + 1);
        let mut dont_care = DontCare::NONE;
        for (i, f) in fields.iter().take(dims + 1).enumerate() {
            // State antecedents only: the action and q always have a value.
            if *f == crate::tsv::DONT_CARE && i + 1 < dims {
                dont_care = dont_care.with(i);
                values.push(0.0);
                col += f.chars().count() + 1;
                continue;
            }
            let v: f64 = f
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| {
                    bad(
                        line_no,
                        col,
                        if i + 1 < dims {
                            format!(
                                "`{}`: `{f}` is not a finite number or `{}`",
                                expected[i],
                                crate::tsv::DONT_CARE
                            )
                        } else {
                            format!("`{}`: `{f}` is not a finite number", expected[i])
                        },
                    )
                })?;
            values.push(v);
            col += f.chars().count() + 1;
        }
        let origin_field = fields[dims + 1];
        let provenance = parse_provenance(origin_field).ok_or_else(|| {
            bad(
                line_no,
                col,
                format!("`origin`: `{origin_field}` is not corner, learned or expert:K"),
            )
        })?;
        let q = values.pop().unwrap_or(0.0);
        rows.push(RuleRow {
            antecedents: values,
            dont_care,
            q,
            provenance,
        });
    }
    Ok(rows)
}
