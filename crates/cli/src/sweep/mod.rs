//! `granhydro ivp PROBLEM --sweep`: error against work and time over the Hairer–Wanner
//! tolerance sweep rtol = 10^(-2-m/4), m = 0..32, for every method of [`METHODS`] (ours and, in
//! builds with the `peer` feature, the external peers), timed interleaved, in one run.

mod ratio;

use crate::CliError;
use crate::closure_cmd::Format;
use crate::output::write_atomic;
use granhydro_ode::problems::{Problem, mescd, scd};
use granhydro_ode::{Bdf, Dopri5, Options, Radau5, Solver, ToleranceMapping, run_solver};
use granhydro_plot::work_precision_svg;
use granhydro_plot::{PlotSize, SweepSeries};
use std::path::Path;
use std::time::Instant;

/// The tolerances of one run. Every method gets the same rtol and the same atol for every
/// component.
#[derive(Clone, Copy, Debug)]
pub struct Tolerances {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance, the same for every component.
    pub atol: f64,
}

/// End state and work of one run, whatever the method.
pub struct Run {
    /// y(t_end).
    pub y: Vec<f64>,
    /// f evaluations, those for finite-difference Jacobians included.
    pub rhs_evals: usize,
    /// Jacobian evaluations.
    pub jacobian_evals: usize,
    /// LU decompositions of the iteration matrix.
    pub lu_decompositions: usize,
    /// Accepted steps.
    pub steps_accepted: usize,
    /// Rejected steps.
    pub steps_rejected: usize,
}

/// Whose a method is: the ratio of `ratio` sets our fastest against the fastest peer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Origin {
    /// A method of granhydro-ode.
    Ours,
    /// An external peer (cargo feature `peer`).
    Peer,
}

/// One method of the sweep.
pub struct Method {
    /// Name in the tables, the JSON and the plot's legend.
    pub name: &'static str,
    /// Ours or a peer's.
    pub origin: Origin,
    /// Solves a problem over its span.
    pub run: fn(Problem, Tolerances) -> Result<Run, String>,
}

/// Every method of the sweep, ours and the peers alike, in the order of the tables and the
/// legend: a further method is one line here. Ours run through [`ours`] (any [`Solver`]).
pub const METHODS: &[Method] = &[
    Method::ours("radau5", |p, t| {
        ours(p, &radau5(t, ToleranceMapping::Radau5))
    }),
    Method::ours("radau5-direct", |p, t| {
        ours(p, &radau5(t, ToleranceMapping::Direct))
    }),
    Method::ours("dopri5", |p, t| ours(p, &Dopri5::new(options(t)))),
    Method::ours("bdf", |p, t| ours(p, &Bdf::new(options(t)))),
    #[cfg(feature = "peer")]
    Method::peer("de-radau5", crate::peer::de_radau5),
    #[cfg(feature = "peer")]
    Method::peer("diffsol-bdf", crate::peer::diffsol_bdf),
    #[cfg(feature = "peer")]
    Method::peer("diffsol-esdirk34", crate::peer::diffsol_esdirk34),
    #[cfg(feature = "peer")]
    Method::peer("diffsol-bdf-sparse", crate::peer::diffsol_bdf_sparse),
];

impl Method {
    /// One of our methods.
    const fn ours(name: &'static str, run: fn(Problem, Tolerances) -> Result<Run, String>) -> Self {
        Method {
            name,
            origin: Origin::Ours,
            run,
        }
    }

    /// An external peer.
    #[cfg(feature = "peer")]
    const fn peer(name: &'static str, run: fn(Problem, Tolerances) -> Result<Run, String>) -> Self {
        Method {
            name,
            origin: Origin::Peer,
            run,
        }
    }
}

/// Our solvers' options for the sweep's tolerances.
fn options(t: Tolerances) -> Options {
    Options {
        max_steps: 1_000_000,
        ..Options::with_tolerances(t.rtol, t.atol)
    }
}

/// Our Radau IIA with a tolerance mapping.
fn radau5(t: Tolerances, tolerance_mapping: ToleranceMapping) -> Radau5 {
    Radau5 {
        tolerance_mapping,
        ..Radau5::new(options(t))
    }
}

/// One of our methods on a problem: its end state and work.
fn ours<M: Solver>(problem: Problem, solver: &M) -> Result<Run, String> {
    let r = run_solver(problem, solver, None, None).map_err(|e| e.to_string())?;
    Ok(Run {
        y: r.y,
        rhs_evals: r.stats.rhs_evals + r.stats.rhs_evals_jacobian,
        jacobian_evals: r.stats.jacobian_evals,
        lu_decompositions: r.stats.lu_decompositions,
        steps_accepted: r.stats.steps_accepted,
        steps_rejected: r.stats.steps_rejected,
    })
}

/// One method at one tolerance.
pub struct Row {
    method: &'static Method,
    tol: Tolerances,
    result: Result<Work, String>,
}

/// A successful run's scores, work and time.
struct Work {
    /// Significant correct digits (largest relative error).
    scd: f64,
    /// Mixed-error significant digits (errors scaled by atol/rtol + |y_ref|).
    mescd: f64,
    run: Run,
    /// Median wall time over the rounds.
    median_seconds: f64,
}

