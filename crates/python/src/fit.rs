//! `granhydro.fit`, `granhydro.Dataset`, `granhydro.FitResult` and `granhydro.synth`: the
//! study's joint profile fit (Huan et al. 2004, §IV.B: per data set a floor z0 and a heat
//! input q0*, one restitution ε) from a study file or from arrays, for several closures.

use crate::closure::{PyClosure, reduce};
use crate::convert::{array, finite_vector, to_py};
use crate::errors::{closure_error, fit_error, guarded, input, internal};
use crate::profile::{PyProfile, SceneKeys, build_scene, closure_arg, closure_over};
use granhydro_closures::Closure;
use granhydro_experiment::rng::SplitMix64;
use granhydro_fit::data::ProfileData;
use granhydro_fit::study::{Dataset, Study, StudyFit, fit_study};
use granhydro_fit::synth::{check_floor, check_noise, synthesize};
use granhydro_integrator::{Drive, Floor};
use granhydro_lsq::FitResult;
use numpy::{PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// One measured profile for `granhydro.fit`: heights `z` (any origin, in d), densities `n`
/// (n* = n d³, or any unit with `normalize=True`), temperatures `T` (T* = T/(m g d)) or both
/// `T_z` and `T_x` (compared with T = T_z/3 + 2 T_x/3), optional one-sigma errors `n_err`,
/// `T_err` (or `T_z_err` and `T_x_err`); the bed's `area_density` n_A*, the start values of
/// `heat_input` q0* and `floor` z0 — or, instead of `heat_input`, a `floor_condition` (a dict,
/// e.g. `{"type": "small-amplitude-floor", "velocity_amplitude": 3.4862, "restitution": 0.9}`;
/// docs/physics/floor.md in the granhydro source repository) that gives q0* from the drive, not fitted. Checked by the rules of a
/// study file's data set.
#[pyclass(name = "Dataset", module = "granhydro", frozen)]
pub struct PyDataset {
    inner: Dataset,
}

#[pymethods]
impl PyDataset {
    #[new]
    #[pyo3(signature = (name, *, z, n, area_density, heat_input=None, T=None, T_z=None, T_x=None,
        n_err=None, T_err=None, T_z_err=None, T_x_err=None, floor=0.0, normalize=false,
        floor_condition=None))]
    #[allow(clippy::too_many_arguments, non_snake_case)]
    fn py_new(
        py: Python<'_>,
        name: String,
        z: &Bound<'_, PyAny>,
        n: &Bound<'_, PyAny>,
        area_density: f64,
        heat_input: Option<f64>,
        T: Option<&Bound<'_, PyAny>>,
        T_z: Option<&Bound<'_, PyAny>>,
        T_x: Option<&Bound<'_, PyAny>>,
        n_err: Option<&Bound<'_, PyAny>>,
        T_err: Option<&Bound<'_, PyAny>>,
        T_z_err: Option<&Bound<'_, PyAny>>,
        T_x_err: Option<&Bound<'_, PyAny>>,
        floor: f64,
        normalize: bool,
        floor_condition: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyDataset> {
        let source = format!("dataset `{name}`");
        let floor_condition = floor_condition
            .map(|f| {
                let value = crate::convert::to_json(f, "floor_condition")?;
                serde_json::from_value::<Floor>(value).map_err(|e| {
                    input(format!(
                        "{source}: floor_condition: {e}; give a dict such as {{\"type\": \
                         \"sine-floor\", \"velocity_amplitude\": 3.4862, \"restitution\": 0.9}}"
                    ))
                })
            })
            .transpose()?;
        let drive = dataset_drive(&source, heat_input, floor_condition)?;
        let mut columns = Vec::new();
        for (key, value) in [
            ("z", Some(z)),
            ("n", Some(n)),
            ("T", T),
            ("T_z", T_z),
            ("T_x", T_x),
            ("n_err", n_err),
            ("T_err", T_err),
            ("T_z_err", T_z_err),
            ("T_x_err", T_x_err),
        ] {
            if let Some(v) = value {
                let values = finite_vector(py, v, &format!("{source}: {key}"))?;
                columns.push((key.to_owned(), values));
            }
        }
        let data = ProfileData::from_columns(&source, columns).map_err(input)?;
        let inner = Dataset::driven(
            "granhydro.Dataset",
            name,
            area_density,
            drive,
            floor,
            normalize,
            data,
        )
        .map_err(input)?;
        Ok(PyDataset { inner })
    }

    /// The data set's name (the prefix of its fit parameters).
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// Heights of the data, d.
    #[getter]
    fn z(&self, py: Python<'_>) -> PyResult<Py<numpy::PyArray1<f64>>> {
        Ok(array(py, self.inner.data.z.clone())?.unbind())
    }

    /// Densities of the data.
    #[getter]
    fn n(&self, py: Python<'_>) -> PyResult<Py<numpy::PyArray1<f64>>> {
        Ok(array(py, self.inner.data.n.clone())?.unbind())
    }

    /// Temperatures of the data (T, or T_z/3 + 2 T_x/3).
    #[getter(T)]
    fn temperature(&self, py: Python<'_>) -> PyResult<Py<numpy::PyArray1<f64>>> {
        Ok(array(py, self.inner.data.t.clone())?.unbind())
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let d = &self.inner;
        let (heat_input, floor_condition) = match d.bed.drive() {
            Drive::HeatInput(q0) => (Some(q0), None),
            Drive::Floor(f) => (None, Some(f)),
            _ => {
                return Err(input(
                    "a data set is driven by a heat input or a floor condition",
                ));
            }
        };
        let state = DatasetState {
            name: d.name.clone(),
            area_density: d.bed.area_density(),
            heat_input,
            floor_condition,
            floor: d.floor,
            normalize: d.normalize,
            z: d.data.z.clone(),
            n: d.data.n.clone(),
            t: d.data.t.clone(),
            n_err: d.data.n_err.clone(),
            t_err: d.data.t_err.clone(),
        };
        reduce(py, "dataset", serde_json::to_string(&state).map_err(input)?)
    }

    fn __repr__(&self) -> String {
        format!(
            "<granhydro.Dataset `{}`: {} heights, n_A* = {}>",
            self.inner.name,
            self.inner.data.z.len(),
            self.inner.bed.area_density()
        )
    }
}

