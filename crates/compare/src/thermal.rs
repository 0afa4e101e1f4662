//! REPORT.md's comparison of the two temperatures a simulated bed offers: the all-phase T (what
//! a fixed-height average over the floor's cycle sees, the bed's phase-locked motion included)
//! and the thermal T_th (that motion removed: `granhydro_sim::observe::phases`), each fitted
//! and predicted the same way, so the change of every statistic is what the observable buys.

use crate::markdown::{Figures, pm, shown_bins};
use crate::{CompareError, Group, Report, fit::FittedGroup, fit::residual_counts};
use granhydro_plot::{XyFigure, XySeries, xy_svg};
use std::fmt::Write as _;

/// Heights (d) at which the table gives the coherent share.
const SHARE_HEIGHTS: [f64; 6] = [0.5, 1.0, 1.5, 2.5, 4.0, 7.0];

/// The coherent share (T_z − T_z,th)/T_z of the bin of `b` nearest z, if the bin has grains and
/// thermal data (all-phase bed).
fn share_at(g: &Group, i: usize, z: f64) -> Option<f64> {
    let bin = g.beds[i].bin_near(z)?;
    Some(1.0 - bin.thermal?.t_z / bin.t_z)
}

/// The section, for every group with a thermal twin.
pub fn section(
    md: &mut String,
    report: &Report,
    figures: &mut Figures,
) -> Result<(), CompareError> {
    let groups: Vec<(&Group, &Group)> = report
        .groups
        .iter()
        .filter_map(|g| g.thermal.as_deref().map(|t| (g, t)))
        .collect();
    if groups.is_empty() {
        return Ok(());
    }
    let _ = writeln!(
        md,
        "## The thermal temperature: what the bed's phase-locked motion costs the fits\n\n\
         The simulation bins every sample by height and by phase of the floor's cycle (20 \
         bins; samples spread over the phases by a Weyl sequence, so that no time average locks \
         to the drive). The all-phase T_z = m⟨v_z²⟩ at a fixed height contains the phase-locked \
         mean velocity u_z(z, φ) — the compression wave that runs up the bed each cycle and the \
         bed's rigid oscillation; the thermal T_z,th = m Σ_φ N_φ ⟨(v_z − u_z)²⟩_φ / Σ_φ N_φ removes \
         it, and T_th = T_z,th/3 + 2T_x/3 is the temperature of the steady theory. The coherent \
         share (T_z − T_z,th)/T_z of the all-phase T_z:\n"
    );
    let mut head = String::from("| bed |");
    let mut rule = String::from("|---|");
    for z in SHARE_HEIGHTS {
        let _ = write!(head, " z = {z} d |");
        rule.push_str("---|");
    }
    let _ = writeln!(md, "{head}\n{rule}");
    for (g, _) in &groups {
        for (i, b) in g.beds.iter().enumerate() {
            let cells: Vec<String> = SHARE_HEIGHTS
                .iter()
                .map(|&z| share_at(g, i, z).map_or("–".into(), |s| format!("{:.1} %", 100.0 * s)))
                .collect();
            let _ = writeln!(md, "| {} | {} |", b.name, cells.join(" | "));
        }
    }
    share_figure(md, &groups, figures)?;
    for (g, t) in &groups {
        comparison_table(md, report, g, t);
    }
    wall_fit_table(md, report, &groups);
    two_temperature_fit_table(md, report, &groups);
    prediction_table(md, report, &groups);
    prediction_figure(md, report, &groups, figures)
}

/// The closures of the prediction-error figure (Garzó–Dufty in every model variant: six
/// series; the dilute theories miss the dense beds' densities by factors).
const FIGURE_CLOSURES: [&str; 1] = ["garzo-dufty"];

/// The model variants of the prediction-error figure, each adding one ingredient to the one
/// before: the study's model, the side wall, the second temperature, q0* from the drive
/// (all twelve are in the tables and in report.json).
const FIGURE_VARIANTS: [crate::fit::Variant; 4] = {
    use crate::fit::{FloorCondition, SinkChoice, Temperatures, Variant};
    const fn v(sink: SinkChoice, floor: FloorCondition, temperatures: Temperatures) -> Variant {
        Variant {
            sink,
            floor,
            temperatures,
        }
    }
    [
        v(
            SinkChoice::None,
            FloorCondition::Simulated,
            Temperatures::One,
        ),
        v(
            SinkChoice::SideWall,
            FloorCondition::Simulated,
            Temperatures::One,
        ),
        v(
            SinkChoice::SideWall,
            FloorCondition::Simulated,
            Temperatures::Two,
        ),
        v(
            SinkChoice::SideWall,
            FloorCondition::Kinetic,
            Temperatures::Two,
        ),
    ]
};

