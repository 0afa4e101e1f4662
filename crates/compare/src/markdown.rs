//! `REPORT.md`, its figures (`figures/*.svg`) and `report.json`: the numbers of a
//! [`Report`], each with its statistical uncertainty, and the figures of the comparison.

use crate::CompareError;
use crate::bed::PACKING_FRACTION;
use crate::bed::{Bin, Observable, SimBed, read_velocities};
use crate::fit::{BEST_FLOOR_RANGE, FittedGroup, PREDICTED_FLOOR, residual_counts};
use crate::{Group, Report};
use granhydro_experiment::mfp::{crossover_time_ms, mean_free_path};
use granhydro_experiment::nmr::{read_qspace, reduce_slice};
use granhydro_experiment::shapes::{Curve, fit_stretched_exponential};
use granhydro_fit::study::StudyModel;
use granhydro_fit::synth::model_at;
use granhydro_plot::{XyFigure, XySeries, fit_svg, xy_svg};
use serde_json::json;
use std::fmt::Write as _;

/// The study's ⟨v_i⟩/v0 (Huan et al. 2004, Table I) by (N, Γ).
const STUDY_RATIOS: [(usize, f64, f64); 4] = [
    (45, 15.0, 0.185),
    (60, 15.0, 0.143),
    (80, 15.0, 0.110),
    (60, 18.0, 0.168),
];

/// Velocity slices with fewer grain-samples are not fitted for α.
const MIN_ALPHA_SAMPLES: f64 = 1e4;
/// Bins above this height scale are left out of the anisotropy and pull figures: n below.
const MIN_FIGURE_DENSITY: f64 = 1e-3;

/// `value ± err` with the error to two significant digits and the value to match.
pub fn pm(value: f64, err: Option<f64>) -> String {
    match err.filter(|e| e.is_finite() && *e > 0.0) {
        Some(e) => {
            let digits = (1 - e.log10().floor() as i32).clamp(0, 8) as usize;
            format!("{value:.digits$} ± {e:.digits$}")
        }
        None => format!("{value:.4}"),
    }
}

/// The figures of a report: (file name under `figures/`, SVG document), in the order drawn.
pub type Figures = Vec<(String, String)>;

/// REPORT.md and its figures.
pub fn markdown(report: &Report) -> Result<(String, Figures), CompareError> {
    let mut figures = Figures::new();
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# granhydro against the event-driven simulation\n\n\
         Written by `granhydro report` (regenerate with `bash examples/report/run.sh`; the \
         simulations behind it with `bash examples/report/simulate.sh --force`). Every number \
         below is computed from the cached simulation outputs in `data/`; ± is one standard \
         error (fits: the curvature of χ² at its minimum; simulated profiles: block averages).\n"
    );
    section_beds(&mut md, report);
    section_errors(&mut md, report);
    for g in &report.groups {
        section_group(&mut md, report, g, &mut figures)?;
    }
    crate::thermal::section(&mut md, report, &mut figures)?;
    crate::floor::section(&mut md, report);
    section_impact(&mut md, report);
    section_profiles(&mut md, report, &mut figures)?;
    section_alpha(&mut md, report, &mut figures)?;
    section_nmr(&mut md, report, &mut figures)?;
    section_findings(&mut md, report);
    if let Some(notes) = &report.notes {
        md.push_str(notes);
    }
    Ok((md, figures))
}

/// `report.json`: the bound on the Knudsen number and, per group, its beds, fits and
/// predictions.
pub fn json(report: &Report) -> serde_json::Value {
    let groups: Vec<_> = report
        .groups
        .iter()
        .map(|g| group_json(report, g))
        .collect();
    json!({
        "knudsen_max": report.knudsen_max,
        "groups": groups,
        "predictions": predictions_json(report),
        "floor_condition": crate::floor::json(report),
    })
}

/// One object per (model variant, bed) of every group: the prediction with nothing fitted (true
/// ε, z0 = 1/2; the variant's sinks and heat input) and its RMS relative deviations over the
/// fitted heights.
fn predictions_json(report: &Report) -> Vec<serde_json::Value> {
    let mut out = Vec::new();
    for g in report.groups.iter().flat_map(Group::with_thermal) {
        let observable = observable_name(g.observable);
        for (variant, per_closure) in crate::fit::VARIANTS.iter().zip(&g.prediction_errors) {
            let (sink, floor) = (sink_name(variant.sink), floor_name(variant.floor));
            let temperatures = temperatures_name(variant.temperatures);
            for (c, per_bed) in report.closures.iter().zip(per_closure) {
                let name = format!(
                    "{c} / {sink} / {floor} at z0 = {PREDICTED_FLOOR} / {temperatures} / \
                     {observable} T"
                );
                for (b, e) in g.beds.iter().zip(per_bed) {
                    let (rms_n, rms_t, error) = match e {
                        Ok(e) => (Some(e.rms_n), Some(e.rms_t), None),
                        Err(why) => (None, None, Some(why)),
                    };
                    let ok = e.as_ref().ok();
                    out.push(json!({
                        "variant": name, "closure": c, "sink": sink, "floor_condition": floor,
                        "temperature_model": temperatures,
                        "observable": observable, "group": g.name, "bed": b.name,
                        "heat_input": ok.map(|e| e.heat_input),
                        "rms_n": rms_n, "rms_T": rms_t, "error": error,
                        "rms_Tz": ok.and_then(|e| e.rms_t_z), "rms_Tx": ok.and_then(|e| e.rms_t_x),
                    }));
                }
            }
        }
    }
    out
}

