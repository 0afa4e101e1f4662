//! Rust errors as Python exceptions: bad input is `granhydro.InputError` (a `ValueError`), a
//! numerical outcome of a valid input is `granhydro.SolveError` (a `RuntimeError`). Both carry
//! the error's typed `kind` (`reaches_packing`, `no_free_surface`, …, the library's kind in
//! snake case) and its fields as attributes (and all of them in `fields`); the message is the
//! library's own. Which errors are input is the library's rule (`ProfileError::is_input`).

use granhydro_closures::ClosureError;
use granhydro_fit::study::StudyFitError;
use granhydro_integrator::ProfileError;
use granhydro_lsq::FitError;
use granhydro_sweep::SweepError;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

create_exception!(
    granhydro,
    InputError,
    PyValueError,
    "Bad input: a value outside its range, an unknown name, an unreadable file. The message \
     says what is wrong and what is valid; `kind` names the error's type."
);
create_exception!(
    granhydro,
    SolveError,
    PyRuntimeError,
    "A valid bed without a steady profile, or a fit that failed: `kind` is the typed outcome \
     (`reaches_packing`, `no_free_surface`, `collapse`, `flux_underflow`, `unresolved`, …) and \
     its fields (`density`, `column_mass`, …) are attributes, all of them in `fields`."
);

create_exception!(
    granhydro,
    GranhydroWarning,
    PyUserWarning,
    "A result that was computed but lies where its theory does not hold (a density above \
     random close packing, a restitution below the closure's range, an unresolved top): the \
     same text as the result's `warnings`. Filter it with Python's `warnings` module."
);

/// Issues `message` as a `GranhydroWarning` through Python's warnings module (shown once per
/// call site by default; an exception where warnings are errors, `-W error`).
pub fn warn(py: Python<'_>, message: &str) -> PyResult<()> {
    let text = std::ffi::CString::new(message.replace('\0', " ")).unwrap_or_default();
    PyErr::warn(py, &py.get_type::<GranhydroWarning>(), &text, 1)
}

/// Issues each of a result's `warnings` as a `GranhydroWarning`.
pub fn warn_all(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    warnings.iter().try_for_each(|w| warn(py, w))
}

/// A field value of an error.
pub enum Field {
    Number(f64),
    Count(usize),
    Text(String),
    Missing,
}

impl From<f64> for Field {
    fn from(x: f64) -> Field {
        Field::Number(x)
    }
}

impl From<Option<f64>> for Field {
    fn from(x: Option<f64>) -> Field {
        x.map_or(Field::Missing, Field::Number)
    }
}

impl From<&str> for Field {
    fn from(s: &str) -> Field {
        Field::Text(s.to_owned())
    }
}

/// A library kind as Python spells every kind: snake case (`reaches-packing` →
/// `reaches_packing`), for errors and a sweep's `outcome` alike.
pub fn python_kind(kind: &str) -> String {
    kind.replace('-', "_")
}

/// An `InputError` with a message alone (kind `input`).
pub fn input(message: impl std::fmt::Display) -> PyErr {
    raise(true, message.to_string(), "input", Vec::new())
}

/// An exception of `input`'s class or else `SolveError`, with `kind` and `fields` set.
fn raise(is_input: bool, message: String, kind: &str, fields: Vec<(&str, Field)>) -> PyErr {
    // an unknown key or name gets the nearest valid one
    let message = granhydro_text::did_you_mean(&message);
    Python::attach(|py| {
        let err = if is_input {
            InputError::new_err(message)
        } else {
            SolveError::new_err(message)
        };
        let value = err.value(py);
        let set = || -> PyResult<()> {
            value.setattr("kind", python_kind(kind))?;
            let dict = PyDict::new(py);
            for (name, field) in fields {
                let v: Py<PyAny> = match field {
                    Field::Number(x) => x.into_pyobject(py)?.into_any().unbind(),
                    Field::Count(n) => n.into_pyobject(py)?.into_any().unbind(),
                    Field::Text(s) => s.into_pyobject(py)?.into_any().unbind(),
                    Field::Missing => py.None(),
                };
                value.setattr(name, &v)?;
                dict.set_item(name, v)?;
            }
            value.setattr("fields", dict)
        };
        match set() {
            Ok(()) => err,
            Err(e) => e,
        }
    })
}

