//! The training session, its rule bases, profiles and expert rules, for Python.

use crate::errors::OrPy;
use crate::obs::Obs;
use friq_core::rule::{DontCare, Provenance};
use friq_host::config::{Profile, BUILTIN_PROFILES};
use friq_host::deploy::{self, ScalarType};
use friq_host::expert::ExpertFile;
use friq_host::train::RuleRow;
use pyo3::prelude::*;
use std::path::Path;

/// A rule base copied out of a session (a snapshot, a merged expert rule base).
#[pyclass(module = "friq._friq", frozen)]
pub struct Rules {
    pub rows: Vec<RuleRow>,
}

/// A rule's provenance as Python sees it: `corner`, `expert:K` (the expert rule's 0-based
/// index) or `learned`.
pub fn provenance_name(p: Provenance) -> String {
    match p {
        Provenance::Corner => "corner".into(),
        Provenance::Expert(k) => format!("expert:{k}"),
        Provenance::Learned => "learned".into(),
    }
}

fn provenance_of(name: &str) -> PyResult<Provenance> {
    match name {
        "corner" => Ok(Provenance::Corner),
        "learned" => Ok(Provenance::Learned),
        _ => name
            .strip_prefix("expert:")
            .and_then(|k| k.parse().ok())
            .map(Provenance::Expert)
            .ok_or_else(|| {
                crate::errors::to_py(friq_host::error::HostError::Usage(format!(
                    "unknown rule provenance `{name}` (expected corner, expert:K or learned)"
                )))
            }),
    }
}

#[pymethods]
impl Rules {
    /// Rules from `(antecedents, q, provenance)` tuples, as [`Rules::to_list`] gives them.
    #[staticmethod]
    fn from_list(rules: Vec<(Vec<f64>, f64, String)>) -> PyResult<Self> {
        let rows = rules
            .into_iter()
            .map(|(antecedents, q, p)| {
                Ok(RuleRow {
                    antecedents,
                    dont_care: DontCare::NONE,
                    q,
                    provenance: provenance_of(&p)?,
                })
            })
            .collect::<PyResult<_>>()?;
        Ok(Self { rows })
    }

    fn __len__(&self) -> usize {
        self.rows.len()
    }

    /// The rules as `(antecedents, q, provenance)` tuples: the state values, then the action
    /// value; provenance `corner`, `expert:K` or `learned`. A rule with "don't care"
    /// antecedents (from `friq reduce --strategy antecedent-redundancy`) has no such tuple: an
    /// error rather than a rule that silently cares.
    fn to_list(&self) -> PyResult<Vec<(Vec<f64>, f64, String)>> {
        self.rows
            .iter()
            .enumerate()
            .map(|(k, r)| {
                if r.dont_care != DontCare::NONE {
                    return Err(crate::errors::to_py(friq_host::error::HostError::Usage(
                        format!(
                            "rule {k} has don't-care antecedents, which a rule list cannot hold"
                        ),
                    )));
                }
                Ok((r.antecedents.clone(), r.q, provenance_name(r.provenance)))
            })
            .collect()
    }
}

/// A step-wise FRIQ-learning session of a profile (see `friq_host::session::Session`).
#[pyclass(module = "friq._friq")]
pub struct Session {
    inner: friq_host::session::Session,
}

/// A profile parsed from TOML text (`origin` names it in errors).
fn parse(text: &str, origin: &str) -> PyResult<Profile> {
    Profile::parse(text, origin).or_py()
}

/// The scalar type of a name (`f64`, `f32`, `i16f16`, `i32f32`).
fn scalar(name: &str) -> PyResult<ScalarType> {
    [
        ScalarType::F64,
        ScalarType::F32,
        ScalarType::I16f16,
        ScalarType::I32f32,
    ]
    .into_iter()
    .find(|s| s.name() == name)
    .ok_or_else(|| {
        crate::errors::to_py(friq_host::error::HostError::Usage(format!(
            "unknown scalar `{name}` (expected f64, f32, i16f16 or i32f32)"
        )))
    })
}

