//! The fit plot: per data set a row of n* and T* against height, the data with their error
//! bars and every fitted model, and below each a panel of the residuals (data − model)/σ.

use super::err;
use super::frame::{
    AXIS, CAPTION, Entry, FONT, Frame, INK, LineLook, LinearChart, Swatch, axis_range, data_marker,
    draw_line, drawing_order, error_bar_paths, grid, max_finite, mesh, min_finite, model_looks,
};
use super::svg::{Canvas, SvgBackend, px, upx};
use crate::PlotError;
use crate::figure::PlotSize;
use granhydro_fit::study::{Dataset, Study, StudyFit};
use granhydro_fit::synth::model_at;
use granhydro_integrator::HeightProfile;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Heights sampled per model curve.
const SAMPLES: usize = 300;

/// What every panel of the figure shares.
struct Models<'a> {
    fits: &'a [StudyFit],
    looks: Vec<LineLook>,
    flagged: Vec<bool>,
}

impl Models<'_> {
    /// Whether fit `c` sets the y-ranges: it is unflagged.
    fn trusted(&self, c: usize) -> bool {
        !self.flagged[c]
    }

    fn attributes(&self, c: usize) -> [(&'static str, &str); 2] {
        let class = if self.flagged[c] {
            "model flagged"
        } else {
            "model"
        };
        [
            ("class", class),
            ("data-closure", self.fits[c].closure.as_str()),
        ]
    }
}

/// The data of every data set with each fitted model, one row per data set.
pub fn fit_svg(
    study: &Study,
    fits: &[StudyFit],
    size: Option<PlotSize>,
) -> Result<String, PlotError> {
    let flagged: Vec<bool> = fits.iter().map(|f| !f.warnings.is_empty()).collect();
    let names: Vec<&str> = fits.iter().map(|f| f.closure.as_str()).collect();
    let models = Models {
        fits,
        looks: model_looks(&names, &flagged),
        flagged,
    };
    let frame = fit_frame(study, &models);
    let rows = study.datasets.len().max(1);
    let size = size.map_or_else(
        || {
            (
                1100,
                (frame.height(1100.0) + 330.0 * rows as f64).round() as u32,
            )
        },
        |s| (s.width, s.height),
    );
    let canvas = Canvas::new(size.0, size.1);
    let root = canvas.area();
    let body = frame.draw(&canvas, &root, size, (560.0, 230.0 * rows as f64))?;
    let cells = body.split_evenly((rows, 2));
    for (i, d) in study.datasets.iter().enumerate() {
        for k in 0..2 {
            let cell = &cells[2 * i + k];
            let (_, h) = cell.dim_in_pixel();
            let (main, residual) = cell.split_vertically(h * 2 / 3);
            let x = x_range(d);
            draw_values(&canvas, &main, d, i, k, x, &models)?;
            let last = i + 1 == study.datasets.len();
            draw_residuals(&canvas, &residual, d, i, k, x, &models, last)?;
        }
    }
    Ok(canvas.finish())
}

/// The legend (data, each fit) and the notes on flagged fits and heights.
fn fit_frame<'a>(study: &Study, models: &Models<'_>) -> Frame<'a> {
    let mut legend = vec![Entry {
        swatch: Swatch::Data,
        label: if study.weighted() {
            "data ± 1σ".into()
        } else {
            "data".into()
        },
    }];
    for (c, f) in models.fits.iter().enumerate() {
        legend.push(Entry {
            swatch: Swatch::Line(models.looks[c]),
            label: if models.flagged[c] {
                format!("{} (flagged)", f.closure)
            } else {
                f.closure.clone()
            },
        });
    }
    let mut notes = Vec::new();
    let flagged = models.flagged.iter().filter(|f| **f).count();
    if flagged > 0 {
        let by = if flagged < models.fits.len() {
            "the data and the unflagged fits"
        } else {
            "the data"
        };
        notes.push(format!(
            "Dashed: flagged fits (with warnings; see the fit report). The y-ranges are set by \
             {by}; a curve is cut where it leaves the axes."
        ));
    }
    let residual = if study.weighted() {
        "(d − m)/σ = (data − model)/σ"
    } else {
        "d − m = data − model (the data have no error columns)"
    };
    notes.push(format!(
        "Heights z in the data's origin; each model starts at its fitted floor z0. Below each \
         panel the residuals {residual} at the data heights."
    ));
    Frame {
        title: None,
        legend,
        notes,
    }
}