/// The prediction error per model variant ([`FIGURE_VARIANTS`], on T_th) and bed: the RMS
/// relative deviations of n and of T_th, one panel each.
fn prediction_figure(
    md: &mut String,
    report: &Report,
    groups: &[(&Group, &Group)],
    figures: &mut Figures,
) -> Result<(), CompareError> {
    let beds: Vec<(&Group, usize)> = groups
        .iter()
        .flat_map(|(_, t)| (0..t.beds.len()).map(move |i| (*t, i)))
        .collect();
    let mut panels = [Vec::new(), Vec::new()];
    for (f, variant) in crate::fit::VARIANTS.iter().enumerate() {
        if !FIGURE_VARIANTS.contains(variant) {
            continue;
        }
        for c in FIGURE_CLOSURES {
            let Some(k) = report.closures.iter().position(|x| x == c) else {
                continue;
            };
            for (p, panel) in panels.iter_mut().enumerate() {
                let points = beds
                    .iter()
                    .enumerate()
                    .filter_map(|(x, (g, i))| {
                        let e = g.prediction_errors[f][k][*i].as_ref().ok()?;
                        Some(((x + 1) as f64, 100.0 * [e.rms_n, e.rms_t][p], None))
                    })
                    .collect();
                panel.push(XySeries {
                    label: format!("{c}, {}", crate::markdown::variant_label(*variant)),
                    points,
                    line: true,
                });
            }
        }
    }
    let names: Vec<String> = beds
        .iter()
        .enumerate()
        .map(|(x, (g, i))| format!("{} {}", x + 1, g.beds[*i].name))
        .collect();
    let [n_series, t_series] = panels;
    for (name, what, series) in [
        ("prediction-error-n.svg", "n", n_series),
        ("prediction-error-T.svg", "T_th", t_series),
    ] {
        let fig = XyFigure {
            title: format!("prediction error of {what} per model variant, nothing fitted"),
            x_label: "bed".into(),
            y_label: format!("RMS relative deviation of {what} [%]"),
            series,
            references: vec![(5.0, "target 5 %".into())],
            y_range: None,
            notes: vec![format!("beds: {}", names.join(", "))],
        };
        figures.push((name.into(), xy_svg(&fig, None)?));
    }
    let _ = writeln!(
        md,
        "![prediction error of n per variant](figures/prediction-error-n.svg)\n\n\
         ![prediction error of T_th per variant](figures/prediction-error-T.svg)\n"
    );
    Ok(())
}

/// RMS relative deviations of the predictions (nothing fitted) over each bed's fitted
/// heights: n, T and T_th, per closure, with the simulated heat input and with the kinetic
/// floor condition.
fn prediction_table(md: &mut String, report: &Report, groups: &[(&Group, &Group)]) {
    let _ = writeln!(
        md,
        "### Predictions with nothing fitted: RMS relative deviation over the fitted heights\n\n\
         The profile from the true ε with the model's floor at z0 = 1/2, against each bed's \
         fitted heights (`predictions` in report.json): RMS of (model − simulation)/simulation \
         of n / of the all-phase T / of the thermal T_th, in %, per model variant: without an \
         energy sink (the study's model) and with the tube's side wall (sinks.md eq. (S5), the \
         bed's D and ε_sw), each with the simulated q0* and with q0* from a floor condition made \
         self-consistent with the model's own state at its floor (the drive alone: V, ε_w; \
         `granhydro_integrator::solve_floor`): the kinetic one (the full collision integral of \
         a sine floor) and its small-amplitude (V²) form; each in the study's one-temperature \
         model and in the two-temperature model (docs/physics/two-temperature.md, where the \
         floor meets T_z and the wall T_x), whose cells add the RMS deviations of T_z,th and of \
         T_x (thermal). The target of a predictive model is 5 %.\n"
    );
    for (f, variant) in crate::fit::VARIANTS.iter().enumerate() {
        let floor = &variant.floor;
        let _ = writeln!(
            md,
            "{}:\n\n| bed | {} |\n|---|{}",
            crate::markdown::variant_label(*variant),
            report.closures.join(" | "),
            "---|".repeat(report.closures.len())
        );
        for (g, t) in groups {
            for (i, b) in g.beds.iter().enumerate() {
                let cells: Vec<String> = (0..report.closures.len())
                    .map(
                        |k| match (&g.prediction_errors[f][k][i], &t.prediction_errors[f][k][i]) {
                            (Ok(a), Ok(th)) => prediction_cell_text(a, th, *floor),
                            _ => "failed".into(),
                        },
                    )
                    .collect();
                let _ = writeln!(md, "| {} | {} |", b.name, cells.join(" | "));
            }
        }
        md.push('\n');
    }
}