/// How report.json names a floor condition.
pub(crate) fn floor_name(f: crate::fit::FloorCondition) -> &'static str {
    match f {
        crate::fit::FloorCondition::Simulated => "simulated heat input",
        crate::fit::FloorCondition::Kinetic => "kinetic floor condition",
        crate::fit::FloorCondition::SmallAmplitude => "small-amplitude floor condition",
    }
}

/// How report.json names a model's sinks.
pub(crate) fn sink_name(s: crate::fit::SinkChoice) -> &'static str {
    match s {
        crate::fit::SinkChoice::None => "no energy sink",
        crate::fit::SinkChoice::SideWall => "side wall",
    }
}

/// How report.json names a temperature model.
pub(crate) fn temperatures_name(t: crate::fit::Temperatures) -> &'static str {
    match t {
        crate::fit::Temperatures::One => "one temperature",
        crate::fit::Temperatures::Two => "two temperatures",
    }
}

/// A variant in a table or a legend: "side wall, kinetic floor condition, two temperatures".
pub(crate) fn variant_label(v: crate::fit::Variant) -> String {
    format!(
        "{}, {}, {}",
        sink_name(v.sink),
        floor_name(v.floor),
        temperatures_name(v.temperatures)
    )
}

/// How report.json names an observable.
pub(crate) fn observable_name(o: Observable) -> &'static str {
    match o {
        Observable::AllPhase => "all-phase",
        Observable::Thermal => "thermal",
    }
}

fn all_beds(report: &Report) -> impl Iterator<Item = (&Group, usize, &SimBed)> {
    report
        .groups
        .iter()
        .flat_map(|g| g.beds.iter().enumerate().map(move |(i, b)| (g, i, b)))
}

fn section_beds(md: &mut String, report: &Report) {
    let _ = writeln!(
        md,
        "## The beds and the heights a fit takes\n\n\
         A fit takes the bins whose lower edge lies above the floor's reach A* + 1/2 (grain \
         centres above the floor's mean surface) and whose local Knudsen number \
         Kn = λ*/H_p (mean free path of eq. (B1) over the pressure scale height, from the \
         simulated column mass) stays at or below {} from there up: the continuum region. \
         The rule and its reasons are in `crates/compare/src/bed.rs`.\n\n\
         | bed | N | ε | Γ | n_A* | A* [d] | fitted z [d] | bins | mass fitted | Kn at top | impulse balance | power balance |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|",
        report.knudsen_max
    );
    for (g, i, b) in all_beds(report) {
        let f = &g.fitted[i];
        let (lo, hi) = (&b.bins[f[0]], &b.bins[f[f.len() - 1]]);
        let mass: f64 = f.iter().map(|&k| b.bins[k].n * b.bin_width).sum();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.1} | {:.3} | {:.3} | {:.2}–{:.2} | {} | {:.1} % | {:.2} | {:+.1e} | {:+.1e} |",
            b.name,
            b.particles,
            b.restitution,
            b.gamma(),
            b.area_density(),
            b.amplitude,
            lo.z,
            hi.z,
            f.len(),
            100.0 * mass / b.area_density(),
            hi.knudsen.unwrap_or(f64::NAN),
            b.floor.impulse_balance_error,
            b.floor.energy_balance_error,
        );
    }
    md.push('\n');
}

/// Standardized differences of two runs' profiles: (count, RMS) for n and for T over the bins
/// both resolve with n above [`MIN_FIGURE_DENSITY`].
fn seed_pulls(a: &SimBed, b: &SimBed) -> ((usize, f64), (usize, f64)) {
    let mut dn = Vec::new();
    let mut dt = Vec::new();
    for x in &a.bins {
        let Some(y) = b.bins.iter().find(|y| (y.z - x.z).abs() < 1e-6) else {
            continue;
        };
        if x.n < MIN_FIGURE_DENSITY || y.n < MIN_FIGURE_DENSITY {
            continue;
        }
        dn.push((x.n - y.n) / x.n_err.hypot(y.n_err));
        dt.push((x.temperature() - y.temperature()) / x.t_err.hypot(y.t_err));
    }
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
    ((dn.len(), rms(&dn)), (dt.len(), rms(&dt)))
}

fn section_errors(md: &mut String, report: &Report) {
    let Some((a, b)) = &report.seeds else { return };
    let ((nn, rn), (nt, rt)) = seed_pulls(a, b);
    let _ = writeln!(
        md,
        "## Are the simulated error bars honest?\n\n\
         The profiles' errors are standard errors of block means (40 blocks of 15 s; the bed \
         forgets its state within a few vibration periods, 0.02 s each, so the block means are \
         independent). Two runs of `{}` with different seeds test them: the difference of the \
         two runs in a bin over the combined error is a standard normal variable if the errors \
         are right. Over the {nn} bins with n* > {MIN_FIGURE_DENSITY} its RMS is **{rn:.2}** for n \
         and **{rt:.2}** for T (over {nt} bins; expected 1, with a sampling spread of about \
         {:.2}). An error estimated from 40 blocks is itself uncertain by 1/√78 ≈ 11 %, which \
         the fits' χ² statistics ignore; neighbouring bins and n and T of one bin are correlated \
         (the same grains), which the fits also ignore, so the quoted fit errors are somewhat \
         optimistic.\n",
        a.name,
        (0.5 / nn.max(1) as f64).sqrt()
    );
}

