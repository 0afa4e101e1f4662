//! `granhydro.simulate`: the event-driven simulation of a vibrated bed (`granhydro_sim`, the
//! engine of `granhydro simulate`) from Python, with the GIL released, Ctrl-C honoured between
//! every 2¹⁸ events, and a checkpoint kept beside the run as the CLI keeps one. The results
//! cross as JSON (every float exact) and become numpy arrays in `granhydro/simulation.py`.

use crate::convert::to_json;
use crate::errors::{input, internal};
use crate::interrupt::interruptible;
use granhydro_sim::{Checkpoint, SimError, SimSpec, Simulation};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The checkpoint is written at each tenth of the run's schedule, as `granhydro simulate
/// --checkpoint` writes it (the same stops, so a run from Python and one from the CLI are the
/// same run).
const CHUNKS: usize = 10;

/// A simulation file's keys as JSON: a path (TOML, or JSON for a name ending in `.json`) or a
/// dict of the keys.
fn spec_keys(source: &Bound<'_, PyAny>) -> PyResult<Value> {
    if source.is_instance_of::<PyDict>() {
        return to_json(source, "simulation");
    }
    if !(source.is_instance_of::<PyString>() || source.hasattr("__fspath__")?) {
        return Err(input(format!(
            "simulation: give a simulation file path or a dict of its keys (e.g. \
             granhydro.examples.simulation(\"n60g15\")), got {}",
            source.get_type().name()?
        )));
    }
    let path: PathBuf = source.extract()?;
    let text = granhydro_experiment::table::read_settings(&path).map_err(|e| {
        input(format!(
            "cannot read simulation file {}: {e}",
            path.display()
        ))
    })?;
    // the CLI's rule for a file's format (a name ending in .json, any case, is JSON)
    let json = matches!(
        granhydro_experiment::table::SpecFormat::of(&path),
        granhydro_experiment::table::SpecFormat::Json
    );
    let parsed = if json {
        serde_json::from_str::<Value>(&text).map_err(|e| e.to_string())
    } else {
        toml::from_str::<toml::Value>(&text)
            .map_err(|e| e.to_string())
            .and_then(|v| serde_json::to_value(v).map_err(|e| e.to_string()))
    };
    parsed.map_err(|e| input(format!("{}: {e}", path.display())))
}

/// `over` merged into `base`: a table (dict) key by key, any other value replacing the base's.
fn merge(base: &mut Value, over: Value) {
    match (base, over) {
        (Value::Object(b), Value::Object(o)) => {
            for (key, value) in o {
                match b.get_mut(&key) {
                    Some(slot) if slot.is_object() && value.is_object() => merge(slot, value),
                    _ => {
                        b.insert(key, value);
                    }
                }
            }
        }
        (b, o) => *b = o,
    }
}

/// The simulation to run: `spec` fresh, or resumed from an existing `checkpoint` made from it.
fn start(spec: &SimSpec, checkpoint: Option<&Path>) -> PyResult<Simulation> {
    let fresh = Simulation::new(spec).map_err(|e| input(format!("simulation: {e}")))?;
    let Some(file) = checkpoint.filter(|f| f.exists()) else {
        return Ok(fresh);
    };
    let bad = |e: &dyn std::fmt::Display| input(format!("checkpoint {}: {e}", file.display()));
    let text = granhydro_experiment::table::read_input(file).map_err(|e| bad(&e))?;
    let saved = Checkpoint::from_json(&text).map_err(|e| bad(&e))?;
    Simulation::resume(spec, saved).map_err(|e| bad(&e))
}

