//! `granhydro work-precision`: error against run time of the profile solver for one bed, every
//! integration method at tolerances 1e-4 … 1e-12 against a Radau IIA solve at 1e-13
//! (`granhydro_integrator::work`).

use crate::CliError;
use crate::closure_cmd::Format;
use crate::output::{check_outputs, write_atomic};
use crate::scene_args::{SceneArgs, profile_error};
use clap::Args;
use granhydro_integrator::Method;
use granhydro_integrator::work::{WorkPlan, WorkPoint, table, work_precision};
use granhydro_plot::work_precision_svg;
use granhydro_plot::{PlotSize, SweepSeries};
use serde_json::json;
use std::path::PathBuf;

/// The largest --budget: a report of 27 points then takes up to half an hour.
const MAX_BUDGET: f64 = 60.0;

/// Arguments of `granhydro work-precision`.
#[derive(Args, Debug)]
pub struct WorkArgs {
    #[command(flatten)]
    pub bed: SceneArgs,
    /// Draw the error against the median time, log-log, one marker per method, to an SVG file.
    #[arg(long, value_name = "wp.svg")]
    pub plot: Option<PathBuf>,
    /// Size of the plot in pixels (default 900 wide).
    #[arg(long, value_name = "WxH", requires = "plot")]
    pub plot_size: Option<PlotSize>,
    /// Seconds of repeated solves behind each median time, in (0, 60].
    #[arg(long, default_value_t = 0.3, allow_negative_numbers = true)]
    pub budget: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Runs `granhydro work-precision`.
pub fn run(args: WorkArgs) -> Result<(), CliError> {
    check_outputs(&[("--plot", args.plot.as_deref())], &args.bed.inputs())?;
    if !(args.budget > 0.0 && args.budget <= MAX_BUDGET) {
        return Err(CliError::Input(format!(
            "--budget {}: give the seconds per point, > 0 and at most {MAX_BUDGET}",
            args.budget
        )));
    }
    let scene = args.bed.resolve_one_temperature("work")?;
    let plan = WorkPlan {
        budget: args.budget,
        ..WorkPlan::default()
    };
    let points = work_precision(&scene.bed, scene.closure.as_ref(), &scene.options, &plan)
        .map_err(profile_error)?;
    let heading = scene.title();
    if let Some(path) = &args.plot {
        let short = format!(
            "{} ({}, ε = {}): profile",
            scene.label(),
            scene.closure.name(),
            scene.closure.restitution()
        );
        let svg = work_precision_svg(
            &short,
            "largest relative error of n*, T*",
            &series(&plan.methods, &points),
            args.plot_size,
        )?;
        write_atomic(path, svg.as_bytes())?;
    }
    match args.format {
        Format::Json => out!("{}", json_report(&heading, &plan, &points)),
        Format::Text => out!("{}", text_report(&heading, &plan, &points).trim_end()),
    }
    Ok(())
}

/// One series per method: (median seconds, error) of its successful solves.
fn series(methods: &[Method], points: &[WorkPoint]) -> Vec<SweepSeries> {
    methods
        .iter()
        .map(|&m| {
            let mine: Vec<&WorkPoint> = points.iter().filter(|p| p.method == m).collect();
            SweepSeries {
                method: m.name(),
                points: mine
                    .iter()
                    .filter_map(|p| p.outcome.as_ref().ok())
                    .map(|w| (w.seconds, w.error))
                    .collect(),
                runs: mine.len(),
            }
        })
        .collect()
}

fn text_report(heading: &str, plan: &WorkPlan, points: &[WorkPoint]) -> String {
    let out = format!(
        "{heading}\nerror: largest relative deviation of n* and T* at 201 heights up to the \
         99.9 % height from radau5 at tolerance {:.0e}; time: median of repeated solves\n",
        plan.reference_tolerance
    );
    out + &crate::error::printable(&table(points))
}

fn json_report(heading: &str, plan: &WorkPlan, points: &[WorkPoint]) -> serde_json::Value {
    let rows: Vec<serde_json::Value> = points
        .iter()
        .map(|p| match &p.outcome {
            Ok(m) => json!({
                "method": p.method.name(),
                "tolerance": p.tolerance,
                "error": m.error,
                "seconds": m.seconds,
                "shots": m.shots,
                "rhs_evals": m.rhs_evals,
                "jacobian_evals": m.jacobians,
                "lu_decompositions": m.lu_decompositions,
            }),
            Err(e) => json!({
                "method": p.method.name(),
                "tolerance": p.tolerance,
                "error": null,
                "failure": e.to_string(),
            }),
        })
        .collect();
    json!({
        "bed": heading,
        "reference_tolerance": plan.reference_tolerance,
        "points": rows,
    })
}
