//! `granhydro.Sweep`: a parameter study over a base scene (a sweep file, or a scene and axes
//! from Python), run on all cores with the GIL released, its rows returned as columns.

use crate::closure::reduce;
use crate::convert::{to_json, to_py};
use crate::errors::{input, internal, sweep_error};
use crate::interrupt::interruptible;
use crate::profile::{SceneKeys, build_scene};
use granhydro_integrator::Scene;
use granhydro_sweep::{Cell, Format, Row, Sweep};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A sweep's state, from which it is rebuilt (pickling): its keys without `base` as TOML,
/// the base scene as JSON, and the name it goes by in errors.
#[derive(Serialize, Deserialize)]
struct SweepState {
    text: String,
    base: String,
    source: PathBuf,
}

impl SweepState {
    fn build(&self) -> PyResult<Sweep> {
        let base: Scene = serde_json::from_str(&self.base).map_err(input)?;
        Sweep::from_toml_with_base(&self.text, &self.source, base).map_err(|e| sweep_error(&e))
    }
}

/// A parameter study: a base scene, closures, and axes over any scene parameter
/// (`restitution`, `area_density` or `layers`, `heat_input` or `temperature`,
/// `pair_correlation`, `tolerance`), each a list (or array) of values or a range
/// `{"linear": [low, high], "points": N}` / `{"log": [low, high], "points": N}`, on the full
/// grid or in a Latin-hypercube sample (`sample={"latin_hypercube": 200, "seed": 7}`); one
/// row per bed, the columns of `granhydro sweep`. Immutable and thread-safe; pickles (to
/// travel to worker processes). `Sweep(path)` reads a sweep file; `Sweep(scene=..., axes=...,
/// closures=None, sample=None, name=None)` builds one in memory.
#[pyclass(name = "Sweep", module = "granhydro", frozen)]
pub struct PySweep {
    inner: Arc<Sweep>,
    state: SweepState,
}

/// Where the kinds of a column's cells put it.
enum Kind {
    Number,
    Count,
    Bool,
    Text,
}

fn kind_of(rows: &[Row], j: usize) -> Kind {
    let mut kind = None;
    for r in rows {
        let k = match &r.cells[j] {
            Cell::Empty => continue,
            Cell::Number(_) => Kind::Number,
            Cell::Count(_) => Kind::Count,
            Cell::Bool(_) => Kind::Bool,
            Cell::Text(_) => Kind::Text,
        };
        kind = match (kind, k) {
            (None, k) => Some(k),
            (Some(Kind::Count), Kind::Number) | (Some(Kind::Number), Kind::Count) => {
                Some(Kind::Number)
            }
            (Some(a), b) if std::mem::discriminant(&a) == std::mem::discriminant(&b) => Some(a),
            _ => Some(Kind::Text),
        };
    }
    kind.unwrap_or(Kind::Number)
}

/// Column `j` of the rows as (data, mask): a float64, int64 or bool array (masked where a cell
/// is empty; never a NaN), or a list of str and None; `kinds`: text cells are error kinds, in
/// Python's spelling (`errors::python_kind`).
fn column<'py>(
    py: Python<'py>,
    rows: &[Row],
    j: usize,
    kinds: bool,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let mask: Vec<bool> = rows
        .iter()
        .map(|r| matches!(r.cells[j], Cell::Empty))
        .collect();
    let data: Bound<'py, PyAny> = match kind_of(rows, j) {
        Kind::Number => {
            let v: Vec<f64> = rows
                .iter()
                .map(|r| match &r.cells[j] {
                    Cell::Number(x) => *x,
                    Cell::Count(n) => *n as f64,
                    _ => 0.0,
                })
                .collect();
            PyArray1::from_vec(py, v).into_any()
        }
        Kind::Count => {
            let v: Vec<i64> = rows
                .iter()
                .map(|r| match &r.cells[j] {
                    Cell::Count(n) => i64::try_from(*n).unwrap_or(i64::MAX),
                    _ => 0,
                })
                .collect();
            PyArray1::from_vec(py, v).into_any()
        }
        Kind::Bool => {
            let v: Vec<bool> = rows
                .iter()
                .map(|r| matches!(r.cells[j], Cell::Bool(true)))
                .collect();
            PyArray1::from_vec(py, v).into_any()
        }
        Kind::Text => {
            let list = PyList::empty(py);
            for r in rows {
                match &r.cells[j] {
                    Cell::Empty => list.append(py.None())?,
                    Cell::Text(s) if kinds => list.append(crate::errors::python_kind(s))?,
                    Cell::Text(s) => list.append(s)?,
                    Cell::Number(x) => list.append(granhydro_sweep::number(*x))?,
                    Cell::Count(n) => list.append(n.to_string())?,
                    Cell::Bool(b) => list.append(b.to_string())?,
                }
            }
            list.into_any()
        }
    };
    Ok((data, PyArray1::from_vec(py, mask).into_any()))
}

