//! `granhydro.Scene`, `granhydro.solve` and `granhydro.Profile`: a bed (closure, area density,
//! drive, solver options), its steady profile, and the profile as numpy arrays.

use crate::closure::{PyClosure, reduce};
use crate::convert::{array, finite_vector, to_json, to_py};
use crate::errors::{guarded, input, internal, profile_error};
use granhydro_closures::Closure;
use granhydro_experiment::table::SpecFormat;
use granhydro_integrator::{Point, Profile, Scene, SceneSpec};
use granhydro_text::short_number;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// A bed to solve: a closure, the area density n_A* = N d²/(π D²/4) (grains per d² of base),
/// the drive (heat input q0* at the floor, in m (g/d)^{3/2}, or for an elastic closure the
/// temperature T* = T/(m g d) of an isothermal atmosphere) and solver options; the keys of a
/// scene file. Immutable and thread-safe; pickles.
///
/// `Scene(source=None, *, closure=None, area_density=None, heat_input=None, temperature=None,
/// tolerance=None, method=None, name=None)`: `source` is a scene file (TOML, or JSON for a
/// name ending in `.json`), a dict of its keys, or another Scene; every keyword given
/// overrides its field (a drive replaces the other drive).
#[pyclass(name = "Scene", module = "granhydro", frozen)]
pub struct PyScene {
    pub inner: Arc<Scene>,
}

/// The keyword arguments that set a scene's fields.
#[derive(Default)]
pub struct SceneKeys<'a, 'py> {
    pub closure: Option<&'a Bound<'py, PyAny>>,
    pub area_density: Option<f64>,
    pub heat_input: Option<f64>,
    pub temperature: Option<f64>,
    pub tolerance: Option<f64>,
    pub method: Option<String>,
    pub name: Option<String>,
    /// Energy sinks: a list of their tables as dicts (docs/physics/sinks.md in the granhydro source repository).
    pub sinks: Option<&'a Bound<'py, PyAny>>,
}

/// Energy sinks from a list of dicts of their keys (`[{"type": "side-wall", "diameter": 4.891,
/// "restitution": 0.9}]`), checked by the sinks' own rules.
pub fn sinks_arg(obj: &Bound<'_, PyAny>) -> PyResult<granhydro_integrator::Sinks> {
    let value = to_json(obj, "sinks")?;
    serde_json::from_value(value).map_err(|e| {
        input(format!(
            "sinks: {e}; give a list of dicts such as [{{\"type\": \"side-wall\", \
             \"diameter\": 4.891, \"restitution\": 0.9}}]"
        ))
    })
}

/// A temperature model from a dict such as `{"type": "two-temperature"}`, checked.
pub fn temperature_model_arg(
    obj: &Bound<'_, PyAny>,
) -> PyResult<Box<dyn granhydro_integrator::TemperatureModel>> {
    let value = to_json(obj, "temperature_model")?;
    let model: Box<dyn granhydro_integrator::TemperatureModel> = serde_json::from_value(value)
        .map_err(|e| {
            input(format!(
                "temperature_model: {e}; give a dict such as {{\"type\": \"two-temperature\"}} \
                 (or \"one-temperature\")"
            ))
        })?;
    model
        .validate()
        .map_err(|e| input(format!("temperature_model: {e}")))?;
    Ok(model)
}

/// A closure from a `Closure` or a registered name (with its default parameters).
pub fn closure_arg(obj: &Bound<'_, PyAny>) -> PyResult<Box<dyn Closure>> {
    if let Ok(c) = obj.cast::<PyClosure>() {
        return c.get().boxed();
    }
    if let Ok(name) = obj.extract::<String>() {
        return PyClosure::from_name(&name)?.boxed();
    }
    Err(input(format!(
        "closure: give a granhydro.Closure or a closure name, got {}",
        obj.get_type().name()?
    )))
}

/// A closure argument over a bed that has one already: a `Closure` as given; a name, that
/// theory for the same bed (the bed's restitution and, for a dense theory, its pair
/// correlation: `granhydro_closures::closure_like`), as the CLI's `--closure` over a scene.
pub fn closure_over(obj: &Bound<'_, PyAny>, base: &dyn Closure) -> PyResult<Box<dyn Closure>> {
    if obj.cast::<PyClosure>().is_err()
        && let Ok(name) = obj.extract::<String>()
    {
        return granhydro_closures::closure_like(name.trim(), base)
            .map_err(|e| crate::errors::closure_error(&e));
    }
    closure_arg(obj)
}

