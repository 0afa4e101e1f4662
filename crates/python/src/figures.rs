//! The project's figures and the theory comparison from Python: each figure is the SVG text the
//! CLI writes for the same inputs (`granhydro_plot`), and `granhydro.report` runs the
//! comparison of `granhydro report` (`granhydro_compare`). The Python package wraps the SVG in
//! `granhydro.Figure` (`.svg`, `.save(path)`, shown inline by notebooks).

use crate::errors::{compare_error, guarded, input, internal, plot_error};
use crate::fit::PyFitResult;
use crate::profile::PyProfile;
use granhydro_compare::{ReportSpec, compare};
use granhydro_plot::{PlotSize, fit_svg, profile_curve, profiles_svg};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

/// A figure size "WxH" (pixels), checked by the CLI's rule.
fn plot_size(size: Option<&str>) -> PyResult<Option<PlotSize>> {
    size.map(|s| s.parse::<PlotSize>().map_err(input))
        .transpose()
}

/// `_profiles_svg(profiles, title, labels=None, z_max=None, size=None)`: the profile figure
/// of `granhydro solve --plot` / `compare --plot`: n* and T* against height, one curve per
/// profile (labelled by its closure unless `labels` are given), up to `z_max` (default: the
/// highest `Profile::view_height` of the profiles).
#[pyfunction]
#[pyo3(signature = (profiles, title, labels=None, z_max=None, size=None))]
pub fn _profiles_svg(
    profiles: Vec<PyRef<'_, PyProfile>>,
    title: &str,
    labels: Option<Vec<String>>,
    z_max: Option<f64>,
    size: Option<&str>,
) -> PyResult<String> {
    if profiles.is_empty() {
        return Err(input("give at least one Profile to draw"));
    }
    if labels.as_ref().is_some_and(|l| l.len() != profiles.len()) {
        return Err(input("labels: give one label per profile"));
    }
    let z_max = match z_max {
        Some(z) if z.is_finite() && z > 0.0 => z,
        Some(z) => return Err(input(format!("z_max must be finite and > 0, got {z}"))),
        None => profiles
            .iter()
            .map(|p| p.inner.profile.view_height())
            .fold(0.0, f64::max),
    };
    let curves: Vec<_> = profiles
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let label = labels
                .as_ref()
                .map_or_else(|| p.inner.profile.closure.clone(), |l| l[i].clone());
            profile_curve(label, &p.inner.profile, z_max)
        })
        .collect();
    profiles_svg(title, &curves, plot_size(size)?).map_err(|e| plot_error(&e))
}

/// `_fit_svg(results, size=None)`: the figure of `granhydro fit --plot`: per data set the data
/// with their error bars, every fitted model and the residuals. The results must come from one
/// `granhydro.fit` call (one study) in this process.
#[pyfunction]
#[pyo3(signature = (results, size=None))]
pub fn _fit_svg(results: Vec<PyRef<'_, PyFitResult>>, size: Option<&str>) -> PyResult<String> {
    let drawn: Vec<_> = results
        .iter()
        .map(|r| {
            r.drawable.clone().ok_or_else(|| {
                input(
                    "this FitResult was restored from a pickle, which keeps no data sets to \
                     draw: plot the results in the process that fitted them",
                )
            })
        })
        .collect::<PyResult<_>>()?;
    let first = drawn
        .first()
        .ok_or_else(|| input("give at least one FitResult to draw"))?;
    if drawn.iter().any(|d| !Arc::ptr_eq(&d.study, &first.study)) {
        return Err(input(
            "the results come from different fits: draw the results of one granhydro.fit call \
             (fit(..., closures=[...]) fits several closures to one study)",
        ));
    }
    let fits: Vec<_> = drawn.iter().map(|d| d.fit.clone()).collect();
    fit_svg(&first.study, &fits, plot_size(size)?).map_err(|e| plot_error(&e))
}

/// `_report(path)`: the comparison of `granhydro report PATH` (the GIL released while it fits),
/// as its output files: a list of (path relative to the output directory, bytes) in the order
/// the CLI writes them.
#[pyfunction]
pub fn _report(py: Python<'_>, path: PathBuf) -> PyResult<Vec<(String, Vec<u8>)>> {
    let outcome = py
        .detach(move || {
            guarded(|| {
                let spec = ReportSpec::load(&path)?;
                compare(&spec, &mut |_| {})?.outputs()
            })
        })
        .map_err(internal)?;
    let files = outcome.map_err(|e| compare_error(&e))?;
    Ok(files
        .into_iter()
        .map(|(p, bytes)| (p.to_string_lossy().replace('\\', "/"), bytes))
        .collect())
}
