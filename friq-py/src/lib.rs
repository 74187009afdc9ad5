//! `friq._friq`: the Python binding of friq's step-wise training session
//! ([`friq_host::session::Session`]), its models ([`friq_host::deploy`]), profiles and expert
//! rules. A thin layer: the Python package `friq` (in `python/friq/`) builds the profiles from
//! Gymnasium spaces and runs the episodes; every decision and update happens in friq-host and
//! friq-core, and every error carries the CLI's one-line message.

mod errors;
mod model;
mod obs;
mod session;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _friq(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    m.add_class::<session::Session>()?;
    m.add_class::<session::Rules>()?;
    m.add_class::<model::Model>()?;
    m.add_function(wrap_pyfunction!(session::check_profile, m)?)?;
    m.add_function(wrap_pyfunction!(session::builtin_profile, m)?)?;
    m.add_function(wrap_pyfunction!(session::builtin_profiles, m)?)?;
    m.add_function(wrap_pyfunction!(session::merge_expert, m)?)?;
    m.add("HOST_MAX_STATES", friq_host::deploy::HOST_MAX_STATES)?;
    m.add("RULE_CAPACITY", friq_host::RULE_CAPACITY)?;
    Ok(())
}