/// The scene spec of a file (TOML, or JSON by its name), named after the file.
fn spec_of_file(path: PathBuf) -> PyResult<SceneSpec> {
    let text = granhydro_experiment::table::read_settings(&path)
        .map_err(|e| input(format!("cannot read scene file {}: {e}", path.display())))?;
    let format = SpecFormat::of(&path);
    let mut spec = match format {
        SpecFormat::Toml => SceneSpec::from_toml(&text),
        SpecFormat::Json => SceneSpec::from_json(&text),
    }
    .map_err(|e| {
        input(format!(
            "{}: invalid {} scene file (a name ending in .json is read as JSON, any other as \
             TOML): {e}",
            path.display(),
            format.name()
        ))
    })?;
    spec.name.get_or_insert_with(|| path.display().to_string());
    Ok(spec)
}

/// The scene spec of a source: a Scene, a dict of scene keys, or a file path.
pub fn spec_of(source: &Bound<'_, PyAny>) -> PyResult<SceneSpec> {
    if let Ok(s) = source.cast::<PyScene>() {
        let text = serde_json::to_string(s.get().inner.as_ref()).map_err(input)?;
        return SceneSpec::from_json(&text).map_err(|e| profile_error(&e));
    }
    if source.is_instance_of::<pyo3::types::PyDict>() {
        let value = to_json(source, "scene")?;
        return SceneSpec::from_value(value).map_err(|e| profile_error(&e));
    }
    if source.is_instance_of::<PyString>() || source.hasattr("__fspath__")? {
        let path: PathBuf = source.extract()?;
        return spec_of_file(path);
    }
    Err(input(format!(
        "scene: give a scene file path, a dict of scene keys or a granhydro.Scene, got {}",
        source.get_type().name()?
    )))
}

/// A scene from a source and keywords, every rule checked once by `Scene::try_from`.
pub fn build_scene(source: Option<&Bound<'_, PyAny>>, keys: SceneKeys<'_, '_>) -> PyResult<Scene> {
    let mut spec = match (source, keys.closure) {
        (Some(s), closure) => {
            let mut spec = spec_of(s)?;
            if let Some(c) = closure {
                spec.closure = closure_over(c, spec.closure.as_ref())?;
            }
            spec
        }
        (None, Some(c)) => {
            let area_density = keys
                .area_density
                .ok_or_else(|| input("area_density is missing: give n_A* > 0 (grains per d²)"))?;
            SceneSpec::new(closure_arg(c)?, area_density)
        }
        (None, None) => {
            return Err(input(
                "give a scene (file, dict or Scene) or a closure with area_density and \
                 heat_input (or temperature)",
            ));
        }
    };
    if let Some(a) = keys.area_density {
        spec.area_density = a;
    }
    if keys.heat_input.is_some() && keys.temperature.is_some() {
        return Err(input(
            "give heat_input or temperature, not both (temperature: the isothermal atmosphere \
             of an elastic closure)",
        ));
    }
    // a drive keyword replaces the scene's drive, whichever it was (a floor condition too)
    if keys.heat_input.is_some() {
        spec.heat_input = keys.heat_input;
        spec.temperature = None;
        spec.floor = None;
    }
    if keys.temperature.is_some() {
        spec.temperature = keys.temperature;
        spec.heat_input = None;
        spec.floor = None;
    }
    if let Some(t) = keys.tolerance {
        spec.solver.tolerance = t;
    }
    if let Some(m) = keys.method {
        spec.solver.method = m.parse::<granhydro_integrator::Method>().map_err(input)?;
    }
    if keys.name.is_some() {
        spec.name = keys.name;
    }
    if let Some(sinks) = keys.sinks {
        spec.sinks = sinks_arg(sinks)?;
    }
    Scene::try_from(spec).map_err(|e| profile_error(&e))
}