fn group_json(report: &Report, g: &Group) -> serde_json::Value {
    let fits = |v: &[crate::fit::ClosureFit]| {
        v.iter()
            .map(|c| match &c.outcome {
                Ok(f) => json!({
                    "closure": c.closure,
                    "chi2": f.fit.result.chi2, "dof": f.fit.result.dof,
                    "reduced_chi2": f.fit.result.reduced_chi2,
                    "aic": f.fit.result.aic, "bic": f.fit.result.bic,
                    "bed_chi2": f.bed_chi2,
                    "parameters": f.fit.result.parameters.iter().map(|p| json!({
                        "name": p.name, "value": p.value, "stderr": p.stderr,
                    })).collect::<Vec<_>>(),
                    "warnings": f.fit.warnings,
                }),
                Err(e) => json!({ "closure": c.closure, "error": e }),
            })
            .collect::<Vec<_>>()
    };
    let predictions: Vec<_> = report
        .closures
        .iter()
        .zip(&g.predictions)
        .map(|(c, p)| {
            json!({ "closure": c, "beds": p.iter().map(|r| match r {
                Ok(p) => json!({ "chi2": p.chi2, "best_floor": p.best_floor, "best_chi2": p.best_chi2 }),
                Err(e) => json!({ "error": e }),
            }).collect::<Vec<_>>() })
        })
        .collect();
    let observable = observable_name(g.observable);
    let mut j = json!({
        "name": g.name,
        "observable": observable,
        "true_restitution": g.beds[0].restitution,
        "beds": g.beds.iter().map(|b| json!({
            "name": b.name, "heat_input": b.floor.heat_input, "power_input": b.floor.power_input,
            "impact_velocity": b.floor.impact_velocity, "area_density": b.area_density(),
        })).collect::<Vec<_>>(),
        "residuals": residual_counts(&g.free),
        "fits_free": fits(&g.fits_free),
        "fits_fixed": fits(&g.fits_fixed),
        "fits_side_wall": match &g.fits_wall {
            Ok(f) => json!(fits(f)),
            Err(why) => json!({ "error": why }),
        },
        "fits_two_temperature": match &g.fits_two {
            Some(Ok(f)) => json!(fits(f)),
            Some(Err(why)) => json!({ "error": why }),
            None => serde_json::Value::Null,
        },
        "predictions": predictions,
    });
    if let Some(t) = &g.thermal {
        j["thermal"] = group_json(report, t);
    }
    j
}

fn section_group(
    md: &mut String,
    report: &Report,
    g: &Group,
    figures: &mut Figures,
) -> Result<(), CompareError> {
    let truth = g.beds[0].restitution;
    let _ = writeln!(
        md,
        "## {}: joint fits (true ε = {truth})\n\n\
         Every closure fitted to the beds {} at once: per bed z0 and q0*, one shared ε. \
         Study files: `fits/{}/study.toml` (ε free) and `study-fixed.toml` (ε fixed). σ is the \
         fit's standard error from the simulated error bars; where χ²/dof ≫ 1 the model is \
         wrong beyond the statistics and σ·√(χ²/dof) (the error inflated until χ²/dof = 1) is \
         the more honest scale of ε's uncertainty, though a bias of that size is no statistical \
         error at all.\n\n\
         | closure | χ² (ε free) | dof | χ²/dof | AIC | BIC | fitted ε | (ε − ε_true)/σ | σ·√(χ²/dof) | χ² (ε fixed) | χ²/dof | AIC | BIC |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|",
        g.title,
        g.beds
            .iter()
            .map(|b| format!("`{}`", b.name))
            .collect::<Vec<_>>()
            .join(", "),
        g.name
    );
    for (free, fixed) in g.fits_free.iter().zip(&g.fits_fixed) {
        let eps = match &free.outcome {
            Ok(f) => {
                let p = &f.fit.result.parameters[0];
                let pull = p.stderr.map_or(f64::NAN, |s| (p.value - truth) / s);
                let scaled = p
                    .stderr
                    .map_or(f64::NAN, |s| s * f.fit.result.reduced_chi2.sqrt());
                format!("{} | {pull:+.1} | {scaled:.1e}", pm(p.value, p.stderr))
            }
            Err(_) => " | | ".into(),
        };
        let [c2, dof, red, aic, bic] = fit_columns(&free.outcome);
        let [f2, _, fred, faic, fbic] = fit_columns(&fixed.outcome);
        let _ = writeln!(
            md,
            "| {} | {c2} | {dof} | {red} | {aic} | {bic} | {eps} | {f2} | {fred} | {faic} | {fbic} |",
            free.closure
        );
    }
    for c in g.fits_free.iter().chain(&g.fits_fixed) {
        match &c.outcome {
            Err(e) => {
                let _ = writeln!(md, "\n- `{}` failed: {e}", c.closure);
            }
            Ok(f) if !f.fit.warnings.is_empty() => {
                let _ = writeln!(
                    md,
                    "\n- `{}`{}: {}",
                    c.closure,
                    if f.fit.result.parameters[0].fixed {
                        " (ε fixed)"
                    } else {
                        ""
                    },
                    f.fit.warnings.join("; ")
                );
            }
            Ok(_) => {}
        }
    }
    md.push('\n');
    variants_table(md, report, g);
    for (i, b) in g.beds.iter().enumerate() {
        bed_table(md, report, g, i, b);
    }
    prediction_figure(md, report, g, figures)?;
    let ok: Vec<_> = g
        .fits_free
        .iter()
        .filter_map(|c| c.outcome.as_ref().ok().map(|f| f.fit.clone()))
        .collect();
    if !ok.is_empty() {
        let name = format!("fit-{}.svg", g.name);
        figures.push((name.clone(), fit_svg(&g.free, &ok, None)?));
        let _ = writeln!(
            md,
            "![the fitted heights of {} with every closure (ε free)](figures/{name})\n",
            g.title
        );
    }
    Ok(())
}