/// A simulation that ran but gave no results (an inelastic collapse, a floor that stalled, a
/// checkpoint that could not be written): a `SolveError` of kind `simulation`.
pub fn simulation_error(message: impl std::fmt::Display) -> PyErr {
    raise(false, message.to_string(), "simulation", Vec::new())
}

/// Runs `work` and turns a panic inside it (a bug: the library returns typed errors) into a
/// `SolveError` of kind `internal`, so that no panic crosses into Python.
pub fn guarded<T>(work: impl FnOnce() -> T) -> Result<T, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)).map_err(|payload| {
        payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".to_owned())
    })
}

/// The error of a panic caught by [`guarded`].
pub fn internal(message: String) -> PyErr {
    raise(
        false,
        format!("internal error in granhydro (please report it): {message}"),
        "internal",
        Vec::new(),
    )
}

/// The fields of a closure error.
fn closure_fields(e: &ClosureError) -> Vec<(&'static str, Field)> {
    match e {
        ClosureError::InvalidRestitution(x) => vec![("value", (*x).into())],
        ClosureError::InvalidDensity(x) => vec![("density", (*x).into())],
        ClosureError::InvalidTemperature(x) => vec![("temperature", (*x).into())],
        ClosureError::BeyondPacking {
            density,
            pole,
            pole_phi,
            model,
        } => vec![
            ("density", (*density).into()),
            ("pole", (*pole).into()),
            ("pole_phi", (*pole_phi).into()),
            ("model", (*model).into()),
        ],
        ClosureError::NonFinite {
            closure,
            quantity,
            density,
            temperature,
        } => vec![
            ("closure", (*closure).into()),
            ("quantity", (*quantity).into()),
            ("density", (*density).into()),
            ("temperature", (*temperature).into()),
        ],
        ClosureError::NonPhysical {
            closure,
            quantity,
            value,
            density,
            temperature,
            expected,
        } => vec![
            ("closure", (*closure).into()),
            ("quantity", (*quantity).into()),
            // a NaN coefficient is missing (None), never a NaN field
            ("value", Some(*value).filter(|x| x.is_finite()).into()),
            ("density", (*density).into()),
            ("temperature", (*temperature).into()),
            ("expected", (*expected).into()),
        ],
        ClosureError::OutsideDomain {
            closure,
            quantity,
            bound,
            density,
            temperature,
            basis,
        } => vec![
            ("closure", (*closure).into()),
            ("quantity", (*quantity).into()),
            ("bound", (*bound).into()),
            ("density", (*density).into()),
            ("temperature", (*temperature).into()),
            ("basis", (*basis).into()),
        ],
        ClosureError::UnknownParameter {
            closure,
            parameter,
            valid,
        } => vec![
            ("closure", (*closure).into()),
            ("parameter", parameter.as_str().into()),
            ("valid", valid.as_str().into()),
        ],
        ClosureError::NotSupplied {
            closure,
            quantity,
            supplied,
        } => vec![
            ("closure", (*closure).into()),
            ("quantity", (*quantity).into()),
            ("supplied", supplied.as_str().into()),
        ],
        ClosureError::MissingParameter { closure, parameter } => vec![
            ("closure", closure.as_str().into()),
            ("parameter", parameter.as_str().into()),
        ],
        _ => Vec::new(),
    }
}

/// The kind of a closure error (snake case, as every kind).
fn closure_kind(e: &ClosureError) -> &'static str {
    match e {
        ClosureError::InvalidRestitution(_) => "invalid_restitution",
        ClosureError::InvalidDensity(_) => "invalid_density",
        ClosureError::InvalidTemperature(_) => "invalid_temperature",
        ClosureError::BeyondPacking { .. } => "beyond_packing",
        ClosureError::NonFinite { .. } => "non_finite",
        ClosureError::NonPhysical { .. } => "non_physical",
        ClosureError::OutsideDomain { .. } => "outside_domain",
        ClosureError::UnknownParameter { .. } => "unknown_parameter",
        ClosureError::MissingParameter { .. } => "missing_parameter",
        ClosureError::NotSupplied { .. } => "not_supplied",
        _ => "closure",
    }
}

