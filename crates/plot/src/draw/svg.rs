//! The SVG canvas every plot draws on: a plotters backend that draws at [`SCALE`] units per
//! pixel and writes coordinates in pixels with that resolution (plotters hands backends whole
//! numbers, so at one unit per pixel every curve would snap to the pixel grid), with round line
//! joins, and lets the plot wrap what it draws in groups (`<g>`) whose attributes — a dash
//! pattern, a class naming what the group shows — the elements inherit.

use plotters::prelude::*;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind, FontStyle,
    FontTransform,
};
use std::cell::RefCell;
use std::convert::Infallible;
use std::fmt::Write;
use std::rc::Rc;

/// Drawing units per pixel: coordinates are resolved to 1/SCALE px.
pub const SCALE: f64 = 4.0;

/// Drawing units of `v` pixels (for sizes handed to plotters).
pub fn px(v: f64) -> i32 {
    (v * SCALE).round() as i32
}

/// Drawing units of `v` pixels, unsigned (stroke widths, radii).
pub fn upx(v: f64) -> u32 {
    (v * SCALE).round().max(0.0) as u32
}

/// The average advance of a sans-serif glyph, in font sizes (for layout estimates).
const GLYPH_WIDTH: f64 = 0.56;

/// The estimated width in pixels of `text` at `size` pixels.
pub fn text_width(text: &str, size: f64) -> f64 {
    GLYPH_WIDTH * size * text.chars().count() as f64
}

/// An SVG document being drawn: `width` × `height` pixels.
pub struct Canvas {
    body: Rc<RefCell<String>>,
    width: u32,
    height: u32,
}

impl Canvas {
    /// An empty white figure.
    pub fn new(width: u32, height: u32) -> Canvas {
        let canvas = Canvas {
            body: Rc::new(RefCell::new(String::new())),
            width,
            height,
        };
        canvas.raw(&format!(
            "<rect x=\"0\" y=\"0\" width=\"{width}\" height=\"{height}\" fill=\"#FFFFFF\"/>\n"
        ));
        canvas
    }

    /// The whole figure as a plotters drawing area (in drawing units).
    pub fn area(&self) -> DrawingArea<SvgBackend, plotters::coord::Shift> {
        SvgBackend {
            body: Rc::clone(&self.body),
            size: (upx(self.width as f64), upx(self.height as f64)),
        }
        .into_drawing_area()
    }

    /// Opens a group; `attributes` are (name, value) pairs, values escaped here.
    pub fn begin_group(&self, attributes: &[(&str, &str)]) {
        let mut tag = String::from("<g");
        for (name, value) in attributes {
            let _ = write!(tag, " {name}=\"{}\"", escape(value));
        }
        tag.push_str(">\n");
        self.raw(&tag);
    }

    /// Closes the innermost group.
    pub fn end_group(&self) {
        self.raw("</g>\n");
    }

    fn raw(&self, text: &str) {
        self.body.borrow_mut().push_str(text);
    }

    /// The SVG document.
    pub fn finish(&self) -> String {
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
             viewBox=\"0 0 {w} {h}\">\n{}</svg>\n",
            self.body.borrow(),
            w = self.width,
            h = self.height
        )
    }
}

/// Text for SVG content and attribute values.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}

/// A coordinate in pixels.
fn c(v: i32) -> f64 {
    v as f64 / SCALE
}

/// A length in pixels.
fn len(v: u32) -> f64 {
    v as f64 / SCALE
}

/// `fill`/`stroke` colour and its opacity attribute (empty when opaque).
fn paint(color: BackendColor) -> (String, String) {
    let (r, g, b) = color.rgb;
    let opacity = if color.alpha < 1.0 {
        format!(" opacity=\"{:.3}\"", color.alpha.clamp(0.0, 1.0))
    } else {
        String::new()
    };
    (format!("#{r:02X}{g:02X}{b:02X}"), opacity)
}

fn points(path: impl IntoIterator<Item = BackendCoord>) -> String {
    path.into_iter().fold(String::new(), |mut s, (x, y)| {
        let _ = write!(s, "{},{} ", c(x), c(y));
        s
    })
}

/// The plotters backend of a [`Canvas`].
pub struct SvgBackend {
    body: Rc<RefCell<String>>,
    size: (u32, u32),
}

type DrawResult = Result<(), DrawingErrorKind<Infallible>>;

impl SvgBackend {
    fn push(&self, element: String) -> DrawResult {
        self.body.borrow_mut().push_str(&element);
        Ok(())
    }
}

impl DrawingBackend for SvgBackend {
    type ErrorType = Infallible;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> DrawResult {
        Ok(())
    }

