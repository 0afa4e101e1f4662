//! SVG plots (the `plot` feature): profiles (n*(z*) and T*(z*) side by side, one curve per
//! profile), fits, the work-precision sweep and the NMR α profile.

mod alpha;
mod fit;
mod work_precision;

pub use alpha::alpha_svg;
pub use fit::fit_svg;
pub use work_precision::work_precision_svg;

use crate::CliError;
use crate::figure::Curve;
use plotters::prelude::*;

/// The palette of all plots, one colour per curve.
pub const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// A plotting failure as a CLI error.
pub fn err(e: impl std::fmt::Display) -> CliError {
    CliError::Numerical(format!("plotting failed: {e}"))
}

/// Draws a labelled line (width 2) into a chart with f64 axes.
pub fn labelled_line<DB, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    points: Vec<(f64, f64)>,
    color: RGBColor,
    label: String,
) -> Result<(), CliError>
where
    DB: DrawingBackend,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    chart
        .draw_series(LineSeries::new(points, color.stroke_width(2)))
        .map_err(err)?
        .label(label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
    Ok(())
}

/// Draws the legend box of a chart.
pub fn legend<'a, DB, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    position: SeriesLabelPosition,
) -> Result<(), CliError>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(position)
        .draw()
        .map_err(err)
}

/// Renders the curves to an SVG document.
pub fn profiles_svg(title: &str, curves: &[Curve]) -> Result<String, CliError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1100, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled(title, ("sans-serif", 20)).map_err(err)?;
        let panels = root.split_evenly((1, 2));
        let z_max = curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.0))
            .fold(0.0f64, f64::max)
            .max(1e-9);
        for (k, panel) in panels.iter().enumerate() {
            let value = |p: &(f64, f64, f64)| if k == 0 { p.1 } else { p.2 };
            let y_max = curves
                .iter()
                .flat_map(|c| c.points.iter().map(value))
                .fold(0.0f64, f64::max)
                .max(1e-12)
                * 1.05;
            let y_label = if k == 0 {
                "n* = n d³"
            } else {
                "T* = T/(m g d)"
            };
            let mut chart = ChartBuilder::on(panel)
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..z_max, 0.0..y_max)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc("z* = z/d")
                .y_desc(y_label)
                .draw()
                .map_err(err)?;
            for (i, c) in curves.iter().enumerate() {
                let pts = c.points.iter().map(|p| (p.0, value(p))).collect();
                labelled_line(&mut chart, pts, COLORS[i % COLORS.len()], c.label.clone())?;
            }
            legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}