/// What a data set pickles as: its bed, start values and columns (T combined, as read).
#[derive(Serialize, Deserialize)]
struct DatasetState {
    name: String,
    area_density: f64,
    heat_input: Option<f64>,
    floor_condition: Option<Floor>,
    floor: f64,
    normalize: bool,
    z: Vec<f64>,
    n: Vec<f64>,
    t: Vec<f64>,
    n_err: Option<Vec<f64>>,
    t_err: Option<Vec<f64>>,
}

impl PyDataset {
    /// A data set from its pickled state, checked again as a new one.
    pub fn from_json(text: &str) -> PyResult<PyDataset> {
        let s: DatasetState = serde_json::from_str(text).map_err(input)?;
        let source = format!("dataset `{}`", s.name);
        let mut columns = vec![
            ("z".to_owned(), s.z),
            ("n".to_owned(), s.n),
            ("T".to_owned(), s.t),
        ];
        columns.extend(s.n_err.map(|v| ("n_err".to_owned(), v)));
        columns.extend(s.t_err.map(|v| ("T_err".to_owned(), v)));
        let data = ProfileData::from_columns(&source, columns).map_err(input)?;
        let drive = dataset_drive(&source, s.heat_input, s.floor_condition)?;
        let inner = Dataset::driven(
            "granhydro.Dataset",
            s.name,
            s.area_density,
            drive,
            s.floor,
            s.normalize,
            data,
        )
        .map_err(input)?;
        Ok(PyDataset { inner })
    }
}