/// Writes `text` to `path` whole: a temporary file beside it renamed over it.
fn write_whole(path: &Path, text: &str) -> std::io::Result<()> {
    let name = path
        .file_name()
        .map_or_else(|| "checkpoint".into(), |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    std::fs::write(&tmp, text)?;
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

/// Why a run from Python ended without results.
enum RunError {
    Simulation(SimError),
    Checkpoint(String),
}

/// Runs `sim` to the end of its schedule in [`CHUNKS`] stops, saving `checkpoint` at each;
/// `stop` is asked every 2¹⁸ events.
fn run_chunks(
    sim: &mut Simulation,
    checkpoint: Option<&Path>,
    stop: &dyn Fn() -> bool,
) -> Result<(), RunError> {
    let end = sim.config().run.warmup + sim.config().run.duration;
    for k in 1..=CHUNKS {
        let target = end * k as f64 / CHUNKS as f64;
        if sim.time() >= target {
            continue; // a tenth a resumed run has passed
        }
        sim.run_for_until(target - sim.time(), None, stop)
            .map_err(RunError::Simulation)?;
        if let Some(file) = checkpoint {
            let json = sim
                .checkpoint()
                .to_json()
                .map_err(|e| RunError::Checkpoint(e.to_string()))?;
            write_whole(file, &json)
                .map_err(|e| RunError::Checkpoint(format!("{}: {e}", file.display())))?;
        }
    }
    Ok(())
}

/// `granhydro.simulate`'s core: the spec (a path or a dict) with `overrides` merged and
/// `seed`, run to its end, as `(summary, results)` in JSON: the summary object of `granhydro
/// simulate --format json` and every measured quantity (`granhydro_sim::Results`).
#[pyfunction]
#[pyo3(signature = (spec, overrides, seed=None, checkpoint=None))]
pub fn _simulate(
    py: Python<'_>,
    spec: &Bound<'_, PyAny>,
    overrides: &Bound<'_, PyDict>,
    seed: Option<u64>,
    checkpoint: Option<PathBuf>,
) -> PyResult<(String, String)> {
    let mut keys = spec_keys(spec)?;
    merge(&mut keys, to_json(overrides.as_any(), "simulation")?);
    let mut spec: SimSpec =
        serde_json::from_value(keys).map_err(|e| input(format!("simulation: {e}")))?;
    if let Some(seed) = seed {
        spec.run.seed = Some(seed);
    }
    let mut sim = start(&spec, checkpoint.as_deref())?;
    let started = Instant::now();
    let outcome = interruptible(py, move |stop| {
        run_chunks(&mut sim, checkpoint.as_deref(), &|| stop.requested()).map(|()| sim)
    })?;
    let sim = outcome.map_err(|e| match e {
        RunError::Simulation(e) => {
            crate::errors::simulation_error(format!("simulation stopped: {e}"))
        }
        RunError::Checkpoint(e) => {
            crate::errors::simulation_error(format!("cannot save the checkpoint: {e}"))
        }
    })?;
    let results = sim
        .results()
        .map_err(|e| crate::errors::simulation_error(format!("no results: {e}")))?;
    let summary = results
        .summary_json(started.elapsed().as_secs_f64())
        .map_err(|e| internal(e.to_string()))?;
    let all = serde_json::to_string(&results).map_err(|e| internal(e.to_string()))?;
    Ok((summary.to_string(), all))
}

/// The text of a built-in simulation file as a dict of its keys (`granhydro.examples.
/// simulation`).
#[pyfunction]
pub fn _simulation_example(py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
    let text = granhydro_sim::examples::text(name).map_err(input)?;
    let value = toml::from_str::<toml::Value>(text)
        .map_err(|e| internal(e.to_string()))
        .and_then(|v| serde_json::to_value(v).map_err(|e| internal(e.to_string())))?;
    crate::convert::to_py(py, &value)
}

/// The names of the built-in simulation files.
#[pyfunction]
pub fn _simulation_examples() -> Vec<&'static str> {
    granhydro_sim::examples::names()
}

/// One run as `granhydro.combine` sends it: seed, summary, profiles, thermal temperatures.
#[derive(serde::Deserialize)]
struct RunJson {
    seed: u64,
    summary: Value,
    profiles: Option<granhydro_sim::Profiles>,
    thermal: Option<Vec<Option<granhydro_sim::ThermalBin>>>,
}

/// Runs of one bed combined (`granhydro_sim::ensemble::combine`, as the CLI's ensembles): the
/// JSON of `{"summary", "profiles", "thermal"}`.
#[pyfunction]
pub fn _combine(runs: Vec<String>) -> PyResult<String> {
    let runs: Vec<RunJson> = runs
        .iter()
        .map(|r| serde_json::from_str(r))
        .collect::<Result<_, _>>()
        .map_err(|e| input(format!("combine: not the runs of a simulation: {e}")))?;
    let parts: Vec<granhydro_sim::ensemble::Run<'_>> = runs
        .iter()
        .map(|r| granhydro_sim::ensemble::Run {
            seed: r.seed,
            summary: &r.summary,
            profiles: r.profiles.as_ref(),
            thermal: r.thermal.as_deref(),
        })
        .collect();
    let c = granhydro_sim::ensemble::combine(&parts).map_err(|e| input(format!("combine: {e}")))?;
    let out = serde_json::json!({
        "summary": c.summary,
        "profiles": c.profiles,
        "thermal": c.thermal,
    });
    Ok(out.to_string())
}