/// A closure error: always bad input (a state or a parameter outside its range).
pub fn closure_error(e: &ClosureError) -> PyErr {
    raise(true, e.to_string(), closure_kind(e), closure_fields(e))
}

/// A closure error with `prefix` before its message (e.g. which state).
pub fn closure_error_in(prefix: &str, e: &ClosureError) -> PyErr {
    raise(
        true,
        format!("{prefix}: {e}"),
        closure_kind(e),
        closure_fields(e),
    )
}

/// The fields of a profile error.
fn profile_fields(e: &ProfileError) -> Vec<(&'static str, Field)> {
    use ProfileError as P;
    match e {
        P::InvalidInput {
            name,
            value,
            expected,
        } => vec![
            ("name", (*name).into()),
            ("value", (*value).into()),
            ("expected", (*expected).into()),
        ],
        P::Drive { found } => vec![("found", (*found).into())],
        P::Closure(c) => closure_fields(c),
        P::NoDissipation {
            closure,
            heat_input,
        } => vec![
            ("closure", (*closure).into()),
            ("heat_input", (*heat_input).into()),
        ],
        P::NoFreeSurface {
            closure,
            restitution,
            conductivity,
            loss,
            ratio,
            nu,
        } => vec![
            ("closure", (*closure).into()),
            ("restitution", (*restitution).into()),
            (
                "conductivity",
                Some(*conductivity).filter(|x| x.is_finite()).into(),
            ),
            ("loss", Some(*loss).filter(|x| x.is_finite()).into()),
            ("ratio", Some(*ratio).filter(|x| x.is_finite()).into()),
            ("nu", Some(*nu).filter(|x| x.is_finite()).into()),
        ],
        _ => outcome_fields(e),
    }
}

/// The fields of a profile error that is a numerical outcome (where the bed fails and why).
fn outcome_fields(e: &ProfileError) -> Vec<(&'static str, Field)> {
    use ProfileError as P;
    match e {
        P::ReachesPacking {
            model,
            limit,
            limit_phi,
            pole_phi,
            density,
            column_mass,
            area_density,
            drive,
        } => vec![
            ("model", (*model).into()),
            ("limit", (*limit).into()),
            ("limit_phi", (*limit_phi).into()),
            ("pole_phi", (*pole_phi).into()),
            ("density", (*density).into()),
            ("column_mass", (*column_mass).into()),
            ("area_density", (*area_density).into()),
            ("drive", (*drive).into()),
        ],
        P::Collapse {
            closure,
            density,
            column_mass,
            area_density,
        } => vec![
            ("closure", (*closure).into()),
            ("density", (*density).into()),
            ("column_mass", (*column_mass).into()),
            ("area_density", (*area_density).into()),
        ],
        P::FluxUnderflow {
            column_mass,
            area_density,
            heat_input,
        } => vec![
            ("column_mass", (*column_mass).into()),
            ("area_density", (*area_density).into()),
            ("heat_input", (*heat_input).into()),
        ],
        P::Integration {
            column_mass,
            area_density,
            source,
        } => vec![
            ("column_mass", (*column_mass).into()),
            ("area_density", (*area_density).into()),
            ("cause", Field::Text(source.to_string())),
        ],
        P::NoConvergence {
            iterations,
            miss,
            reason,
        } => vec![
            ("iterations", Field::Count(*iterations)),
            ("miss", (*miss).into()),
            ("reason", (*reason).into()),
        ],
        P::Unresolved {
            mass_residual,
            energy_residual,
            limit,
            peak_density,
            top_height,
        } => vec![
            ("mass_residual", (*mass_residual).into()),
            ("energy_residual", (*energy_residual).into()),
            ("limit", (*limit).into()),
            ("peak_density", (*peak_density).into()),
            ("top_height", (*top_height).into()),
        ],
        P::NonFinite {
            quantity,
            column_mass,
        } => vec![
            ("quantity", (*quantity).into()),
            ("column_mass", (*column_mass).into()),
        ],
        _ => Vec::new(),
    }
}

