//! # granhydro-python
//!
//! The Python module `granhydro._granhydro` (PyO3), re-exported by the pure-Python package
//! `granhydro` (`python/granhydro/__init__.py`): closures evaluated over numpy arrays, steady
//! profiles as arrays, the study fit from files or arrays, parameter sweeps on all cores.
//! Everything is computed by the library crates; this crate converts at the boundary, maps
//! the typed errors to `granhydro.InputError` (a `ValueError`) and `granhydro.SolveError` (a
//! `RuntimeError`), releases the GIL around every solve, fit and sweep, and pickles every
//! object through its JSON form. Built by maturin (`pip install ./crates/python`); the feature
//! `extension-module` is maturin's. Tests: `crates/python/tests` (pytest).

use pyo3::prelude::*;

mod closure;
mod convert;
mod errors;
mod figures;
mod fit;
mod interrupt;
mod profile;
mod simulate;
mod sweep;
mod two_temperature;

/// Rebuilds a pickled object of `kind` from its JSON state.
#[pyfunction]
fn _from_state(py: Python<'_>, kind: &str, state: &str) -> PyResult<Py<PyAny>> {
    Ok(match kind {
        "closure" => closure::PyClosure::from_json(state)?
            .into_pyobject(py)?
            .into_any()
            .unbind(),
        "scene" => profile::PyScene::from_json(state)?
            .into_pyobject(py)?
            .into_any()
            .unbind(),
        "profile" => profile::PyProfile::from_json(state)?
            .into_pyobject(py)?
            .into_any()
            .unbind(),
        "two-temperature-profile" => two_temperature::PyTwoTemperatureProfile::from_json(state)?
            .into_pyobject(py)?
            .into_any()
            .unbind(),
        "dataset" => fit::PyDataset::from_json(state)?
            .into_pyobject(py)?
            .into_any()
            .unbind(),
        "fit" => fit::PyFitResult::from_json(state)?
            .into_pyobject(py)?
            .into_any()
            .unbind(),
        "sweep" => sweep::PySweep::from_json(state)?
            .into_pyobject(py)?
            .into_any()
            .unbind(),
        other => return Err(errors::input(format!("unknown pickled kind `{other}`"))),
    })
}

#[pymodule]
fn _granhydro(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    // numpy's C API is loaded now, at import: loaded on first use instead, a pending Ctrl-C
    // made its import fail and the numpy crate panic (issue 31, item 14)
    py.import("numpy")?;
    numpy::PyArray1::<f64>::zeros(py, 0, false);
    // the package's version is the workspace's (Cargo.toml), one number for Rust and Python
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("InputError", py.get_type::<errors::InputError>())?;
    m.add("SolveError", py.get_type::<errors::SolveError>())?;
    m.add(
        "GranhydroWarning",
        py.get_type::<errors::GranhydroWarning>(),
    )?;
    m.add_class::<closure::PyClosure>()?;
    m.add_class::<closure::Coefficients>()?;
    m.add_class::<profile::PyScene>()?;
    m.add_class::<profile::PyProfile>()?;
    m.add_class::<fit::PyDataset>()?;
    m.add_class::<fit::PyFitResult>()?;
    m.add_class::<sweep::PySweep>()?;
    m.add_function(wrap_pyfunction!(closure::closures, m)?)?;
    m.add_function(wrap_pyfunction!(closure::_coefficients, m)?)?;
    m.add_function(wrap_pyfunction!(closure::_evaluate_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(profile::solve, m)?)?;
    m.add_function(wrap_pyfunction!(profile::solve_floor, m)?)?;
    m.add_function(wrap_pyfunction!(profile::_example, m)?)?;
    m.add_function(wrap_pyfunction!(profile::_examples, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::_combine, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::_simulation_example, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::_simulation_examples, m)?)?;
    m.add_function(wrap_pyfunction!(two_temperature::solve_model, m)?)?;
    m.add_class::<two_temperature::PyTwoTemperatureProfile>()?;
    m.add_function(wrap_pyfunction!(fit::fit, m)?)?;
    m.add_function(wrap_pyfunction!(fit::synth, m)?)?;
    m.add_function(wrap_pyfunction!(figures::_profiles_svg, m)?)?;
    m.add_function(wrap_pyfunction!(figures::_fit_svg, m)?)?;
    m.add_function(wrap_pyfunction!(figures::_report, m)?)?;
    m.add_function(wrap_pyfunction!(_from_state, m)?)?;
    Ok(())
}