/// A data set's drive: a heat input (its fitted q0*'s start value) or a floor condition, one of
/// them.
fn dataset_drive(source: &str, heat_input: Option<f64>, floor: Option<Floor>) -> PyResult<Drive> {
    match (heat_input, floor) {
        (Some(q0), None) => Ok(Drive::HeatInput(q0)),
        (None, Some(f)) => Ok(Drive::Floor(f)),
        (given, _) => Err(input(format!(
            "{source}: give heat_input (the start value of the fitted q0*) or floor_condition (q0* \
             from the drive), {}",
            if given.is_some() {
                "not both"
            } else {
                "one of them"
            }
        ))),
    }
}

/// What a fit result holds (and pickles as).
#[derive(Serialize, Deserialize)]
struct FitState {
    closure: String,
    fitted_closure: Box<dyn Closure>,
    weighted: bool,
    result: FitResult,
    profiles: Vec<granhydro_integrator::ModelProfile>,
    datasets: Vec<String>,
    /// Per data set: the indices of q0*, z0 and the density scale in the parameters.
    layout: Vec<(Option<usize>, usize, Option<usize>)>,
    warnings: Vec<String>,
    profiles_solved: usize,
    seconds: f64,
}

/// A fitted study for one closure: the parameters (`restitution`, then per data set
/// `NAME/heat_input`, `NAME/floor` and for a normalized one `NAME/density_scale`) with their
/// standard errors, the covariance and correlation of the free parameters as arrays, χ²,
/// reduced χ², AIC, BIC, the p-value of a weighted fit, convergence, warnings, and the fitted
/// model profile of each data set. Immutable; pickles.
#[pyclass(name = "FitResult", module = "granhydro", frozen)]
pub struct PyFitResult {
    inner: Arc<FitState>,
    /// The study and the fit as fitted, for its figure; none for a result restored from a
    /// pickle (its data sets are not pickled).
    pub drawable: Option<Arc<Drawable>>,
}

/// What the fit figure draws: the study (its data sets) and the fit.
pub struct Drawable {
    pub study: Arc<Study>,
    pub fit: StudyFit,
}

#[pymethods]
impl PyFitResult {
    /// The closure fitted (its name).
    #[getter]
    fn closure(&self) -> String {
        self.inner.closure.clone()
    }

    /// The closure at the fitted ε, every other parameter as given.
    #[getter]
    fn fitted_closure(&self) -> PyResult<PyClosure> {
        crate::closure::owned(self.inner.fitted_closure.as_ref()).map(PyClosure::new)
    }

