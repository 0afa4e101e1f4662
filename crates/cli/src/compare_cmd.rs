//! `granhydro compare`: every listed closure on one bed, side by side.

use crate::CliError;
use crate::closure_cmd::Format;
use crate::output::{check_outputs, write_atomic};
use crate::scene_args::{SceneArgs, solve};
use crate::solve_cmd::plot_height;
use clap::Args;
use granhydro_closures::{Validity, closure_like, registered};
use granhydro_integrator::{Profile, Scene};
use granhydro_plot::PlotSize;
use granhydro_plot::{profile_curve, profiles_svg};
use granhydro_text::decimals;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `granhydro compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    #[command(flatten)]
    pub bed: SceneArgs,
    /// Comma-separated closure names (default: every registered closure). The scene's own
    /// closure is used as given; the others get its restitution and, for dense theories, its
    /// pair correlation.
    #[arg(long, value_delimiter = ',')]
    pub closures: Option<Vec<String>>,
    /// Draw all n*(z*) and T*(z*) curves to one SVG file; a closure outside its range of
    /// validity is drawn dashed and marked (!).
    #[arg(long, value_name = "compare.svg")]
    pub plot: Option<PathBuf>,
    /// Size of the plot in pixels (default 1100 wide).
    #[arg(long, value_name = "WxH", requires = "plot")]
    pub plot_size: Option<PlotSize>,
    /// Top of the plot (default: the largest of the closures' plot heights, each the height
    /// below which 99.9 % of the grains lie or 1.5 times that of a temperature minimum).
    #[arg(long, allow_negative_numbers = true)]
    pub z_max: Option<f64>,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Runs `granhydro compare`.
pub fn run(args: CompareArgs) -> Result<(), CliError> {
    check_outputs(&[("--plot", args.plot.as_deref())], &args.bed.inputs())?;
    let scene = args.bed.resolve_one_temperature("compare")?;
    let names: Vec<String> = match &args.closures {
        Some(list) => list.iter().map(|s| s.trim().to_owned()).collect(),
        None => registered().iter().map(|i| i.name.to_owned()).collect(),
    };
    if names.is_empty() {
        return Err(CliError::Input("--closures is empty".into()));
    }
    let closures = names
        .iter()
        .map(|n| closure_like(n, scene.closure.as_ref()))
        .collect::<Result<Vec<_>, _>>()?;
    crate::closure_cmd::check_distinct_closures(closures.iter().map(|c| c.name()))?;
    let mut results = Vec::new();
    for c in &closures {
        let start = Instant::now();
        let r = solve(&scene, Some(c.as_ref()));
        results.push(Outcome {
            name: c.name(),
            validity: c.validity(),
            profile: r,
            seconds: start.elapsed().as_secs_f64(),
        });
    }
    if results.iter().all(|r| r.profile.is_err()) {
        let msgs: Vec<String> = results
            .iter()
            .map(|r| {
                format!(
                    "{}: {}",
                    r.name,
                    r.profile
                        .as_ref()
                        .err()
                        .map_or(String::new(), |e| e.to_string())
                )
            })
            .collect();
        return Err(CliError::Numerical(format!(
            "no closure gave a profile:\n  {}",
            msgs.join("\n  ")
        )));
    }
    if let Some(path) = &args.plot {
        let mut z_max: f64 = 0.0;
        for r in &results {
            if let Ok(p) = &r.profile {
                z_max = z_max.max(plot_height(p, args.z_max)?);
            }
        }
        let curves: Vec<_> = results
            .iter()
            .filter_map(|r| {
                r.profile
                    .as_ref()
                    .ok()
                    .map(|p| profile_curve(r.name.to_string(), p, z_max))
            })
            .collect();
        let title = heading(&scene);
        write_atomic(
            path,
            profiles_svg(&title, &curves, args.plot_size)?.as_bytes(),
        )?;
    }
    match args.format {
        Format::Json => {
            let items: Vec<_> = results
                .iter()
                .map(|r| match &r.profile {
                    Ok(p) => p.summary_json(&r.validity, Some(r.seconds)),
                    Err(e) => json!({"closure": r.name, "error": e.to_string()}),
                })
                .collect();
            out!("{}", serde_json::Value::Array(items));
        }
        Format::Text => print_table(&scene, &results)?,
    }
    Ok(())
}

/// One closure's outcome.
struct Outcome {
    name: &'static str,
    /// The closure's range of validity.
    validity: Validity,
    /// The profile, or why there is none.
    profile: Result<Profile, CliError>,
    /// Seconds the solve took.
    seconds: f64,
}

/// The heading of the table and the title of the plot: "N60 G15: n_A* = 3.42, q0* = 3.4, ε =
/// 0.87" (the bed shared by every closure compared).
fn heading(scene: &Scene) -> String {
    format!(
        "{}: n_A* = {}, {}, ε = {}",
        scene.label(),
        granhydro_integrator::short_number(scene.bed.area_density()),
        scene.bed.drive().describe(),
        scene.closure.restitution()
    )
}

/// The text table: one row per closure.
fn print_table(scene: &Scene, results: &[Outcome]) -> Result<(), CliError> {
    out!("{}", heading(scene));
    out!(
        "{:<24} {:>9} {:>9} {:>9} {:>13} {:>8} {:>9} {:>8} {:>8} {:>9} {:>8}",
        "closure",
        "n*(0)",
        "T*(0)",
        "n* peak",
        "φ max (valid)",
        "z* peak",
        "T* min",
        "z* Tmin",
        "<z*>",
        "residual",
        "ms"
    );
    for r in results {
        let (n, t) = (r.name, r.seconds);
        match &r.profile {
            Ok(p) => {
                let s = &p.summary;
                // a closure used outside its range of validity is marked, and says why below
                let n = if p.warnings.is_empty() {
                    n.to_string()
                } else {
                    format!("{n} (!)")
                };
                let phi = format!(
                    "{} (≤{})",
                    decimals(s.max_solid_fraction, 3),
                    r.validity.max_solid_fraction
                );
                // a missing value in words: no temperature minimum, or a centre of mass at
                // infinity
                let opt = |v: Option<f64>, w: usize, missing: &str| {
                    v.map_or(format!("{missing:>w$}"), |x| {
                        format!("{:>w$}", decimals(x, 4))
                    })
                };
                out!(
                    "{:<24} {:>9} {:>9} {:>9} {:>13} {:>8} {} {} {} {:>9.1e} {:>8.2}",
                    n,
                    decimals(s.bottom_density, 5),
                    decimals(s.bottom_temperature, 5),
                    decimals(s.peak_density, 5),
                    phi,
                    decimals(s.peak_height, 4),
                    opt(s.temperature_min, 9, "none"),
                    opt(s.temperature_min_height, 8, "none"),
                    opt(s.center_of_mass, 8, "infinite"),
                    s.mass_residual.max(s.energy_residual),
                    t * 1e3
                );
            }
            Err(e) => out!("{n:<24} error: {e}"),
        }
    }
    let flagged: Vec<&String> = results
        .iter()
        .filter_map(|r| r.profile.as_ref().ok())
        .flat_map(|p| &p.warnings)
        .collect();
    if !flagged.is_empty() {
        out!("(!) outside the closure's range of validity:");
        for w in flagged {
            out!("  {w}");
        }
    }
    Ok(())
}
