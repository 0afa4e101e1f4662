//! The `nmr alpha` plot.

use super::{err, legend};
use crate::CliError;
use plotters::prelude::*;

/// The stretching exponent α against height, with the reference lines α = 2 and 3/2.
pub fn alpha_svg(rows: &[serde_json::Value]) -> Result<String, CliError> {
    let pts: Vec<(f64, f64, f64)> = rows
        .iter()
        .filter_map(|r| {
            Some((
                r["v"].as_f64()?,
                r["alpha"].as_f64()?,
                r["alpha_err"].as_f64().unwrap_or(0.0),
            ))
        })
        .collect();
    let (vmin, vmax) = pts
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (700, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let pad = 0.05 * (vmax - vmin).max(1e-9);
        let mut chart = ChartBuilder::on(&root)
            .caption("stretching exponent α against height", ("sans-serif", 18))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d((vmin - pad)..(vmax + pad), 1.0..2.5)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("height [mm]")
            .y_desc("α")
            .draw()
            .map_err(|e| err(&e))?;
        for (level, label) in [(2.0, "Gaussian α = 2"), (1.5, "α = 3/2")] {
            chart
                .draw_series(LineSeries::new(
                    vec![(vmin - pad, level), (vmax + pad, level)],
                    BLACK.mix(0.5).stroke_width(1),
                ))
                .map_err(|e| err(&e))?
                .label(label)
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.5)));
        }
        chart
            .draw_series(pts.iter().map(|&(v, a, e)| {
                PathElement::new(vec![(v, a - e), (v, a + e)], RGBColor(31, 119, 180))
            }))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(
                pts.iter()
                    .map(|&(v, a, _)| Circle::new((v, a), 4, RGBColor(31, 119, 180).filled())),
            )
            .map_err(|e| err(&e))?
            .label("fitted α ± 1σ")
            .legend(|(x, y)| Circle::new((x + 10, y), 4, RGBColor(31, 119, 180).filled()));
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}