/// The simulated n and T of the group's first bed (every height above the floor's reach with
/// n* ≥ [`MIN_FIGURE_DENSITY`]) with each closure's prediction (true ε, simulated q0*, z0 =
/// [`PREDICTED_FLOOR`]).
fn prediction_figure(
    md: &mut String,
    report: &Report,
    g: &Group,
    figures: &mut Figures,
) -> Result<(), CompareError> {
    let b = &g.beds[0];
    let shown: Vec<_> = b
        .bins
        .iter()
        .filter(|x| x.n >= MIN_FIGURE_DENSITY && x.z - 0.5 * b.bin_width >= b.floor_reach())
        .collect();
    let mut n_series = vec![XySeries {
        label: "simulation".into(),
        points: shown.iter().map(|x| (x.z, x.n, Some(x.n_err))).collect(),
        line: false,
    }];
    let mut t_series = vec![XySeries {
        label: "simulation".into(),
        points: shown
            .iter()
            .map(|x| (x.z, x.temperature(), Some(x.t_err)))
            .collect(),
        line: false,
    }];
    for name in &report.closures {
        let Ok(model) = StudyModel::new(&g.fixed, Some(name)) else {
            continue;
        };
        let Ok(profile) = model.profile(0, b.restitution, Some(b.floor.heat_input)) else {
            continue;
        };
        let at = |k: usize| -> Vec<(f64, f64, Option<f64>)> {
            shown
                .iter()
                .filter_map(|x| {
                    let m = model_at(&profile, x.z, PREDICTED_FLOOR)?;
                    Some((x.z, if k == 0 { m.0 } else { m.1 }, None))
                })
                .collect()
        };
        n_series.push(XySeries {
            label: name.clone(),
            points: at(0),
            line: true,
        });
        t_series.push(XySeries {
            label: name.clone(),
            points: at(1),
            line: true,
        });
    }
    let t_max = shown.iter().map(|x| x.temperature()).fold(0.0, f64::max);
    for (quantity, series, range, y) in [
        ("density", n_series, None, "n* [grains per d³]"),
        (
            "temperature",
            t_series,
            Some((0.0, 1.5 * t_max)),
            "T* [m g d]",
        ),
    ] {
        let fig = XyFigure {
            title: format!(
                "{}: predicted {quantity} (true ε, simulated q0*, nothing fitted)",
                b.name
            ),
            x_label: "height z [d]".into(),
            y_label: y.into(),
            series,
            references: Vec::new(),
            y_range: range,
            notes: Vec::new(),
        };
        let name = format!("predicted-{}-{quantity}.svg", b.name);
        figures.push((name.clone(), xy_svg(&fig, None)?));
        let _ = writeln!(
            md,
            "![predicted {quantity} of {}](figures/{name})\n",
            b.name
        );
    }
    Ok(())
}

/// How the joint fit (ε free) depends on the height rule.
fn variants_table(md: &mut String, report: &Report, g: &Group) {
    let _ = writeln!(
        md,
        "How the fitted ε (χ²/dof in brackets) depends on the rule for the fitted heights: the \
         lower cut raised by a margin above the floor's reach, the bound on Kn varied.\n\n\
         | lower cut | Kn ≤ | residuals | {} |\n|---|---|---|{}",
        report.closures.join(" | "),
        "---|".repeat(report.closures.len())
    );
    for v in &g.variants {
        let residuals = v
            .fits
            .iter()
            .find_map(|f| f.as_ref().ok().map(|f| f.residuals.to_string()))
            .unwrap_or_default();
        let cells: Vec<String> = v
            .fits
            .iter()
            .map(|f| match f {
                Ok(f) => format!("{} ({:.0})", pm(f.restitution, f.stderr), f.reduced_chi2),
                Err(_) => "failed".into(),
            })
            .collect();
        let _ = writeln!(
            md,
            "| A* + 1/2 + {} | {} | {residuals} | {} |",
            v.rule.0,
            v.rule.1,
            cells.join(" | ")
        );
    }
    md.push('\n');
}

/// χ², dof, χ²/dof, AIC and BIC of a fit as table cells.
fn fit_columns(f: &Result<FittedGroup, String>) -> [String; 5] {
    match f {
        Ok(f) => {
            let r = &f.fit.result;
            [
                format!("{:.1}", r.chi2),
                r.dof.to_string(),
                format!("{:.2}", r.reduced_chi2),
                format!("{:.1}", r.aic),
                format!("{:.1}", r.bic),
            ]
        }
        Err(_) => [
            "failed".into(),
            String::new(),
            String::new(),
            String::new(),
            String::new(),
        ],
    }
}

