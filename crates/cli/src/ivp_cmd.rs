//! `granhydro ivp PROBLEM`: one reference stiff problem, solved and scored against its
//! published reference solution, with the work counts.

use crate::CliError;
use crate::closure_cmd::Format;
use clap::Args;
use granhydro_ode::problems::Problem;
use granhydro_ode::{
    AnySolver, IntegrationError, Method, Options, Radau5, RunResult, ToleranceMapping, UnknownName,
    run_solver,
};

/// What the two scores mean, one line each, for the text outputs of `ivp` and `ivp --sweep`.
pub const DIGITS_LEGEND: [&str; 2] = [
    "scd:   significant correct digits, -log10 of the largest relative error |y - y_ref|/|y_ref|",
    "mescd: mixed-error significant digits, -log10 of the largest |y - y_ref|/(atol/rtol + \
     |y_ref|): components below atol/rtol count by their absolute error (Bari test set)",
];

/// The most timing rounds `ivp --sweep --rounds` may ask for (33 tolerances × every method
/// each round: 1000 rounds of a slow problem already take hours).
const MAX_ROUNDS: usize = 1000;

/// Arguments of `granhydro ivp`. The scores: scd (significant correct digits) = -log10 of the
/// largest relative error at the end point; mescd (mixed-error significant digits) = -log10
/// of the largest |y - y_ref|/(atol/rtol + |y_ref|).
#[derive(Args, Debug)]
pub struct IvpArgs {
    /// Problem: rober, vdpol, hires, orego, e5, pollu (any case).
    pub problem: String,
    /// Method: radau5 (implicit Radau IIA, default), bdf (implicit variable-order BDF/NDF, the
    /// faster on POLLU) or dopri5 (explicit), any case.
    #[arg(long, default_value = "radau5")]
    pub method: String,
    /// Relative tolerance (not with --sweep).
    #[arg(long, allow_negative_numbers = true, required_unless_present = "sweep")]
    pub rtol: Option<f64>,
    /// Absolute tolerance (default: the test set's customary value for the problem).
    #[arg(long, allow_negative_numbers = true)]
    pub atol: Option<f64>,
    /// How rtol maps to the local error tolerance of radau5: `direct` (rtol itself, the
    /// default: about -log10(rtol) - 1 correct digits) or `radau5` (RADAU5's 0.1 rtol^(2/3),
    /// looser below rtol 1e-3; its work counts compare with Hairer's code).
    #[arg(long, default_value = "direct")]
    pub tolerance_mapping: String,
    /// Initial step size.
    #[arg(long, allow_negative_numbers = true)]
    pub initial_step: Option<f64>,
    /// Output format: text, or JSON with `scd` (significant correct digits, -log10 of the
    /// largest relative error) and `mescd` (mixed-error significant digits, -log10 of the
    /// largest |y - y_ref|/(atol/rtol + |y_ref|)).
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
    /// Run the Hairer–Wanner sweep rtol = 10^(-2-m/4), m = 0..32 (customary atol), for every
    /// method and, in builds with the `peer` feature, the external peers
    /// (`differential-equations` Radau5, diffsol BDF and ESDIRK34, diffsol BDF on its sparse
    /// LU): mescd and scd, counts and
    /// median wall time per method and tolerance, and our time against the peers' at equal
    /// accuracy.
    #[arg(long, conflicts_with_all = ["rtol", "atol", "initial_step", "method", "tolerance_mapping"])]
    pub sweep: bool,
    /// With --sweep: timing rounds per tolerance, each timing every method once in turn; the
    /// time of a run is its median over the rounds (1 to 1000).
    #[arg(long, default_value_t = 11, requires = "sweep")]
    pub rounds: usize,
    /// With --sweep: draw the error 10^(-mescd) against median time, log-log, to an SVG file.
    #[arg(long, value_name = "wp.svg", requires = "sweep")]
    pub plot: Option<std::path::PathBuf>,
    /// Size of the plot in pixels (default 900 wide).
    #[arg(long, value_name = "WxH", requires = "plot")]
    pub plot_size: Option<granhydro_plot::PlotSize>,
}

