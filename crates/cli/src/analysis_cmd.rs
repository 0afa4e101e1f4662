//! `granhydro derive`, `granhydro mean-free-path` and `granhydro nmr ...`: the study's
//! analysis toolkit (Huan et al. 2004 §§II–IV and appendices; docs/physics/model.md §3).

use crate::CliError;
use crate::closure_cmd::Format;
use crate::output::{check_outputs, write_atomic};
use clap::{Args, Subcommand};
use granhydro_experiment::derived::Experiment;
use granhydro_experiment::mfp::{crossover_time_ms, mean_free_path};
use granhydro_experiment::nmr::{
    ReduceError, displacement_grid, propagator, read_qspace, reduce_slice,
};
use granhydro_experiment::shapes::{Curve, fit_cylinder, fit_stretched_exponential};
use granhydro_experiment::table::Table;
use granhydro_lsq::FitError;
use granhydro_plot::alpha_svg;
use granhydro_text::{decimals, short_number};
use serde_json::json;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `granhydro derive`.
#[derive(Args, Debug)]
pub struct DeriveArgs {
    /// Number of grains N.
    #[arg(long, allow_negative_numbers = true)]
    pub particles: f64,
    /// Grain diameter d in mm.
    #[arg(long, allow_negative_numbers = true)]
    pub grain_diameter_mm: f64,
    /// Grain mass m in mg.
    #[arg(long, allow_negative_numbers = true)]
    pub grain_mass_mg: f64,
    /// Effective tube diameter D in mm.
    #[arg(long, allow_negative_numbers = true)]
    pub tube_diameter_mm: f64,
    /// Vibration frequency ω/2π in Hz.
    #[arg(long, allow_negative_numbers = true)]
    pub frequency_hz: f64,
    /// Dimensionless acceleration Γ = ω² z_amp/g.
    #[arg(long, allow_negative_numbers = true)]
    pub gamma: f64,
    /// Restitution ε.
    #[arg(long, allow_negative_numbers = true)]
    pub restitution: f64,
    /// Dimensionless heat input q0* (adds power, impact velocity and its ratio to v0).
    #[arg(long, allow_negative_numbers = true)]
    pub heat_input: Option<f64>,
    /// Packing fraction of the bed at rest φ0.
    #[arg(long, default_value_t = 0.60, allow_negative_numbers = true)]
    pub packing_fraction: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Runs `granhydro derive`.
pub fn derive(a: DeriveArgs) -> Result<(), CliError> {
    let e = Experiment {
        particles: a.particles,
        grain_diameter_mm: a.grain_diameter_mm,
        grain_mass_mg: a.grain_mass_mg,
        tube_diameter_mm: a.tube_diameter_mm,
        frequency_hz: a.frequency_hz,
        gamma: a.gamma,
        restitution: a.restitution,
        packing_fraction: a.packing_fraction,
    };
    let d = e
        .derive(a.heat_input)
        .map_err(|e| CliError::Input(e.to_string()))?;
    crate::limits::check_finite(
        "derive",
        &[
            ("area_density", d.area_density),
            ("layers", d.layers),
            ("fluidization_number", d.fluidization_number),
            ("omega_star", d.omega_star),
            ("peak_base_velocity_cm_s", d.peak_base_velocity_cm_s),
            ("power_w", d.power_w.unwrap_or(0.0)),
            (
                "impact_velocity_cm_s",
                d.impact_velocity_cm_s.unwrap_or(0.0),
            ),
            (
                "impact_velocity_ratio",
                d.impact_velocity_ratio.unwrap_or(0.0),
            ),
        ],
    )?;
    match a.format {
        Format::Json => {
            let mut v = json!({
                "area_density": d.area_density,
                "layers": d.layers,
                "fluidization_number": d.fluidization_number,
                "omega_star": d.omega_star,
                "peak_base_velocity_cm_s": d.peak_base_velocity_cm_s,
            });
            if let (Some(p), Some(vi), Some(r)) =
                (d.power_w, d.impact_velocity_cm_s, d.impact_velocity_ratio)
            {
                v["power_w"] = json!(p);
                v["impact_velocity_cm_s"] = json!(vi);
                v["impact_velocity_ratio"] = json!(r);
            }
            out!("{v}");
        }
        Format::Text => {
            let mut lines = vec![
                (
                    "area density n_A* = N d²/(π D²/4)",
                    decimals(d.area_density, 4),
                ),
                ("layers N_ℓ = (π/6φ0) n_A*", decimals(d.layers, 3)),
                (
                    "fluidization number X = N_ℓ (1-ε)",
                    decimals(d.fluidization_number, 3),
                ),
                ("ω* = ω (d/g)^(1/2)", decimals(d.omega_star, 3)),
                (
                    "peak base velocity v0 = Γ g/ω",
                    format!("{} cm/s", decimals(d.peak_base_velocity_cm_s, 2)),
                ),
            ];
            if let (Some(p), Some(vi), Some(r)) =
                (d.power_w, d.impact_velocity_cm_s, d.impact_velocity_ratio)
            {
                lines.extend([
                    ("power P = (π D²/4) q0* m (g/d)^(3/2)", format!("{p:.4e} W")),
                    (
                        "impact velocity <v_i> = P/(2 N m g)",
                        format!("{} cm/s", decimals(vi, 3)),
                    ),
                    ("<v_i>/v0", decimals(r, 4)),
                ]);
            }
            for (label, value) in lines {
                out!("{label:<40}{value}");
            }
        }
    }
    Ok(())
}

/// Arguments of `granhydro mean-free-path`.
#[derive(Args, Debug)]
pub struct MfpArgs {
    /// Reduced density n*, between 0 and the contact density n0* = (6/π) φ0 (1.146 at
    /// φ0 = 0.60).
    #[arg(long, allow_negative_numbers = true)]
    pub density: f64,
    /// T* (with the grain diameter: the ballistic/diffusive crossover time).
    #[arg(long, allow_negative_numbers = true, requires = "grain_diameter_mm")]
    pub temperature: Option<f64>,
    /// Grain diameter d in mm.
    #[arg(long, allow_negative_numbers = true, requires = "temperature")]
    pub grain_diameter_mm: Option<f64>,
    /// Contact packing fraction φ0.
    #[arg(long, default_value_t = 0.60, allow_negative_numbers = true)]
    pub packing_fraction: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Runs `granhydro mean-free-path`.
pub fn mfp(a: MfpArgs) -> Result<(), CliError> {
    let input = |e: granhydro_experiment::InvalidInput| CliError::Input(e.to_string());
    let l = mean_free_path(a.density, a.packing_fraction).map_err(input)?;
    let t = match (a.temperature, a.grain_diameter_mm) {
        (Some(t), Some(d)) => Some(crossover_time_ms(l, t, d).map_err(input)?),
        _ => None,
    };
    crate::limits::check_finite(
        "mean-free-path",
        &[("lambda", l), ("crossover_time_ms", t.unwrap_or(0.0))],
    )?;
    match a.format {
        Format::Json => {
            let mut v = json!({ "lambda": l });
            if let Some(t) = t {
                v["crossover_time_ms"] = json!(t);
            }
            out!("{v}");
        }
        Format::Text => {
            out!(
                "λ* = λ/d = {} at n* = {}",
                decimals(l, 5),
                short_number(a.density)
            );
            if let Some(t) = t {
                out!("t_cr = (32/3π)^1/2 λ/v_rms = {} ms", decimals(t, 3));
            }
        }
    }
    Ok(())
}

/// `granhydro nmr ...`.
#[derive(Subcommand, Debug)]
pub enum NmrCommand {
    /// n(v) and Δu_rms(v) (and T_u*) at each height v from q-space data h(q, v) by fitting its
    /// central part.
    Reduce(ReduceArgs),
    /// The propagator p(Δu, v) by Fourier transform of h(q, v).
    Propagator(PropagatorArgs),
    /// Fit p(Δu) ∝ exp(-|Δu/σ_α|^α) (eq. (4); in the velocity Δu/Δt with --dt-ms) per height
    /// slice of a propagator: α, σ_α with errors.
    Alpha(AlphaArgs),
    /// Fit the horizontal profile p(x) = f [1-(2x/D)²]^1/2 (optionally convolved with a
    /// sphere of diameter δ) for the effective tube diameter D.
    Cylinder(CylinderArgs),
}

/// Arguments of `granhydro nmr reduce`.
#[derive(Args, Debug)]
pub struct ReduceArgs {
    /// q-space CSV: `v [mm], q [rad/mm], h_re` and optional `h_im`, `h_err`.
    pub data: PathBuf,
    /// Central region |q| ≤ q_max (default: where Re h ≥ 0.7 h(0)).
    #[arg(long, allow_negative_numbers = true)]
    pub q_max: Option<f64>,
    /// Even terms beyond the constant (q², q⁴, …, up to q^(2·order)), 1 to 4.
    #[arg(long, default_value_t = 3)]
    pub order: usize,
    /// Displacement time Δt in ms (for T_u*).
    #[arg(long, allow_negative_numbers = true, requires = "grain_diameter_mm")]
    pub dt_ms: Option<f64>,
    /// Grain diameter d in mm (for T_u*).
    #[arg(long, allow_negative_numbers = true, requires = "dt_ms")]
    pub grain_diameter_mm: Option<f64>,
    /// Write the table as CSV.
    #[arg(long)]
    pub output: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Arguments of `granhydro nmr propagator`.
#[derive(Args, Debug)]
pub struct PropagatorArgs {
    /// q-space CSV (as for `reduce`).
    pub data: PathBuf,
    /// Δu points per slice over the range ±π/Δq the q grid resolves (3 to 1 000 000).
    #[arg(long, default_value_t = 129)]
    pub points: usize,
    /// Output CSV: `v [mm], du [mm], p`.
    #[arg(long)]
    pub output: PathBuf,
}

/// Arguments of `granhydro nmr alpha`.
#[derive(Args, Debug)]
pub struct AlphaArgs {
    /// Propagator CSV: `v` (the height of the slice, mm), `du` (the displacement, mm), `p` and
    /// optional `p_err` (as written by `nmr propagator`).
    pub data: PathBuf,
    /// Δt in ms: report σ_α as a velocity (cm/s) instead of a displacement.
    #[arg(long, allow_negative_numbers = true)]
    pub dt_ms: Option<f64>,
    /// Plot α against height to an SVG file.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Size of the plot in pixels (default 800 wide).
    #[arg(long, value_name = "WxH", requires = "plot")]
    pub plot_size: Option<granhydro_plot::PlotSize>,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Arguments of `granhydro nmr cylinder`.
#[derive(Args, Debug)]
pub struct CylinderArgs {
    /// Horizontal profile CSV: `x [mm], p` and optional `p_err`.
    pub data: PathBuf,
    /// Diameter δ of the signal sphere in mm (0: point sources).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub sphere_diameter_mm: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

fn data_error(e: impl std::fmt::Display) -> CliError {
    CliError::Input(e.to_string())
}

fn read_table(
    path: &std::path::Path,
    required: &[&str],
    optional: &[&str],
) -> Result<Table, CliError> {
    let (text, file) = granhydro_experiment::table::read_text(path).map_err(data_error)?;
    Table::parse(&text, &file, required, optional).map_err(data_error)
}

/// Runs `granhydro nmr ...`.
pub fn nmr(cmd: NmrCommand) -> Result<(), CliError> {
    match cmd {
        NmrCommand::Reduce(a) => nmr_reduce(a),
        NmrCommand::Propagator(a) => nmr_propagator(a),
        NmrCommand::Alpha(a) => nmr_alpha(a),
        NmrCommand::Cylinder(a) => nmr_cylinder(a),
    }
}

/// `granhydro nmr reduce`: n, Δu_rms (and T*) per slice.
fn nmr_reduce(a: ReduceArgs) -> Result<(), CliError> {
    check_outputs(&[("--output", a.output.as_deref())], &[&a.data])?;
    let slices = read_qspace(&a.data).map_err(data_error)?;
    let mut rows = Vec::new();
    for s in &slices {
        let r = reduce_slice(s, a.q_max, a.order, a.dt_ms, a.grain_diameter_mm).map_err(|e| {
            let sep = if e.line() > 0 { ", " } else { ": " };
            let located = format!("{}{sep}{e}", a.data.display());
            match e {
                ReduceError::Input(_) => CliError::Input(e.to_string()),
                ReduceError::Slice { .. } => CliError::Input(located),
                _ => CliError::Numerical(located),
            }
        })?;
        crate::limits::check_finite(
            "nmr reduce",
            &[
                ("n", r.density),
                ("n_err", r.density_err),
                ("du_rms", r.du_rms_mm),
                ("du_rms_err", r.du_rms_err_mm),
                ("T", r.temperature.unwrap_or(0.0)),
                ("T_err", r.temperature_err.unwrap_or(0.0)),
            ],
        )?;
        // a width that gives T* = 0 has underflowed: (Δu_rms/Δt)² is below the smallest double
        if r.temperature == Some(0.0) && r.du_rms_mm > 0.0 {
            return Err(CliError::Input(format!(
                "nmr reduce: --dt-ms {} --grain-diameter-mm {} give T* = (Δu_rms/Δt)²/(g d) below \
                 the smallest number (Δu_rms = {} mm): give values of realistic magnitude",
                short_number(a.dt_ms.unwrap_or(0.0)),
                short_number(a.grain_diameter_mm.unwrap_or(0.0)),
                short_number(r.du_rms_mm)
            )));
        }
        rows.push(r);
    }
    if let Some(path) = &a.output {
        let mut out = String::from("v [mm],n,n_err,du_rms [mm],du_rms_err [mm],T,T_err,points\n");
        for r in &rows {
            let _ = writeln!(
                out,
                "{},{:.8e},{:.3e},{:.8e},{:.3e},{},{},{}",
                r.v,
                r.density,
                r.density_err,
                r.du_rms_mm,
                r.du_rms_err_mm,
                r.temperature.map_or(String::new(), |t| format!("{t:.6e}")),
                r.temperature_err
                    .map_or(String::new(), |t| format!("{t:.3e}")),
                r.points
            );
        }
        write_atomic(path, out.as_bytes())?;
    }
    match a.format {
        Format::Json => out!("{}", serde_json::to_string(&rows).map_err(data_error)?),
        Format::Text => {
            out!(
                "{:>11} {:>12} {:>10} {:>12} {:>10} {:>10} {:>9} {:>6}",
                "height [mm]",
                "n",
                "± n",
                "Δu_rms [mm]",
                "±",
                "T*",
                "± T*",
                "points"
            );
            for r in &rows {
                out!(
                    "{:>11} {:>12.5e} {:>10.2e} {:>12.5e} {:>10.2e} {:>10} {:>9} {:>6}",
                    decimals(r.v, 3),
                    r.density,
                    r.density_err,
                    r.du_rms_mm,
                    r.du_rms_err_mm,
                    r.temperature.map_or("-".into(), |t| decimals(t, 4)),
                    r.temperature_err.map_or("-".into(), |t| decimals(t, 4)),
                    r.points
                );
            }
            if rows.iter().any(|r| r.temperature.is_none()) {
                out!(
                    "T*: - where not computed; give --dt-ms and --grain-diameter-mm for \
                     T_u* = (Δu_rms/Δt)²/(g d)"
                );
            }
        }
    }
    Ok(())
}

/// `granhydro nmr propagator`: p(Δu, v) by Fourier transform.
fn nmr_propagator(a: PropagatorArgs) -> Result<(), CliError> {
    check_outputs(&[("--output", Some(&a.output))], &[&a.data])?;
    crate::limits::check_points("--points", a.points, 3)?;
    let slices = read_qspace(&a.data).map_err(data_error)?;
    let mut out = String::from("v [mm],du [mm],p\n");
    for s in &slices {
        let du = displacement_grid(s, a.points)
            .map_err(|why| CliError::Input(format!("{}: {why}", a.data.display())))?;
        for (u, p) in du.iter().zip(propagator(s, &du)) {
            let _ = writeln!(out, "{},{:.8e},{:.8e}", s.v, u, p);
        }
    }
    write_atomic(&a.output, out.as_bytes())?;
    warn!(
        "wrote {} slices × {} displacements to {}",
        slices.len(),
        a.points,
        a.output.display()
    );
    Ok(())
}

/// What the text prints where a fit gives no standard error (a singular covariance); the JSON
/// has null there.
const UNDETERMINED: &str = "undetermined";

/// A fitted number for a text table, right-aligned in `width` with `precision` decimals, or
/// "undetermined" where there is none: never NaN.
fn number_or_undetermined(x: Option<f64>, width: usize, precision: usize) -> String {
    match x.filter(|x| x.is_finite()) {
        Some(x) => format!("{:>width$}", decimals(x, precision)),
        None => format!("{UNDETERMINED:>width$}"),
    }
}

/// One height slice of `nmr alpha`: the fitted α and σ_α with their standard errors.
struct AlphaRow {
    v: f64,
    alpha: Option<f64>,
    alpha_err: Option<f64>,
    sigma: Option<f64>,
    sigma_err: Option<f64>,
    center: Option<f64>,
    reduced_chi2: f64,
}

impl AlphaRow {
    /// The row as a point of the α figure: (v, α, σ of α), where α was fitted.
    fn point(&self) -> Option<(f64, f64, Option<f64>)> {
        Some((self.v, self.alpha?, self.alpha_err))
    }

