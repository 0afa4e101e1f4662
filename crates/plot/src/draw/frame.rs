//! The look every figure shares: text sizes, colours and line styles, the frame around the
//! panels (title, a legend above them that never covers data, notes below), axis meshes, decade
//! ticks, and curves clipped at the axes instead of flattened onto them.

use super::err;
use super::svg::{Canvas, SvgBackend, px, text_width, upx};
use crate::PlotError;
use plotters::chart::MeshStyle;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The font family of every text.
pub const FONT: &str = "sans-serif";
/// Text sizes in pixels: figure title, panel caption, axis label, tick label, legend, note.
pub const TITLE: f64 = 18.0;
pub const CAPTION: f64 = 15.0;
pub const AXIS: f64 = 15.0;
pub const TICK: f64 = 14.0;
pub const LEGEND: f64 = 14.0;
pub const NOTE: f64 = 13.0;

/// Text and axes.
pub const INK: RGBColor = RGBColor(34, 34, 34);

/// Gridlines: a light neutral grey no curve uses.
pub fn grid() -> RGBAColor {
    BLACK.mix(0.11)
}

/// Curve colours (Okabe & Ito's palette, distinguishable with the common colour-vision
/// deficiencies), one per curve in order.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(128, 128, 128),
];

/// Dash patterns (SVG `stroke-dasharray`, pixels) of flagged curves, one per flagged curve in
/// order: dashed, dotted, dash-dot, long dash, dash-dot-dot.
const DASHES: [&str; 5] = ["8 4", "2 3", "10 3 2 3", "16 5", "8 3 2 3 2 3"];

/// Widths of the solid (unflagged) curves in order: curves that coincide show as a thin line
/// inside a wider one of another colour.
const SOLID_WIDTHS: [f64; 3] = [3.4, 2.2, 1.3];

/// Widths of the dashed (flagged) curves in order, thinner than the solid ones and decreasing
/// for the same reason.
const DASHED_WIDTHS: [f64; 3] = [2.4, 1.8, 1.4];

/// How a line is drawn.
#[derive(Clone, Copy, Debug)]
pub struct LineLook {
    pub color: RGBColor,
    /// Stroke width in pixels.
    pub width: f64,
    /// SVG dash pattern; `None` is solid.
    pub dash: Option<&'static str>,
}

/// The looks of model curves of the closures `names`, given which are flagged: every closure
/// its own colour, the same in every figure (by its place in the registry); unflagged curves
/// solid, flagged ones thinner and each with its own dash pattern, both of decreasing width.
pub fn model_looks(names: &[&str], flagged: &[bool]) -> Vec<LineLook> {
    let registry: Vec<&str> = granhydro_closures::registered()
        .iter()
        .map(|c| c.name)
        .collect();
    let (mut solid, mut dashed) = (0, 0);
    names
        .iter()
        .zip(flagged)
        .enumerate()
        .map(|(k, (name, &f))| {
            let slot = registry
                .iter()
                .position(|r| r == name)
                .unwrap_or(registry.len() + k);
            let color = PALETTE[slot % PALETTE.len()];
            if f {
                dashed += 1;
                LineLook {
                    color,
                    width: DASHED_WIDTHS[(dashed - 1) % DASHED_WIDTHS.len()],
                    dash: Some(DASHES[(dashed - 1) % DASHES.len()]),
                }
            } else {
                solid += 1;
                LineLook {
                    color,
                    width: SOLID_WIDTHS[(solid - 1) % SOLID_WIDTHS.len()],
                    dash: None,
                }
            }
        })
        .collect()
}

