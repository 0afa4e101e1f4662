//! What figures are made of: the typed data each `*_svg` function draws, and the figure size.

use std::fmt;
use std::str::FromStr;

/// One curve: a label and (z*, n*, T*) samples.
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// (z*, n*, T*).
    pub points: Vec<(f64, f64, f64)>,
    /// Where the profile leaves its closure's range of validity (`Profile::warnings`; empty
    /// inside it). Such a curve is drawn dashed, marked (!) and explained in a note.
    pub outside_validity: Vec<String>,
}

/// One method of the work–precision sweep.
pub struct SweepSeries {
    /// Method name.
    pub method: &'static str,
    /// (median seconds, error 10^-mescd) of each successful run, in tolerance order.
    pub points: Vec<(f64, f64)>,
    /// Runs attempted.
    pub runs: usize,
}

/// An axis of a phase map.
pub struct MapAxis {
    /// Label with unit.
    pub label: String,
    /// Logarithmic (the sweep's axis is a log range).
    pub log: bool,
    /// The grid values, ascending (empty for a Latin-hypercube sample).
    pub values: Vec<f64>,
    /// The axis's range (lowest and highest value).
    pub range: (f64, f64),
}

/// One bed on a phase map.
pub struct MapPoint {
    pub x: f64,
    pub y: f64,
    pub region: granhydro_sweep::Region,
    /// The contoured quantity, where the bed has it.
    pub value: Option<f64>,
}

/// One closure's panel of a phase map.
pub struct MapPanel {
    pub closure: String,
    pub points: Vec<MapPoint>,
}

/// A phase map: outcome regions over two axes, contours of one quantity, a panel per closure.
pub struct PhaseMap {
    pub title: String,
    pub x: MapAxis,
    pub y: MapAxis,
    /// Cells on a grid (else markers at scattered points, without contours).
    pub grid: bool,
    /// The contoured quantity's label, if any.
    pub contour: Option<String>,
    pub panels: Vec<MapPanel>,
    /// Notes below the panels (the slice, the quantity's definition).
    pub notes: Vec<String>,
}

/// The smallest and largest figure side in pixels.
pub const PLOT_SIDE: (u32, u32) = (320, 8000);

/// A figure size in pixels, `WxH` on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlotSize {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

/// A `--plot-size` that is not `WxH` with both sides in [`PLOT_SIDE`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlotSizeError {
    input: String,
}

impl fmt::Display for PlotSizeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "`{}` is not a figure size: give WxH in pixels, W and H whole numbers from {} to {} \
             (e.g. 1600x1000)",
            self.input, PLOT_SIDE.0, PLOT_SIDE.1
        )
    }
}

impl std::error::Error for PlotSizeError {}

impl FromStr for PlotSize {
    type Err = PlotSizeError;

    fn from_str(s: &str) -> Result<PlotSize, PlotSizeError> {
        let error = || PlotSizeError {
            input: s.to_owned(),
        };
        let (w, h) = s.trim().split_once(['x', 'X', '×']).ok_or_else(error)?;
        let side = |t: &str| {
            t.trim()
                .parse::<u32>()
                .ok()
                .filter(|v| (PLOT_SIDE.0..=PLOT_SIDE.1).contains(v))
        };
        match (side(w), side(h)) {
            (Some(width), Some(height)) => Ok(PlotSize { width, height }),
            _ => Err(error()),
        }
    }
}

impl fmt::Display for PlotSize {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}x{}", self.width, self.height)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plot_sizes_parse_and_bad_ones_say_what_is_valid() {
        assert_eq!(
            "1600x900".parse::<PlotSize>(),
            Ok(PlotSize {
                width: 1600,
                height: 900
            })
        );
        assert_eq!(
            " 800 X 600 ".parse::<PlotSize>().map(|p| p.to_string()),
            Ok("800x600".to_owned())
        );
        for bad in [
            "", "1600", "x900", "1600x", "16.5x900", "-5x900", "100x900", "9000x900",
        ] {
            let e = bad.parse::<PlotSize>().unwrap_err().to_string();
            assert!(
                e.contains("WxH") && e.contains("320") && e.contains("8000"),
                "{e}"
            );
        }
    }
}

/// One series of an [`XyFigure`]: points (x, y, optional ±1σ of y), drawn as markers with their
/// error bars, or as a line through them.
#[derive(Clone, Debug, PartialEq)]
pub struct XySeries {
    /// Legend label.
    pub label: String,
    /// The points.
    pub points: Vec<(f64, f64, Option<f64>)>,
    /// A line through the points instead of markers.
    pub line: bool,
}

/// A figure of series against one x axis, with horizontal reference lines (the report's
/// anisotropy, α, Knudsen-number and NMR figures).
#[derive(Clone, Debug, PartialEq)]
pub struct XyFigure {
    /// Title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// The series.
    pub series: Vec<XySeries>,
    /// Horizontal reference lines: (y, legend label).
    pub references: Vec<(f64, String)>,
    /// The y range; `None`: the data's, references included. Points outside are not drawn.
    pub y_range: Option<(f64, f64)>,
    /// Notes below the panel.
    pub notes: Vec<String>,
}
