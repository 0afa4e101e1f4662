//! The phase map of a sweep: for each closure a panel over two axes, each bed's cell filled in
//! the colour of its outcome region, with contour lines of one quantity (marching squares on the
//! grid, the same levels in every panel). Log axes are drawn in log10 of the value with decade
//! (or 1-2-5) ticks; a Latin-hypercube sample is drawn as markers without contours.

use super::err;
use super::frame::{
    Entry, FONT, Frame, INK, LineLook, Swatch, axis_range, check_magnitudes, log_ticks, mesh,
    pow10_label,
};
use super::svg::{Canvas, SvgBackend, px, upx};
use crate::PlotError;
use crate::figure::{MapAxis, MapPanel, PhaseMap, PlotSize};
use granhydro_sweep::Region;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The fill of each region: light tints of Okabe & Ito's palette, so that the contour lines in
/// ink stay legible on every one; failures in greys.
pub fn region_color(r: Region) -> RGBColor {
    match r {
        Region::FluidizedInversion => RGBColor(158, 211, 240),
        Region::Fluidized => RGBColor(166, 219, 199),
        Region::Packing => RGBColor(242, 200, 119),
        Region::NoFreeSurface => RGBColor(227, 179, 207),
        Region::Unresolved => RGBColor(200, 200, 200),
        Region::Failed => RGBColor(127, 127, 127),
    }
}

const CONTOUR: LineLook = LineLook {
    color: INK,
    width: 1.3,
    dash: None,
};

/// Panel size in pixels and panels per row.
const PANEL: (f64, f64) = (440.0, 400.0);
const PER_ROW: usize = 3;

