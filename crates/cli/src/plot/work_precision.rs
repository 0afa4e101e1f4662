//! The `ivp --sweep` work-precision plot.

use super::{COLORS, err, labelled_line, legend};
use crate::CliError;
use plotters::prelude::*;

/// Error against median wall time, one line per method: `series` holds (method, points of
/// (seconds, error)).
pub fn work_precision_svg(
    problem: &str,
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<String, CliError> {
    let all: Vec<(f64, f64)> = series.iter().flat_map(|s| s.1.iter().copied()).collect();
    let (tmin, tmax) = all
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (emin, emax) = all
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
    if all.is_empty() {
        return Err(CliError::Numerical("no successful run to plot".into()));
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{problem}: error against median wall time"),
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(
                (tmin / 1.5..tmax * 1.5).log_scale(),
                (emin / 3.0..emax * 3.0).log_scale(),
            )
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("median wall time [s]")
            .y_desc("error 10^-mescd")
            .x_label_formatter(&|x| format!("{x:.0e}"))
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .draw()
            .map_err(|e| err(&e))?;
        for ((m, pts), color) in series.iter().zip(COLORS) {
            let pts = pts.clone();
            labelled_line(&mut chart, pts.clone(), color, m.to_string())?;
            chart
                .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, color.filled())))
                .map_err(|e| err(&e))?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}
