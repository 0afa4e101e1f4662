//! The report's generic figure ([`XyFigure`]): series of points with ±1σ bars or lines
//! against one x axis, and horizontal reference lines.

use super::err;
use super::frame::{
    Entry, Frame, LineLook, PALETTE, Swatch, axis_range, draw_line, draw_points, max_finite, mesh,
    min_finite,
};
use super::svg::{Canvas, px};
use crate::PlotError;
use crate::figure::{PlotSize, XyFigure};
use plotters::prelude::*;

/// The look of series `k` (markers and lines cycle through the palette; lines are solid) and
/// of reference `k` (grey, dashed).
fn series_look(k: usize) -> LineLook {
    LineLook {
        color: PALETTE[k % PALETTE.len()],
        width: 2.0,
        dash: None,
    }
}

fn reference_look(k: usize) -> LineLook {
    const DASHES: [&str; 3] = ["9 4", "2 3", "6 2 2 2"];
    LineLook {
        color: RGBColor(90, 90, 90),
        width: 1.6,
        dash: Some(DASHES[k % DASHES.len()]),
    }
}

/// The y range of the figure: its own, or the points' with their bars and the references.
fn y_range(fig: &XyFigure) -> Option<(f64, f64)> {
    if let Some(r) = fig.y_range {
        return Some(r);
    }
    let pts = fig.series.iter().flat_map(|s| s.points.iter());
    let lo = min_finite(
        pts.clone()
            .map(|p| p.1 - p.2.unwrap_or(0.0))
            .chain(fig.references.iter().map(|r| r.0)),
    )?;
    let hi = max_finite(
        pts.map(|p| p.1 + p.2.unwrap_or(0.0))
            .chain(fig.references.iter().map(|r| r.0)),
    )?;
    let margin = 0.06 * (hi - lo).max(1e-12 + 1e-3 * hi.abs());
    Some((lo - margin, hi + margin))
}

/// Renders the figure to SVG.
pub fn xy_svg(fig: &XyFigure, size: Option<PlotSize>) -> Result<String, PlotError> {
    let xs = || fig.series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let (Some(x0), Some(x1), Some((y0, y1))) = (min_finite(xs()), max_finite(xs()), y_range(fig))
    else {
        return Err(PlotError::Failed(format!("{}: nothing to plot", fig.title)));
    };
    let mut legend: Vec<Entry> = fig
        .series
        .iter()
        .enumerate()
        .map(|(k, s)| Entry {
            swatch: if s.line {
                Swatch::Line(series_look(k))
            } else {
                Swatch::HollowData(series_look(k).color)
            },
            label: s.label.clone(),
        })
        .collect();
    legend.extend(fig.references.iter().enumerate().map(|(k, r)| Entry {
        swatch: Swatch::Line(reference_look(k)),
        label: r.1.clone(),
    }));
    let frame = Frame {
        title: Some(&fig.title),
        legend,
        notes: fig.notes.clone(),
    };
    let size = size.map_or_else(
        || (820, (480.0 + frame.height(820.0)).round() as u32),
        |s| (s.width, s.height),
    );
    let canvas = Canvas::new(size.0, size.1);
    let root = canvas.area();
    let body = frame.draw(&canvas, &root, size, (320.0, 220.0))?;
    let pad = 0.04 * (x1 - x0).max(1e-9);
    let (x0, x1) = (x0 - pad, x1 + pad);
    let mut chart = ChartBuilder::on(&body)
        .margin_top(px(8.0))
        .margin_right(px(20.0))
        .margin_left(px(8.0))
        .x_label_area_size(px(48.0))
        .y_label_area_size(px(70.0))
        .build_cartesian_2d(
            axis_range(&fig.x_label, x0, x1)?,
            axis_range(&fig.y_label, y0, y1)?,
        )
        .map_err(err)?;
    mesh(&mut chart.configure_mesh())
        .x_desc(fig.x_label.as_str())
        .y_desc(fig.y_label.as_str())
        .draw()
        .map_err(err)?;
    for (k, (level, label)) in fig.references.iter().enumerate() {
        let attributes = [("class", "reference"), ("data-label", label.as_str())];
        let line = [(x0, *level), (x1, *level)];
        draw_line(
            &mut chart,
            &canvas,
            &line,
            (y0, y1),
            &reference_look(k),
            &attributes,
        )?;
    }
    for (k, s) in fig.series.iter().enumerate() {
        let look = series_look(k);
        let attributes = [("class", "series"), ("data-label", s.label.as_str())];
        if s.line {
            let line: Vec<(f64, f64)> = s.points.iter().map(|p| (p.0, p.1)).collect();
            draw_line(&mut chart, &canvas, &line, (y0, y1), &look, &attributes)?;
            continue;
        }
        canvas.begin_group(&attributes);
        let inside: Vec<_> = s
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite() && p.1 >= y0 && p.1 <= y1)
            .collect();
        let drawn = draw_points(&mut chart, &inside, look.color);
        canvas.end_group();
        drawn?;
    }
    Ok(canvas.finish())
}
