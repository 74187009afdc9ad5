//! friq's errors as Python exceptions: one class per kind of [`HostError`], all under
//! `friq.FriqError`, each with the CLI's one-line message.

use friq_host::error::HostError;
use pyo3::exceptions::{PyException, PyOSError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(friq, FriqError, PyException, "Any error of friq.");
pyo3::create_exception!(
    friq,
    ConfigError,
    FriqError,
    "A profile, setting or expert file is invalid (the message names file, line, column and key)."
);
pyo3::create_exception!(
    friq,
    ModelError,
    FriqError,
    "A model file is unusable, or a model cannot be written."
);
pyo3::create_exception!(
    friq,
    UsageError,
    FriqError,
    "A call that friq cannot carry out as asked."
);
pyo3::create_exception!(
    friq,
    RunError,
    FriqError,
    "The core refused something during a run (a non-finite observation or reward, say)."
);
pyo3::create_exception!(
    friq,
    FriqIOError,
    FriqError,
    "A file could not be read or written."
);

/// Registers the exception classes in the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("FriqError", py.get_type::<FriqError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("UsageError", py.get_type::<UsageError>())?;
    m.add("RunError", py.get_type::<RunError>())?;
    m.add("FriqIOError", py.get_type::<FriqIOError>())?;
    // The standard bases a caller may catch instead (ValueError, OSError) are mixed in by the
    // Python package; these are referenced so that the imports stay meaningful.
    let _ = (py.get_type::<PyValueError>(), py.get_type::<PyOSError>());
    Ok(())
}

/// The Python exception of a host error, with the CLI's message.
pub fn to_py(e: HostError) -> PyErr {
    let message = e.to_string();
    match e {
        HostError::Config { .. } => ConfigError::new_err(message),
        HostError::Model { .. } => ModelError::new_err(message),
        HostError::Usage(_) => UsageError::new_err(message),
        HostError::Core { .. } => RunError::new_err(message),
        HostError::Io { .. } => FriqIOError::new_err(message),
    }
}

/// `Result<T, HostError>` to `PyResult<T>`.
pub trait OrPy<T> {
    /// The value, or the error as a Python exception.
    fn or_py(self) -> PyResult<T>;
}

impl<T> OrPy<T> for Result<T, HostError> {
    fn or_py(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}