fn bed_table(md: &mut String, report: &Report, g: &Group, i: usize, b: &SimBed) {
    let points = residual_counts(&g.free)[i];
    let _ = writeln!(
        md,
        "**{}** — simulated q0* = (P − floor loss)/area = {:.4} (P/area = {:.4}; {} residuals). χ²_b is the bed's share of χ² (per \
         residual); the per-bed AIC χ²_b + 4 ranks closures as χ²_b does. The prediction takes \
         the true ε and the simulated q0*, nothing fitted, with z0 = {PREDICTED_FLOOR} (and with \
         the best z0 alone, searched from {} d to A* + 1/2 + {} d).\n\n\
         | closure | fitted q0* | q0*/q0*_sim | z0 [d] | χ²_b/res (ε free) | χ²_b/res (ε fixed) | predicted χ²_b/res | best z0 | χ²_b/res there |\n\
         |---|---|---|---|---|---|---|---|---|",
        b.name,
        b.floor.heat_input,
        b.floor.power_input / b.area,
        points,
        BEST_FLOOR_RANGE.0,
        BEST_FLOOR_RANGE.1
    );
    let at = g.free.layout()[i];
    for (k, c) in report.closures.iter().enumerate() {
        let free = g.fits_free[k].outcome.as_ref().ok();
        let fixed = g.fits_fixed[k].outcome.as_ref().ok();
        let q = free.map_or(" | ".into(), |f| {
            let (value, stderr) = f.fit.heat_input_estimate(i);
            format!(
                "{} | {}",
                pm(value, stderr),
                pm(
                    value / b.floor.heat_input,
                    stderr.map(|s| s / b.floor.heat_input)
                )
            )
        });
        let z = free.map_or(String::new(), |f| {
            let p = &f.fit.result.parameters[at.floor];
            pm(p.value, p.stderr)
        });
        let per = |f: Option<&FittedGroup>| {
            f.map_or("failed".into(), |f| {
                format!("{:.2}", f.bed_chi2[i] / points as f64)
            })
        };
        let pred = match &g.predictions[k][i] {
            Ok(p) => format!(
                "{:.1} | {:.2} | {:.2}",
                p.chi2 / points as f64,
                p.best_floor,
                p.best_chi2 / points as f64
            ),
            Err(_) => "failed | | ".into(),
        };
        let _ = writeln!(
            md,
            "| {c} | {q} | {z} | {} | {} | {pred} |",
            per(free),
            per(fixed)
        );
    }
    md.push('\n');
}

fn section_impact(md: &mut String, report: &Report) {
    let _ = writeln!(
        md,
        "## The floor's power and the impact velocity\n\n\
         P is the simulated floor power input (units m g^{{3/2}} d^{{1/2}}), q0*_sim = (P − floor \
         loss)/area the heat the grains receive. The study infers ⟨v_i⟩ = P/(2 N m g) from its \
         fitted q0* (⟨v_i⟩* = q0*/(2 n_A*)); the simulation measures the impulse-weighted floor \
         velocity at impact ⟨V⟩_Δp = Σ V Δp / Σ Δp directly. The floor's work is Σ V Δp, so \
         P = (impulse rate) ⟨V⟩_Δp = N m g ⟨V⟩_Δp in a steady state for any floor restitution \
         (docs/physics/model.md §3.4): the columns P/(2Nmg) and ⟨V⟩_Δp/2 agree up to the \
         impulse balance, and the study's ⟨v_i⟩ is half the impulse-weighted floor velocity. \
         The test of the study's inference is its last columns: the ⟨v_i⟩ a fitted q0* implies \
         against the simulated one. Velocities in (g d)^{{1/2}}; v0 = A ω the peak floor velocity. The fitted q0* \
         is Garzó–Dufty's (ε free).\n\n\
         | bed | P | q0*_sim | fitted q0* | ⟨V⟩_Δp (direct) | P/(2Nmg) | ⟨V⟩_Δp/2 | fitted q0*/(2n_A*) | v0 | ⟨V⟩_Δp/(2v0) | fitted ⟨v_i⟩/v0 | study's ⟨v_i⟩/v0 |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for (g, i, b) in all_beds(report) {
        let gd = report.closures.iter().position(|c| c == "garzo-dufty");
        let fitted = gd
            .and_then(|k| g.fits_free[k].outcome.as_ref().ok())
            .map(|f| f.fit.heat_input_estimate(i));
        let na = b.area_density();
        let v0 = b.peak_floor_velocity();
        let study = STUDY_RATIOS
            .iter()
            .find(|s| s.0 == b.particles && (s.1 - b.gamma()).abs() < 0.05 && b.restitution == 0.87)
            .map_or("—".into(), |s| format!("{}", s.2));
        let _ = writeln!(
            md,
            "| {} | {:.2} | {:.3} | {} | {:.3} | {:.3} | {:.3} | {} | {:.3} | {:.3} | {} | {study} |",
            b.name,
            b.floor.power_input,
            b.floor.heat_input,
            fitted.map_or("—".into(), |(q, se)| pm(q, se)),
            b.floor.impact_velocity,
            b.floor.power_input / (2.0 * b.particles as f64),
            b.floor.impact_velocity / 2.0,
            fitted.map_or("—".into(), |(q, se)| pm(
                q / (2.0 * na),
                se.map(|s| s / (2.0 * na))
            )),
            v0,
            b.floor.impact_velocity / (2.0 * v0),
            fitted.map_or("—".into(), |(q, se)| pm(
                q / (2.0 * na * v0),
                se.map(|s| s / (2.0 * na * v0))
            )),
        );
    }
    md.push('\n');
}

