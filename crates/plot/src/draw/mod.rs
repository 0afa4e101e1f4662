//! The drawing (the `svg` feature): profiles (n*(z*) and T*(z*) side by side, one curve per
//! profile), fits, the work-precision sweep and the NMR α profile.
//!
//! Every figure is drawn on a [`svg::Canvas`] (sub-pixel coordinates, groups with dash
//! patterns and classes) in the look of [`frame`]: legends above the panels, never over data;
//! y-ranges set by what is trusted (data and unflagged models); flagged curves dashed, each in
//! its own pattern and colour; curves cut where they leave the axes.

mod alpha;
mod fit;
mod frame;
mod phase_map;
mod series;
mod svg;
mod work_precision;

pub use alpha::alpha_svg;
pub use fit::fit_svg;
pub use phase_map::phase_map_svg;
pub use series::xy_svg;
pub use work_precision::work_precision_svg;

use crate::PlotError;
use crate::figure::{Curve, PlotSize};
use frame::{
    Entry, Frame, LineLook, Swatch, axis_range, draw_line, drawing_order, max_finite, mesh,
    model_looks,
};
use plotters::prelude::*;
use svg::{Canvas, px};

/// A plotting failure as a CLI error.
pub fn err(e: impl std::fmt::Display) -> PlotError {
    PlotError::Failed(format!("plotting failed: {e}"))
}

/// The y-range [0, top] of a panel: the largest value of the curves that are trusted (all of
/// them when none is), with 6 % headroom.
fn panel_top(values: &[Vec<f64>], trusted: &[bool]) -> f64 {
    let any = trusted.iter().any(|&t| t);
    let top = max_finite(
        values
            .iter()
            .zip(trusted)
            .filter(|(_, t)| **t || !any)
            .flat_map(|(v, _)| v.iter().copied()),
    )
    .unwrap_or(1.0);
    if top > 0.0 { top * 1.06 } else { 1.0 }
}

/// The legend label of a model curve: its name, and (!) when it leaves its range of validity.
fn curve_label(c: &Curve) -> String {
    if c.outside_validity.is_empty() {
        c.label.clone()
    } else {
        format!("{} (!)", c.label)
    }
}

/// The frame of a profile figure: a legend when there are several curves or a marked one, and
/// the notes on the marked ones.
fn profiles_frame<'a>(title: &'a str, curves: &[Curve], looks: &[LineLook]) -> Frame<'a> {
    let marked: Vec<&Curve> = curves
        .iter()
        .filter(|c| !c.outside_validity.is_empty())
        .collect();
    let legend = if curves.len() > 1 || !marked.is_empty() {
        curves
            .iter()
            .zip(looks)
            .map(|(c, l)| Entry {
                swatch: Swatch::Line(*l),
                label: curve_label(c),
            })
            .collect()
    } else {
        Vec::new()
    };
    let mut notes = Vec::new();
    if !marked.is_empty() {
        let range = if marked.len() < curves.len() {
            "; the y-ranges are set by the closures inside their range"
        } else {
            ""
        };
        notes.push(format!(
            "(!) outside the closure's range of validity, drawn dashed{range}:"
        ));
        notes.extend(
            marked
                .iter()
                .flat_map(|c| c.outside_validity.iter().map(|w| format!("– {w}"))),
        );
    }
    Frame {
        title: Some(title),
        legend,
        notes,
    }
}

/// Renders the curves to an SVG document: n*(z*) and T*(z*) side by side.
pub fn profiles_svg(
    title: &str,
    curves: &[Curve],
    size: Option<PlotSize>,
) -> Result<String, PlotError> {
    let flagged: Vec<bool> = curves
        .iter()
        .map(|c| !c.outside_validity.is_empty())
        .collect();
    let names: Vec<&str> = curves.iter().map(|c| c.label.as_str()).collect();
    let looks = model_looks(&names, &flagged);
    let frame = profiles_frame(title, curves, &looks);
    let size = size.map_or_else(
        || (1100, (470.0 + frame.height(1100.0)).round() as u32),
        |s| (s.width, s.height),
    );
    let canvas = Canvas::new(size.0, size.1);
    let root = canvas.area();
    let body = frame.draw(&canvas, &root, size, (480.0, 260.0))?;
    let panels = body.split_evenly((1, 2));
    let z_max = max_finite(curves.iter().flat_map(|c| c.points.iter().map(|p| p.0)))
        .filter(|z| *z > 0.0)
        .unwrap_or(1.0);
    let trusted: Vec<bool> = flagged.iter().map(|f| !f).collect();
    for (k, panel) in panels.iter().enumerate() {
        let value = |p: &(f64, f64, f64)| if k == 0 { p.1 } else { p.2 };
        let values: Vec<Vec<f64>> = curves
            .iter()
            .map(|c| c.points.iter().map(value).collect())
            .collect();
        let top = panel_top(&values, &trusted);
        let mut chart = ChartBuilder::on(panel)
            .margin_top(px(8.0))
            .margin_right(px(20.0))
            .margin_left(px(8.0))
            .x_label_area_size(px(48.0))
            .y_label_area_size(px(64.0))
            .build_cartesian_2d(
                axis_range("height", 0.0, z_max)?,
                axis_range("value", 0.0, top)?,
            )
            .map_err(err)?;
        mesh(&mut chart.configure_mesh())
            .x_desc("height z* [d]")
            .y_desc(if k == 0 {
                "density n* [grains per d³]"
            } else {
                "temperature T* [m g d]"
            })
            .draw()
            .map_err(err)?;
        for i in drawing_order(&looks) {
            let c = &curves[i];
            let pts: Vec<(f64, f64)> = c.points.iter().map(|p| (p.0, value(p))).collect();
            let class = if flagged[i] {
                "model outside-validity"
            } else {
                "model"
            };
            let attributes = [("class", class), ("data-closure", c.label.as_str())];
            draw_line(
                &mut chart,
                &canvas,
                &pts,
                (0.0, top),
                &looks[i],
                &attributes,
            )?;
        }
    }
    Ok(canvas.finish())
}
