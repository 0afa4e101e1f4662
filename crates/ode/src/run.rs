//! Running a reference problem of the test set with any solver: the engine of `granhydro ivp`,
//! the benchmarks and the test-set tests.

use crate::problems::{self, E5, Hires, Orego, Pollu, Problem, Rober, Vdpol};
use crate::{IntegrationError, Method, OdeSystem, Options, Solver, Stats};
use nalgebra::{DefaultAllocator, Dim, OVector, SVector, allocator::Allocator};
use serde::Serialize;

/// End state, work and accuracy of one run.
#[derive(Clone, Debug, Serialize)]
#[non_exhaustive]
pub struct RunResult {
    /// End time.
    pub t_end: f64,
    /// End state.
    pub y: Vec<f64>,
    /// Work counters.
    pub stats: Stats,
    /// scd against the reference: correct significant digits, -log10 of the largest relative
    /// error over the components.
    pub scd: f64,
    /// mescd against the reference with the run's atol/rtol: -log10 of the largest error scaled
    /// by atol/rtol + |y_ref| (Bari test set).
    pub mescd: f64,
}

fn run_system<D: Dim, Sys: OdeSystem<D>, M: Solver>(
    system: &Sys,
    solver: &M,
    (t0, t_end): (f64, f64),
    y0: OVector<f64, D>,
) -> Result<(Vec<f64>, Stats), IntegrationError>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    let sol = solver.solve(system, t0, y0, t_end)?;
    Ok((sol.y_end.as_slice().to_vec(), sol.stats))
}

/// Solves a reference problem over its span (or to `t_end`) with a method and options.
pub fn run_problem(
    problem: Problem,
    method: Method,
    options: &Options,
    y0: Option<&[f64]>,
    t_end: Option<f64>,
) -> Result<RunResult, IntegrationError> {
    run_solver(problem, &method.solver(options.clone()), y0, t_end)
}

/// Runs a problem with a configured solver; the scores use the solver's own tolerances and are
/// computed against the published reference (meaningful when the span is the problem's own).
pub fn run_solver<M: Solver>(
    problem: Problem,
    solver: &M,
    y0: Option<&[f64]>,
    t_end: Option<f64>,
) -> Result<RunResult, IntegrationError> {
    let default_y0 = problem.y0();
    let y0 = y0.unwrap_or(&default_y0);
    let t_end = t_end.unwrap_or(problem.span().1);
    if y0.len() != default_y0.len() {
        return Err(IntegrationError::InvalidInput(format!(
            "{} has {} components, y0 has {}",
            problem.name(),
            default_y0.len(),
            y0.len()
        )));
    }
    let span = (problem.span().0, t_end);
    // each problem has its own fixed dimension N
    macro_rules! solve {
        ($system:expr, $n:literal) => {
            run_system(
                &$system,
                solver,
                span,
                SVector::<f64, $n>::from_column_slice(y0),
            )?
        };
    }
    let (y, stats) = match problem {
        Problem::Rober => solve!(Rober, 3),
        Problem::Vdpol => solve!(Vdpol::default(), 2),
        Problem::Hires => solve!(Hires, 8),
        Problem::Orego => solve!(Orego, 3),
        Problem::E5 => solve!(E5, 4),
        Problem::Pollu => solve!(Pollu, 20),
    };
    let reference = problem.reference();
    let rtol = solver.options().rtol.get(0);
    let atol = solver.options().atol.get(0);
    Ok(RunResult {
        t_end,
        scd: problems::scd(&y, &reference),
        mescd: problems::mescd(&y, &reference, rtol, atol),
        y,
        stats,
    })
}
