//! Running a reference problem by name with a chosen method: the engine of `granhydro ivp`, the
//! benchmarks and the test-set tests.

use crate::problems::{self, E5, Hires, Orego, Pollu, Problem, Rober, Vdpol};
use crate::{Dopri5, IntegrationError, OdeSystem, Options, Radau5, Stats};
use nalgebra::{DefaultAllocator, Dim, OVector, SVector, allocator::Allocator};
use serde::Serialize;

/// Integration methods behind one interface.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    /// Radau IIA order 5 (implicit, L-stable): ours.
    Radau5,
    /// Dormand–Prince 5(4) (explicit), from `ode_solvers`.
    Dopri5,
}

impl Method {
    /// All methods.
    pub const ALL: [Method; 2] = [Method::Radau5, Method::Dopri5];
    /// Name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::Radau5 => "radau5",
            Method::Dopri5 => "dopri5",
        }
    }
    /// Parses a name; the error lists the valid ones.
    pub fn from_name(name: &str) -> Result<Method, String> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| format!("unknown method `{name}`; valid: radau5, dopri5"))
    }
}

/// End state and work of one run.
#[derive(Clone, Debug, Serialize)]
pub struct RunResult {
    /// End time.
    pub t_end: f64,
    /// End state.
    pub y: Vec<f64>,
    /// Work counters.
    pub stats: Stats,
    /// scd against the reference.
    pub scd: f64,
    /// mescd against the reference with the run's atol/rtol.
    pub mescd: f64,
}

/// A configured solver to run a problem with.
#[derive(Clone, Copy, Debug)]
pub enum Configured<'a> {
    /// Radau IIA with its controls.
    Radau5(&'a Radau5),
    /// Dormand–Prince.
    Dopri5(&'a Dopri5),
}

fn run_system<D: Dim, S: OdeSystem<D>>(
    system: &S,
    method: Configured<'_>,
    (t0, t_end): (f64, f64),
    y0: OVector<f64, D>,
) -> Result<(Vec<f64>, Stats), IntegrationError>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    let sol = match method {
        Configured::Radau5(s) => s.solve(system, t0, y0, t_end)?,
        Configured::Dopri5(s) => s.solve(system, t0, y0, t_end)?,
    };
    Ok((sol.y_end.as_slice().to_vec(), sol.stats))
}

/// Solves a reference problem over its span (or to `t_end`) with a method and options; scores
/// are computed against the published reference when the span is the problem's own.
pub fn run_problem(
    problem: Problem,
    method: Method,
    options: &Options,
    y0: Option<&[f64]>,
    t_end: Option<f64>,
) -> Result<RunResult, IntegrationError> {
    match method {
        Method::Radau5 => run_configured(
            problem,
            Configured::Radau5(&Radau5::new(options.clone())),
            y0,
            t_end,
        ),
        Method::Dopri5 => run_configured(
            problem,
            Configured::Dopri5(&Dopri5::new(options.clone())),
            y0,
            t_end,
        ),
    }
}

/// Runs a problem with a configured solver; the scores use the solver's own tolerances.
pub fn run_configured(
    problem: Problem,
    method: Configured<'_>,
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
                method,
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
    let options = match method {
        Configured::Radau5(s) => &s.options,
        Configured::Dopri5(s) => &s.options,
    };
    let rtol = options.rtol.get(0);
    let atol = options.atol.get(0);
    Ok(RunResult {
        t_end,
        scd: problems::scd(&y, &reference),
        mescd: problems::mescd(&y, &reference, rtol, atol),
        y,
        stats,
    })
}