    /// The row as JSON: missing (or non-finite) numbers are null.
    fn json(&self) -> serde_json::Value {
        let finite = |x: Option<f64>| x.filter(|x| x.is_finite());
        json!({
            "v": self.v,
            "alpha": finite(self.alpha), "alpha_err": finite(self.alpha_err),
            "sigma": finite(self.sigma), "sigma_err": finite(self.sigma_err),
            "center": finite(self.center),
            "reduced_chi2": finite(Some(self.reduced_chi2)),
        })
    }
}

/// The fits of `nmr alpha`, one per height slice, in the order of the file.
fn alpha_rows(t: &Table, scale: f64) -> Result<Vec<AlphaRow>, CliError> {
    let mut vs: Vec<f64> = Vec::new();
    for r in 0..t.rows() {
        let v = t.get(r, "v");
        if !vs.contains(&v) {
            vs.push(v);
        }
    }
    let mut rows = Vec::new();
    for &v in &vs {
        let idx: Vec<usize> = (0..t.rows()).filter(|&r| t.get(r, "v") == v).collect();
        let curve = Curve {
            x: idx.iter().map(|&r| t.get(r, "du") * scale).collect(),
            y: idx.iter().map(|&r| t.get(r, "p")).collect(),
            err: t
                .has("p_err")
                .then(|| idx.iter().map(|&r| t.get(r, "p_err")).collect()),
        };
        let f = fit_stretched_exponential(&curve)
            .map_err(|e| CliError::Numerical(format!("slice at height v = {v} mm: {e}")))?;
        rows.push(AlphaRow {
            v,
            alpha: f.value("alpha"),
            alpha_err: f.stderr("alpha"),
            sigma: f.value("sigma"),
            sigma_err: f.stderr("sigma"),
            center: f.value("center"),
            reduced_chi2: f.reduced_chi2,
        });
    }
    Ok(rows)
}

/// `granhydro nmr alpha`: the stretched-exponential fit per slice.
fn nmr_alpha(a: AlphaArgs) -> Result<(), CliError> {
    check_outputs(&[("--plot", a.plot.as_deref())], &[&a.data])?;
    if let Some(dt) = a.dt_ms {
        granhydro_experiment::positive("dt-ms", dt).map_err(data_error)?;
    }
    let t = read_table(&a.data, &["v", "du", "p"], &["p_err"])?;
    let scale = a.dt_ms.map_or(1.0, |dt| 100.0 / dt); // mm/ms = m/s → cm/s
    let rows = alpha_rows(&t, scale)?;
    let json: Vec<serde_json::Value> = rows.iter().map(AlphaRow::json).collect();
    if let Some(path) = &a.plot {
        let points: Vec<_> = rows.iter().filter_map(AlphaRow::point).collect();
        write_atomic(path, alpha_svg(&points, a.plot_size)?.as_bytes())?;
    }
    match a.format {
        Format::Json => out!("{}", serde_json::Value::Array(json)),
        Format::Text => {
            let unit = if a.dt_ms.is_some() { "cm/s" } else { "mm" };
            out!(
                "{:>11} {:>12} {:>12} {:>12} {:>12}",
                "height [mm]",
                "α",
                "± α",
                format!("σ_α [{unit}]"),
                "±"
            );
            for r in &rows {
                out!(
                    "{:>11.3} {} {} {} {}",
                    r.v,
                    number_or_undetermined(r.alpha, 12, 4),
                    number_or_undetermined(r.alpha_err, 12, 4),
                    number_or_undetermined(r.sigma, 12, 5),
                    number_or_undetermined(r.sigma_err, 12, 5)
                );
            }
            if rows
                .iter()
                .any(|r| r.alpha_err.is_none() || r.sigma_err.is_none())
            {
                out!("{UNDETERMINED}: the fit's covariance is singular there (null in JSON)");
            }
        }
    }
    Ok(())
}

/// `granhydro nmr cylinder`: the effective tube diameter.
fn nmr_cylinder(a: CylinderArgs) -> Result<(), CliError> {
    let t = read_table(&a.data, &["x", "p"], &["p_err"])?;
    let rows = 0..t.rows();
    let curve = Curve {
        x: rows.clone().map(|r| t.get(r, "x")).collect(),
        y: rows.clone().map(|r| t.get(r, "p")).collect(),
        err: t
            .has("p_err")
            .then(|| rows.clone().map(|r| t.get(r, "p_err")).collect()),
    };
    let f = fit_cylinder(&curve, a.sphere_diameter_mm).map_err(|e| match e {
        FitError::Invalid(_) => CliError::Input(format!("{}: {e}", a.data.display())),
        _ => CliError::Numerical(format!("{}: {e}", a.data.display())),
    })?;
    let finite = |x: Option<f64>| x.filter(|x| x.is_finite());
    let v = json!({
        "diameter_mm": finite(f.value("diameter")),
        "diameter_err_mm": finite(f.stderr("diameter")),
        "amplitude": finite(f.value("amplitude")), "center_mm": finite(f.value("center")),
        "sphere_diameter_mm": a.sphere_diameter_mm,
        "reduced_chi2": finite(Some(f.reduced_chi2)), "weighted": curve.err.is_some(),
    });
    match a.format {
        Format::Json => out!("{v}"),
        Format::Text => out!(
            "effective tube diameter D = {} ± {} mm (δ = {} mm, centre {} mm, reduced χ² {}{})",
            number_or_undetermined(f.value("diameter"), 0, 4),
            number_or_undetermined(f.stderr("diameter"), 0, 4),
            a.sphere_diameter_mm,
            number_or_undetermined(f.value("center"), 0, 4),
            number_or_undetermined(Some(f.reduced_chi2), 0, 3),
            if curve.err.is_some() {
                ""
            } else {
                ", unweighted"
            }
        ),
    }
    Ok(())
}