/// "n / T / T_th" in %, for a two-temperature model "; T_z,th / T_x", and for a floor
/// condition the q0* it gave.
fn prediction_cell_text(
    a: &crate::fit::PredictionError,
    th: &crate::fit::PredictionError,
    floor: crate::fit::FloorCondition,
) -> String {
    let mut errors = format!(
        "{:.0} / {:.0} / {:.0}",
        100.0 * a.rms_n,
        100.0 * a.rms_t,
        100.0 * th.rms_t
    );
    if let (Some(z), Some(x)) = (th.rms_t_z, th.rms_t_x) {
        errors.push_str(&format!("; {:.0} / {:.0}", 100.0 * z, 100.0 * x));
    }
    match floor {
        crate::fit::FloorCondition::Simulated => errors,
        crate::fit::FloorCondition::Kinetic | crate::fit::FloorCondition::SmallAmplitude => {
            format!("{errors} (q0* {:.2})", a.heat_input)
        }
    }
}

/// The highest height of the coherent-share figure, d (above it the share is below 1 %).
const SHARE_FIGURE_TOP: f64 = 12.0;

/// The coherent share against height, one series per bed of the first group.
fn share_figure(
    md: &mut String,
    groups: &[(&Group, &Group)],
    figures: &mut Figures,
) -> Result<(), CompareError> {
    let Some((g, _)) = groups.first() else {
        return Ok(());
    };
    let series = g
        .beds
        .iter()
        .enumerate()
        .map(|(i, b)| XySeries {
            label: b.name.clone(),
            points: shown_bins(b)
                .iter()
                .filter(|x| x.z <= SHARE_FIGURE_TOP)
                .filter_map(|x| Some((x.z, 100.0 * share_at(g, i, x.z)?, None)))
                .collect(),
            line: true,
        })
        .collect();
    let fig = XyFigure {
        title: format!(
            "{}: coherent share (T_z − T_z,th)/T_z of the phase-locked motion",
            g.title
        ),
        x_label: "height z [d]".into(),
        y_label: "coherent share [%]".into(),
        series,
        references: vec![(0.0, "none".into())],
        y_range: None,
        notes: Vec::new(),
    };
    figures.push(("thermal-share.svg".into(), xy_svg(&fig, None)?));
    let _ = writeln!(
        md,
        "\n![coherent share of T_z](figures/thermal-share.svg)\n"
    );
    Ok(())
}

/// ε and its bias, χ²/dof and the mean fitted/simulated q0* of a joint fit (ε free).
fn fit_cells(g: &Group, f: &Result<FittedGroup, String>) -> [String; 3] {
    let Ok(f) = f else {
        return ["failed".into(), String::new(), String::new()];
    };
    let e = &f.fit.result.parameters[0];
    let ratio: f64 = g
        .beds
        .iter()
        .enumerate()
        .map(|(i, b)| f.fit.heat_input(i) / b.floor.heat_input)
        .sum::<f64>()
        / g.beds.len() as f64;
    [
        format!("{:.1}", f.fit.result.reduced_chi2),
        format!(
            "{} ({:+.3})",
            pm(e.value, e.stderr),
            e.value - g.beds[0].restitution
        ),
        format!("{ratio:.3}"),
    ]
}

/// Per group and closure: the joint fit (ε free) in the model with the beds' side wall, on
/// both temperatures, beside the fit without it.
fn wall_fit_table(md: &mut String, report: &Report, groups: &[(&Group, &Group)]) {
    let _ = writeln!(
        md,
        "### Joint fits with the side wall\n\n\
         The same joint fits (ε free, z0 and q0* per bed) in the model whose energy balance \
         has the tube's side wall besides the collisional cooling (docs/physics/sinks.md eq. \
         (S5), the simulation's D and ε_sw; `study-wall.toml` beside each group's study files), \
         on the all-phase T and on the thermal T_th; \"no sink\" repeats the fit without it on \
         T_th.\n\n\
         | group | closure | χ²/dof | thermal | no sink, thermal | fitted ε (bias) | thermal | no sink, thermal | q0 ratio | thermal | no sink, thermal |\n\
         |---|---|---|---|---|---|---|---|---|---|---|"
    );
    for (g, t) in groups {
        let (Ok(wall), Ok(wall_t)) = (&g.fits_wall, &t.fits_wall) else {
            let why = g.fits_wall.as_ref().err().or(t.fits_wall.as_ref().err());
            let _ = writeln!(
                md,
                "| {} | – | {} |",
                g.name,
                why.map_or("", |w| w.as_str())
            );
            continue;
        };
        for (k, c) in report.closures.iter().enumerate() {
            let [a_chi, a_eps, a_q] = fit_cells(g, &wall[k].outcome);
            let [t_chi, t_eps, t_q] = fit_cells(t, &wall_t[k].outcome);
            let [n_chi, n_eps, n_q] = fit_cells(t, &t.fits_free[k].outcome);
            let _ = writeln!(
                md,
                "| {} | {c} | {a_chi} | {t_chi} | {n_chi} | {a_eps} | {t_eps} | {n_eps} | {a_q} | {t_q} | {n_q} |",
                g.name
            );
        }
    }
    md.push('\n');
}