    /// Every parameter's name, fixed ones included, in order.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.inner
            .result
            .parameters
            .iter()
            .map(|p| p.name.clone())
            .collect()
    }

    /// The free parameters' names: the rows and columns of `covariance` and `correlation`.
    #[getter]
    fn free(&self) -> Vec<String> {
        self.inner
            .result
            .parameters
            .iter()
            .filter(|p| !p.fixed)
            .map(|p| p.name.clone())
            .collect()
    }

    /// The best-fit values by name.
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for p in &self.inner.result.parameters {
            d.set_item(&p.name, p.value)?;
        }
        Ok(d)
    }

    /// The standard errors by name: None for a fixed parameter or one the data do not
    /// determine (a singular covariance; the warnings name it).
    #[getter]
    fn stderr<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for p in &self.inner.result.parameters {
            d.set_item(&p.name, p.stderr)?;
        }
        Ok(d)
    }

    /// The profile-likelihood intervals by name, `(lower, upper)`, when asked for
    /// (`profile_intervals=`); empty otherwise.
    #[getter]
    fn intervals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for p in &self.inner.result.parameters {
            if let Some(iv) = &p.interval {
                d.set_item(&p.name, (iv.lower.value(), iv.upper.value()))?;
            }
        }
        Ok(d)
    }

    /// The parameters at a bound (their standard errors do not describe them).
    #[getter]
    fn at_bound(&self) -> Vec<String> {
        self.inner
            .result
            .parameters
            .iter()
            .filter(|p| p.at_bound)
            .map(|p| p.name.clone())
            .collect()
    }

    /// Covariance of the free parameters (order of `free`).
    #[getter]
    fn covariance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        matrix(py, &self.inner.result.covariance)
    }

    /// Correlation matrix of the free parameters (order of `free`).
    #[getter]
    fn correlation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        matrix(py, &self.inner.result.correlation)
    }

    /// χ² = Σ r² (r = (model − data)/σ).
    #[getter]
    fn chi2(&self) -> f64 {
        self.inner.result.chi2
    }

    /// χ²/dof, None without degrees of freedom.
    #[getter]
    fn reduced_chi2(&self) -> Option<f64> {
        (self.inner.result.dof > 0).then_some(self.inner.result.reduced_chi2)
    }

    /// Degrees of freedom: residuals minus free parameters.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.result.dof
    }

    /// Akaike information criterion.
    #[getter]
    fn aic(&self) -> f64 {
        self.inner.result.aic
    }

    /// Bayesian information criterion.
    #[getter]
    fn bic(&self) -> f64 {
        self.inner.result.bic
    }

    /// P(χ²_dof ≥ χ²) of a weighted fit, else None.
    #[getter]
    fn p_value(&self) -> Option<f64> {
        self.inner.result.p_value
    }

    /// Whether the optimizer converged.
    #[getter]
    fn converged(&self) -> bool {
        self.inner.result.converged
    }

    /// Why it stopped (`ftol`, `xtol`, `gtol`, `max_evaluations`, …, as the CLI's JSON).
    #[getter]
    fn termination(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let v = serde_json::to_value(self.inner.result.termination).map_err(input)?;
        to_py(py, &v)
    }

    /// Whether the fit was weighted by the data's error bars.
    #[getter]
    fn weighted(&self) -> bool {
        self.inner.weighted
    }

    /// What makes the numbers doubtful, one sentence each (empty when nothing does).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings.clone()
    }

    /// Per data set: its name, fitted `heat_input` q0* (for a data set with a floor condition
    /// the q0* it takes from the floor, not fitted), `floor` z0 and `density_scale`.
    #[getter]
    fn datasets<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let r = &self.inner.result.parameters;
        self.inner
            .datasets
            .iter()
            .zip(&self.inner.layout)
            .zip(&self.inner.profiles)
            .map(|((name, &(q, z, a)), profile)| {
                let d = PyDict::new(py);
                d.set_item("name", name)?;
                d.set_item("heat_input", q.map_or(profile.heat_input(), |j| r[j].value))?;
                d.set_item("floor", r[z].value)?;
                d.set_item("density_scale", a.map_or(1.0, |j| r[j].value))?;
                Ok(d)
            })
            .collect()
    }

    /// The fitted model profile of each data set: a `Profile`, or a `TwoTemperatureProfile`
    /// for a study in the two-temperature model.
    #[getter]
    fn profiles(&self, py: Python<'_>) -> PyResult<Vec<Py<PyAny>>> {
        self.inner
            .profiles
            .iter()
            .map(|p| {
                let closure = crate::closure::owned(self.inner.fitted_closure.as_ref())?;
                crate::two_temperature::model_profile_object(py, p.clone(), closure, None)
            })
            .collect()
    }

    /// The work: residual and Jacobian evaluations, iterations, restarts, profiles solved,
    /// the wall time in seconds.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.inner.result.stats;
        let d = PyDict::new(py);
        d.set_item("residual_evals", s.residual_evals)?;
        d.set_item("jacobian_evals", s.jacobian_evals)?;
        d.set_item("iterations", s.iterations)?;
        d.set_item("restarts", s.restarts)?;
        d.set_item("profiles_solved", self.inner.profiles_solved)?;
        d.set_item("seconds", self.inner.seconds)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let r = &self.inner.result;
        format!(
            "<granhydro.FitResult {}: ε = {:.6}, χ² = {:.4} (dof {}), {}>",
            self.inner.closure,
            r.parameters[0].value,
            r.chi2,
            r.dof,
            if r.converged {
                "converged"
            } else {
                "not converged"
            }
        )
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let state = serde_json::to_string(self.inner.as_ref()).map_err(input)?;
        reduce(py, "fit", state)
    }
}