/// The order to draw model curves in: flagged ones first (below), then the solid ones, each
/// kind from the widest to the thinnest.
pub fn drawing_order(looks: &[LineLook]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..looks.len()).collect();
    order.sort_by(|&a, &b| {
        let key = |k: usize| (looks[k].dash.is_none(), -looks[k].width);
        key(a)
            .partial_cmp(&key(b))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    order
}

/// Point markers.
#[derive(Clone, Copy, Debug)]
pub enum Marker {
    Circle,
    Square,
    Triangle,
    Diamond,
    /// A triangle pointing down.
    TriangleDown,
    /// A plus sign (a filled cross of two bars).
    Plus,
    /// The plus sign turned by 45°.
    Cross,
    /// A five-pointed star.
    Star,
}

/// One marker per series in order (with [`PALETTE`], eight series differ in both shape and
/// colour: the methods of `ivp --sweep` with its peers).
pub const MARKERS: [Marker; 8] = [
    Marker::Circle,
    Marker::Square,
    Marker::Triangle,
    Marker::Diamond,
    Marker::TriangleDown,
    Marker::Plus,
    Marker::Cross,
    Marker::Star,
];

/// A marker of radius `r` pixels centred at backend point `at`, filled.
pub fn marker_element(
    marker: Marker,
    at: (i32, i32),
    r: f64,
    color: RGBColor,
) -> DynElement<'static, SvgBackend, (i32, i32)> {
    let (x, y) = at;
    let (d, style) = (px(r), color.filled());
    match marker {
        Marker::Circle => Circle::new(at, upx(r), style).into_dyn(),
        Marker::Square => {
            let d = px(0.85 * r);
            Rectangle::new([(x - d, y - d), (x + d, y + d)], style).into_dyn()
        }
        Marker::Triangle => Polygon::new(
            vec![
                (x, y - d),
                (x + px(r * 0.95), y + px(r * 0.65)),
                (x - px(r * 0.95), y + px(r * 0.65)),
            ],
            style,
        )
        .into_dyn(),
        Marker::Diamond => {
            Polygon::new(vec![(x, y - d), (x + d, y), (x, y + d), (x - d, y)], style).into_dyn()
        }
        Marker::TriangleDown => Polygon::new(
            vec![
                (x, y + d),
                (x + px(r * 0.95), y - px(r * 0.65)),
                (x - px(r * 0.95), y - px(r * 0.65)),
            ],
            style,
        )
        .into_dyn(),
        Marker::Plus => Polygon::new(plus(at, r, 0.0), style).into_dyn(),
        Marker::Cross => Polygon::new(plus(at, r, std::f64::consts::FRAC_PI_4), style).into_dyn(),
        Marker::Star => Polygon::new(star(at, 1.15 * r), style).into_dyn(),
    }
}

/// The outline of a five-pointed star of outer radius r pixels (inner radius 0.45 r) centred
/// at `at`, a point upwards.
fn star(at: (i32, i32), r: f64) -> Vec<(i32, i32)> {
    (0..10)
        .map(|k| {
            let radius = if k % 2 == 0 { r } else { 0.45 * r };
            let angle = std::f64::consts::PI * (k as f64 / 5.0 - 0.5);
            (
                at.0 + px(radius * angle.cos()),
                at.1 + px(radius * angle.sin()),
            )
        })
        .collect()
}

/// The outline of a plus sign of radius r pixels (bars 0.7 r wide) centred at `at`, turned by
/// `angle` radians.
fn plus(at: (i32, i32), r: f64, angle: f64) -> Vec<(i32, i32)> {
    let (w, (sin, cos)) = (0.35 * r, angle.sin_cos());
    [
        (-w, -r),
        (w, -r),
        (w, -w),
        (r, -w),
        (r, w),
        (w, w),
        (w, r),
        (-w, r),
        (-w, w),
        (-r, w),
        (-r, -w),
        (-w, -w),
    ]
    .into_iter()
    .map(|(u, v)| {
        let (u, v) = (u * cos - v * sin, u * sin + v * cos);
        (at.0 + px(u), at.1 + px(v))
    })
    .collect()
}

/// A legend entry's symbol.
#[derive(Clone, Copy, Debug)]
pub enum Swatch {
    Line(LineLook),
    Marker(Marker, RGBColor),
    /// A data point with its error bar.
    Data,
    /// A hollow marker with its error bar.
    HollowData(RGBColor),
    /// A filled patch (a region of a map).
    Patch(RGBColor),
}

/// One legend entry.
pub struct Entry {
    pub swatch: Swatch,
    pub label: String,
}