pub fn run(args: IvpArgs) -> Result<(), CliError> {
    crate::output::check_outputs(&[("--plot", args.plot.as_deref())], &[])?;
    let unknown = |e: UnknownName| CliError::Input(e.to_string());
    let problem: Problem = args.problem.parse().map_err(unknown)?;
    if args.sweep {
        if !(1..=MAX_ROUNDS).contains(&args.rounds) {
            return Err(CliError::Input(format!(
                "--rounds {}: give between 1 and {MAX_ROUNDS} timing rounds",
                args.rounds
            )));
        }
        return crate::sweep::run(
            problem,
            args.rounds,
            args.plot.as_deref(),
            args.plot_size,
            args.format,
        );
    }
    let method: Method = args.method.parse().map_err(unknown)?;
    let rtol = args
        .rtol
        .ok_or_else(|| CliError::Input("--rtol is required without --sweep".into()))?;
    let atol = args.atol.unwrap_or_else(|| problem.customary_atol(rtol));
    let mut options = Options::with_tolerances(rtol, atol);
    options.initial_step = args.initial_step;
    options
        .validate(problem.y0().len())
        .map_err(|e| CliError::Input(e.to_string()))?;
    let started = std::time::Instant::now();
    let mapping = match args.tolerance_mapping.to_ascii_lowercase().as_str() {
        "radau5" => ToleranceMapping::Radau5,
        "direct" => ToleranceMapping::Direct,
        _ => {
            let other = &args.tolerance_mapping;
            return Err(CliError::Input(format!(
                "unknown tolerance mapping `{other}`; valid: radau5, direct"
            )));
        }
    };
    let solver = match method {
        Method::Radau5 => AnySolver::Radau5(Radau5 {
            tolerance_mapping: mapping,
            ..Radau5::new(options)
        }),
        other => other.solver(options),
    };
    let r: RunResult = run_solver(problem, &solver, None, None).map_err(|e| match e {
        IntegrationError::InvalidInput(m) => CliError::Input(m),
        other => CliError::Numerical(format!(
            "{} with {}: {other}",
            problem.name(),
            method.name()
        )),
    })?;
    let seconds = started.elapsed().as_secs_f64();
    print_run(problem, method, (rtol, atol), &r, seconds, args.format)
}

/// Prints one solve: its end state against the reference, mescd and the work counts.
fn print_run(
    problem: Problem,
    method: Method,
    (rtol, atol): (f64, f64),
    r: &RunResult,
    seconds: f64,
    format: Format,
) -> Result<(), CliError> {
    match format {
        Format::Json => {
            let obj = serde_json::json!({
                "problem": problem.name(),
                "method": method.name(),
                "t_end": r.t_end,
                "y": r.y,
                "scd": r.scd,
                "mescd": r.mescd,
                "stats": {
                    "rhs_evals": r.stats.rhs_evals,
                    "jacobian_evals": r.stats.jacobian_evals,
                    "lu_decompositions": r.stats.lu_decompositions,
                    "steps_accepted": r.stats.steps_accepted,
                    "steps_rejected": r.stats.steps_rejected,
                },
            });
            out!("{obj}");
        }
        Format::Text => {
            out!(
                "{} with {} at rtol {:e}, atol {:e}: t_end = {:e}",
                problem.name(),
                method.name(),
                rtol,
                atol,
                r.t_end
            );
            for (i, (y, yr)) in r.y.iter().zip(problem.reference()).enumerate() {
                out!("  y{:<2} = {:>24.16e}   reference {:>24.16e}", i + 1, y, yr);
            }
            out!("  mescd {:.2}, scd {:.2}", r.mescd, r.scd);
            let s = r.stats;
            out!(
                "  f-evals {}, Jacobians {}, LU {}, steps {} accepted / {} rejected, Newton failures {}, {:.3} ms",
                s.rhs_evals,
                s.jacobian_evals,
                s.lu_decompositions,
                s.steps_accepted,
                s.steps_rejected,
                s.newton_failures,
                seconds * 1e3
            );
            for line in DIGITS_LEGEND {
                out!("  {line}");
            }
        }
    }
    Ok(())
}