impl PyFitResult {
    pub fn from_json(text: &str) -> PyResult<PyFitResult> {
        let state: FitState = serde_json::from_str(text).map_err(input)?;
        Ok(PyFitResult {
            inner: Arc::new(state),
            drawable: None,
        })
    }

    fn new(study: &Arc<Study>, f: StudyFit, seconds: f64) -> PyResult<PyFitResult> {
        let fitted = crate::closure::owned(f.fitted_closure.as_ref())?;
        let drawable = Some(Arc::new(Drawable {
            study: Arc::clone(study),
            fit: f.clone(),
        }));
        Ok(PyFitResult {
            drawable,
            inner: Arc::new(FitState {
                closure: f.closure,
                fitted_closure: fitted,
                weighted: f.weighted,
                result: f.result,
                profiles: f.profiles,
                datasets: study.datasets.iter().map(|d| d.name.clone()).collect(),
                layout: f
                    .layout
                    .iter()
                    .map(|l| (l.heat_input, l.floor, l.density_scale))
                    .collect(),
                warnings: f.warnings,
                profiles_solved: f.profiles_solved,
                seconds,
            }),
        })
    }
}

/// A nalgebra matrix as a read-only 2-D array.
fn matrix<'py>(
    py: Python<'py>,
    m: &granhydro_lsq::nalgebra::DMatrix<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows: Vec<Vec<f64>> = (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect();
    let a = if rows.is_empty() {
        numpy::PyArray1::<f64>::from_vec(py, Vec::new()).reshape([0, 0])?
    } else {
        PyArray2::from_vec2(py, &rows).map_err(|e| input(e.to_string()))?
    };
    crate::convert::read_only(a.as_any())?;
    Ok(a)
}

/// The start value of the shared ε of a fit of data sets given no restitution: inside every
/// closure's range (`granhydro.closures()`, `min_restitution`), and the fits of the study's
/// beds end within 0.1 of it.
const START_RESTITUTION: f64 = 0.9;

/// The closure of a fit of data sets: a `Closure` as given (at `restitution` if that is given
/// too); a name (or, with no closure, the first of `closures`) at `restitution`, or when ε is
/// fitted and none is given at [`START_RESTITUTION`].
fn datasets_closure(
    closure: Option<&Bound<'_, PyAny>>,
    closures: Option<&[String]>,
    restitution: Option<f64>,
    fit_restitution: bool,
) -> PyResult<Box<dyn Closure>> {
    let name = match closure {
        Some(c) if c.cast::<PyClosure>().is_ok() => {
            let c = closure_arg(c)?;
            return match restitution {
                Some(e) => c.with_restitution(e).map_err(|e| closure_error(&e)),
                None => Ok(c),
            };
        }
        Some(c) => c.extract::<String>().map_err(|_| {
            input("closure: give a granhydro.Closure or a closure name (see granhydro.closures())")
        })?,
        None => closures
            .and_then(|list| list.first())
            .cloned()
            .ok_or_else(|| {
                input("closure is missing: give closure= (a Closure or a name) or closures=[names]")
            })?,
    };
    let e = match (restitution, fit_restitution) {
        (Some(e), _) => e,
        (None, true) => START_RESTITUTION,
        (None, false) => {
            return Err(input(
                "restitution is missing: a fit with fit_restitution=False holds ε at the closure's \
                 value; give restitution= or a Closure",
            ));
        }
    };
    granhydro_closures::closure_by_name(name.trim(), Some(e), None).map_err(|e| closure_error(&e))
}