const SWATCH: f64 = 34.0;
const ENTRY_GAP: f64 = 26.0;
const LEGEND_ROW: f64 = 24.0;
const NOTE_ROW: f64 = 18.0;
const TITLE_BAND: f64 = 36.0;
const NOTE_GAP: f64 = 8.0;

fn entry_width(e: &Entry) -> f64 {
    SWATCH + 8.0 + text_width(&e.label, LEGEND)
}

/// The legend's rows: entries laid out left to right, wrapped at `width` pixels.
fn legend_rows(entries: &[Entry], width: f64) -> Vec<Vec<&Entry>> {
    let mut rows: Vec<Vec<&Entry>> = Vec::new();
    let mut used = 0.0;
    for e in entries {
        let w = entry_width(e);
        match rows.last_mut() {
            Some(row) if used + ENTRY_GAP + w <= width => {
                used += ENTRY_GAP + w;
                row.push(e);
            }
            _ => {
                used = w;
                rows.push(vec![e]);
            }
        }
    }
    rows
}

/// Words of `text` in lines of at most `width` pixels at the note size.
fn wrap(text: &str, width: f64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split(' ') {
        match lines.last_mut() {
            Some(line) if text_width(&format!("{line} {word}"), NOTE) <= width => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_owned()),
        }
    }
    lines
}

/// What surrounds the panels of a figure.
pub struct Frame<'a> {
    pub title: Option<&'a str>,
    pub legend: Vec<Entry>,
    pub notes: Vec<String>,
}

impl Frame<'_> {
    /// The height in pixels the frame takes at figure width `width`.
    pub fn height(&self, width: f64) -> f64 {
        let side = width - 2.0 * FRAME_MARGIN;
        let title = if self.title.is_some() {
            TITLE_BAND
        } else {
            10.0
        };
        let legend = legend_rows(&self.legend, side).len() as f64 * LEGEND_ROW;
        let notes: usize = self.notes.iter().map(|n| wrap(n, side).len()).sum();
        let gap = if notes > 0 { NOTE_GAP } else { 0.0 };
        title + legend + 6.0 + gap + notes as f64 * NOTE_ROW + 10.0
    }

    /// Draws the title, legend and notes; returns the area left for the panels, at least
    /// `min_body` pixels (else the figure size is an input error).
    pub fn draw(
        &self,
        canvas: &Canvas,
        root: &DrawingArea<SvgBackend, Shift>,
        size: (u32, u32),
        min_body: (f64, f64),
    ) -> Result<DrawingArea<SvgBackend, Shift>, PlotError> {
        let (w, h) = (size.0 as f64, size.1 as f64);
        let side = w - 2.0 * FRAME_MARGIN;
        let body_h = h - self.height(w);
        if body_h < min_body.1 || w < min_body.0 {
            let need = (
                min_body.0.max(w),
                (self.height(min_body.0.max(w)) + min_body.1).ceil(),
            );
            return Err(PlotError::Input(format!(
                "--plot-size {}x{} is too small for this figure: it needs at least {:.0}x{:.0} \
                 pixels",
                size.0, size.1, need.0, need.1
            )));
        }
        let mut y = 10.0;
        if let Some(title) = self.title {
            let style = TextStyle::from((FONT, px(TITLE)))
                .color(&INK)
                .pos(Pos::new(HPos::Center, VPos::Top));
            root.draw(&Text::new(title.to_owned(), (px(w / 2.0), px(8.0)), style))
                .map_err(err)?;
            y = TITLE_BAND;
        }
        for row in legend_rows(&self.legend, side) {
            let row_w: f64 = row.iter().map(|e| entry_width(e)).sum::<f64>()
                + ENTRY_GAP * (row.len() as f64 - 1.0);
            let mut x = (w - row_w) / 2.0;
            for e in row {
                draw_entry(canvas, root, e, x, y + LEGEND_ROW / 2.0)?;
                x += entry_width(e) + ENTRY_GAP;
            }
            y += LEGEND_ROW;
        }
        let top = y + 6.0;
        let mut ny = top + body_h + NOTE_GAP;
        for note in &self.notes {
            for line in wrap(note, side) {
                let style = TextStyle::from((FONT, px(NOTE)))
                    .color(&INK)
                    .pos(Pos::new(HPos::Left, VPos::Top));
                root.draw(&Text::new(line, (px(FRAME_MARGIN), px(ny)), style))
                    .map_err(err)?;
                ny += NOTE_ROW;
            }
        }
        Ok(root.margin(px(top), px(h - top - body_h), 0, 0))
    }
}

