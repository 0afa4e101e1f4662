//! The fit plot: data and fitted models.

use super::{COLORS, err, labelled_line, legend};
use crate::CliError;
use granhydro_fit::study::{Study, StudyFit};
use granhydro_fit::synth::model_at;
use plotters::prelude::*;

/// The data of every data set with each fitted model: n and T against height, one row per
/// data set.
pub fn fit_svg(study: &Study, fits: &[StudyFit]) -> Result<String, CliError> {
    let rows = study.datasets.len();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1000, 300 * rows as u32)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let panels = root.split_evenly((rows, 2));
        for (i, d) in study.datasets.iter().enumerate() {
            let z_max = d.data.z.iter().cloned().fold(f64::MIN, f64::max);
            let z_min = d.data.z.iter().cloned().fold(f64::MAX, f64::min);
            for k in 0..2 {
                let values = if k == 0 { &d.data.n } else { &d.data.t };
                let y_max = values.iter().cloned().fold(0.0, f64::max) * 1.25;
                let mut chart = ChartBuilder::on(&panels[2 * i + k])
                    .caption(
                        format!("{}: {}", d.name, if k == 0 { "n*" } else { "T*" }),
                        ("sans-serif", 16),
                    )
                    .margin(10)
                    .x_label_area_size(35)
                    .y_label_area_size(50)
                    .build_cartesian_2d(z_min.min(0.0)..z_max, 0.0..y_max.max(1e-12))
                    .map_err(|e| err(&e))?;
                chart
                    .configure_mesh()
                    .x_desc("z (data origin) / d")
                    .draw()
                    .map_err(|e| err(&e))?;
                chart
                    .draw_series(
                        d.data
                            .z
                            .iter()
                            .zip(values)
                            .map(|(&z, &v)| Circle::new((z, v), 3, BLACK.filled())),
                    )
                    .map_err(|e| err(&e))?
                    .label("data")
                    .legend(|(x, y)| Circle::new((x + 10, y), 3, BLACK.filled()));
                for (c, f) in fits.iter().enumerate() {
                    let z0 = f.floor(i);
                    let color = COLORS[c % COLORS.len()];
                    let p = &f.profiles[i];
                    // the model in the data's units (a fitted density scale for normalized data)
                    let scale = f.density_scale(i);
                    let pts: Vec<(f64, f64)> = (0..=300)
                        .filter_map(|s| {
                            let z = z0 + (z_max - z0) * s as f64 / 300.0;
                            model_at(p, z, z0).map(|(n, t)| (z, if k == 0 { scale * n } else { t }))
                        })
                        .collect();
                    labelled_line(&mut chart, pts, color, f.closure.clone())?;
                }
                legend(&mut chart, SeriesLabelPosition::UpperRight)?;
            }
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}