/// `granhydro.fit(study=None, *, datasets=None, closure=None, closures=None, restitution=None,
/// fit_restitution=True, tolerance=None, profile_intervals=None, sinks=None,
/// temperature_model=None)`: the joint fit of a study file (path), or of `datasets` (a list of
/// `Dataset`) with `closure` (a `Closure`, or a name); `restitution` is the start of the
/// shared ε (the value held with `fit_restitution=False`; default the closure's, or 0.9 for a
/// name when ε is fitted — held fixed, a name needs `restitution=`); over a study file a name
/// keeps the study's ε and pair correlation; `sinks` (a
/// list of dicts, as a study file's `[[sinks]]`) replaces the study's energy sinks and
/// `temperature_model` (a dict, e.g. `{"type": "two-temperature"}`; docs/physics/
/// two-temperature.md in the granhydro source repository) its temperature model. `closures` (a
/// list of names) fits each of them in turn, each at the study's ε start and pair correlation:
/// a list of `FitResult`, one per closure;
/// without it a single `FitResult` for the study's own closure. The GIL is released while
/// fitting.
#[pyfunction]
#[pyo3(signature = (study=None, *, datasets=None, closure=None, closures=None,
    restitution=None, fit_restitution=true, tolerance=None, profile_intervals=None, sinks=None,
    temperature_model=None))]
#[allow(clippy::too_many_arguments)]
pub fn fit(
    py: Python<'_>,
    study: Option<PathBuf>,
    datasets: Option<Vec<Bound<'_, PyDataset>>>,
    closure: Option<&Bound<'_, PyAny>>,
    closures: Option<Vec<String>>,
    restitution: Option<f64>,
    fit_restitution: bool,
    tolerance: Option<f64>,
    profile_intervals: Option<f64>,
    sinks: Option<&Bound<'_, PyAny>>,
    temperature_model: Option<&Bound<'_, PyAny>>,
) -> PyResult<Py<PyAny>> {
    let mut study = match (study, datasets) {
        (Some(path), None) => {
            let mut s = Study::load(&path).map_err(input)?;
            if let Some(c) = closure {
                s.closure = closure_over(c, s.closure.as_ref())?;
            }
            if let Some(e) = restitution {
                s.closure = s
                    .closure
                    .with_restitution(e)
                    .map_err(|e| crate::errors::closure_error(&e))?;
            }
            if let Some(t) = tolerance {
                s.tolerance = t;
            }
            s
        }
        (None, Some(list)) => {
            let c = datasets_closure(closure, closures.as_deref(), restitution, fit_restitution)?;
            let sets = list.iter().map(|d| d.get().inner.clone()).collect();
            Study::new(
                "granhydro.fit",
                c,
                fit_restitution,
                tolerance,
                profile_intervals,
                sets,
            )
            .map_err(input)?
        }
        _ => {
            return Err(input(
                "give a study file or datasets=[granhydro.Dataset, ...], one of them",
            ));
        }
    };
    if let Some(s) = sinks {
        study.sinks = crate::profile::sinks_arg(s)?;
    }
    if let Some(m) = temperature_model {
        study.temperature_model = crate::profile::temperature_model_arg(m)?;
    }
    if let Some(s) = profile_intervals {
        granhydro_fit::study::check_interval_width(s)
            .map_err(|why| input(format!("profile_intervals = {s}: {why}")))?;
        study.profile_intervals = Some(s);
    }
    let names: Vec<Option<String>> = match &closures {
        None => vec![None],
        Some(list) => list.iter().map(|n| Some(n.trim().to_owned())).collect(),
    };
    for n in names.iter().flatten() {
        granhydro_closures::closure_like(n, study.closure.as_ref())
            .map_err(|e| crate::errors::closure_error(&e))?;
    }
    let study = Arc::new(study);
    let mut results = Vec::new();
    for name in names {
        // a Ctrl-C between two closures' fits ends the call there
        py.check_signals()?;
        let s = Arc::clone(&study);
        let (fitted, seconds) = py
            .detach(move || {
                guarded(|| {
                    let t = Instant::now();
                    let f = fit_study(&s, name.as_deref(), None);
                    (f, t.elapsed().as_secs_f64())
                })
            })
            .map_err(internal)?;
        let label = fitted
            .as_ref()
            .map_or_else(|_| String::new(), |f| f.closure.clone());
        let f = fitted.map_err(|e| fit_error(&format!("fit {label}: "), &e))?;
        crate::errors::warn_all(py, &f.warnings)?;
        results.push(PyFitResult::new(&study, f, seconds)?);
    }
    if closures.is_some() {
        Ok(results.into_pyobject(py)?.into_any().unbind())
    } else {
        Ok(results.remove(0).into_pyobject(py)?.into_any().unbind())
    }
}