/// The left and right margin of titles, legends and notes, in pixels.
const FRAME_MARGIN: f64 = 16.0;

fn draw_entry(
    canvas: &Canvas,
    root: &DrawingArea<SvgBackend, Shift>,
    e: &Entry,
    x: f64,
    y: f64,
) -> Result<(), PlotError> {
    let mid = (px(x + SWATCH / 2.0), px(y));
    match e.swatch {
        Swatch::Line(look) => {
            group(canvas, &look, &[("class", "legend-swatch")]);
            let line = PathElement::new(
                vec![(px(x), px(y)), (px(x + SWATCH), px(y))],
                look.color.stroke_width(upx(look.width)),
            );
            let drawn = root.draw(&line).map_err(err);
            canvas.end_group();
            drawn?;
        }
        Swatch::Marker(m, color) => {
            root.draw(&marker_element(m, mid, 4.5, color))
                .map_err(err)?;
        }
        Swatch::Patch(color) => {
            let corners = [
                (px(x + 4.0), px(y - 7.0)),
                (px(x + SWATCH - 4.0), px(y + 7.0)),
            ];
            root.draw(&Rectangle::new(corners, color.filled()))
                .map_err(err)?;
            root.draw(&Rectangle::new(corners, INK.stroke_width(upx(0.8))))
                .map_err(err)?;
        }
        Swatch::Data | Swatch::HollowData(_) => {
            let (color, hollow) = match e.swatch {
                Swatch::HollowData(c) => (c, true),
                _ => (INK, false),
            };
            for path in error_bar_paths(mid, px(8.0)) {
                root.draw(&PathElement::new(path, color.stroke_width(upx(1.3))))
                    .map_err(err)?;
            }
            root.draw(&data_marker(mid, color, hollow)).map_err(err)?;
        }
    }
    let style = TextStyle::from((FONT, px(LEGEND)))
        .color(&INK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    root.draw(&Text::new(
        e.label.clone(),
        (px(x + SWATCH + 8.0), px(y)),
        style,
    ))
    .map_err(err)?;
    Ok(())
}

/// Hollow markers with their ±1σ bars and caps drawn over them (a bar shorter than the marker
/// still shows inside it; the caps are wider than the marker); points without a finite
/// positive error get the marker alone.
pub fn draw_points(
    chart: &mut LinearChart<'_>,
    pts: &[(f64, f64, Option<f64>)],
    color: RGBColor,
) -> Result<(), PlotError> {
    chart
        .draw_series(
            pts.iter()
                .map(|&(x, y, _)| EmptyElement::at((x, y)) + data_marker((0, 0), color, true)),
        )
        .map_err(err)?;
    let style = color.stroke_width(upx(1.4));
    for &(x, y, e) in pts {
        let Some(e) = e.filter(|e| e.is_finite() && *e > 0.0) else {
            continue;
        };
        let half = (chart.backend_coord(&(x, y - e)).1 - chart.backend_coord(&(x, y + e)).1) / 2;
        chart
            .draw_series(
                error_bar_paths((0, 0), half)
                    .into_iter()
                    .map(|path| EmptyElement::at((x, y)) + PathElement::new(path, style)),
            )
            .map_err(err)?;
    }
    Ok(())
}

/// The bar and two caps of an error bar from `at.1 - half` to `at.1 + half` (backend units).
pub fn error_bar_paths(at: (i32, i32), half: i32) -> [Vec<(i32, i32)>; 3] {
    let (x, y) = at;
    let cap = px(4.0);
    [
        vec![(x, y - half), (x, y + half)],
        vec![(x - cap, y - half), (x + cap, y - half)],
        vec![(x - cap, y + half), (x + cap, y + half)],
    ]
}

/// A data point's marker: filled, or hollow so that a short error bar shows through it.
pub fn data_marker(
    at: (i32, i32),
    color: RGBColor,
    hollow: bool,
) -> DynElement<'static, SvgBackend, (i32, i32)> {
    if hollow {
        Circle::new(at, upx(3.6), color.stroke_width(upx(1.5))).into_dyn()
    } else {
        Circle::new(at, upx(3.0), color.filled()).into_dyn()
    }
}