/// The bins the report's figures show: above the floor's reach, with n* ≥
/// [`MIN_FIGURE_DENSITY`].
pub(crate) fn shown_bins(b: &SimBed) -> Vec<&Bin> {
    b.bins
        .iter()
        .filter(|x| x.n >= MIN_FIGURE_DENSITY && x.z - 0.5 * b.bin_width >= b.floor_reach())
        .collect()
}

/// Per bed, the series of the profile figures: T_z/T_x with its error, the local Knudsen
/// number, and the temperature pulls of the bed's best closure.
fn profile_series(report: &Report) -> (Vec<XySeries>, Vec<XySeries>, Vec<XySeries>) {
    let mut aniso = Vec::new();
    let mut kn = Vec::new();
    let mut pulls = Vec::new();
    for (g, i, b) in all_beds(report) {
        let shown = shown_bins(b);
        aniso.push(XySeries {
            label: b.name.clone(),
            points: shown
                .iter()
                .map(|x| {
                    let r = x.t_z / x.t_x;
                    (
                        x.z,
                        r,
                        Some(r * (x.t_z_err / x.t_z).hypot(x.t_x_err / x.t_x)),
                    )
                })
                .collect(),
            line: false,
        });
        kn.push(XySeries {
            label: b.name.clone(),
            points: shown
                .iter()
                .filter_map(|x| Some((x.z, x.knudsen?, None)))
                .collect(),
            line: true,
        });
        let best = best_closure(g, i);
        if let Some((k, f)) = best {
            let (profile, z0) = (&f.fit.profiles[i], f.fit.floor(i));
            pulls.push(XySeries {
                label: format!("{} ({})", b.name, report.closures[k]),
                points: shown
                    .iter()
                    .filter_map(|x| {
                        let (_, t) = model_at(profile, x.z, z0)?;
                        Some((x.z, (t - x.temperature()) / x.t_err, None))
                    })
                    .collect(),
                line: true,
            });
        }
    }
    (aniso, kn, pulls)
}

/// Figures of the simulated profiles: T_z/T_x, the local Knudsen number and the pulls of the
/// best closure's fit against height.
fn section_profiles(
    md: &mut String,
    report: &Report,
    figures: &mut Figures,
) -> Result<(), CompareError> {
    let (aniso, kn, pulls) = profile_series(report);
    let fig =
        |title: &str, y: &str, series: Vec<XySeries>, refs: Vec<(f64, String)>, range| XyFigure {
            title: title.into(),
            x_label: "height z [d]".into(),
            y_label: y.into(),
            series,
            references: refs,
            y_range: range,
            notes: Vec::new(),
        };
    let list = [
        (
            "anisotropy.svg",
            fig(
                "temperature anisotropy T_z/T_x against height",
                "T_z / T_x",
                aniso,
                vec![(1.0, "isotropic".into())],
                None,
            ),
        ),
        (
            "knudsen.svg",
            fig(
                "local Knudsen number λ*/H_p against height",
                "Kn",
                kn,
                vec![(report.knudsen_max, "the fit's bound".into())],
                Some((0.0, 3.0 * report.knudsen_max)),
            ),
        ),
        (
            "pulls.svg",
            fig(
                "temperature pulls (model − simulation)/σ of each bed's best closure",
                "pull of T",
                pulls,
                vec![(0.0, "perfect".into())],
                Some((-30.0, 30.0)),
            ),
        ),
    ];
    for (name, f) in &list {
        figures.push((name.to_string(), xy_svg(f, None)?));
    }
    let _ = writeln!(
        md,
        "## Profiles: anisotropy, rarefaction, where the fits fail\n\n\
         Above the floor's reach, bins with n* ≥ {MIN_FIGURE_DENSITY}. The pulls are those of \
         each bed's best closure (smallest χ²_b, ε free) over every shown height, fitted or \
         not: where the fit's heights end (Kn = {}), the model's T departs from the simulation's.\n\n\
         ![T_z/T_x against height](figures/anisotropy.svg)\n\n\
         ![local Knudsen number](figures/knudsen.svg)\n\n\
         ![temperature pulls](figures/pulls.svg)\n",
        report.knudsen_max
    );
    Ok(())
}

/// The study's closure (Garzó–Dufty, ε free) in group `g`: its ε and q0* ratios.
fn study_closure_finding(md: &mut String, report: &Report, g: &Group) {
    let Some(k) = report.closures.iter().position(|c| c == "garzo-dufty") else {
        return;
    };
    let Ok(f) = &g.fits_free[k].outcome else {
        return;
    };
    let e = &f.fit.result.parameters[0];
    let ratios: Vec<String> = g
        .beds
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let (value, stderr) = f.fit.heat_input_estimate(i);
            let r = pm(
                value / b.floor.heat_input,
                stderr.map(|s| s / b.floor.heat_input),
            );
            format!("{} {r}", b.name)
        })
        .collect();
    let _ = writeln!(
        md,
        "  - the study's closure `garzo-dufty`: ε = {} (bias {:+.4}, χ²/dof = {:.0}); fitted over \
         simulated q0*: {}.",
        pm(e.value, e.stderr),
        e.value - g.beds[0].restitution,
        f.fit.result.reduced_chi2,
        ratios.join(", ")
    );
}

