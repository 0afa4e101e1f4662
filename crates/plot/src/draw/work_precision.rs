//! The work-precision plots of `ivp --sweep` and `work-precision`.

use super::err;
use super::frame::{
    Entry, Frame, MARKERS, PALETTE, Swatch, log_axis_range, log_ticks, marker_element, max_finite,
    mesh, min_finite, pow10_label,
};
use super::svg::{Canvas, px};
use crate::PlotError;
use crate::figure::{PlotSize, SweepSeries};
use plotters::prelude::*;

/// Error against median wall time, log-log, one marker shape and colour per method and one
/// point per run (no lines: the median time of the repeated runs still scatters, and lines
/// through the points in tolerance order would double back). A method without a successful
/// run is left out of the legend and named in a note.
pub fn work_precision_svg(
    problem: &str,
    error_label: &str,
    series: &[SweepSeries],
    size: Option<PlotSize>,
) -> Result<String, PlotError> {
    let all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite())
        .collect();
    let (Some(t0), Some(t1), Some(e0), Some(e1)) = (
        min_finite(all.iter().map(|p| p.0)),
        max_finite(all.iter().map(|p| p.0)),
        min_finite(all.iter().map(|p| p.1)),
        max_finite(all.iter().map(|p| p.1)),
    ) else {
        return Err(PlotError::Failed("no successful run to plot".into()));
    };
    let title = format!("{problem}: error against median wall time");
    let frame = sweep_frame(&title, series);
    let size = size.map_or_else(
        || (900, (560.0 + frame.height(900.0)).round() as u32),
        |s| (s.width, s.height),
    );
    let canvas = Canvas::new(size.0, size.1);
    let root = canvas.area();
    let body = frame.draw(&canvas, &root, size, (360.0, 260.0))?;
    let (t0, t1) = (t0 / 1.5, t1 * 1.5);
    let (e0, e1) = (e0 / 3.0, e1 * 3.0);
    let (x_range, y_range) = (
        log_axis_range("wall time", t0, t1)?,
        log_axis_range("error", e0, e1)?,
    );
    let (x_major, x_minor) = log_ticks(t0, t1);
    let (y_major, y_minor) = log_ticks(e0, e1);
    let mut chart = ChartBuilder::on(&body)
        .margin_top(px(8.0))
        .margin_right(px(24.0))
        .margin_left(px(8.0))
        .x_label_area_size(px(50.0))
        .y_label_area_size(px(76.0))
        .build_cartesian_2d(
            x_range
                .log_scale()
                .with_key_points(x_major)
                .with_light_points(x_minor),
            y_range
                .log_scale()
                .with_key_points(y_major)
                .with_light_points(y_minor),
        )
        .map_err(err)?;
    let minor = super::frame::grid().mix(0.45);
    mesh(&mut chart.configure_mesh())
        .light_line_style(minor.stroke_width(super::svg::upx(1.0)))
        .x_desc("median wall time [s]")
        .y_desc(error_label)
        .x_label_formatter(&|x| pow10_label(*x))
        .y_label_formatter(&|y| pow10_label(*y))
        .draw()
        .map_err(err)?;
    for (k, s) in series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.points.is_empty())
    {
        let (marker, color) = (MARKERS[k % MARKERS.len()], PALETTE[k % PALETTE.len()]);
        canvas.begin_group(&[("class", "method"), ("data-method", s.method)]);
        let drawn = chart
            .draw_series(
                s.points
                    .iter()
                    .filter(|p| all.contains(p))
                    .map(|&p| EmptyElement::at(p) + marker_element(marker, (0, 0), 4.5, color)),
            )
            .map(|_| ())
            .map_err(err);
        canvas.end_group();
        drawn?;
    }
    Ok(canvas.finish())
}

/// The legend (the methods with a successful run) and a note on every failed run.
fn sweep_frame<'a>(title: &'a str, series: &[SweepSeries]) -> Frame<'a> {
    let mut legend = Vec::new();
    let mut notes = Vec::new();
    for (k, s) in series.iter().enumerate() {
        let failed = s.runs.saturating_sub(s.points.len());
        if s.points.is_empty() {
            notes.push(format!(
                "{}: every run failed ({} of {}); not shown.",
                s.method, failed, s.runs
            ));
            continue;
        }
        if failed > 0 {
            notes.push(format!(
                "{}: {failed} of {} runs failed; the others are shown.",
                s.method, s.runs
            ));
        }
        legend.push(Entry {
            swatch: Swatch::Marker(MARKERS[k % MARKERS.len()], PALETTE[k % PALETTE.len()]),
            label: s.method.to_owned(),
        });
    }
    Frame {
        title: Some(title),
        legend,
        notes,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 13, item 5: errors down to the smallest subnormal (5e-324, which the plot's
    /// margin rounds to 0) made the logarithmic axis lay out 2^31 decades; now a named error.
    #[test]
    fn absurd_work_precision_ranges_are_refused() {
        for points in [
            vec![(1e-3, 5e-324), (2e-3, 1e-6)],
            vec![(1e-3, 1e-6), (2e-3, 1e308)],
            vec![(5e-324, 1e-6), (2e-3, 1e-8)],
        ] {
            let series = [SweepSeries {
                method: "radau5",
                points,
                runs: 2,
            }];
            match work_precision_svg("rober", "error", &series, None) {
                Err(PlotError::Input(m)) => assert!(m.contains("cannot plot"), "{m}"),
                Err(e) => panic!("not an input error: {e}"),
                Ok(_) => panic!("an absurd range was plotted"),
            }
        }
        let series = [SweepSeries {
            method: "radau5",
            points: vec![(1e-3, 1e-6), (2e-3, 1e-9)],
            runs: 2,
        }];
        assert!(work_precision_svg("rober", "error", &series, None).is_ok());
    }
}
