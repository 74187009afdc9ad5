//! A model file loaded for Python: greedy decisions exactly as `friq run` and a device take
//! them, and what the file records about its dimensions.

use crate::errors::OrPy;
use crate::obs::Obs;
use friq_host::deploy::{self, LoadedModel};
use friq_host::input;
use pyo3::prelude::*;
use std::path::Path;

/// A loaded `.friq` model.
#[pyclass(module = "friq._friq", frozen)]
pub struct Model {
    model: LoadedModel,
}

#[pymethods]
impl Model {
    /// Loads a model file (any scalar type, 1 to 6 state dimensions).
    #[staticmethod]
    fn load(path: &str) -> PyResult<Self> {
        let bytes = input::read_bytes(Path::new(path), input::MODEL).or_py()?;
        let model = deploy::load(&bytes, path).or_py()?;
        Ok(Self { model })
    }

    /// The greedy action index at a raw observation. With `in_scalar`, the observation is
    /// first converted to the model's scalar type, as a device's sensor hands it over.
    #[pyo3(signature = (obs, in_scalar = false))]
    fn act(&self, obs: Obs, in_scalar: bool) -> PyResult<usize> {
        if in_scalar {
            self.model.decide_in_scalar(obs.as_slice()).or_py()
        } else {
            self.model.decide(obs.as_slice()).or_py()
        }
    }

    /// `f64`, `f32`, `i16f16` or `i32f32`.
    #[getter]
    fn scalar(&self) -> &'static str {
        self.model.scalar.name()
    }

    /// State dimensions.
    #[getter]
    fn states(&self) -> u8 {
        self.model.info.states
    }

    /// Number of rules.
    #[getter]
    fn rule_count(&self) -> u32 {
        self.model.info.rules
    }

    /// The action values.
    #[getter]
    fn actions(&self) -> Vec<f64> {
        self.model.actions()
    }

    /// The recorded plant (`external`, `mountain_car`, ...), or `None` for a version-1 file.
    #[getter]
    fn plant(&self) -> Option<&'static str> {
        self.model.info.recorded.map(|r| r.plant.name())
    }

    /// The recorded step limit of an episode, or `None`.
    #[getter]
    fn max_steps(&self) -> Option<u32> {
        self.model.info.recorded.map(|r| r.max_steps)
    }

    /// The Shepard power λ.
    #[getter]
    fn shepard_power(&self) -> u32 {
        self.model.info.shepard.power
    }

    /// The CRC-32 trailer.
    #[getter]
    fn crc(&self) -> u32 {
        self.model.crc
    }

    /// The type alias of the smallest device controller that loads the model.
    #[getter]
    fn controller_alias(&self) -> String {
        self.model.controller_alias()
    }

    /// Per dimension (the states, then the action): a dict with `name`, `terms`,
    /// `universe_points`, `universe_step`, `scaling` (`[point, left, right]` rows), `grid` and
    /// `grid_step`.
    fn dims<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, pyo3::types::PyDict>>> {
        use pyo3::types::PyDictMethods;
        self.model
            .dims
            .iter()
            .map(|d| {
                let dict = pyo3::types::PyDict::new(py);
                dict.set_item("name", &d.name)?;
                dict.set_item("terms", &d.terms)?;
                dict.set_item("universe_points", d.universe_points)?;
                dict.set_item("universe_step", d.universe_step)?;
                let scaling: Vec<[f64; 3]> = d
                    .scaling
                    .iter()
                    .map(|s| [s.point, s.left, s.right])
                    .collect();
                dict.set_item("scaling", scaling)?;
                dict.set_item("grid", &d.grid)?;
                dict.set_item("grid_step", d.grid_step)?;
                Ok(dict)
            })
            .collect()
    }

    /// The rules as `(antecedents, q, provenance)` tuples, converted to `f64`.
    fn rules(&self) -> Vec<(Vec<f64>, f64, String)> {
        self.model
            .rules()
            .into_iter()
            .map(|r| {
                (
                    r.antecedents,
                    r.q,
                    crate::session::provenance_name(r.provenance),
                )
            })
            .collect()
    }
}
