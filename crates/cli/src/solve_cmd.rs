//! `granhydro solve`: the steady profile of one bed.

use crate::CliError;
use crate::closure_cmd::Format;
use crate::output::{check_outputs, profile_csv, write_atomic};
use crate::scene_args::SceneArgs;
use clap::Args;
use granhydro_integrator::{Drive, ModelProfile, Profile, Scene};
use granhydro_plot::profiles_svg;
use granhydro_plot::{PlotSize, profile_curve};
use granhydro_text::{decimals, short_number};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `granhydro solve`.
#[derive(Args, Debug)]
pub struct SolveArgs {
    #[command(flatten)]
    pub bed: SceneArgs,
    /// Write the profile as CSV (header with units).
    #[arg(long, value_name = "profile.csv")]
    pub output: Option<PathBuf>,
    /// CSV rows: 0 (default) for the solver's mesh, N (at most 1 000 000) for N heights evenly
    /// spaced up to --z-max.
    #[arg(long, default_value_t = 0)]
    pub points: usize,
    /// Top of the evenly spaced CSV rows and of the plot (default: the height below which
    /// 99.9 % of the grains lie or, where the temperature has a minimum, 1.5 times its height
    /// if that is higher, so that the inversion shows).
    #[arg(long, allow_negative_numbers = true)]
    pub z_max: Option<f64>,
    /// Draw n*(z*) and T*(z*) to an SVG file.
    #[arg(long, value_name = "profile.svg")]
    pub plot: Option<PathBuf>,
    /// Size of the plot in pixels (default 1100 wide).
    #[arg(long, value_name = "WxH", requires = "plot")]
    pub plot_size: Option<PlotSize>,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// The height plots and resampled CSVs go up to: `--z-max`, or [`Profile::view_height`].
pub fn plot_height(p: &Profile, z_max: Option<f64>) -> Result<f64, CliError> {
    match z_max {
        Some(z) if z.is_finite() && z > 0.0 => Ok(z),
        Some(z) => Err(CliError::Input(format!(
            "--z-max must be finite and > 0, got {z}"
        ))),
        None => Ok(p.view_height()),
    }
}

/// The temperature-minimum line of the summary: where the minimum is, or why there is none.
fn temperature_min_text(scene: &Scene, p: &Profile) -> String {
    let s = &p.summary;
    match (
        s.temperature_min,
        s.temperature_min_height,
        scene.bed.drive(),
    ) {
        (Some(t), Some(z), _) => format!(
            "{} at z* = {} (inversion above)",
            decimals(t, 6),
            decimals(z, 4)
        ),
        (_, _, Drive::Temperature(t)) => format!(
            "none (isothermal: T* = {} at every height)",
            short_number(t)
        ),
        _ => "none (T falls monotonically with height)".into(),
    }
}

fn text_summary(scene: &Scene, p: &Profile, seconds: f64) -> String {
    let s = &p.summary;
    let st = &p.stats;
    let mut out = format!("{}\n", scene.title());
    let line = |label: &str, value: String| format!("  {label:<28} {value}\n");
    if matches!(scene.bed.drive(), Drive::Floor(_)) {
        out += &line("heat input q0* (floor)", decimals(p.heat_input, 6));
    }
    out += &line("bottom density n*(0)", decimals(s.bottom_density, 6));
    out += &line(
        "bottom temperature T*(0)",
        decimals(s.bottom_temperature, 6),
    );
    out += &line(
        "peak density",
        format!(
            "{} at z* = {}",
            decimals(s.peak_density, 6),
            decimals(s.peak_height, 4)
        ),
    );
    out += &line("temperature minimum", temperature_min_text(scene, p));
    out += &line(
        "centre of mass <z*>",
        s.center_of_mass
            .map_or("infinite (slowly decaying top)".into(), |c| decimals(c, 4)),
    );
    out += &line(
        "resolved up to z*",
        format!(
            "{} ({:.2e} grains per d² above)",
            decimals(s.resolved_top_height, 4),
            s.mass_above_top
        ),
    );
    out += &line(
        "identity residuals",
        format!(
            "mass {:.1e}, energy {:.1e}",
            s.mass_residual, s.energy_residual
        ),
    );
    for w in &p.warnings {
        out += &format!("  warning: {w}\n");
    }
    out += &line(
        "work",
        format!(
            "{} shots, {} f-evaluations, {} Jacobians, {} LU, {} mesh points, {:.2} ms",
            st.shooting_iterations,
            st.integrator.rhs_evals,
            st.integrator.jacobian_evals,
            st.integrator.lu_decompositions,
            p.len(),
            seconds * 1e3
        ),
    );
    out
}

/// Runs `granhydro solve`.
pub fn run(args: SolveArgs) -> Result<(), CliError> {
    check_outputs(
        &[
            ("--output", args.output.as_deref()),
            ("--plot", args.plot.as_deref()),
        ],
        &args.bed.inputs(),
    )?;
    if args.points != 0 {
        crate::limits::check_points("--points", args.points, 1)?;
        if args.output.is_none() {
            return Err(CliError::Input(
                "--points sets the rows of the CSV: give --output".into(),
            ));
        }
    }
    if args.z_max.is_some() && args.output.is_none() && args.plot.is_none() {
        return Err(CliError::Input(
            "--z-max sets the top of the CSV rows and of the plot: give --output or --plot".into(),
        ));
    }
    let scene = args.bed.resolve()?;
    let start = Instant::now();
    let solved = scene
        .solve_model()
        .map_err(crate::scene_args::profile_error)?;
    let seconds = start.elapsed().as_secs_f64();
    match solved {
        ModelProfile::One(profile) => report(&args, &scene, &profile, seconds),
        ModelProfile::Two(p) => crate::solve_two::report(&args, &scene, &p, seconds),
    }
}

/// Writes the outputs of a one-temperature profile that `args` asks for and prints the summary.
fn report(
    args: &SolveArgs,
    scene: &Scene,
    profile: &Profile,
    seconds: f64,
) -> Result<(), CliError> {
    if args.output.is_some() || args.plot.is_some() {
        let z_max = plot_height(profile, args.z_max)?;
        if let Some(path) = &args.output {
            let points = if args.points == 0 {
                profile.mesh()
            } else {
                profile.sample(args.points, z_max)
            };
            write_atomic(path, profile_csv(&points).as_bytes())?;
        }
        if let Some(path) = &args.plot {
            let curves = [profile_curve(profile.closure.clone(), profile, z_max)];
            let svg = profiles_svg(&scene.title(), &curves, args.plot_size)?;
            write_atomic(path, svg.as_bytes())?;
        }
    }
    match args.format {
        Format::Json => out!(
            "{}",
            profile.summary_json(&scene.closure.validity(), Some(seconds))
        ),
        Format::Text => out!(
            "{}",
            text_summary(scene, profile, seconds).trim_end_matches('\n')
        ),
    }
    Ok(())
}