/// Opens the group a line is drawn in: its dash pattern and the given attributes.
pub fn group(canvas: &Canvas, look: &LineLook, attributes: &[(&str, &str)]) {
    let mut a: Vec<(&str, &str)> = attributes.to_vec();
    if let Some(d) = look.dash {
        a.push(("stroke-dasharray", d));
    }
    canvas.begin_group(&a);
}

/// A chart with linear f64 axes on the canvas.
pub type LinearChart<'a> =
    ChartContext<'a, SvgBackend, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The common mesh: light grey gridlines at the labelled ticks, no minor lines, ink axes and
/// labels at the figure's text sizes.
pub fn mesh<'m, 'a, 'b, X, Y>(
    m: &'m mut MeshStyle<'a, 'b, X, Y, SvgBackend>,
) -> &'m mut MeshStyle<'a, 'b, X, Y, SvgBackend>
where
    X: Ranged,
    Y: Ranged,
{
    m.bold_line_style(grid().stroke_width(upx(1.0)))
        .light_line_style(TRANSPARENT)
        .axis_style(INK.stroke_width(upx(1.2)))
        .label_style(TextStyle::from((FONT, px(TICK))).color(&INK))
        .axis_desc_style(TextStyle::from((FONT, px(AXIS))).color(&INK))
        .set_all_tick_mark_size(px(5.0))
        .x_labels(7)
        .y_labels(6)
}

/// The pieces of a polyline that lie within lo ≤ y ≤ hi, cut where it crosses a bound (so a
/// curve leaving the axes ends at their edge instead of running along it); non-finite points
/// break the line too.
pub fn clip(points: &[(f64, f64)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    let mut pieces: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    let inside = |p: (f64, f64)| p.0.is_finite() && p.1.is_finite() && p.1 >= lo && p.1 <= hi;
    if let Some(&first) = points.first().filter(|&&p| inside(p)) {
        pieces[0].push(first);
    }
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let open = pieces.last().is_some_and(|p| !p.is_empty());
        let finite = [a.0, a.1, b.0, b.1].iter().all(|v| v.is_finite());
        let Some((t0, t1)) = finite.then(|| span_within(a.1, b.1, lo, hi)).flatten() else {
            if open {
                pieces.push(Vec::new());
            }
            continue;
        };
        let at = |t: f64| (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
        if t0 > 0.0 || !open {
            if open {
                pieces.push(Vec::new());
            }
            if let Some(piece) = pieces.last_mut() {
                piece.push(at(t0));
            }
        }
        if let Some(piece) = pieces.last_mut() {
            piece.push(at(t1));
        }
        if t1 < 1.0 {
            pieces.push(Vec::new());
        }
    }
    pieces.retain(|p| p.len() > 1);
    pieces
}

/// The parameter interval [t0, t1] ⊂ [0, 1] where y(t) = ya + t (yb - ya) lies in [lo, hi].
fn span_within(ya: f64, yb: f64, lo: f64, hi: f64) -> Option<(f64, f64)> {
    let dy = yb - ya;
    if dy == 0.0 {
        return (ya >= lo && ya <= hi).then_some((0.0, 1.0));
    }
    let (ta, tb) = ((lo - ya) / dy, (hi - ya) / dy);
    let (t0, t1) = (ta.min(tb).max(0.0), ta.max(tb).min(1.0));
    (t0 <= t1).then_some((t0, t1))
}

/// Draws a line, clipped to lo ≤ y ≤ hi, in its look, inside a group with `attributes`.
pub fn draw_line<X, Y>(
    chart: &mut ChartContext<'_, SvgBackend, Cartesian2d<X, Y>>,
    canvas: &Canvas,
    points: &[(f64, f64)],
    (lo, hi): (f64, f64),
    look: &LineLook,
    attributes: &[(&str, &str)],
) -> Result<(), PlotError>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    group(canvas, look, attributes);
    let style = look.color.stroke_width(upx(look.width));
    let drawn = clip(points, lo, hi)
        .into_iter()
        .try_for_each(|piece| {
            chart
                .draw_series(std::iter::once(PathElement::new(piece, style)))
                .map(|_| ())
        })
        .map_err(err);
    canvas.end_group();
    drawn
}

