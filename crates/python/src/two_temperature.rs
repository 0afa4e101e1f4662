//! `granhydro.solve_model` and `granhydro.TwoTemperatureProfile`: a scene solved in its own
//! temperature model (docs/physics/two-temperature.md).

use crate::convert::array;
use crate::errors::{guarded, input, internal, profile_error};
use crate::profile::{PyProfile, Stored, spec_of};
use granhydro_integrator::{ModelProfile, Scene, TwoTemperaturePoint, TwoTemperatureProfile};
use numpy::PyArray1;
use pyo3::prelude::*;
use std::sync::Arc;
use std::time::Instant;

/// A solved two-temperature profile: n, the mean T, T_z, T_x and the two energy fluxes on the
/// solver's mesh, floor first (units of `Profile`).
#[pyclass(name = "TwoTemperatureProfile", module = "granhydro", frozen)]
pub struct PyTwoTemperatureProfile {
    inner: Arc<TwoTemperatureProfile>,
    seconds: Option<f64>,
}

impl PyTwoTemperatureProfile {
    fn column<'py>(
        &self,
        py: Python<'py>,
        f: fn(&TwoTemperaturePoint) -> f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        array(py, self.inner.points().iter().map(f).collect())
    }
}

#[pymethods]
impl PyTwoTemperatureProfile {
    /// Heights z* of the mesh, from the floor up.
    #[getter]
    fn z<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.column(py, |p| p.height)
    }
    /// n*.
    #[getter]
    fn n<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.column(py, |p| p.density)
    }
    /// The mean temperature T* = (T_z* + 2 T_x*)/3.
    #[getter(T)]
    fn temperature<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.column(py, |p| p.temperature)
    }
    /// T_z* = m⟨v_z²⟩.
    #[getter(T_z)]
    fn vertical_temperature<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.column(py, |p| p.vertical_temperature)
    }
    /// T_x* = m⟨v_x²⟩.
    #[getter(T_x)]
    fn horizontal_temperature<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.column(py, |p| p.horizontal_temperature)
    }
    /// q_z*, the upward flux of vertical energy.
    #[getter]
    fn q_z<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.column(py, |p| p.vertical_flux)
    }
    /// q_x*, the upward flux of horizontal energy.
    #[getter]
    fn q_x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.column(py, |p| p.horizontal_flux)
    }
    /// The column mass above each point, grains per d².
    #[getter]
    fn column_mass<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.column(py, |p| p.column_mass)
    }
    /// q0*, the heat input (the floor condition's where the scene has one).
    #[getter]
    fn heat_input(&self) -> f64 {
        self.inner.heat_input
    }
    /// n_A*.
    #[getter]
    fn area_density(&self) -> f64 {
        self.inner.area_density
    }
    /// Wall time of the solve, s (None for a fit's profile).
    #[getter]
    fn seconds(&self) -> Option<f64> {
        self.seconds
    }
    /// (n, T, T_z, T_x) at height z* (cubic Hermite between mesh points); an InputError outside
    /// [0, the resolved top].
    fn at(&self, z: f64) -> PyResult<(f64, f64, f64, f64)> {
        let p = self.inner.at_height(z).ok_or_else(|| {
            let top = self.inner.points().last().map_or(0.0, |q| q.height);
            input(format!(
                "z = {z}: give a height in [0, {top}] (the floor to the resolved top)"
            ))
        })?;
        Ok((
            p.density,
            p.temperature,
            p.vertical_temperature,
            p.horizontal_temperature,
        ))
    }
    fn __len__(&self) -> usize {
        self.inner.points().len()
    }
    fn __repr__(&self) -> String {
        format!(
            "granhydro.TwoTemperatureProfile(n_A* = {}, q0* = {}, {} points)",
            self.inner.area_density,
            self.inner.heat_input,
            self.inner.points().len()
        )
    }
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let state = serde_json::to_string(&(self.inner.as_ref(), self.seconds)).map_err(input)?;
        crate::closure::reduce(py, "two-temperature-profile", state)
    }
}

impl PyTwoTemperatureProfile {
    /// A profile from its pickled JSON form (checked whole by the library).
    pub fn from_json(state: &str) -> PyResult<PyTwoTemperatureProfile> {
        let (profile, seconds): (TwoTemperatureProfile, Option<f64>) =
            serde_json::from_str(state).map_err(|e| input(format!("a pickled profile: {e}")))?;
        Ok(PyTwoTemperatureProfile {
            inner: Arc::new(profile),
            seconds,
        })
    }
}

/// `granhydro.solve_model(source)`: a scene (a `Scene`, a scene file path or a dict of its keys)
/// solved in its own temperature model (`temperature_model` in the scene; the study's one
/// temperature where absent): a `Profile` for one temperature, a `TwoTemperatureProfile` for
/// two. The GIL is released during the solve.
#[pyfunction]
pub fn solve_model(py: Python<'_>, source: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
    let scene = Scene::try_from(spec_of(source)?).map_err(|e| profile_error(&e))?;
    let closure = crate::closure::owned(scene.closure.as_ref())?;
    let (result, seconds) = py
        .detach(move || {
            guarded(|| {
                let start = Instant::now();
                let r = scene.solve_model();
                (r, start.elapsed().as_secs_f64())
            })
        })
        .map_err(internal)?;
    let profile = result.map_err(|e| profile_error(&e))?;
    crate::errors::warn_all(py, profile.warnings())?;
    model_profile_object(py, profile, closure, Some(seconds))
}

/// A solved bed as its Python object: a `Profile` (with the closure that solved it) or a
/// `TwoTemperatureProfile`.
pub fn model_profile_object(
    py: Python<'_>,
    profile: ModelProfile,
    closure: Box<dyn granhydro_closures::Closure>,
    seconds: Option<f64>,
) -> PyResult<Py<PyAny>> {
    match profile {
        ModelProfile::One(profile) => {
            let stored = Stored {
                profile,
                closure,
                seconds,
            };
            Ok(Py::new(
                py,
                PyProfile {
                    inner: Arc::new(stored),
                },
            )?
            .into_any())
        }
        ModelProfile::Two(p) => Ok(Py::new(
            py,
            PyTwoTemperatureProfile {
                inner: Arc::new(p),
                seconds,
            },
        )?
        .into_any()),
    }
}