/// The closure with the smallest χ²_b of bed `i` (ε free): (index, fit).
fn best_closure(g: &Group, i: usize) -> Option<(usize, &FittedGroup)> {
    g.fits_free
        .iter()
        .enumerate()
        .filter_map(|(k, c)| c.outcome.as_ref().ok().map(|f| (k, f)))
        .min_by(|a, b| a.1.bed_chi2[i].total_cmp(&b.1.bed_chi2[i]))
}

fn section_alpha(
    md: &mut String,
    report: &Report,
    figures: &mut Figures,
) -> Result<(), CompareError> {
    let Some(g) = report.groups.first() else {
        return Ok(());
    };
    let mut series = Vec::new();
    for b in &g.beds {
        let slices = read_velocities(&report.data.join(&b.name).join("velocities.csv"))?;
        for (label, vertical) in [("v_z", true), ("v_x", false)] {
            let points = slices
                .iter()
                .filter(|s| s.samples >= MIN_ALPHA_SAMPLES && s.z_low >= b.floor_reach())
                .filter_map(|s| {
                    let y = if vertical { &s.pdf_z } else { &s.pdf_x };
                    let curve = Curve {
                        x: s.v.clone(),
                        y: y.clone(),
                        err: None,
                    };
                    let fit = fit_stretched_exponential(&curve).ok()?;
                    let a = &fit.parameters[3];
                    Some((s.z, a.value, a.stderr))
                })
                .collect();
            series.push(XySeries {
                label: format!("{} {label}", b.name),
                points,
                line: false,
            });
        }
    }
    let fig = XyFigure {
        title: format!(
            "stretching exponent α of the velocity distributions, {}",
            g.title
        ),
        x_label: "height z [d] (slice centre)".into(),
        y_label: "α".into(),
        series,
        references: vec![(2.0, "Gaussian".into()), (1.5, "α = 3/2".into())],
        y_range: None,
        notes: Vec::new(),
    };
    figures.push(("alpha.svg".into(), xy_svg(&fig, None)?));
    let _ = writeln!(
        md,
        "## Velocity distributions\n\n\
         p(v) ∝ exp(−|v/σ_α|^α) (Huan et al. 2004 eq. (4)) fitted to the simulated distributions \
         of v_z and v_x per 1 d slice (slices above the floor's reach with at least {MIN_ALPHA_SAMPLES:.0} \
         grain-samples; unweighted fits, so the bars are from the scatter about the fit).\n\n\
         ![α against height](figures/alpha.svg)\n"
    );
    Ok(())
}

/// The mean density and the density-weighted mean T_z over the slice of width `w` centred at
/// `z` (the grains an NMR slice sees): each profile bin weighted by its overlap with the slice.
fn slice_mean(b: &SimBed, z: f64, w: f64) -> Option<(f64, f64)> {
    let half = 0.5 * b.bin_width;
    let overlap = |x: f64| ((x + half).min(z + 0.5 * w) - (x - half).max(z - 0.5 * w)).max(0.0);
    let (mut length, mut mass, mut energy) = (0.0, 0.0, 0.0);
    for x in &b.bins {
        let o = overlap(x.z);
        length += o;
        mass += o * x.n;
        energy += o * x.n * x.t_z;
    }
    (mass > 0.0).then(|| (mass / length, energy / mass))
}

/// The virtual NMR chain: `nmr reduce` on each bed's q-space data against the simulated T_z.
fn section_nmr(
    md: &mut String,
    report: &Report,
    figures: &mut Figures,
) -> Result<(), CompareError> {
    if report.nmr.is_empty() {
        return Ok(());
    }
    let _ = writeln!(
        md,
        "## The virtual NMR chain\n\n\
         The simulation records, per start slice (0.5 d in these files), the PFG signal h(q) of the vertical \
         displacements over Δt; `nmr reduce` (order 3, central region) turns it into T_z,NMR = \
         (Δz_rms/Δt)²/(g d), which the table compares with the simulated T_z (over the slice, \
         density-weighted). Ballistic motion over Δt gives the true T; collisions and gravity within \
         Δt bias it.\n\n\
         | Δt [ms] | slices | T_NMR/T_z, 1–3 d | T_NMR/T_z, 3–6 d |\n|---|---|---|---|"
    );
    let mut series = Vec::new();
    for (b, dir) in &report.nmr {
        let (Some(dt), Some(width)) = (b.nmr_interval_ms, b.nmr_slice) else {
            return Err(CompareError::Input(format!(
                "bed `{}` has no [nmr] table",
                b.name
            )));
        };
        let slices =
            read_qspace(&dir.join("nmr_z.csv")).map_err(|e| CompareError::Input(e.to_string()))?;
        let mut points = Vec::new();
        for s in &slices {
            let z = s.v / b.grain_diameter_mm;
            let Some((n, t_z)) = slice_mean(b, z, width) else {
                continue;
            };
            if n < 0.01 || z - 0.5 * width < b.floor_reach() {
                continue;
            }
            let Ok(r) = reduce_slice(s, None, 3, Some(dt), Some(b.grain_diameter_mm)) else {
                continue;
            };
            if let (Some(t), Some(e)) = (r.temperature, r.temperature_err) {
                points.push((z, t / t_z, Some(e / t_z)));
            }
        }
        let mean_in = |lo: f64, hi: f64| {
            let v: Vec<f64> = points
                .iter()
                .filter(|p| p.0 >= lo && p.0 < hi)
                .map(|p| p.1)
                .collect();
            let m = v.iter().sum::<f64>() / v.len().max(1) as f64;
            let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len().max(2) - 1) as f64)
                .sqrt();
            pm(m, Some(sd / (v.len().max(1) as f64).sqrt()))
        };
        let _ = writeln!(
            md,
            "| {dt:.3} | {} | {} | {} |",
            points.len(),
            mean_in(1.0, 3.0),
            mean_in(3.0, 6.0)
        );
        series.push(XySeries {
            label: format!("Δt = {dt:.3} ms"),
            points,
            line: false,
        });
    }
    let fig = XyFigure {
        title: "virtual NMR: T_z from nmr reduce over the simulated T_z".into(),
        x_label: "height z [d]".into(),
        y_label: "T_z,NMR / T_z".into(),
        series,
        references: vec![(1.0, "unbiased".into())],
        y_range: None,
        notes: Vec::new(),
    };
    figures.push(("nmr.svg".into(), xy_svg(&fig, None)?));
    let _ = writeln!(
        md,
        "\n![NMR temperature over the true one](figures/nmr.svg)\n\n{}\n",
        crossover_text(study_interval(&report.nmr))
    );
    Ok(())
}

