//! The `nmr alpha` plot.

use super::err;
use super::frame::{
    Entry, Frame, LineLook, PALETTE, Swatch, axis_range, draw_line, draw_points, max_finite, mesh,
    min_finite,
};
use super::svg::{Canvas, px};
use crate::PlotError;
use crate::figure::PlotSize;
use plotters::prelude::*;

/// The reference exponents: (α, legend label, look). Their own colours and dash patterns, not
/// the gridlines' grey.
fn references() -> [(f64, &'static str, LineLook); 2] {
    [
        (
            2.0,
            "Gaussian, α = 2",
            LineLook {
                color: PALETTE[1],
                width: 2.0,
                dash: Some("9 4"),
            },
        ),
        (
            1.5,
            "α = 3/2",
            LineLook {
                color: PALETTE[2],
                width: 2.0,
                dash: Some("2 3"),
            },
        ),
    ]
}

/// The points that can be drawn: finite height and α, the error bar where it is a finite
/// non-negative number.
fn points(rows: &[(f64, f64, Option<f64>)]) -> Vec<(f64, f64, Option<f64>)> {
    rows.iter()
        .filter(|(v, a, _)| v.is_finite() && a.is_finite())
        .map(|&(v, a, e)| (v, a, e.filter(|e| e.is_finite() && *e >= 0.0)))
        .collect()
}

/// The stretching exponent α against height, ±1σ, with the reference lines α = 2 and 3/2:
/// `rows` are (height v in mm, α, σ of α where known), one per fitted slice of `nmr alpha`.
pub fn alpha_svg(
    rows: &[(f64, f64, Option<f64>)],
    size: Option<PlotSize>,
) -> Result<String, PlotError> {
    let pts = points(rows);
    let (Some(v0), Some(v1)) = (
        min_finite(pts.iter().map(|p| p.0)),
        max_finite(pts.iter().map(|p| p.0)),
    ) else {
        return Err(PlotError::Failed("no fitted α to plot".into()));
    };
    let refs = references();
    let color = PALETTE[0];
    let mut legend = vec![Entry {
        swatch: Swatch::HollowData(color),
        label: "fitted α ± 1σ".into(),
    }];
    legend.extend(refs.iter().map(|(_, label, look)| Entry {
        swatch: Swatch::Line(*look),
        label: (*label).into(),
    }));
    let frame = Frame {
        title: Some("stretching exponent α against height"),
        legend,
        notes: Vec::new(),
    };
    let size = size.map_or_else(
        || (800, (500.0 + frame.height(800.0)).round() as u32),
        |s| (s.width, s.height),
    );
    let canvas = Canvas::new(size.0, size.1);
    let root = canvas.area();
    let body = frame.draw(&canvas, &root, size, (320.0, 220.0))?;
    let pad = 0.05 * (v1 - v0).max(1.0);
    let (x0, x1) = (v0 - pad, v1 + pad);
    let ends = |f: fn(f64, f64) -> f64| pts.iter().map(move |p| f(p.1, p.2.unwrap_or(0.0)));
    let a0 = min_finite(ends(|a, e| a - e).chain([1.5])).unwrap_or(1.5);
    let a1 = max_finite(ends(|a, e| a + e).chain([2.0])).unwrap_or(2.0);
    let margin = 0.08 * (a1 - a0);
    let (y0, y1) = (a0 - margin, a1 + margin);
    let mut chart = ChartBuilder::on(&body)
        .margin_top(px(8.0))
        .margin_right(px(20.0))
        .margin_left(px(8.0))
        .x_label_area_size(px(48.0))
        .y_label_area_size(px(64.0))
        .build_cartesian_2d(axis_range("height", x0, x1)?, axis_range("α", y0, y1)?)
        .map_err(err)?;
    mesh(&mut chart.configure_mesh())
        .x_desc("height [mm]")
        .y_desc("stretching exponent α")
        .draw()
        .map_err(err)?;
    for (level, label, look) in &refs {
        let attributes = [("class", "reference"), ("data-label", *label)];
        draw_line(
            &mut chart,
            &canvas,
            &[(x0, *level), (x1, *level)],
            (y0, y1),
            look,
            &attributes,
        )?;
    }
    canvas.begin_group(&[("class", "data")]);
    let drawn = draw_points(&mut chart, &pts, color);
    canvas.end_group();
    drawn?;
    Ok(canvas.finish())
}