    fn present(&mut self) -> DrawResult {
        Ok(())
    }

    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> DrawResult {
        self.draw_rect(point, (point.0 + 1, point.1 + 1), &color, true)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> DrawResult {
        if style.color().alpha == 0.0 {
            return Ok(());
        }
        let (stroke, opacity) = paint(style.color());
        self.push(format!(
            "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{stroke}\"{opacity} \
             stroke-width=\"{}\"/>\n",
            c(from.0),
            c(from.1),
            c(to.0),
            c(to.1),
            len(style.stroke_width())
        ))
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> DrawResult {
        if style.color().alpha == 0.0 {
            return Ok(());
        }
        let (look, opacity) = shape_look(style, fill, "none");
        self.push(format!(
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" {look}{opacity}/>\n",
            c(upper_left.0),
            c(upper_left.1),
            c(bottom_right.0 - upper_left.0),
            c(bottom_right.1 - upper_left.1),
        ))
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> DrawResult {
        if style.color().alpha == 0.0 {
            return Ok(());
        }
        let (stroke, opacity) = paint(style.color());
        self.push(format!(
            "<polyline fill=\"none\" stroke=\"{stroke}\"{opacity} stroke-width=\"{}\" \
             stroke-linejoin=\"round\" points=\"{}\"/>\n",
            len(style.stroke_width()),
            points(path).trim_end()
        ))
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> DrawResult {
        if style.color().alpha == 0.0 {
            return Ok(());
        }
        // an open marker is hollow: white inside, so the line it sits on does not show through
        let (look, opacity) = shape_look(style, fill, "#FFFFFF");
        self.push(format!(
            "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" {look}{opacity}/>\n",
            c(center.0),
            c(center.1),
            len(radius)
        ))
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> DrawResult {
        if style.color().alpha == 0.0 {
            return Ok(());
        }
        let (fill, opacity) = paint(style.color());
        self.push(format!(
            "<polygon fill=\"{fill}\"{opacity} points=\"{}\"/>\n",
            points(vert).trim_end()
        ))
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> DrawResult {
        if style.color().alpha == 0.0 {
            return Ok(());
        }
        let (fill, opacity) = paint(style.color());
        let anchor = match style.anchor().h_pos {
            HPos::Left => "start",
            HPos::Right => "end",
            HPos::Center => "middle",
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => "0.76em",
            VPos::Center => "0.35em",
            VPos::Bottom => "-0.2em",
        };
        let (x, y) = (c(pos.0), c(pos.1));
        let weight = match style.style() {
            FontStyle::Bold => " font-weight=\"bold\"",
            FontStyle::Italic | FontStyle::Oblique => " font-style=\"italic\"",
            FontStyle::Normal => "",
        };
        let rotate = match style.transform() {
            FontTransform::Rotate90 => format!(" transform=\"rotate(90, {x}, {y})\""),
            FontTransform::Rotate180 => format!(" transform=\"rotate(180, {x}, {y})\""),
            FontTransform::Rotate270 => format!(" transform=\"rotate(270, {x}, {y})\""),
            FontTransform::None => String::new(),
        };
        self.push(format!(
            "<text x=\"{x}\" y=\"{y}\" dy=\"{dy}\" text-anchor=\"{anchor}\" font-family=\"{}\" \
             font-size=\"{}\"{weight} fill=\"{fill}\"{opacity}{rotate}>{}</text>\n",
            escape(style.family().as_str()),
            style.size() / SCALE,
            escape(text)
        ))
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Infallible>> {
        let size = style.size();
        Ok((text_width(text, size).ceil() as u32, size.ceil() as u32))
    }
}

/// The fill and stroke attributes of a rectangle or circle, and its opacity attribute: filled in
/// the style's colour, or outlined in it over `inside` (a fill colour or `none`).
fn shape_look<S: BackendStyle>(style: &S, fill: bool, inside: &str) -> (String, String) {
    let (color, opacity) = paint(style.color());
    let look = if fill {
        format!("fill=\"{color}\"")
    } else {
        format!(
            "fill=\"{inside}\" stroke=\"{color}\" stroke-width=\"{}\"",
            len(style.stroke_width().max(1))
        )
    };
    (look, opacity)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coordinates_keep_sub_pixel_resolution_and_text_is_escaped() {
        let canvas = Canvas::new(100, 50);
        {
            let area = canvas.area();
            area.draw(&PathElement::new(
                vec![(1, 2), (399, 198)],
                ShapeStyle::from(&BLACK).stroke_width(upx(1.5)),
            ))
            .unwrap();
            area.draw(&Text::new("a < b & c", (10, 10), ("sans-serif", px(14.0))))
                .unwrap();
        }
        let svg = canvas.finish();
        assert!(svg.contains("viewBox=\"0 0 100 50\""), "{svg}");
        assert!(svg.contains("points=\"0.25,0.5 99.75,49.5\""), "{svg}");
        assert!(svg.contains("stroke-width=\"1.5\""), "{svg}");
        assert!(svg.contains("font-size=\"14\""), "{svg}");
        assert!(svg.contains(">a &lt; b &amp; c</text>"), "{svg}");
    }

    #[test]
    fn groups_wrap_what_is_drawn_between_them() {
        let canvas = Canvas::new(10, 10);
        canvas.begin_group(&[("class", "model \"x\""), ("stroke-dasharray", "6 3")]);
        canvas
            .area()
            .draw(&PathElement::new(vec![(0, 0), (4, 4)], BLACK))
            .unwrap();
        canvas.end_group();
        let svg = canvas.finish();
        let open = svg.find("<g class=\"model &quot;x&quot;\" stroke-dasharray=\"6 3\">");
        let line = svg.find("<polyline");
        let close = svg.find("</g>");
        assert!(open < line && line < close && open.is_some(), "{svg}");
    }
}