#[pymethods]
impl Session {
    #[new]
    #[pyo3(signature = (profile, origin, seed, initial = None))]
    fn new(
        profile: &str,
        origin: &str,
        seed: u64,
        initial: Option<PyRef<'_, Rules>>,
    ) -> PyResult<Self> {
        let profile = parse(profile, origin)?;
        let initial = initial.as_ref().map(|r| r.rows.as_slice());
        let inner = friq_host::session::Session::new(&profile, initial, seed).or_py()?;
        Ok(Self { inner })
    }

    /// Starts an episode at `obs`; returns the action index to apply.
    fn begin(&mut self, obs: Obs) -> PyResult<usize> {
        self.inner.begin(obs.as_slice()).or_py()
    }

    /// Learns from the last action's reward and next observation; returns the next action
    /// index, or `None` after a terminal state.
    fn step(&mut self, reward: f64, obs: Obs, terminated: bool) -> PyResult<Option<usize>> {
        self.inner.step(reward, obs.as_slice(), terminated).or_py()
    }

    /// The greedy action index at `obs` (no learning).
    fn act(&mut self, obs: Obs) -> PyResult<usize> {
        self.inner.act(obs.as_slice()).or_py()
    }

    /// Reseeds the policy's generator.
    fn reseed(&mut self, seed: u64) {
        self.inner.reseed(seed);
    }

    /// A copy of the rule base.
    fn rules(&self) -> Rules {
        Rules {
            rows: self.inner.rules(),
        }
    }

    /// Number of rules.
    #[getter]
    fn rule_count(&self) -> usize {
        self.inner.rule_count()
    }

    /// Episodes begun.
    #[getter]
    fn episodes(&self) -> u32 {
        self.inner.episodes()
    }

    /// The profile's TOML text.
    #[getter]
    fn profile(&self) -> String {
        self.inner.profile().source.clone()
    }

    /// Writes `rules` (the session's own if `None`) as a model file computing in `scalar`;
    /// returns its size in bytes and the type alias of the smallest device controller.
    #[pyo3(signature = (path, scalar = "f64", rules = None))]
    fn save(
        &self,
        path: &str,
        scalar: &str,
        rules: Option<PyRef<'_, Rules>>,
    ) -> PyResult<(usize, String)> {
        let kind = self::scalar(scalar)?;
        let own;
        let rows = match &rules {
            Some(r) => r.rows.as_slice(),
            None => {
                own = self.inner.rules();
                own.as_slice()
            }
        };
        let (bytes, model) =
            deploy::export_loaded(self.inner.profile(), rows, kind, path).or_py()?;
        friq_host::output::write(Path::new(path), &bytes).or_py()?;
        Ok((bytes.len(), model.controller_alias()))
    }
}

/// Parses and checks a profile's TOML text; raises `ConfigError` with the CLI's message.
#[pyfunction]
pub fn check_profile(text: &str, origin: &str) -> PyResult<()> {
    parse(text, origin).map(|_| ())
}

/// The TOML text of a built-in profile.
#[pyfunction]
pub fn builtin_profile(name: &str) -> PyResult<String> {
    Profile::builtin(name).or_py().map(|p| p.source)
}

/// The names of the built-in profiles.
#[pyfunction]
pub fn builtin_profiles() -> Vec<&'static str> {
    BUILTIN_PROFILES.iter().map(|(n, _)| *n).collect()
}

/// The initial rule base of the expert rules of `expert` (TOML text named `expert_origin`)
/// merged with the corner rules of `profile` at `eta` (the paper's Table 3).
#[pyfunction]
pub fn merge_expert(
    profile: &str,
    origin: &str,
    expert: &str,
    expert_origin: &str,
    eta: f64,
) -> PyResult<Rules> {
    let profile = parse(profile, origin)?;
    let file = ExpertFile::parse(expert, expert_origin, &profile).or_py()?;
    let (rows, _) = file.merged(&profile, eta).or_py()?;
    Ok(Rules { rows })
}
