//! `granhydro ivp PROBLEM --sweep`: error against work and time over the Hairer–Wanner
//! tolerance sweep rtol = 10^(-2-m/4), m = 0..32, for our Radau IIA (RADAU5's tolerance mapping
//! and the direct one), Dormand–Prince
//! (ode_solvers) and, in builds with the `peer` feature, the external peer (Radau5 of
//! `differential-equations`), in one run.

use crate::CliError;
use crate::closure_cmd::Format;
use crate::figure::{PlotSize, SweepSeries};
use crate::output::write_atomic;
use crate::plot::work_precision_svg;
use granhydro_ode::problems::Problem;
#[cfg(feature = "peer")]
use granhydro_ode::problems::{mescd, scd};
use granhydro_ode::{Dopri5, Options, Radau5, Solver, ToleranceMapping, run_solver};
use std::path::Path;
use std::time::Instant;

/// One method at one tolerance.
struct Row {
    method: &'static str,
    rtol: f64,
    atol: f64,
    result: Result<Work, String>,
}

struct Work {
    /// Significant correct digits (largest relative error).
    scd: f64,
    /// Mixed-error significant digits (errors scaled by atol/rtol + |y_ref|).
    mescd: f64,
    rhs_evals: usize,
    jacobian_evals: usize,
    lu_decompositions: usize,
    steps_accepted: usize,
    steps_rejected: usize,
    median_seconds: f64,
}

/// Every method of the sweep; the peer only in builds with the `peer` feature.
#[cfg(feature = "peer")]
const METHODS: [&str; 4] = ["radau5", "radau5-direct", "dopri5", "peer-radau5"];
#[cfg(not(feature = "peer"))]
const METHODS: [&str; 3] = ["radau5", "radau5-direct", "dopri5"];