/// A linear coordinate (of the value, or of its log10) with ticks of our choosing.
struct Ticked {
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let fraction = (v - self.lo) / (self.hi - self.lo);
        let length = (limit.1 - limit.0) as f64;
        limit.0 + (length * fraction + 1e-3).floor() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.max_num_points() == 0 {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

type MapChart<'a> = ChartContext<'a, SvgBackend, Cartesian2d<Ticked, Ticked>>;

/// An axis in drawing coordinates: log10 of the value on a log axis.
fn t(axis: &MapAxis, v: f64) -> f64 {
    if axis.log { v.log10() } else { v }
}

/// The drawn extent of an axis: half a grid step beyond the outer grid values, or the range
/// with 3 % margins.
fn extent(axis: &MapAxis) -> (f64, f64) {
    let v: Vec<f64> = axis.values.iter().map(|&x| t(axis, x)).collect();
    match v.as_slice() {
        [] | [_] => {
            let (lo, hi) = (t(axis, axis.range.0), t(axis, axis.range.1));
            let pad = if hi > lo { 0.03 * (hi - lo) } else { 0.5 };
            (lo - pad, hi + pad)
        }
        v => {
            let (a, b, y, z) = (v[0], v[1], v[v.len() - 2], v[v.len() - 1]);
            (a - (b - a) / 2.0, z + (z - y) / 2.0)
        }
    }
}

/// The lower and upper edge of the cell of grid value k.
fn cell_edges(axis: &MapAxis, k: usize) -> (f64, f64) {
    let v: Vec<f64> = axis.values.iter().map(|&x| t(axis, x)).collect();
    let (lo, hi) = extent(axis);
    let below = if k == 0 { lo } else { (v[k - 1] + v[k]) / 2.0 };
    let above = if k + 1 == v.len() {
        hi
    } else {
        (v[k] + v[k + 1]) / 2.0
    };
    (below, above)
}

/// Ticks (in drawing coordinates) and their labels.
fn ticks(axis: &MapAxis, (lo, hi): (f64, f64)) -> Vec<f64> {
    if axis.log {
        log_ticks(10f64.powf(lo), 10f64.powf(hi))
            .0
            .into_iter()
            .map(f64::log10)
            .collect()
    } else {
        let step = nice_step((hi - lo) / 5.0);
        let first = (lo / step).ceil() as i64;
        let last = (hi / step).floor() as i64;
        (first..=last).map(|k| k as f64 * step).collect()
    }
}

/// 1, 2 or 5 times a power of ten, at least `raw`.
fn nice_step(raw: f64) -> f64 {
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * mag)
}

/// A tick label: plain for values of 0.001 to 10⁴, powers of ten beyond.
fn tick_label(axis: &MapAxis, u: f64) -> String {
    let v = if axis.log { 10f64.powf(u) } else { u };
    if v == 0.0 || (1e-3..1e4).contains(&v.abs()) {
        short(v)
    } else {
        pow10_label(v)
    }
}

/// A number to three significant digits, without trailing zeros.
fn short(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

/// Contour levels strictly inside the values' range: 1-2-5 decades for a positive quantity
/// spanning more than a factor 30, else evenly spaced nice values (about five).
fn levels(values: &[f64]) -> Vec<f64> {
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return Vec::new();
    }
    let inside = |v: &f64| *v > lo && *v < hi;
    if lo > 0.0 && hi / lo > 30.0 {
        let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
        let with = |ms: &[f64]| -> Vec<f64> {
            (k0..=k1)
                .flat_map(|k| ms.iter().map(move |m| m * 10f64.powi(k)))
                .filter(inside)
                .collect()
        };
        let fine = with(&[1.0, 2.0, 5.0]);
        return if fine.len() > 12 { with(&[1.0]) } else { fine };
    }
    let step = nice_step((hi - lo) / 5.0);
    ((lo / step).floor() as i64..=(hi / step).ceil() as i64)
        .map(|k| format!("{:.10e}", k as f64 * step).parse().unwrap_or(0.0))
        .filter(inside)
        .collect()
}

/// Renders the phase map to an SVG document.
pub fn phase_map_svg(map: &PhaseMap, size: Option<PlotSize>) -> Result<String, PlotError> {
    let n = map.panels.len().max(1);
    let cols = n.min(PER_ROW);
    let rows = n.div_ceil(cols);
    let values: Vec<f64> = map
        .panels
        .iter()
        .flat_map(|p| p.points.iter().filter_map(|q| q.value))
        .collect();
    let levels = match &map.contour {
        Some(label) if map.grid => {
            check_magnitudes(&format!("the contoured {label}"), &values)?;
            levels(&values)
        }
        _ => Vec::new(),
    };
    let frame = map_frame(map, &levels);
    let width = (cols as f64 * PANEL.0 + 20.0).round();
    let size = size.map_or_else(
        || {
            let h = rows as f64 * PANEL.1 + frame.height(width);
            (width as u32, h.round() as u32)
        },
        |s| (s.width, s.height),
    );
    let canvas = Canvas::new(size.0, size.1);
    let root = canvas.area();
    let body = frame.draw(
        &canvas,
        &root,
        size,
        (cols as f64 * 300.0, rows as f64 * 260.0),
    )?;
    let areas = body.split_evenly((rows, cols));
    for (panel, area) in map.panels.iter().zip(&areas) {
        draw_panel(&canvas, area, map, panel, &levels)?;
    }
    Ok(canvas.finish())
}

/// The legend (the regions that occur, the contour lines) and the notes.
fn map_frame<'a>(map: &'a PhaseMap, levels: &[f64]) -> Frame<'a> {
    let mut legend: Vec<Entry> = Region::ALL
        .into_iter()
        .filter(|r| {
            map.panels
                .iter()
                .any(|p| p.points.iter().any(|q| q.region == *r))
        })
        .map(|r| Entry {
            swatch: Swatch::Patch(region_color(r)),
            label: r.label().to_owned(),
        })
        .collect();
    let mut notes = map.notes.clone();
    if let (Some(label), false) = (&map.contour, levels.is_empty()) {
        legend.push(Entry {
            swatch: Swatch::Line(CONTOUR),
            label: format!("contours of {label}"),
        });
        let list: Vec<String> = levels.iter().map(|&v| short(v)).collect();
        notes.push(format!("Contour levels of {label}: {}.", list.join(", ")));
    }
    Frame {
        title: Some(&map.title),
        legend,
        notes,
    }
}