/// The median of `times` (the upper one of the middle two for an even count).
fn median(mut times: Vec<f64>) -> f64 {
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// Every method at one tolerance: one run each for the scores and the work, then `rounds`
/// rounds that time each successful method once in turn, so that a change of the machine's load
/// falls on every method alike; each method's time is its median over the rounds.
fn runs_at(problem: Problem, tol: Tolerances, rounds: usize) -> Vec<Row> {
    let reference = problem.reference();
    let first: Vec<_> = METHODS.iter().map(|m| (m.run)(problem, tol)).collect();
    let mut times = vec![Vec::with_capacity(rounds); METHODS.len()];
    for _ in 0..rounds {
        for (k, m) in METHODS.iter().enumerate() {
            if first[k].is_ok() {
                let t = Instant::now();
                let _ = std::hint::black_box((m.run)(problem, std::hint::black_box(tol)));
                times[k].push(t.elapsed().as_secs_f64());
            }
        }
    }
    METHODS
        .iter()
        .zip(first)
        .zip(times)
        .map(|((method, first), times)| Row {
            method,
            tol,
            result: first.map(|run| Work {
                scd: scd(&run.y, &reference),
                mescd: mescd(&run.y, &reference, tol.rtol, tol.atol),
                run,
                median_seconds: median(times),
            }),
        })
        .collect()
}

/// Each method's runs for the plot: (median time, error) of the successful ones.
fn series(rows: &[Row]) -> Vec<SweepSeries> {
    METHODS
        .iter()
        .map(|method| {
            let runs = rows.iter().filter(|r| r.method.name == method.name);
            SweepSeries {
                method: method.name,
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

/// Runs the sweep, `rounds` timing rounds per tolerance, and prints one row per method and
/// tolerance (and, as text, the time ratio of ours to the peers at equal accuracy).
pub fn run(
    problem: Problem,
    rounds: usize,
    plot_path: Option<&Path>,
    plot_size: Option<PlotSize>,
    format: Format,
) -> Result<(), CliError> {
    let mut rows = Vec::new();
    for m in 0..=32 {
        let rtol = 10f64.powf(-2.0 - m as f64 / 4.0);
        let tol = Tolerances {
            rtol,
            atol: problem.customary_atol(rtol),
        };
        rows.extend(runs_at(problem, tol, rounds));
    }
    if let Some(path) = plot_path {
        let svg = work_precision_svg(
            problem.name(),
            "error 10^(−mescd)",
            &series(&rows),
            plot_size,
        )?;
        write_atomic(path, svg.as_bytes())?;
    }
    match format {
        Format::Json => out!("{}", rows_json(&rows)),
        Format::Text => {
            print_text(problem, rounds, &rows)?;
            ratio::print(&rows)?;
        }
    }
    Ok(())
}

/// The rows as one JSON array: each run's scores and work, or its error.
fn rows_json(rows: &[Row]) -> serde_json::Value {
    let items: Vec<_> = rows
        .iter()
        .map(|r| {
            let (method, rtol, atol) = (r.method.name, r.tol.rtol, r.tol.atol);
            match &r.result {
                Ok(w) => serde_json::json!({
                    "method": method, "rtol": rtol, "atol": atol, "scd": w.scd,
                    "mescd": w.mescd,
                    "rhs_evals": w.run.rhs_evals, "jacobian_evals": w.run.jacobian_evals,
                    "lu_decompositions": w.run.lu_decompositions,
                    "steps_accepted": w.run.steps_accepted,
                    "steps_rejected": w.run.steps_rejected,
                    "median_seconds": w.median_seconds,
                }),
                Err(e) => serde_json::json!({
                    "method": method, "rtol": rtol, "atol": atol, "error": e,
                }),
            }
        })
        .collect();
    serde_json::Value::Array(items)
}

/// The text table: one row per method and tolerance, and what the scores mean.
fn print_text(problem: Problem, rounds: usize, rows: &[Row]) -> Result<(), CliError> {
    out!(
        "{}: rtol = 10^(-2-m/4), m = 0..32, customary atol; f-evals include those for \
         Jacobians; median of {rounds} interleaved timing rounds",
        problem.name()
    );
    // the method column as wide as the longest name of the table
    let width = METHODS
        .iter()
        .fold("method".len(), |w, m| w.max(m.name.len()));
    out!(
        "{:<width$} {:>9} {:>7} {:>7} {:>8} {:>6} {:>6} {:>7} {:>5} {:>11}",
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
                "{:<width$} {:>9.2e} {:>7.2} {:>7.2} {:>8} {:>6} {:>6} {:>7} {:>5} {:>11.4}",
                r.method.name,
                r.tol.rtol,
                w.mescd,
                w.scd,
                w.run.rhs_evals,
                w.run.jacobian_evals,
                w.run.lu_decompositions,
                w.run.steps_accepted,
                w.run.steps_rejected,
                w.median_seconds * 1e3
            ),
            Err(e) => {
                // the message without the state vector it ends with
                let short = e.split("; y = ").next().unwrap_or(e);
                out!(
                    "{:<width$} {:>9.2e} failed: {short}",
                    r.method.name,
                    r.tol.rtol
                )
            }
        }
    }
    for line in crate::ivp_cmd::DIGITS_LEGEND {
        out!("{line}");
    }
    Ok(())
}