/// `granhydro.synth(source, *, heights, noise, seed=1, floor=0.0, ...)`: synthetic data of the
/// model for twin experiments: the profile of `source` (a `Profile`, or anything
/// `granhydro.solve` takes, with its keywords) at `heights` (data origin, floor at `floor`),
/// n* and T* each multiplied by 1 + noise·N(0, 1) (SplitMix64 from `seed`), with the matching
/// one-sigma errors. A dict of arrays `z`, `n`, `T`, `n_err`, `T_err`.
#[pyfunction]
#[pyo3(signature = (source=None, *, heights, noise, seed=1, floor=0.0, closure=None,
    area_density=None, heat_input=None, temperature=None, tolerance=None))]
#[allow(clippy::too_many_arguments)]
pub fn synth<'py>(
    py: Python<'py>,
    source: Option<&Bound<'py, PyAny>>,
    heights: &Bound<'py, PyAny>,
    noise: f64,
    seed: u64,
    floor: f64,
    closure: Option<&Bound<'py, PyAny>>,
    area_density: Option<f64>,
    heat_input: Option<f64>,
    temperature: Option<f64>,
    tolerance: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    check_noise(noise).map_err(|e| input(e.to_string()))?;
    check_floor(floor).map_err(|why| input(format!("floor {why}, got {floor}")))?;
    let heights = finite_vector(py, heights, "heights")?;
    let profile = match source {
        Some(s) if s.cast::<PyProfile>().is_ok() => Arc::clone(&s.cast::<PyProfile>()?.get().inner),
        _ => {
            let (source, closure) = match source {
                Some(s) if s.cast::<PyClosure>().is_ok() && closure.is_none() => (None, Some(s)),
                other => (other, closure),
            };
            let keys = SceneKeys {
                closure,
                area_density,
                heat_input,
                temperature,
                tolerance,
                ..SceneKeys::default()
            };
            let scene = Arc::new(build_scene(source, keys)?);
            // solved (and warned about) as granhydro.solve solves it
            Arc::clone(&crate::profile::solve_scene(py, &scene)?.inner)
        }
    };
    let data = synthesize(
        &profile.profile,
        &heights,
        floor,
        noise,
        &mut SplitMix64::new(seed),
    )
    .map_err(|e| input(e.to_string()))?;
    let d = PyDict::new(py);
    d.set_item("z", array(py, data.z)?)?;
    d.set_item("n", array(py, data.n)?)?;
    d.set_item("T", array(py, data.t)?)?;
    // noise > 0 (check_noise), so synthetic data always carry their errors
    let missing = || internal("synthetic data without their errors".into());
    d.set_item("n_err", array(py, data.n_err.ok_or_else(missing)?)?)?;
    d.set_item("T_err", array(py, data.t_err.ok_or_else(missing)?)?)?;
    Ok(d)
}