fn draw_panel(
    canvas: &Canvas,
    area: &DrawingArea<SvgBackend, Shift>,
    map: &PhaseMap,
    panel: &MapPanel,
    levels: &[f64],
) -> Result<(), PlotError> {
    let (xr, yr) = (extent(&map.x), extent(&map.y));
    axis_range(&map.x.label, xr.0, xr.1)?;
    axis_range(&map.y.label, yr.0, yr.1)?;
    let mut chart = ChartBuilder::on(area)
        .caption(
            &panel.closure,
            TextStyle::from((FONT, px(15.0))).color(&INK),
        )
        .margin_top(px(4.0))
        .margin_right(px(16.0))
        .margin_left(px(6.0))
        .x_label_area_size(px(46.0))
        .y_label_area_size(px(58.0))
        .build_cartesian_2d(
            Ticked {
                lo: xr.0,
                hi: xr.1,
                ticks: ticks(&map.x, xr),
            },
            Ticked {
                lo: yr.0,
                hi: yr.1,
                ticks: ticks(&map.y, yr),
            },
        )
        .map_err(err)?;
    mesh(&mut chart.configure_mesh())
        .x_desc(map.x.label.as_str())
        .y_desc(map.y.label.as_str())
        .x_label_formatter(&|u| tick_label(&map.x, *u))
        .y_label_formatter(&|u| tick_label(&map.y, *u))
        .draw()
        .map_err(err)?;
    if map.grid {
        draw_cells(canvas, &mut chart, map, panel)?;
        let grid = node_grid(map, panel);
        let mut placed = Vec::new();
        for (k, &level) in levels.iter().enumerate() {
            let along = (k as f64 + 1.0) / (levels.len() as f64 + 1.0);
            draw_contour(canvas, &mut chart, map, &grid, level, along, &mut placed)?;
        }
    } else {
        draw_markers(canvas, &mut chart, map, panel)?;
    }
    // the axes over the cells
    mesh(&mut chart.configure_mesh())
        .disable_mesh()
        .x_labels(0)
        .y_labels(0)
        .draw()
        .map_err(err)
}

/// The grid index of value `v` of an axis.
fn grid_index(axis: &MapAxis, v: f64) -> Option<usize> {
    axis.values
        .iter()
        .position(|&g| g == v || (g - v).abs() <= 1e-12 * g.abs())
}

fn draw_cells(
    canvas: &Canvas,
    chart: &mut MapChart,
    map: &PhaseMap,
    panel: &MapPanel,
) -> Result<(), PlotError> {
    for region in Region::ALL {
        let rects: Vec<_> = panel
            .points
            .iter()
            .filter(|p| p.region == region)
            .filter_map(|p| Some((grid_index(&map.x, p.x)?, grid_index(&map.y, p.y)?)))
            .map(|(i, j)| {
                let (x0, x1) = cell_edges(&map.x, i);
                let (y0, y1) = cell_edges(&map.y, j);
                Rectangle::new([(x0, y0), (x1, y1)], region_color(region).filled())
            })
            .collect();
        if rects.is_empty() {
            continue;
        }
        canvas.begin_group(&[("class", "region"), ("data-region", region.name())]);
        let drawn = chart.draw_series(rects).map(|_| ()).map_err(err);
        canvas.end_group();
        drawn?;
    }
    Ok(())
}