/// The height range of a data set's panels: from the floor (or the lowest point) to the last
/// point, padded so that no point sits on the edge.
fn x_range(d: &Dataset) -> (f64, f64) {
    let lo = min_finite(d.data.z.iter().copied()).unwrap_or(0.0).min(0.0);
    let hi = max_finite(d.data.z.iter().copied()).unwrap_or(1.0);
    let pad = 0.04 * (hi - lo).max(1e-9);
    (lo, hi + pad)
}

/// Data set `d`'s n* (k = 0) or T* (k = 1) values and one-sigma errors.
fn column(d: &Dataset, k: usize) -> (&[f64], Option<&[f64]>) {
    if k == 0 {
        (&d.data.n, d.data.n_err.as_deref())
    } else {
        (&d.data.t, d.data.t_err.as_deref())
    }
}

/// Fit `c`'s model of data set `i` at heights from its floor to the panel's right edge, in the
/// data's units; heights beyond the resolved profile break the line (NaN) instead of repeating
/// its last value.
fn model_curve(f: &StudyFit, i: usize, k: usize, (lo, hi): (f64, f64)) -> Vec<(f64, f64)> {
    let z0 = f.floor(i);
    let start = z0.max(lo);
    if start >= hi {
        return Vec::new();
    }
    let (p, scale) = (&f.profiles[i], f.density_scale(i));
    (0..=SAMPLES)
        .map(|s| {
            let z = start + (hi - start) * s as f64 / SAMPLES as f64;
            let v = p.state_at(z - z0).map_or(f64::NAN, |pt| {
                if k == 0 {
                    scale * pt.density
                } else {
                    pt.temperature
                }
            });
            (z, v)
        })
        .collect()
}

/// The panel of n* or T*: data with error bars, and every model.
fn draw_values(
    canvas: &Canvas,
    area: &DrawingArea<SvgBackend, Shift>,
    d: &Dataset,
    i: usize,
    k: usize,
    x: (f64, f64),
    models: &Models<'_>,
) -> Result<(), PlotError> {
    let (values, errors) = column(d, k);
    let curves: Vec<Vec<(f64, f64)>> = (0..models.fits.len())
        .map(|c| model_curve(&models.fits[c], i, k, x))
        .collect();
    let data_top = values
        .iter()
        .enumerate()
        .map(|(j, v)| v + errors.map_or(0.0, |e| e[j]));
    let model_top = curves
        .iter()
        .enumerate()
        .filter(|(c, _)| models.trusted(*c))
        .flat_map(|(_, pts)| pts.iter().map(|p| p.1));
    let top = max_finite(data_top.chain(model_top))
        .filter(|t| *t > 0.0)
        .map_or(1.0, |t| 1.08 * t);
    let mut chart = ChartBuilder::on(area)
        .caption(&d.name, TextStyle::from((FONT, px(CAPTION))).color(&INK))
        .margin_top(px(6.0))
        .margin_bottom(px(10.0))
        .margin_right(px(16.0))
        .margin_left(px(8.0))
        .x_label_area_size(0)
        .y_label_area_size(px(64.0))
        .build_cartesian_2d(
            axis_range("height", x.0, x.1)?,
            axis_range("value", 0.0, top)?,
        )
        .map_err(err)?;
    mesh(&mut chart.configure_mesh())
        .y_desc(if k == 0 {
            "n* [grains per d³]"
        } else {
            "T* [m g d]"
        })
        .draw()
        .map_err(err)?;
    for c in drawing_order(&models.looks) {
        let attributes = models.attributes(c);
        draw_line(
            &mut chart,
            canvas,
            &curves[c],
            (0.0, top),
            &models.looks[c],
            &attributes,
        )?;
    }
    canvas.begin_group(&[("class", "data")]);
    let drawn = draw_data(&mut chart, &d.data.z, values, errors);
    canvas.end_group();
    drawn
}

/// Data points with their error bars (capped), markers on top.
fn draw_data(
    chart: &mut LinearChart<'_>,
    z: &[f64],
    values: &[f64],
    errors: Option<&[f64]>,
) -> Result<(), PlotError> {
    let style = INK.stroke_width(upx(1.2));
    if let Some(e) = errors {
        for j in 0..z.len() {
            let (v, e) = (values[j], e[j]);
            let half =
                (chart.backend_coord(&(z[j], v - e)).1 - chart.backend_coord(&(z[j], v + e)).1) / 2;
            chart
                .draw_series(
                    error_bar_paths((0, 0), half)
                        .into_iter()
                        .map(|path| EmptyElement::at((z[j], v)) + PathElement::new(path, style)),
                )
                .map_err(err)?;
        }
    }
    chart
        .draw_series(
            z.iter()
                .zip(values)
                .map(|(&z, &v)| EmptyElement::at((z, v)) + data_marker((0, 0), INK, false)),
        )
        .map_err(err)?;
    Ok(())
}