#[pymethods]
impl PyScene {
    #[new]
    #[pyo3(signature = (source=None, *, closure=None, area_density=None, heat_input=None,
        temperature=None, tolerance=None, method=None, name=None, sinks=None))]
    #[allow(clippy::too_many_arguments)]
    fn py_new(
        source: Option<&Bound<'_, PyAny>>,
        closure: Option<&Bound<'_, PyAny>>,
        area_density: Option<f64>,
        heat_input: Option<f64>,
        temperature: Option<f64>,
        tolerance: Option<f64>,
        method: Option<String>,
        name: Option<String>,
        sinks: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyScene> {
        let keys = SceneKeys {
            closure,
            area_density,
            heat_input,
            temperature,
            tolerance,
            method,
            name,
            sinks,
        };
        Ok(PyScene {
            inner: Arc::new(build_scene(source, keys)?),
        })
    }

    /// The label, if any.
    #[getter]
    fn name(&self) -> Option<String> {
        self.inner.name.clone()
    }

    /// The title line of `granhydro solve` and of its plot: "N60 G15: garzo-dufty (ε = 0.87,
    /// pair correlation carnahan-starling), n_A* = 3.42, q0* = 3.4".
    #[getter]
    fn title(&self) -> String {
        self.inner.title()
    }

    /// The closure.
    #[getter]
    fn closure(&self) -> PyResult<PyClosure> {
        crate::closure::owned(self.inner.closure.as_ref()).map(PyClosure::new)
    }

    /// n_A*, grains per d² of base.
    #[getter]
    fn area_density(&self) -> f64 {
        self.inner.bed.area_density()
    }

    /// The scene as a dict of its file's keys.
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let v = serde_json::to_value(self.inner.as_ref()).map_err(input)?;
        to_py(py, &v)
    }

    /// The scene as JSON (the keys of a scene file).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(self.inner.as_ref()).map_err(input)
    }

    /// Solves the scene (the GIL released): its steady profile.
    fn solve(&self, py: Python<'_>) -> PyResult<PyProfile> {
        solve_scene(py, &self.inner)
    }

    fn __repr__(&self) -> PyResult<String> {
        Ok(format!("granhydro.Scene({})", self.to_json()?))
    }

    /// Scenes are equal when their files' keys are (the same bed, drive and options); another
    /// type is left to its own comparison.
    fn __eq__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        match other.cast::<PyScene>() {
            Ok(o) => {
                let equal = o.get().to_json()? == self.to_json()?;
                Ok(pyo3::types::PyBool::new(py, equal)
                    .to_owned()
                    .into_any()
                    .unbind())
            }
            Err(_) => Ok(py.NotImplemented()),
        }
    }

    fn __hash__(&self) -> PyResult<u64> {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        self.to_json()?.hash(&mut h);
        Ok(h.finish())
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(py, "scene", self.to_json()?)
    }
}

impl PyScene {
    /// A scene from its JSON form (checked as a scene file is).
    pub fn from_json(text: &str) -> PyResult<PyScene> {
        let spec = SceneSpec::from_json(text).map_err(|e| profile_error(&e))?;
        let scene = Scene::try_from(spec).map_err(|e| profile_error(&e))?;
        Ok(PyScene {
            inner: Arc::new(scene),
        })
    }
}

/// A built-in scene by name (`granhydro.examples.scene`, the CLI's `--example`).
#[pyfunction]
pub fn _example(name: &str) -> PyResult<PyScene> {
    let spec = granhydro_integrator::examples::scene(name).map_err(|e| profile_error(&e))?;
    let scene = Scene::try_from(spec).map_err(|e| profile_error(&e))?;
    Ok(PyScene {
        inner: Arc::new(scene),
    })
}

/// The names of the built-in scenes.
#[pyfunction]
pub fn _examples() -> Vec<&'static str> {
    granhydro_integrator::examples::names()
}

/// Solves a scene with the GIL released, timing the solve.
pub fn solve_scene(py: Python<'_>, scene: &Arc<Scene>) -> PyResult<PyProfile> {
    let s = Arc::clone(scene);
    let (result, seconds) = py
        .detach(move || {
            guarded(|| {
                let start = Instant::now();
                let r = s.solve();
                (r, start.elapsed().as_secs_f64())
            })
        })
        .map_err(internal)?;
    let profile = result.map_err(|e| profile_error(&e))?;
    crate::errors::warn_all(py, &profile.warnings)?;
    let closure = crate::closure::owned(scene.closure.as_ref())?;
    Ok(PyProfile {
        inner: Arc::new(Stored {
            profile,
            closure,
            seconds: Some(seconds),
        }),
    })
}