/// The largest magnitude a plotted axis may reach: beyond, the width of a range (and the tick
/// steps) can overflow to infinity, on which the axis layout would never end.
pub const MAX_AXIS_MAGNITUDE: f64 = 1e300;

/// An axis range checked before a chart is built on it, the one rule for every plot: both ends
/// finite and at most [`MAX_AXIS_MAGNITUDE`], and `lo < hi` by more than rounding (a range of
/// zero width at 1.7e308, padded by 0.05, is still of zero width). `what` names the axis.
pub fn axis_range(what: &str, lo: f64, hi: f64) -> Result<std::ops::Range<f64>, PlotError> {
    let scale = lo.abs().max(hi.abs());
    if scale <= MAX_AXIS_MAGNITUDE && hi - lo > 1e-12 * scale {
        Ok(lo..hi)
    } else {
        Err(PlotError::Input(format!(
            "cannot plot: the {what} axis would span [{lo:e}, {hi:e}]; a plot needs a finite \
             range of nonzero width with values of magnitude at most {MAX_AXIS_MAGNITUDE:e} \
             (the data or results hold absurd values)"
        )))
    }
}

/// A logarithmic axis range, checked by the rule of [`axis_range`] on the decades it spans
/// (log10 of both ends, each of a normal positive number, so that a range reaching 0 or a
/// subnormal is refused rather than laid out with billions of decades).
pub fn log_axis_range(what: &str, lo: f64, hi: f64) -> Result<std::ops::Range<f64>, PlotError> {
    let decades = if lo.is_normal() && lo > 0.0 && hi.is_normal() && hi > 0.0 {
        (lo.log10(), hi.log10())
    } else {
        (f64::NAN, f64::NAN)
    };
    axis_range(&format!("{what} (logarithmic)"), decades.0, decades.1)
        .map(|_| lo..hi)
        .map_err(|_| {
            PlotError::Input(format!(
                "cannot plot: the {what} axis would span [{lo:e}, {hi:e}] on a logarithmic \
                 scale; a plot needs a range of nonzero width between {:e} and \
                 {MAX_AXIS_MAGNITUDE:e} (the data or results hold absurd values)",
                f64::MIN_POSITIVE
            ))
        })
}

/// Values drawn without an axis of their own (a map's contoured quantity), checked by the
/// magnitude rule of [`axis_range`]: a non-finite value or one beyond [`MAX_AXIS_MAGNITUDE`]
/// is an error rather than a silently empty or garbled drawing.
pub fn check_magnitudes(what: &str, values: &[f64]) -> Result<(), PlotError> {
    match values
        .iter()
        .find(|v| v.is_nan() || v.abs() > MAX_AXIS_MAGNITUDE)
    {
        None => Ok(()),
        Some(v) => Err(PlotError::Input(format!(
            "cannot plot: {what} holds {v:e}; a plot draws values of magnitude at most \
             {MAX_AXIS_MAGNITUDE:e} (the data or results hold absurd values)"
        ))),
    }
}

/// The largest finite value, if any.
pub fn max_finite(values: impl IntoIterator<Item = f64>) -> Option<f64> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |m, v| Some(m.map_or(v, |m: f64| m.max(v))))
}

/// The smallest finite value, if any.
pub fn min_finite(values: impl IntoIterator<Item = f64>) -> Option<f64> {
    max_finite(values.into_iter().map(|v| -v)).map(|v| -v)
}