/// Median wall time of `f`: repeated until 20 ms have passed (at least 3, at most 25 runs).
fn median_time(mut f: impl FnMut()) -> f64 {
    let mut times = Vec::new();
    let start = Instant::now();
    while times.len() < 3 || (times.len() < 25 && start.elapsed().as_secs_f64() < 0.02) {
        let t = Instant::now();
        f();
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn one(problem: Problem, method: &'static str, rtol: f64, atol: f64) -> Result<Work, String> {
    #[cfg(feature = "peer")]
    if method == "peer-radau5" {
        return peer(problem, rtol, atol);
    }
    let o = Options {
        max_steps: 1_000_000,
        ..Options::with_tolerances(rtol, atol)
    };
    match method {
        "dopri5" => ours(problem, &Dopri5::new(o)),
        _ => {
            let radau = Radau5 {
                tolerance_mapping: if method == "radau5-direct" {
                    ToleranceMapping::Direct
                } else {
                    ToleranceMapping::Radau5
                },
                ..Radau5::new(o)
            };
            ours(problem, &radau)
        }
    }
}

/// One of our methods: its work and median time.
fn ours<M: Solver>(problem: Problem, solver: &M) -> Result<Work, String> {
    let r = run_solver(problem, solver, None, None).map_err(|e| e.to_string())?;
    let t = median_time(|| {
        let _ = std::hint::black_box(run_solver(problem, solver, None, None));
    });
    Ok(Work {
        scd: r.scd,
        mescd: r.mescd,
        rhs_evals: r.stats.rhs_evals + r.stats.rhs_evals_jacobian,
        jacobian_evals: r.stats.jacobian_evals,
        lu_decompositions: r.stats.lu_decompositions,
        steps_accepted: r.stats.steps_accepted,
        steps_rejected: r.stats.steps_rejected,
        median_seconds: t,
    })
}

/// The benchmark peer: its work and median time.
#[cfg(feature = "peer")]
fn peer(problem: Problem, rtol: f64, atol: f64) -> Result<Work, String> {
    use crate::peer::run_peer;
    let reference = problem.reference();
    let r = run_peer(problem, rtol, atol)?;
    let t = median_time(|| {
        let _ = std::hint::black_box(run_peer(problem, rtol, atol));
    });
    Ok(Work {
        scd: scd(&r.y, &reference),
        mescd: mescd(&r.y, &reference, rtol, atol),
        rhs_evals: r.rhs_evals,
        jacobian_evals: r.jacobian_evals,
        lu_decompositions: r.lu_decompositions,
        steps_accepted: r.steps_accepted,
        steps_rejected: r.steps_rejected,
        median_seconds: t,
    })
}

/// Each method's runs for the plot: (median time, error) of the successful ones.
fn series(rows: &[Row]) -> Vec<SweepSeries> {
    METHODS
        .iter()
        .map(|&method| {
            let runs = rows.iter().filter(|r| r.method == method);
            SweepSeries {
                method,
                points: runs
                    .clone()
                    .filter_map(|r| r.result.as_ref().ok())
                    .filter(|w| w.mescd.is_finite())
                    .map(|w| (w.median_seconds, 10f64.powf(-w.mescd)))
                    .collect(),
                runs: runs.count(),
            }
        })
        .collect()
}

/// Runs the sweep and prints one row per method and tolerance.
pub fn run(
    problem: Problem,
    plot_path: Option<&Path>,
    plot_size: Option<PlotSize>,
    format: Format,
) -> Result<(), CliError> {
    let mut rows = Vec::new();
    for m in 0..=32 {
        let rtol = 10f64.powf(-2.0 - m as f64 / 4.0);
        let atol = problem.customary_atol(rtol);
        for method in METHODS {
            rows.push(Row {
                method,
                rtol,
                atol,
                result: one(problem, method, rtol, atol),
            });
        }
    }
    if let Some(path) = plot_path {
        let svg = work_precision_svg(problem.name(), &series(&rows), plot_size)?;
        write_atomic(path, svg.as_bytes())?;
    }
    match format {
        Format::Json => out!("{}", rows_json(&rows)),
        Format::Text => print_text(problem, &rows)?,
    }
    Ok(())
}

/// The rows as one JSON array: each run's scores and work, or its error.
fn rows_json(rows: &[Row]) -> serde_json::Value {
    let items: Vec<_> = rows
        .iter()
        .map(|r| match &r.result {
            Ok(w) => serde_json::json!({
                "method": r.method, "rtol": r.rtol, "atol": r.atol, "scd": w.scd,
                "mescd": w.mescd,
                "rhs_evals": w.rhs_evals, "jacobian_evals": w.jacobian_evals,
                "lu_decompositions": w.lu_decompositions,
                "steps_accepted": w.steps_accepted, "steps_rejected": w.steps_rejected,
                "median_seconds": w.median_seconds,
            }),
            Err(e) => serde_json::json!({
                "method": r.method, "rtol": r.rtol, "atol": r.atol, "error": e,
            }),
        })
        .collect();
    serde_json::Value::Array(items)
}

/// The text table: one row per method and tolerance, and what the scores mean.
fn print_text(problem: Problem, rows: &[Row]) -> Result<(), CliError> {
    out!(
        "{}: rtol = 10^(-2-m/4), m = 0..32, customary atol; f-evals include those for \
         Jacobians",
        problem.name()
    );
    out!(
        "{:<13} {:>9} {:>7} {:>7} {:>8} {:>6} {:>6} {:>7} {:>5} {:>11}",
        "method",
        "rtol",
        "mescd",
        "scd",
        "f-evals",
        "jac",
        "LU",
        "steps",
        "rej",
        "median ms"
    );
    for r in rows {
        match &r.result {
            Ok(w) => out!(
                "{:<13} {:>9.2e} {:>7.2} {:>7.2} {:>8} {:>6} {:>6} {:>7} {:>5} {:>11.4}",
                r.method,
                r.rtol,
                w.mescd,
                w.scd,
                w.rhs_evals,
                w.jacobian_evals,
                w.lu_decompositions,
                w.steps_accepted,
                w.steps_rejected,
                w.median_seconds * 1e3
            ),
            Err(e) => {
                // the message without the state vector it ends with
                let short = e.split("; y = ").next().unwrap_or(e);
                out!("{:<13} {:>9.2e} failed: {short}", r.method, r.rtol)
            }
        }
    }
    for line in crate::ivp_cmd::DIGITS_LEGEND {
        out!("{line}");
    }
    Ok(())
}