fn draw_markers(
    canvas: &Canvas,
    chart: &mut MapChart,
    map: &PhaseMap,
    panel: &MapPanel,
) -> Result<(), PlotError> {
    for region in Region::ALL {
        let color = region_color(region);
        let marks: Vec<_> = panel
            .points
            .iter()
            .filter(|p| p.region == region)
            .map(|p| {
                EmptyElement::at((t(&map.x, p.x), t(&map.y, p.y)))
                    + Circle::new((0, 0), upx(4.0), color.filled())
                    + Circle::new((0, 0), upx(4.0), INK.stroke_width(upx(0.6)))
            })
            .collect();
        canvas.begin_group(&[("class", "region"), ("data-region", region.name())]);
        let drawn = chart.draw_series(marks).map(|_| ()).map_err(err);
        canvas.end_group();
        drawn?;
    }
    Ok(())
}

/// The contoured values on the grid's nodes, `grid[i][j]` at (x_i, y_j).
fn node_grid(map: &PhaseMap, panel: &MapPanel) -> Vec<Vec<Option<f64>>> {
    let mut grid = vec![vec![None; map.y.values.len()]; map.x.values.len()];
    for p in &panel.points {
        if let (Some(i), Some(j)) = (grid_index(&map.x, p.x), grid_index(&map.y, p.y)) {
            grid[i][j] = p.value;
        }
    }
    grid
}

