//! Observations from Python: a 1-D numpy array of float32 or float64 read in place, or any
//! sequence of numbers, into a small stack buffer of `f64` (friq's plants and quantizers are
//! `f64`; at most seven values).

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

/// Most values an observation may have (the core's `MAX_STATE_DIMS`).
pub const MAX: usize = friq_host::deploy::HOST_MAX_STATES + 1;

/// An observation converted to `f64`.
pub struct Obs {
    values: [f64; MAX],
    len: usize,
}

impl Obs {
    /// The values.
    pub fn as_slice(&self) -> &[f64] {
        &self.values[..self.len]
    }

    fn from_iter(it: impl IntoIterator<Item = f64>) -> PyResult<Self> {
        let mut values = [0.0; MAX];
        let mut len = 0;
        for x in it {
            let slot = values.get_mut(len).ok_or_else(too_long)?;
            *slot = x;
            len += 1;
        }
        Ok(Self { values, len })
    }
}

fn too_long() -> PyErr {
    PyTypeError::new_err(format!(
        "an observation has at most {MAX} values (friq's models have 1 to {} state dimensions)",
        MAX - 1
    ))
}

impl<'py> FromPyObject<'_, 'py> for Obs {
    type Error = PyErr;

    fn extract(ob: Borrowed<'_, 'py, PyAny>) -> PyResult<Self> {
        if let Ok(a) = ob.cast::<PyArray1<f32>>() {
            let r = a.try_readonly()?;
            if let Ok(s) = r.as_slice() {
                return Self::from_iter(s.iter().map(|&x| f64::from(x)));
            }
        }
        if let Ok(a) = ob.cast::<PyArray1<f64>>() {
            let r = a.try_readonly()?;
            if let Ok(s) = r.as_slice() {
                return Self::from_iter(s.iter().copied());
            }
        }
        let mut values = Vec::new();
        for item in ob.try_iter()? {
            values.push(item?.extract::<f64>()?);
        }
        Self::from_iter(values)
    }
}