/// The study's NMR observation interval Δt, ms (Huan et al. 2004 §II).
const STUDY_INTERVAL_MS: f64 = 1.38;

/// The bed of the NMR series observed at the Δt nearest the study's.
fn study_interval(nmr: &[(SimBed, std::path::PathBuf)]) -> &SimBed {
    let off = |b: &SimBed| {
        b.nmr_interval_ms
            .map_or(f64::INFINITY, |t| (t - STUDY_INTERVAL_MS).abs())
    };
    &nmr.iter()
        .min_by(|a, b| off(&a.0).total_cmp(&off(&b.0)))
        .unwrap_or(&nmr[0])
        .0
}

/// The ballistic/diffusive crossover time t_cr of Huan et al. 2004 Appendix B at a few heights
/// of bed `b`, from the simulated n and T.
fn crossover_text(b: &SimBed) -> String {
    let at: Vec<String> = [2.0, 4.0, 6.0, 8.0]
        .iter()
        .filter_map(|&z| {
            let x = b
                .bins
                .iter()
                .min_by(|p, q| (p.z - z).abs().total_cmp(&(q.z - z).abs()))?;
            let lambda = mean_free_path(x.n, PACKING_FRACTION).ok()?;
            let t = crossover_time_ms(lambda, x.temperature(), b.grain_diameter_mm).ok()?;
            Some(format!("{t:.2} ms at z = {z} d (λ* = {lambda:.2})"))
        })
        .collect();
    format!(
        "The crossover from ballistic to diffusive displacement, t_cr = (32/(3π))^{{1/2}} λ/v_rms \
         (Huan et al. 2004 Appendix B) with the simulated n and T of `{}`: {}. Where Δt \
         approaches t_cr the displacement over Δt is no longer v Δt, and T_NMR falls below T.",
        b.name,
        at.join(", ")
    )
}

fn section_findings(md: &mut String, report: &Report) {
    let _ = writeln!(md, "## Findings (computed)\n");
    for g in report.groups.iter().flat_map(Group::with_thermal) {
        let truth = g.beds[0].restitution;
        let best = g
            .fits_free
            .iter()
            .filter_map(|c| c.outcome.as_ref().ok().map(|f| (c, f)))
            .min_by(|a, b| a.1.fit.result.aic.total_cmp(&b.1.fit.result.aic));
        if let Some((c, f)) = best {
            let e = &f.fit.result.parameters[0];
            let _ = writeln!(
                md,
                "- {}{}: best joint fit by AIC `{}` (χ²/dof = {:.2}); its ε = {} against the \
                 true {truth} (bias {:+.4}).",
                g.title,
                match g.observable {
                    Observable::AllPhase => "",
                    Observable::Thermal => ", thermal T_th",
                },
                c.closure,
                f.fit.result.reduced_chi2,
                pm(e.value, e.stderr),
                e.value - truth
            );
        }
        study_closure_finding(md, report, g);
        for (i, b) in g.beds.iter().enumerate() {
            if let Some((k, f)) = best_closure(g, i) {
                let (value, stderr) = f.fit.heat_input_estimate(i);
                let _ = writeln!(
                    md,
                    "  - `{}`: best by per-bed AIC `{}` (χ²_b/residual {:.2}); fitted/simulated \
                     q0* = {}.",
                    b.name,
                    report.closures[k],
                    f.bed_chi2[i] / residual_counts(&g.free)[i] as f64,
                    pm(
                        value / b.floor.heat_input,
                        stderr.map(|s| s / b.floor.heat_input)
                    )
                );
            }
            let predicted = g
                .predictions
                .iter()
                .enumerate()
                .filter_map(|(k, p)| p[i].as_ref().ok().map(|p| (k, p)))
                .min_by(|a, b| a.1.chi2.total_cmp(&b.1.chi2));
            if let Some((k, p)) = predicted {
                let res = residual_counts(&g.free)[i] as f64;
                let _ = writeln!(
                    md,
                    "    best prediction (true ε, simulated q0*, z0 = {PREDICTED_FLOOR}) `{}`: \
                     χ²_b/residual {:.1}, {:.1} with its best z0 = {:.2} d.",
                    report.closures[k],
                    p.chi2 / res,
                    p.best_chi2 / res,
                    p.best_floor
                );
            }
        }
    }
    md.push('\n');
}