/// Tick values of a logarithmic axis from lo to hi (0 < lo < hi): (labelled, minor). The
/// labelled ones are the decades, with 2× and 5× (then every multiple) added while fewer than
/// three lie in the range.
pub fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let within = |mantissas: &[f64]| -> Vec<f64> {
        (k0..=k1)
            .flat_map(|k| mantissas.iter().map(move |m| m * 10f64.powi(k)))
            .filter(|v| *v >= lo * (1.0 - 1e-9) && *v <= hi * (1.0 + 1e-9))
            .collect()
    };
    let every: Vec<f64> = (1..10).map(f64::from).collect();
    let mut labelled = within(&[1.0]);
    if labelled.len() < 3 {
        labelled = within(&[1.0, 2.0, 5.0]);
    }
    if labelled.len() < 3 {
        labelled = within(&every);
    }
    let minor = within(&every)
        .into_iter()
        .filter(|v| !labelled.iter().any(|l| (l / v - 1.0).abs() < 1e-9))
        .collect();
    (labelled, minor)
}

/// A tick label of a logarithmic axis: 10⁻⁴, 2×10⁻⁵.
pub fn pow10_label(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return String::new();
    }
    let k = (v.log10() + 1e-9).floor() as i32;
    let mantissa = (v / 10f64.powi(k)).round();
    let exponent: String = k
        .to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            d => ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'][d as usize - '0' as usize],
        })
        .collect();
    if mantissa == 1.0 {
        format!("10{exponent}")
    } else {
        format!("{mantissa}×10{exponent}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_clipped_line_ends_at_the_bound_instead_of_running_along_it() {
        let pts = [(0.0, 0.5), (1.0, 1.5), (2.0, 3.0), (3.0, 1.5), (4.0, 0.5)];
        let pieces = clip(&pts, 0.0, 2.0);
        assert_eq!(pieces.len(), 2, "{pieces:?}");
        assert_eq!(pieces[0], vec![(0.0, 0.5), (1.0, 1.5), (4.0 / 3.0, 2.0)]);
        assert_eq!(pieces[1], vec![(8.0 / 3.0, 2.0), (3.0, 1.5), (4.0, 0.5)]);
        // a line wholly outside, a non-finite point
        assert!(clip(&[(0.0, 5.0), (1.0, 6.0)], 0.0, 2.0).is_empty());
        let broken = clip(
            &[
                (0.0, 1.0),
                (1.0, 1.0),
                (2.0, f64::NAN),
                (3.0, 1.0),
                (4.0, 1.0),
            ],
            0.0,
            2.0,
        );
        assert_eq!(broken.len(), 2, "{broken:?}");
        // a segment that crosses the whole range
        assert_eq!(
            clip(&[(0.0, -1.0), (1.0, 3.0)], 0.0, 2.0),
            vec![vec![(0.25, 0.0), (0.75, 2.0)]]
        );
    }

    #[test]
    fn log_axes_get_at_least_three_labelled_ticks() {
        let (major, minor) = log_ticks(2e-5, 1.1e-3);
        assert_eq!(major.len(), 6, "{major:?}"); // 2e-5 5e-5 1e-4 2e-4 5e-4 1e-3
        assert!(minor.iter().all(|v| !major.contains(v)));
        let (major, _) = log_ticks(1e-14, 1e-4);
        assert_eq!(major.len(), 11);
        assert_eq!(pow10_label(1e-4), "10⁻⁴");
        assert_eq!(pow10_label(2e-5), "2×10⁻⁵");
        assert_eq!(pow10_label(1000.0), "10³");
    }

    #[test]
    fn flagged_models_are_dashed_each_in_its_own_pattern_and_colour() {
        let names = [
            "garzo-dufty",
            "lun",
            "elastic-enskog",
            "a-closure-of-another-crate",
        ];
        let looks = model_looks(&names, &[false, true, true, false]);
        assert_ne!(looks[1].color, looks[2].color);
        assert!(looks[0].dash.is_none() && looks[3].dash.is_none());
        assert!(looks[0].width > looks[3].width);
        assert!(looks[1].dash.is_some() && looks[1].dash != looks[2].dash);
        assert_eq!(drawing_order(&looks), vec![1, 2, 0, 3]);
    }
}