/// (z, (data − model)/σ) of every fit at the data heights of data set `d` (number `i`), with
/// the model as the fit evaluates it (clamped to the floor below it); σ = 1 without errors.
fn residuals(d: &Dataset, i: usize, k: usize, models: &Models<'_>) -> Vec<Vec<(f64, f64)>> {
    let (values, errors) = column(d, k);
    models
        .fits
        .iter()
        .map(|f| {
            let z0 = f.floor(i);
            let scale = if k == 0 { f.density_scale(i) } else { 1.0 };
            (0..d.data.z.len())
                .map(|j| {
                    let z = d.data.z[j];
                    let m = model_at(&f.profiles[i], z, z0)
                        .map_or(f64::NAN, |(n, t)| if k == 0 { scale * n } else { t });
                    (z, (values[j] - m) / errors.map_or(1.0, |e| e[j]))
                })
                .collect()
        })
        .collect()
}

/// The half-range of a residual panel: the largest residual of the unflagged fits (of all
/// when every fit is flagged), at least 3σ for weighted data, with 15 % headroom.
fn residual_limit(residuals: &[Vec<(f64, f64)>], models: &Models<'_>, weighted: bool) -> f64 {
    let any_trusted = (0..models.fits.len()).any(|c| models.trusted(c));
    let reach = max_finite(
        residuals
            .iter()
            .enumerate()
            .filter(|(c, _)| models.trusted(*c) || !any_trusted)
            .flat_map(|(_, r)| r.iter().map(|p| p.1.abs())),
    );
    let floor = if weighted { 3.0 } else { 0.0 };
    let limit = 1.15 * reach.unwrap_or(1.0).max(floor);
    if limit > 0.0 { limit } else { 1.0 }
}

/// The residual panel: (data − model)/σ of every fit at the data heights.
#[allow(clippy::too_many_arguments)]
fn draw_residuals(
    canvas: &Canvas,
    area: &DrawingArea<SvgBackend, Shift>,
    d: &Dataset,
    i: usize,
    k: usize,
    x: (f64, f64),
    models: &Models<'_>,
    last: bool,
) -> Result<(), PlotError> {
    let errors = column(d, k).1;
    let residuals = residuals(d, i, k, models);
    let limit = residual_limit(&residuals, models, errors.is_some());
    let mut chart = ChartBuilder::on(area)
        .margin_right(px(16.0))
        .margin_left(px(8.0))
        .margin_bottom(px(4.0))
        .x_label_area_size(px(if last { 48.0 } else { 26.0 }))
        .y_label_area_size(px(64.0))
        .build_cartesian_2d(
            axis_range("height", x.0, x.1)?,
            axis_range("residual", -limit, limit)?,
        )
        .map_err(err)?;
    let mut m = chart.configure_mesh();
    mesh(&mut m)
        .y_labels(3)
        .y_desc(if errors.is_some() {
            "(d − m)/σ"
        } else {
            "d − m"
        })
        .axis_desc_style(TextStyle::from((FONT, px(AXIS - 2.0))).color(&INK));
    if last {
        m.x_desc("height z [d] (data origin)");
    }
    m.draw().map_err(err)?;
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(x.0, 0.0), (x.1, 0.0)],
            grid().mix(4.0).stroke_width(upx(1.0)),
        )))
        .map_err(err)?;
    for c in drawing_order(&models.looks) {
        let mut look = models.looks[c];
        look.width = look.width.min(if models.trusted(c) { 1.6 } else { 1.2 });
        draw_line(
            &mut chart,
            canvas,
            &residuals[c],
            (-limit, limit),
            &look,
            &models.attributes(c),
        )?;
        if models.trusted(c) {
            let color = look.color;
            chart
                .draw_series(
                    residuals[c]
                        .iter()
                        .filter(|p| p.1.abs() <= limit)
                        .map(|&p| {
                            EmptyElement::at(p) + Circle::new((0, 0), upx(2.4), color.filled())
                        }),
                )
                .map_err(err)?;
        }
    }
    Ok(())
}