impl PySweep {
    fn from_state(state: SweepState) -> PyResult<PySweep> {
        let sweep = state.build()?;
        Ok(PySweep {
            inner: Arc::new(sweep),
            state,
        })
    }

    pub fn from_json(text: &str) -> PyResult<PySweep> {
        PySweep::from_state(serde_json::from_str(text).map_err(input)?)
    }

    /// A sweep file, kept as its keys without `base` and its base scene.
    fn from_file(path: &Path) -> PyResult<PySweep> {
        let sweep = Sweep::from_file(path).map_err(|e| sweep_error(&e))?;
        let text = granhydro_experiment::table::read_settings(path).map_err(input)?;
        let mut table: toml::Table = toml::from_str(&text).map_err(input)?;
        table.remove("base");
        let state = SweepState {
            text: toml::to_string(&table).map_err(input)?,
            base: serde_json::to_string(&sweep.base).map_err(input)?,
            source: path.to_owned(),
        };
        Ok(PySweep {
            inner: Arc::new(sweep),
            state,
        })
    }
}

#[pymethods]
impl PySweep {
    #[new]
    #[pyo3(signature = (source=None, *, scene=None, axes=None, closures=None, sample=None,
        name=None))]
    fn py_new(
        source: Option<PathBuf>,
        scene: Option<&Bound<'_, PyAny>>,
        axes: Option<&Bound<'_, PyDict>>,
        closures: Option<Vec<String>>,
        sample: Option<&Bound<'_, PyDict>>,
        name: Option<String>,
    ) -> PyResult<PySweep> {
        if let Some(path) = source {
            if scene.is_some() || axes.is_some() || closures.is_some() || sample.is_some() {
                return Err(input(
                    "give a sweep file alone, or scene= and axes= (with closures=, sample=)",
                ));
            }
            return PySweep::from_file(&path);
        }
        let scene = scene.ok_or_else(|| input("give a sweep file, or scene= and axes="))?;
        let base = build_scene(Some(scene), SceneKeys::default())?;
        let mut table = serde_json::Map::new();
        if let Some(n) = name {
            table.insert("name".into(), n.into());
        }
        if let Some(c) = closures {
            table.insert("closures".into(), c.into());
        }
        if let Some(s) = sample {
            table.insert("sample".into(), to_json(s.as_any(), "sample")?);
        }
        let axes = match axes {
            Some(a) => to_json(a.as_any(), "axes")?,
            None => serde_json::Value::Object(serde_json::Map::new()),
        };
        table.insert("axes".into(), axes);
        let toml_value = toml::Value::try_from(serde_json::Value::Object(table))
            .map_err(|e| input(format!("sweep: {e}")))?;
        let state = SweepState {
            text: toml::to_string(&toml_value).map_err(input)?,
            base: serde_json::to_string(&base).map_err(input)?,
            source: PathBuf::from("granhydro.Sweep"),
        };
        PySweep::from_state(state)
    }

    /// The number of beds (points × closures).
    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// The column keys of every row (units in `units`).
    #[getter]
    fn columns(&self) -> Vec<&'static str> {
        let s = self.inner.as_ref();
        s.columns().iter().map(|c| c.key(s)).collect()
    }

    /// The unit of each number column, by key (the CSV header's).
    #[getter]
    fn units<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.as_ref();
        let d = PyDict::new(py);
        for c in s.columns() {
            if let Some(u) = c.unit(s) {
                d.set_item(c.key(s), u)?;
            }
        }
        Ok(d)
    }

    /// The CSV header line of `granhydro sweep` (with its newline).
    #[getter]
    fn csv_header(&self) -> String {
        Format::Csv.header(&self.inner)
    }

    /// The base scene as a dict of its keys.
    #[getter]
    fn base(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let v: serde_json::Value = serde_json::from_str(&self.state.base).map_err(input)?;
        to_py(py, &v)
    }

    /// Runs beds `beds` (indices, default all) on `threads` threads (default: all cores) with
    /// the GIL released: a `granhydro.SweepResult` (the rows as columns, and as the CSV lines
    /// of `granhydro sweep`, the same bytes). A bed's numerical failure is its row (`outcome`
    /// names the error's kind), never an exception.
    #[pyo3(signature = (beds=None, threads=None))]
    fn run<'py>(
        slf: &Bound<'py, Self>,
        beds: Option<Vec<i64>>,
        threads: Option<i64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        // indices as Python gives them (a negative one is an InputError, not an OverflowError)
        let total = slf.get().inner.len();
        let beds = beds
            .map(|list| {
                list.into_iter()
                    .map(|b| {
                        usize::try_from(b).map_err(|_| {
                            input(format!(
                                "bed {b} is not in the sweep: give indices 0 ≤ bed < {total}"
                            ))
                        })
                    })
                    .collect::<PyResult<Vec<usize>>>()
            })
            .transpose()?;
        let threads = threads
            .map(|k| {
                usize::try_from(k).map_err(|_| input("threads must be ≥ 1 (or None for all cores)"))
            })
            .transpose()?;
        let raw = slf.get().run_raw(py, beds, threads)?;
        py.import("granhydro")?
            .getattr("SweepResult")?
            .call_method1("_from_raw", (slf, raw))
    }

    fn __repr__(&self) -> String {
        format!(
            "<granhydro.Sweep {}: {} beds>",
            self.inner.name.as_deref().unwrap_or("(unnamed)"),
            self.inner.len()
        )
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(
            py,
            "sweep",
            serde_json::to_string(&self.state).map_err(input)?,
        )
    }
}