/// The segments of the contour at `level` (marching squares; a square with a corner without a
/// value has none; a saddle is split by the value at its centre).
fn segments(map: &PhaseMap, grid: &[Vec<Option<f64>>], level: f64) -> Vec<[(f64, f64); 2]> {
    let (xs, ys): (Vec<f64>, Vec<f64>) = (
        map.x.values.iter().map(|&v| t(&map.x, v)).collect(),
        map.y.values.iter().map(|&v| t(&map.y, v)).collect(),
    );
    let mut out = Vec::new();
    for i in 0..xs.len().saturating_sub(1) {
        for j in 0..ys.len().saturating_sub(1) {
            let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let Some(v) = corners
                .iter()
                .map(|&(a, b)| grid[a][b])
                .collect::<Option<Vec<f64>>>()
            else {
                continue;
            };
            let cross = |e: usize| -> Option<(f64, f64)> {
                let (a, b) = (e, (e + 1) % 4);
                if (v[a] >= level) == (v[b] >= level) {
                    return None;
                }
                let s = (level - v[a]) / (v[b] - v[a]);
                let (pa, pb) = (corners[a], corners[b]);
                Some((
                    xs[pa.0] + s * (xs[pb.0] - xs[pa.0]),
                    ys[pa.1] + s * (ys[pb.1] - ys[pa.1]),
                ))
            };
            let hits: Vec<(usize, (f64, f64))> =
                (0..4).filter_map(|e| cross(e).map(|p| (e, p))).collect();
            match hits.as_slice() {
                [(_, p), (_, q)] => out.push([*p, *q]),
                [(_, p0), (_, p1), (_, p2), (_, p3)] => {
                    let centre = v.iter().sum::<f64>() / 4.0;
                    if (centre >= level) == (v[0] >= level) {
                        out.push([*p0, *p1]);
                        out.push([*p2, *p3]);
                    } else {
                        out.push([*p0, *p3]);
                        out.push([*p1, *p2]);
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// Where to label a contour: the point of its segments nearest to the point a fraction `along`
/// up the panel's diagonal, away from the labels already placed (in fractions of the panel).
fn label_at(
    segs: &[[(f64, f64); 2]],
    (xr, yr): ((f64, f64), (f64, f64)),
    along: f64,
    placed: &mut Vec<(f64, f64)>,
) -> Option<(f64, f64)> {
    let unit = |p: (f64, f64)| ((p.0 - xr.0) / (xr.1 - xr.0), (p.1 - yr.0) / (yr.1 - yr.0));
    let mut candidates: Vec<(f64, (f64, f64))> = segs
        .iter()
        .map(|s| ((s[0].0 + s[1].0) / 2.0, (s[0].1 + s[1].1) / 2.0))
        .map(|m| {
            let u = unit(m);
            ((u.0 - along).hypot(u.1 - along), m)
        })
        .filter(|(_, m)| {
            let u = unit(*m);
            (0.06..0.94).contains(&u.0) && (0.05..0.95).contains(&u.1)
        })
        .collect();
    candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
    let free = |m: (f64, f64)| {
        let u = unit(m);
        placed
            .iter()
            .all(|p| ((p.0 - u.0) * 3.0).hypot((p.1 - u.1) * 8.0) > 1.0)
    };
    let (_, at) = *candidates.iter().find(|(_, m)| free(*m))?;
    placed.push(unit(at));
    Some(at)
}

fn draw_contour(
    canvas: &Canvas,
    chart: &mut MapChart,
    map: &PhaseMap,
    grid: &[Vec<Option<f64>>],
    level: f64,
    along: f64,
    placed: &mut Vec<(f64, f64)>,
) -> Result<(), PlotError> {
    let segs = segments(map, grid, level);
    if segs.is_empty() {
        return Ok(());
    }
    let text = short(level);
    canvas.begin_group(&[("class", "contour"), ("data-level", text.as_str())]);
    let style = CONTOUR.color.stroke_width(upx(CONTOUR.width));
    let drawn = chart
        .draw_series(segs.iter().map(|s| PathElement::new(s.to_vec(), style)))
        .map(|_| ());
    let nearest = label_at(&segs, (extent(&map.x), extent(&map.y)), along, placed);
    let labelled = drawn.and_then(|()| match nearest {
        Some(at) => {
            let half = (px(3.6 * text.chars().count() as f64 + 3.0), px(8.0));
            let label = TextStyle::from((FONT, px(12.0)))
                .color(&INK)
                .pos(Pos::new(HPos::Center, VPos::Center));
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(at)
                        + Rectangle::new(
                            [(-half.0, -half.1), (half.0, half.1)],
                            WHITE.mix(0.85).filled(),
                        )
                        + Text::new(text.clone(), (0, 0), label),
                ))
                .map(|_| ())
        }
        None => Ok(()),
    });
    canvas.end_group();
    labelled.map_err(err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contour_levels_lie_inside_the_range_and_ticks_are_nice() {
        assert_eq!(levels(&[0.05, 0.95]), vec![0.2, 0.4, 0.6, 0.8]);
        let log = levels(&[0.01, 50.0]);
        assert!(log.contains(&0.1) && log.contains(&10.0) && log.iter().all(|v| *v > 0.01));
        assert!(levels(&[1.0, 1.0]).is_empty());
        assert_eq!(nice_step(0.13), 0.2);
        assert_eq!(short(0.5), "0.5");
        assert_eq!(short(12.345), "12.3");
    }

    #[test]
    fn a_square_crossed_by_a_level_gives_one_segment() {
        let axis = |values: Vec<f64>| MapAxis {
            label: String::new(),
            log: false,
            values,
            range: (0.0, 1.0),
        };
        let map = PhaseMap {
            title: String::new(),
            x: axis(vec![0.0, 1.0]),
            y: axis(vec![0.0, 1.0]),
            grid: true,
            contour: None,
            panels: Vec::new(),
            notes: Vec::new(),
        };
        // z = x: the level 0.25 is the vertical line x = 0.25
        let grid = vec![vec![Some(0.0), Some(0.0)], vec![Some(1.0), Some(1.0)]];
        let s = segments(&map, &grid, 0.25);
        assert_eq!(s.len(), 1);
        assert!(s[0].iter().all(|p| (p.0 - 0.25).abs() < 1e-15));
        // a corner without a value: no segment
        let holed = vec![vec![Some(0.0), None], vec![Some(1.0), Some(1.0)]];
        assert!(segments(&map, &holed, 0.25).is_empty());
    }
}
