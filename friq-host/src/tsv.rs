//! Tab-separated output files: the episode log and the rule base.

use crate::train::{EpisodeRow, RuleRow};
use friq_core::rule::Provenance;
use std::fmt::Write as _;

/// The episode log, with the header `episode steps total_reward rules` of the reference file
/// (total reward with six decimals, as the C program prints it).
pub fn episodes(rows: &[EpisodeRow]) -> String {
    let mut out = String::from("episode\tsteps\ttotal_reward\trules\n");
    for r in rows {
        let _ = writeln!(
            out,
            "{}\t{}\t{:.6}\t{}",
            r.episode, r.steps, r.total_reward, r.rules
        );
    }
    out
}

/// Name of a provenance in files: `corner`, `expert:K` (1-based, as in the expert's file) or
/// `learned`.
pub fn provenance_name(p: Provenance) -> String {
    match p {
        Provenance::Corner => "corner".into(),
        Provenance::Expert(k) => format!("expert:{}", u32::from(k) + 1),
        Provenance::Learned => "learned".into(),
    }
}

/// What a rules file shows for a don't-care antecedent (and reads back as one).
pub const DONT_CARE: &str = "*";

/// The rule base in rule order: one column per antecedent (named after the profile's
/// dimensions; [`DONT_CARE`] where the rule does not care), `q`, and `origin`; floats in their
/// shortest round-trip form.
pub fn rules(names: &[String], rows: &[RuleRow]) -> String {
    let mut out = names.join("\t");
    out.push_str("\tq\torigin\n");
    for r in rows {
        for (k, a) in r.antecedents.iter().enumerate() {
            if r.dont_care.contains(k) {
                let _ = write!(out, "{DONT_CARE}\t");
            } else {
                let _ = write!(out, "{a:?}\t");
            }
        }
        let _ = writeln!(out, "{:?}\t{}", r.q, provenance_name(r.provenance));
    }
    out
}
