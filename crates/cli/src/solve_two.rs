//! `granhydro solve` for a scene of the two-temperature model (docs/physics/two-temperature.md):
//! the profile's CSV, plot, text and JSON summaries with T_z and T_x beside the mean T.

use crate::CliError;
use crate::closure_cmd::Format;
use crate::output::write_atomic;
use crate::solve_cmd::SolveArgs;
use granhydro_integrator::{Drive, Scene, TwoTemperaturePoint, TwoTemperatureProfile};
use granhydro_plot::{Curve, profiles_svg};
use granhydro_text::decimals;
use serde_json::json;
use std::fmt::Write as _;

/// The CSV header of a two-temperature profile, with units.
pub const TWO_TEMPERATURE_HEADER: &str = "z [d],n [d^-3],T [m g d],T_z [m g d],T_x [m g d],\
     q_z [m (g/d)^(3/2)],q_x [m (g/d)^(3/2)],column_mass [d^-2]";

/// A two-temperature profile as CSV, one row per point, floor first.
pub fn two_temperature_csv(points: &[TwoTemperaturePoint]) -> String {
    let mut out = String::with_capacity(96 * (points.len() + 1));
    out.push_str(TWO_TEMPERATURE_HEADER);
    out.push('\n');
    for p in points {
        let _ = writeln!(
            out,
            "{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e}",
            p.height,
            p.density,
            p.temperature,
            p.vertical_temperature,
            p.horizontal_temperature,
            p.vertical_flux,
            p.horizontal_flux,
            p.column_mass
        );
    }
    out
}

/// `count` points evenly spaced from the floor to `z_max` (held at the resolved top above it).
fn sample(p: &TwoTemperatureProfile, count: usize, z_max: f64) -> Vec<TwoTemperaturePoint> {
    let top = p.summary.resolved_top_height;
    (0..count)
        .filter_map(|i| {
            let z = z_max * i as f64 / (count.max(2) - 1) as f64;
            p.at_height(z.min(top))
                .map(|q| TwoTemperaturePoint { height: z, ..q })
        })
        .collect()
}

/// The height of the plot and of resampled rows: `--z-max`, or the height below which 99.9 %
/// of the grains lie.
fn view_height(p: &TwoTemperatureProfile, z_max: Option<f64>) -> Result<f64, CliError> {
    match z_max {
        Some(z) if z.is_finite() && z > 0.0 => Ok(z),
        Some(z) => Err(CliError::Input(format!(
            "--z-max must be finite and > 0, got {z}"
        ))),
        None => {
            let total = p.area_density;
            let z = p
                .points()
                .iter()
                .find(|q| q.column_mass <= 1e-3 * total)
                .map_or(p.points().last().map_or(1.0, |q| q.height), |q| q.height);
            Ok(z.max(1.0))
        }
    }
}

/// The plot: n with T_z, T_x and the mean T as three curves.
fn plot(
    scene: &Scene,
    p: &TwoTemperatureProfile,
    args: &SolveArgs,
    z_max: f64,
) -> Result<String, CliError> {
    let pts = sample(p, 400, z_max);
    let curve = |label: &str, t: fn(&TwoTemperaturePoint) -> f64| Curve {
        label: label.to_owned(),
        points: pts.iter().map(|q| (q.height, q.density, t(q))).collect(),
        outside_validity: Vec::new(),
    };
    let curves = [
        curve("T (mean)", |q| q.temperature),
        curve("T_z", |q| q.vertical_temperature),
        curve("T_x", |q| q.horizontal_temperature),
    ];
    let title = format!("{}: {}", scene.label(), scene.temperature_model.describe());
    Ok(profiles_svg(&title, &curves, args.plot_size)?)
}

fn text_summary(scene: &Scene, p: &TwoTemperatureProfile, seconds: f64) -> String {
    let floor = p.points()[0];
    let line = |label: &str, value: String| format!("  {label:<28} {value}\n");
    let mut out = format!("{}\n", scene.title());
    if matches!(scene.bed.drive(), Drive::Floor(_)) {
        out += &line("heat input q0* (floor)", decimals(p.heat_input, 6));
    }
    out += &line("bottom density n*(0)", decimals(floor.density, 6));
    out += &line(
        "bottom T_z*(0), T_x*(0)",
        format!(
            "{}, {} (T_z/T_x = {})",
            decimals(floor.vertical_temperature, 6),
            decimals(floor.horizontal_temperature, 6),
            decimals(floor.vertical_temperature / floor.horizontal_temperature, 4)
        ),
    );
    let summary = &p.summary;
    out += &line(
        "peak density",
        format!(
            "{} at z* = {}",
            decimals(summary.peak_density, 6),
            decimals(summary.peak_height, 4)
        ),
    );
    out += &line(
        "resolved up to z*",
        decimals(summary.resolved_top_height, 4),
    );
    out += &line(
        "work",
        format!(
            "{} Newton iterations, {} meshes, {} f-evaluations, {} mesh points, {:.2} ms",
            p.stats.newton_iterations,
            p.stats.meshes,
            p.stats.rhs_evaluations,
            p.points().len(),
            seconds * 1e3
        ),
    );
    out
}

fn json_summary(p: &TwoTemperatureProfile, seconds: f64) -> serde_json::Value {
    let floor = p.points()[0];
    json!({
        "temperature_model": "two-temperature",
        "area_density": p.area_density,
        "heat_input": p.heat_input,
        "bottom_density": floor.density,
        "bottom_vertical_temperature": floor.vertical_temperature,
        "bottom_horizontal_temperature": floor.horizontal_temperature,
        "resolved_top_height": p.summary.resolved_top_height,
        "mesh_points": p.points().len(),
        "stats": {
            "newton_iterations": p.stats.newton_iterations,
            "meshes": p.stats.meshes,
            "rhs_evaluations": p.stats.rhs_evaluations,
            "factorizations": p.stats.factorizations,
        },
        "seconds": seconds,
    })
}

/// Writes the outputs `args` asks for and prints the summary.
pub fn report(
    args: &SolveArgs,
    scene: &Scene,
    p: &TwoTemperatureProfile,
    seconds: f64,
) -> Result<(), CliError> {
    if args.output.is_some() || args.plot.is_some() {
        let z_max = view_height(p, args.z_max)?;
        if let Some(path) = &args.output {
            let points = if args.points == 0 {
                p.points().to_vec()
            } else {
                sample(p, args.points, z_max)
            };
            write_atomic(path, two_temperature_csv(&points).as_bytes())?;
        }
        if let Some(path) = &args.plot {
            write_atomic(path, plot(scene, p, args, z_max)?.as_bytes())?;
        }
    }
    match args.format {
        Format::Json => out!("{}", json_summary(p, seconds)),
        Format::Text => out!("{}", text_summary(scene, p, seconds).trim_end_matches('\n')),
    }
    Ok(())
}