/// What a Python profile holds: the profile, the closure it was solved with (for its range of
/// validity) and the wall time of the solve.
#[derive(Serialize, Deserialize)]
pub struct Stored {
    pub profile: Profile,
    pub closure: Box<dyn Closure>,
    /// None for a profile that was not timed (a fit's best profile).
    pub seconds: Option<f64>,
}

/// A steady profile: the solver's mesh as numpy arrays `z` (height z*, in d), `n` (n* = n d³),
/// `T` (T* = T/(m g d)), `p` (p* = p d²/(m g), equal to the column mass above), `q` (the
/// upward heat flux q* = q (d/g)^{3/2}/m) and `column_mass` (grains per d² above the point),
/// from the floor up; `.at(z)` at any heights by the dense output; `.summary` with the keys
/// of `granhydro solve --format json`. It solves dp/dz = -n, dq/dz = -P_c, q = -κ dT/dz -
/// μ dn/dz, p = n T f(n) with p(0) = n_A, q(0) = q0, q(∞) = 0 (Huan et al. 2004, eqs. (5)-(7),
/// (9) and (10)); its identities ∫n dz = n_A and ∫P_c dz = q0 are checked (`mass_residual`,
/// `energy_residual`). Immutable and thread-safe; pickles.
#[pyclass(name = "Profile", module = "granhydro", frozen)]
pub struct PyProfile {
    pub inner: Arc<Stored>,
}

/// Points as six arrays, in the order of [`Point`]'s fields.
fn point_arrays<'py>(py: Python<'py>, points: &[Point]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let col = |f: fn(&Point) -> f64| array(py, points.iter().map(f).collect());

    d.set_item("z", col(|p| p.height)?)?;
    d.set_item("n", col(|p| p.density)?)?;
    d.set_item("T", col(|p| p.temperature)?)?;
    d.set_item("p", col(|p| p.pressure)?)?;
    d.set_item("q", col(|p| p.heat_flux)?)?;
    d.set_item("column_mass", col(|p| p.column_mass)?)?;
    Ok(d)
}

impl PyProfile {
    fn column(&self, py: Python<'_>, f: fn(&Point) -> f64) -> PyResult<Py<PyArray1<f64>>> {
        let mesh = self.inner.profile.mesh();
        Ok(array(py, mesh.iter().map(f).collect())?.unbind())
    }

    /// A profile from its pickled JSON form (the mesh checked by the library).
    pub fn from_json(text: &str) -> PyResult<PyProfile> {
        let stored: Stored = serde_json::from_str(text).map_err(input)?;
        Ok(PyProfile::from_stored(stored))
    }

    pub fn from_stored(stored: Stored) -> PyProfile {
        PyProfile {
            inner: Arc::new(stored),
        }
    }
}

#[pymethods]
impl PyProfile {
    /// Heights z* of the mesh, from the floor (0) up to the resolved top, in d.
    #[getter]
    fn z(&self, py: Python<'_>) -> PyResult<Py<PyArray1<f64>>> {
        self.column(py, |p| p.height)
    }

    /// Density n* = n d³ at the mesh heights.
    #[getter]
    fn n(&self, py: Python<'_>) -> PyResult<Py<PyArray1<f64>>> {
        self.column(py, |p| p.density)
    }

    /// Granular temperature T* = T/(m g d) at the mesh heights.
    #[getter(T)]
    fn temperature(&self, py: Python<'_>) -> PyResult<Py<PyArray1<f64>>> {
        self.column(py, |p| p.temperature)
    }

    /// Pressure p* = p d²/(m g) at the mesh heights (= the column mass above, dp/dz = -n).
    #[getter]
    fn p(&self, py: Python<'_>) -> PyResult<Py<PyArray1<f64>>> {
        self.column(py, |p| p.pressure)
    }

    /// Upward heat flux q* = q (d/g)^{3/2}/m at the mesh heights (dq/dz = -P_c).
    #[getter]
    fn q(&self, py: Python<'_>) -> PyResult<Py<PyArray1<f64>>> {
        self.column(py, |p| p.heat_flux)
    }

    /// Column mass above each mesh height, grains per d².
    #[getter]
    fn column_mass(&self, py: Python<'_>) -> PyResult<Py<PyArray1<f64>>> {
        self.column(py, |p| p.column_mass)
    }

