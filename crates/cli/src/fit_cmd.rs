//! `granhydro fit STUDY.toml`: the joint profile fit, for one closure or several side by side.

use crate::CliError;
use crate::closure_cmd::Format;
use crate::output::{check_outputs, write_atomic};
use clap::Args;
use granhydro_closures::closure_like;
use granhydro_fit::study::{
    FitProgress, Study, StudyFit, StudyFitError, check_interval_width, fit_study,
};
use granhydro_lsq::profile::Limit;
use granhydro_plot::PlotSize;
use granhydro_plot::fit_svg;
use granhydro_text::decimals;
use serde_json::json;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `granhydro fit`.
#[derive(Args, Debug)]
pub struct FitArgs {
    /// Study file (TOML): closure, shared parameters to fit, `[[dataset]]` entries.
    #[arg(value_name = "STUDY.toml")]
    pub study: PathBuf,
    /// Comma-separated closures to fit (default: the study's). Several give the theory
    /// comparison: a table of χ², AIC, BIC, ε and q0 per closure; a closure that cannot be
    /// fitted is reported with its reason (text, and an entry with `error` and `kind` in the
    /// JSON array), and the run fails only when none is fitted.
    #[arg(long, value_delimiter = ',')]
    pub closures: Option<Vec<String>>,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
    /// Draw the data with each fitted model and the residuals to an SVG file; flagged fits
    /// (with warnings) are dashed and do not set the y-ranges.
    #[arg(long, value_name = "fit.svg")]
    pub plot: Option<PathBuf>,
    /// Also give every fitted parameter its profile-likelihood interval of SIGMAS standard
    /// deviations (1 when the flag stands alone): honest where χ² is not quadratic over the
    /// uncertainty, at about ten constrained fits per parameter. Overrides the study file's
    /// `profile_intervals`.
    #[arg(long, value_name = "SIGMAS", num_args = 0..=1, default_missing_value = "1")]
    pub profile_intervals: Option<f64>,
    /// Size of the plot in pixels (default 1100 wide, 330 high per data set).
    #[arg(long, value_name = "WxH", requires = "plot")]
    pub plot_size: Option<PlotSize>,
}

fn fit_json(study: &Study, f: &StudyFit, seconds: f64) -> serde_json::Value {
    let r = &f.result;
    json!({
        "closure": f.closure,
        "temperature_model": study.temperature_model.name(),
        "weighted": f.weighted,
        "parameters": r.parameters.iter().map(|p| json!({
            "name": p.name, "value": p.value, "stderr": p.stderr, "fixed": p.fixed,
            "at_bound": p.at_bound, "interval": p.interval,
        })).collect::<Vec<_>>(),
        "chi2": r.chi2,
        "reduced_chi2": r.reduced_chi2,
        "dof": r.dof,
        "aic": r.aic,
        "bic": r.bic,
        "p_value": r.p_value,
        "converged": r.converged,
        "termination": r.termination,
        "warnings": f.warnings,
        "stats": {
            "residual_evals": r.stats.residual_evals,
            "jacobian_evals": r.stats.jacobian_evals,
            "iterations": r.stats.iterations,
            "restarts": r.stats.restarts,
            "profiles_solved": f.profiles_solved,
            "seconds": seconds,
        },
    })
}

/// Runs `granhydro fit`.
pub fn run(args: FitArgs) -> Result<(), CliError> {
    let data = granhydro_fit::study::data_files(&args.study).unwrap_or_default();
    let mut inputs: Vec<&std::path::Path> = vec![&args.study];
    inputs.extend(data.iter().map(PathBuf::as_path));
    check_outputs(&[("--plot", args.plot.as_deref())], &inputs)?;
    let mut study = Study::load(&args.study).map_err(|e| CliError::Input(e.to_string()))?;
    if let Some(s) = args.profile_intervals {
        check_interval_width(s)
            .map_err(|why| CliError::Input(format!("--profile-intervals {s}: {why}")))?;
        study.profile_intervals = Some(s);
    }
    let names: Vec<Option<String>> = match &args.closures {
        None => vec![None],
        Some(list) => {
            let mut v = Vec::new();
            let mut built = Vec::new();
            for n in list {
                let n = n.trim();
                // Built exactly as the fit will build it; the registry's error names the valid ones.
                built.push(closure_like(n, study.closure.as_ref())?);
                v.push(Some(n.to_owned()));
            }
            crate::closure_cmd::check_distinct_closures(built.iter().map(|c| c.name()))?;
            v
        }
    };
    let terminal = std::io::stderr().is_terminal();
    let shown = std::cell::Cell::new(false);
    // On a terminal, a progress line once the fit has run for a second.
    let progress = |p: &FitProgress<'_>| {
        if terminal && p.elapsed.as_secs_f64() > 1.0 {
            shown.set(true);
            warn_part!(
                "\r  fitting {}: {} model evaluations, {} profiles, {:.1} s",
                p.closure,
                p.evaluations,
                p.profiles,
                p.elapsed.as_secs_f64()
            );
        }
    };
    let mut fits = Vec::new();
    let mut outputs = Vec::new();
    let mut failed: Vec<(String, CliError)> = Vec::new();
    for name in &names {
        let t = Instant::now();
        let f = fit_study(&study, name.as_deref(), Some(&progress));
        if shown.replace(false) {
            warn!();
        }
        let closure = name.as_deref().unwrap_or(study.closure.name()).to_owned();
        match f {
            Ok(f) => {
                outputs.push(fit_json(&study, &f, t.elapsed().as_secs_f64()));
                fits.push(f);
            }
            Err(e) => {
                let message = format!("fit with {closure}: {e}");
                let error = match e {
                    StudyFitError::Setup(_) => CliError::Input(message),
                    _ => CliError::Numerical(message),
                };
                // a comparison reports every closure: a failed one carries its reason
                outputs.push(serde_json::json!({
                    "closure": closure,
                    "error": error.to_string(),
                    "kind": if error.exit_code() == 2 { "input" } else { "numerical" },
                }));
                failed.push((closure, error));
            }
        }
    }
    if fits.is_empty() {
        // nothing was fitted: the first failure decides the exit code
        return Err(failed.remove(0).1);
    }
    if let Some(path) = &args.plot {
        write_atomic(path, fit_svg(&study, &fits, args.plot_size)?.as_bytes())?;
    }
    match args.format {
        Format::Json => {
            if outputs.len() == 1 {
                out!("{}", outputs[0]);
            } else {
                out!("{}", serde_json::Value::Array(outputs));
            }
        }
        Format::Text => {
            print_text(&study, &fits)?;
            for (closure, error) in &failed {
                out!("{closure}: not fitted: {error}");
            }
        }
    }
    Ok(())
}