/// Per group and closure: the joint fit (ε free) on the thermal T_th in the model with the
/// side wall and two temperatures, beside the one-temperature fit with the wall.
fn two_temperature_fit_table(md: &mut String, report: &Report, groups: &[(&Group, &Group)]) {
    let _ = writeln!(
        md,
        "### Joint fits with the side wall and two temperatures\n\n\
         The joint fits on the thermal temperature (ε free, z0 and q0* per bed) in the model \
         with the side wall and T_z, T_x apart (docs/physics/two-temperature.md; the data's \
         T_th against the model's (T_z + 2 T_x)/3; `study-two.toml` in each group's `thermal/` \
         study files), beside the one-temperature fit with the wall.\n\n\
         | group | closure | χ²/dof | one temperature | fitted ε (bias) | one temperature | q0 ratio | one temperature |\n\
         |---|---|---|---|---|---|---|---|"
    );
    for (_, t) in groups {
        let (Some(Ok(two)), Ok(wall)) = (&t.fits_two, &t.fits_wall) else {
            let why = match (&t.fits_two, &t.fits_wall) {
                (Some(Err(w)), _) | (_, Err(w)) => w.as_str(),
                _ => "no two-temperature fit",
            };
            let _ = writeln!(md, "| {} | – | {why} |", t.name);
            continue;
        };
        for (k, c) in report.closures.iter().enumerate() {
            let [chi, eps, q] = fit_cells(t, &two[k].outcome);
            let [w_chi, w_eps, w_q] = fit_cells(t, &wall[k].outcome);
            let _ = writeln!(
                md,
                "| {} | {c} | {chi} | {w_chi} | {eps} | {w_eps} | {q} | {w_q} |",
                t.name
            );
        }
    }
    md.push('\n');
}

/// The mean over the group's beds of the prediction's χ²_b per residual (true ε, simulated q0*,
/// z0 = 1/2) of closure k.
fn prediction_cell(g: &Group, k: usize) -> String {
    let res = residual_counts(&g.free);
    let per_bed: Option<Vec<f64>> = g.predictions[k]
        .iter()
        .zip(&res)
        .map(|(p, &r)| p.as_ref().ok().map(|p| p.chi2 / r as f64))
        .collect();
    per_bed.map_or("failed".into(), |v| {
        format!("{:.0}", v.iter().sum::<f64>() / v.len() as f64)
    })
}

/// Per closure: the joint fit (ε free) and the prediction, all-phase beside thermal.
fn comparison_table(md: &mut String, report: &Report, g: &Group, t: &Group) {
    let _ = writeln!(
        md,
        "### {}: all-phase T → thermal T_th\n\n\
         Joint fits with ε free (true ε = {}; q0 ratio: the mean over the beds of fitted over \
         simulated q0*) and predictions with nothing fitted (mean χ²_b per residual). Study files \
         on the thermal temperature: `fits/{}/thermal/`.\n\n\
         | closure | χ²/dof | → thermal | fitted ε (bias) | → thermal | q0 ratio | → thermal | prediction χ²_b/residual | → thermal |\n\
         |---|---|---|---|---|---|---|---|---|",
        g.title, g.beds[0].restitution, g.name
    );
    for (k, c) in report.closures.iter().enumerate() {
        let [a_chi, a_eps, a_q] = fit_cells(g, &g.fits_free[k].outcome);
        let [t_chi, t_eps, t_q] = fit_cells(t, &t.fits_free[k].outcome);
        let _ = writeln!(
            md,
            "| {c} | {a_chi} | {t_chi} | {a_eps} | {t_eps} | {a_q} | {t_q} | {} | {} |",
            prediction_cell(g, k),
            prediction_cell(t, k)
        );
    }
    md.push('\n');
}
