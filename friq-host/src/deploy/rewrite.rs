//! A loaded model written again with other rules: the same scalar type, dimensions, terms,
//! grids, actions, Shepard weighting, quantizer and record, so that a rewritten file differs
//! from its source only in the rule section (`friq reduce`).

use super::export::encode;
use super::loaded::LoadedModel;
use crate::error::HostError;
use crate::train::RuleRow;
use friq_core::model::{DimSpec, ModelSpec, Recorded};

/// `model` encoded with `rules` instead of its own, recording `recorded` (a version-2 model's
/// own record; a version-1 model records none, so the caller supplies one). Written in the
/// model's own scalar type; rewriting a model with its own rules and record gives its bytes.
///
/// # Errors
/// [`HostError::Model`] naming `origin` for a rule the scalar type cannot represent,
/// [`HostError::Usage`] for a rule with the wrong antecedent count.
pub fn rewrite(
    model: &LoadedModel,
    recorded: Recorded,
    rules: &[RuleRow],
    origin: &str,
) -> Result<Vec<u8>, HostError> {
    let terms: Vec<Vec<&str>> = model
        .dims
        .iter()
        .map(|d| d.terms.iter().map(String::as_str).collect())
        .collect();
    let states = usize::from(model.info.states);
    let dims: Vec<DimSpec<'_>> = model
        .dims
        .iter()
        .zip(&terms)
        .enumerate()
        .map(|(k, (d, terms))| DimSpec {
            name: &d.name,
            universe_points: d.universe_points,
            universe_step: d.universe_step,
            scaling: &d.scaling,
            grid: if k < states { &d.grid } else { &[] },
            grid_step: d.grid_step,
            terms,
        })
        .collect();
    let actions = model.actions();
    let spec = ModelSpec {
        shepard: model.info.shepard,
        quantizer: model.info.quantizer,
        recorded,
        dims: &dims,
        actions: &actions,
    };
    encode(&spec, rules, model.scalar, origin)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deploy::load;

    #[test]
    fn a_model_rewritten_with_its_own_rules_is_its_own_bytes() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/models");
        for name in [
            "reference-f64",
            "reference-f32",
            "reference-i16f16",
            "reference-i32f32",
            "cartpole-f64",
            "cartpole-i16f16",
            "acrobot-f32",
            "tuned-i32f32",
        ] {
            let path = dir.join(format!("{name}.friq"));
            let bytes = std::fs::read(&path).expect("fixture model");
            let model = load(&bytes, name).expect("loads");
            let recorded = model.info.recorded.expect("version 2");
            let again = rewrite(&model, recorded, &model.rules(), name).expect("rewrites");
            assert!(again == bytes, "{name}: rewritten bytes differ");
            let fewer = rewrite(&model, recorded, &model.rules()[1..], name).expect("rewrites");
            let reduced = load(&fewer, name).expect("loads");
            assert_eq!(reduced.info.rules + 1, model.info.rules, "{name}");
            assert_eq!(reduced.scalar, model.scalar, "{name}");
        }
    }
}