/// A free parameter's standard error where the covariance gives none (its warning names the
/// parameters the data do not determine).
const UNDETERMINED_ERROR: &str = "± undetermined (singular covariance, see the warning)";

/// One fitted parameter's line: value, standard error (or why none), bound and interval.
fn print_parameter(p: &granhydro_lsq::FittedParameter) -> Result<(), CliError> {
    let se = match (p.stderr, p.fixed) {
        (Some(s), _) => format!("± {}", decimals(s, 6)),
        (None, true) => "fixed".into(),
        (None, false) => UNDETERMINED_ERROR.into(),
    };
    let bound = if p.at_bound { "  (at its bound)" } else { "" };
    let interval = p.interval.as_ref().map_or(String::new(), |iv| {
        let open = |l: &Limit| if l.is_found() { "" } else { " (open)" };
        format!(
            "  [{}{}, {}{}] ({} σ profile likelihood)",
            decimals(iv.lower.value(), 6),
            open(&iv.lower),
            decimals(iv.upper.value(), 6),
            open(&iv.upper),
            iv.sigmas
        )
    });
    out!(
        "  {:<26} {:>12} {se}{bound}{interval}",
        p.name,
        decimals(p.value, 6)
    );
    Ok(())
}

/// The text report: each fit with its parameters, and the comparison table for several.
fn print_text(study: &Study, fits: &[StudyFit]) -> Result<(), CliError> {
    if !study.temperature_model.is_isotropic() {
        out!("model: {}", study.temperature_model.describe());
    }
    for f in fits {
        let r = &f.result;
        out!(
            "{}: χ² = {} ({}), dof {}, reduced χ² {}, AIC {}, BIC {}, {} ({} iterations, {} residual evaluations, {} profiles)",
            f.closure,
            decimals(r.chi2, 4),
            if f.weighted {
                "weighted by the data's error bars"
            } else {
                "unweighted: no error columns"
            },
            r.dof,
            if r.dof > 0 {
                decimals(r.reduced_chi2, 4)
            } else {
                "undefined (no degrees of freedom)".to_owned()
            },
            decimals(r.aic, 3),
            decimals(r.bic, 3),
            r.termination.describe(),
            r.stats.iterations,
            r.stats.residual_evals,
            f.profiles_solved
        );
        for p in &r.parameters {
            print_parameter(p)?;
        }
        if let Some(p) = r.p_value {
            out!("  χ² p-value {p:.3e}");
        }
        for w in &f.warnings {
            out!("  warning: {w}");
        }
    }
    if fits.len() > 1 {
        out!(
            "\ntheory comparison (rank by AIC among the fits without warnings; flagged fits are \
             marked \"flagged\" and not ranked)"
        );
        // ranks by AIC among the unflagged fits
        let mut order: Vec<usize> = (0..fits.len())
            .filter(|&k| fits[k].warnings.is_empty())
            .collect();
        order.sort_by(|&a, &b| fits[a].result.aic.total_cmp(&fits[b].result.aic));
        let rank = |k: usize| {
            order
                .iter()
                .position(|&o| o == k)
                .map_or("flagged".to_owned(), |r| (r + 1).to_string())
        };
        let mut header = format!(
            "{:<24} {:>8} {:>10} {:>10} {:>10} {:>8}",
            "closure", "rank", "chi2", "AIC", "BIC", "ε"
        );
        for d in &study.datasets {
            header += &format!(" {:>12}", format!("q0 {}", d.name));
        }
        out!("{header}");
        for (k, f) in fits.iter().enumerate() {
            let r = &f.result;
            let mut line = format!(
                "{:<24} {:>8} {:>10} {:>10} {:>10} {:>8}",
                f.closure,
                rank(k),
                decimals(r.chi2, 3),
                decimals(r.aic, 3),
                decimals(r.bic, 3),
                decimals(r.parameters[0].value, 4)
            );
            for i in 0..study.datasets.len() {
                line += &format!(" {:>12}", decimals(f.heat_input(i), 4));
            }
            out!("{line}");
        }
    }
    Ok(())
}