/// The kind of a profile error: the library's (`ProfileError::kind`), or for a closure error
/// the closure's.
fn profile_kind(e: &ProfileError) -> &'static str {
    match e {
        ProfileError::Closure(c) => closure_kind(c),
        _ => e.kind(),
    }
}

/// A profile error, `prefix` (if not empty) before its message.
pub fn profile_error_in(prefix: &str, e: &ProfileError) -> PyErr {
    let message = if prefix.is_empty() {
        e.to_string()
    } else {
        format!("{prefix}: {e}")
    };
    raise(e.is_input(), message, profile_kind(e), profile_fields(e))
}

/// A profile error.
pub fn profile_error(e: &ProfileError) -> PyErr {
    profile_error_in("", e)
}

/// A study fit's error: its setup is bad input; a failed fit is a `SolveError` whose kind is
/// that of the profile error that stopped it, where one did (found along the error's sources),
/// else the optimizer's (`fit_model`, `fit_non_finite`, `fit_solver`, `fit_invalid`).
pub fn fit_error(prefix: &str, e: &StudyFitError) -> PyErr {
    let message = format!("{prefix}{e}");
    match e {
        StudyFitError::Setup(_) => raise(true, message, "study", Vec::new()),
        StudyFitError::Fit(f) => {
            let mut source: Option<&(dyn std::error::Error + 'static)> = Some(f);
            while let Some(s) = source {
                if let Some(p) = s.downcast_ref::<ProfileError>() {
                    return raise(false, message, profile_kind(p), profile_fields(p));
                }
                source = s.source();
            }
            let kind = match f {
                FitError::Invalid(_) => "fit_invalid",
                FitError::Model { .. } => "fit_model",
                FitError::NonFinite { .. } => "fit_non_finite",
                _ => "fit_solver",
            };
            raise(matches!(f, FitError::Invalid(_)), message, kind, Vec::new())
        }
        _ => raise(false, message, "fit", Vec::new()),
    }
}

/// A sweep's error: always bad input (a bed's numerical failure is its row).
pub fn sweep_error(e: &SweepError) -> PyErr {
    let kind = match e {
        SweepError::Read { .. } => "read",
        SweepError::Parse { .. } => "parse",
        SweepError::Base { .. } => "base",
        SweepError::UnknownAxis { .. } => "unknown_axis",
        SweepError::Field { .. } => "field",
        SweepError::Conflict { .. } => "conflict",
        _ => "sweep",
    };
    let fields = match e {
        SweepError::Field {
            field,
            problem,
            expected,
        } => vec![
            ("field", field.as_str().into()),
            ("problem", problem.as_str().into()),
            ("expected", expected.as_str().into()),
        ],
        SweepError::UnknownAxis { name, valid } => vec![
            ("name", name.as_str().into()),
            ("valid", valid.as_str().into()),
        ],
        _ => Vec::new(),
    };
    raise(true, e.to_string(), kind, fields)
}

/// A figure that was not drawn: data that cannot be drawn (or a build without plots) is an
/// `InputError` of kind `plot`, a drawing that failed a `SolveError` of kind `plot`.
pub fn plot_error(e: &granhydro_plot::PlotError) -> PyErr {
    let is_input = !matches!(e, granhydro_plot::PlotError::Failed(_));
    raise(is_input, e.to_string(), "plot", Vec::new())
}

/// A comparison that failed: bad report input is an `InputError`, a comparison that cannot be
/// made from the outputs a `SolveError`; both of kind `report`.
pub fn compare_error(e: &granhydro_compare::CompareError) -> PyErr {
    let is_input = matches!(e, granhydro_compare::CompareError::Input(_));
    raise(is_input, e.to_string(), "report", Vec::new())
}