    /// The profile at heights `z` (any array-like, in d), by the solver's dense output: a dict
    /// of read-only arrays `z`, `n`, `T`, `p`, `q`, `column_mass` of z's shape (0-d for a
    /// scalar). The profile spans 0 ≤ z* ≤ the resolved top (`summary["resolved_top_height"]`);
    /// a height outside raises `InputError`, unless `clip=True` (the state at the nearer end,
    /// `z` then holds the clipped heights) or `fill=x` (every quantity but `z` is x there, e.g.
    /// `fill=0.0` above the bed or `fill=numpy.nan`). The GIL is released while they are
    /// evaluated.
    #[pyo3(signature = (z, *, fill=None, clip=false))]
    fn at<'py>(
        &self,
        py: Python<'py>,
        z: &Bound<'py, PyAny>,
        fill: Option<f64>,
        clip: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        if clip && fill.is_some() {
            return Err(input(
                "at: give fill= or clip=True, not both (fill: a value outside the profile; \
                 clip: the state at its nearer end)",
            ));
        }
        let np = py.import("numpy")?;
        let shape = np.call_method1("shape", (z,))?;
        let heights = finite_vector(py, z, "z")?;
        let stored = Arc::clone(&self.inner);
        let top = stored.profile.summary.resolved_top_height;
        let points = py.detach(move || {
            heights
                .iter()
                .map(|&h| {
                    let h = if clip { h.clamp(0.0, top) } else { h };
                    match (stored.profile.at_height(h), fill) {
                        (Some(p), _) => Ok(p),
                        (None, Some(x)) => Ok(Point {
                            height: h,
                            column_mass: x,
                            density: x,
                            temperature: x,
                            pressure: x,
                            heat_flux: x,
                        }),
                        (None, None) => Err(h),
                    }
                })
                .collect::<Result<Vec<_>, f64>>()
        });
        let points = points.map_err(|h| {
            input(format!(
                "z = {} is outside the profile: give heights 0 ≤ z* ≤ {} (the resolved top), \
                 or clip=True or fill=",
                short_number(h),
                short_number(top)
            ))
        })?;
        let d = point_arrays(py, &points)?;
        for (k, v) in d.iter() {
            // a view of a read-only array is read-only
            d.set_item(k, v.call_method1("reshape", (&shape,))?)?;
        }
        Ok(d)
    }

    /// The summary as a dict: the keys of `granhydro solve --format json` (the validity of
    /// the closure, n*(0), T*(0), the peak density and its height, the temperature minimum,
    /// ⟨z*⟩, the identity residuals, warnings, and `stats`).
    #[getter]
    fn summary(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let s = &self.inner;
        to_py(
            py,
            &s.profile.summary_json(&s.closure.validity(), s.seconds),
        )
    }

    /// The work of the solve (the `stats` of the summary): shots, right-hand sides,
    /// Jacobians, LU decompositions, steps, mesh points and the wall time in seconds.
    #[getter]
    fn stats(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let s = &self.inner;
        let v = s.profile.summary_json(&s.closure.validity(), s.seconds);
        to_py(py, &v["stats"])
    }

    /// Where the profile leaves its closure's range of validity (one sentence each).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.profile.warnings.clone()
    }

    /// The closure the profile was solved with.
    #[getter]
    fn closure(&self) -> PyResult<PyClosure> {
        crate::closure::owned(self.inner.closure.as_ref()).map(PyClosure::new)
    }

    /// n_A*, grains per d².
    #[getter]
    fn area_density(&self) -> f64 {
        self.inner.profile.area_density
    }

    /// q0*, in m (g/d)^{3/2} (0 for the isothermal atmosphere).
    #[getter]
    fn heat_input(&self) -> f64 {
        self.inner.profile.heat_input
    }

    /// The height below which `fraction` of the grains lie, z* in d.
    fn height_of_mass_fraction(&self, fraction: f64) -> PyResult<f64> {
        if !(fraction > 0.0 && fraction < 1.0) {
            return Err(input(format!("fraction must be in (0, 1), got {fraction}")));
        }
        self.inner
            .profile
            .height_of_mass_fraction(fraction)
            .ok_or_else(|| input(format!("fraction {fraction} lies above the resolved top")))
    }

    fn __len__(&self) -> usize {
        self.inner.profile.len()
    }

    fn __repr__(&self) -> String {
        let p = &self.inner.profile;
        format!(
            "<granhydro.Profile {} ε = {}, n_A* = {}, q0* = {}: {} mesh points, n*(0) = {:.6}>",
            p.closure,
            p.restitution,
            p.area_density,
            p.heat_input,
            p.len(),
            p.summary.bottom_density
        )
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let state = serde_json::to_string(self.inner.as_ref()).map_err(input)?;
        reduce(py, "profile", state)
    }
}