impl PySweep {
    /// The rows of beds `beds` as `(keys, columns, lines)`: the column keys, per column
    /// `(data, mask)`, and the CSV lines.
    fn run_raw<'py>(
        &self,
        py: Python<'py>,
        beds: Option<Vec<usize>>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let total = self.inner.len();
        let beds: Vec<usize> = beds.unwrap_or_else(|| (0..total).collect());
        if let Some(&b) = beds.iter().find(|&&b| b >= total) {
            return Err(input(format!(
                "bed {b} is not in the sweep: give indices 0 ≤ bed < {total}"
            )));
        }
        if threads == Some(0) {
            return Err(input("threads must be ≥ 1 (or None for all cores)"));
        }
        let sweep = Arc::clone(&self.inner);
        // a Ctrl-C stops the sweep before its next bed (issue 31, item 14)
        let rows = interruptible(py, move |stop| -> Result<Vec<Option<Row>>, String> {
            let work = || {
                beds.par_iter()
                    .map(|&b| (!stop.requested()).then(|| sweep.run(b)))
                    .collect::<Vec<_>>()
            };
            match threads {
                Some(k) => rayon::ThreadPoolBuilder::new()
                    .num_threads(k)
                    .build()
                    .map(|pool| pool.install(work))
                    .map_err(|e| e.to_string()),
                None => Ok(work()),
            }
        })?;
        let rows = rows
            .map_err(input)?
            .into_iter()
            .collect::<Option<Vec<Row>>>()
            .ok_or_else(|| internal("a bed was skipped without an interrupt".into()))?;
        let s = self.inner.as_ref();
        let keys = PyList::new(py, s.columns().iter().map(|c| c.key(s)))?;
        let columns = PyList::empty(py);
        for (j, c) in s.columns().iter().enumerate() {
            // a bed's outcome: `profile`, or the kind of the error that stopped it
            columns.append(column(py, &rows, j, c.key(s) == "outcome")?)?;
        }
        let lines = PyList::new(py, rows.iter().map(|r| Format::Csv.render(s, r)))?;
        PyTuple::new(py, [keys.into_any(), columns.into_any(), lines.into_any()])
    }
}