/// `granhydro.solve(source=None, *, closure=..., area_density=..., heat_input=... |
/// temperature=..., tolerance=..., method=..., name=..., sinks=...)`: the steady profile of a scene (a
/// `Scene`, a scene file path or a dict of its keys; keywords override its fields) or of a
/// closure and a bed given by keywords. The first argument may also be the closure. The GIL
/// is released during the solve.
#[pyfunction]
#[pyo3(signature = (source=None, *, closure=None, area_density=None, heat_input=None,
    temperature=None, tolerance=None, method=None, name=None, sinks=None))]
#[allow(clippy::too_many_arguments)]
pub fn solve(
    py: Python<'_>,
    source: Option<&Bound<'_, PyAny>>,
    closure: Option<&Bound<'_, PyAny>>,
    area_density: Option<f64>,
    heat_input: Option<f64>,
    temperature: Option<f64>,
    tolerance: Option<f64>,
    method: Option<String>,
    name: Option<String>,
    sinks: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyProfile> {
    // A closure (or its name) given first is the closure of a bed by keywords.
    let (source, closure) = match source {
        Some(s) if s.cast::<PyClosure>().is_ok() && closure.is_none() => (None, Some(s)),
        other => (other, closure),
    };
    if let Some(s) = source
        && let Ok(scene) = s.cast::<PyScene>()
        && closure.is_none()
        && [area_density, heat_input, temperature, tolerance]
            .iter()
            .all(Option::is_none)
        && method.is_none()
        && name.is_none()
        && sinks.is_none()
    {
        return solve_scene(py, &scene.get().inner);
    }
    let keys = SceneKeys {
        closure,
        area_density,
        heat_input,
        temperature,
        tolerance,
        method,
        name,
        sinks,
    };
    let scene = Arc::new(build_scene(source, keys)?);
    solve_scene(py, &scene)
}

/// `granhydro.solve_floor(closure, *, area_density, floor, sinks=None, tolerance=1e-10)`: the
/// steady profile of a bed whose heat input is a floor condition's (a dict of its keys, e.g.
/// `{"type": "sine-floor", "velocity_amplitude": 3.49, "restitution": 0.9}`;
/// docs: `granhydro_integrator::floor`), made self-consistent with the profile's own floor
/// state: nothing fitted, q0* predicted from the drive (`Profile.heat_input`). The GIL is
/// released during the solves.
#[pyfunction]
#[pyo3(signature = (closure, *, area_density, floor, sinks=None, tolerance=None))]
pub fn solve_floor(
    py: Python<'_>,
    closure: &Bound<'_, PyAny>,
    area_density: f64,
    floor: &Bound<'_, PyAny>,
    sinks: Option<&Bound<'_, PyAny>>,
    tolerance: Option<f64>,
) -> PyResult<PyProfile> {
    let closure = closure_arg(closure)?;
    let floor: Box<dyn granhydro_integrator::FloorCondition> =
        serde_json::from_value(to_json(floor, "floor")?).map_err(|e| {
            input(format!(
                "floor: {e}; give a dict such as {{\"type\": \"sine-floor\", \
                 \"velocity_amplitude\": 3.49, \"restitution\": 0.9}}"
            ))
        })?;
    let sinks = match sinks {
        Some(s) => sinks_arg(s)?,
        None => granhydro_integrator::Sinks::none(),
    };
    let options = granhydro_integrator::ProfileOptions::with_tolerance(tolerance.unwrap_or(1e-10));
    let c = crate::closure::owned(closure.as_ref())?;
    let (result, seconds) = py
        .detach(move || {
            guarded(|| {
                let start = Instant::now();
                let r = granhydro_integrator::solve_floor(
                    closure.as_ref(),
                    &sinks,
                    area_density,
                    floor.as_ref(),
                    &options,
                );
                (r, start.elapsed().as_secs_f64())
            })
        })
        .map_err(internal)?;
    let profile = result.map_err(|e| profile_error(&e))?;
    crate::errors::warn_all(py, &profile.warnings)?;
    Ok(PyProfile {
        inner: Arc::new(Stored {
            profile,
            closure: c,
            seconds: Some(seconds),
        }),
    })
}
