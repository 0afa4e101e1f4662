//! The figures of granhydro as SVG text.
//!
//! Each figure is a function from typed data to an SVG document (a `String`): the caller
//! decides where it goes (the CLI writes it atomically to `--plot FILE`, the Python package
//! returns it to a notebook, the comparison crate puts it beside `REPORT.md`). The same data
//! give the same bytes, whoever draws them.
//!
//! | figure | function | data |
//! |---|---|---|
//! | steady profiles n*(z*) and T*(z*) side by side | [`profiles_svg`] | [`Curve`]s ([`profile_curve`] from a [`Profile`](granhydro_integrator::Profile)) |
//! | a study fit: data, models and residuals per data set | [`fit_svg`] | a [`Study`](granhydro_fit::study::Study) and its [`StudyFit`](granhydro_fit::study::StudyFit)s |
//! | error against run time | [`work_precision_svg`] | [`SweepSeries`] |
//! | a sweep's phase map | [`phase_map_svg`] | a [`PhaseMap`] |
//! | NMR stretching exponent α against height | [`alpha_svg`] | (v, α, σ) points |
//! | series against one axis with reference lines | [`xy_svg`] | an [`XyFigure`] |
//!
//! Every figure is drawn in one look: legends above the panels, never over data; y-ranges
//! set by what is trusted (data and unflagged models); flagged curves dashed, each in its own
//! pattern and colour; curves cut where they leave the axes; text of 13–18 px at the default
//! sizes; coordinates to a quarter pixel.
//!
//! # Features
//!
//! `svg` (default) draws, with plotters. Without it the types remain and every `*_svg`
//! function returns [`PlotError::Unavailable`], so a build that wants no figures compiles no
//! plotting code.

pub mod figure;
mod profile;

#[cfg(feature = "svg")]
mod draw;
#[cfg(feature = "svg")]
pub use draw::{alpha_svg, fit_svg, phase_map_svg, profiles_svg, work_precision_svg, xy_svg};

#[cfg(not(feature = "svg"))]
mod off;
#[cfg(not(feature = "svg"))]
pub use off::{alpha_svg, fit_svg, phase_map_svg, profiles_svg, work_precision_svg, xy_svg};

pub use figure::{
    Curve, MapAxis, MapPanel, MapPoint, PLOT_SIDE, PhaseMap, PlotSize, PlotSizeError, SweepSeries,
    XyFigure, XySeries,
};
pub use profile::{PROFILE_SAMPLES, profile_curve};

use std::fmt;

/// Why a figure was not drawn.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PlotError {
    /// The data cannot be drawn as given (an axis range beyond the representable, values of
    /// absurd magnitude): the message says which and why. A caller's input error.
    Input(String),
    /// Drawing failed, or there is nothing to draw (no fitted α, no points).
    Failed(String),
    /// This build has no drawing (the `svg` feature is off).
    Unavailable,
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlotError::Input(m) | PlotError::Failed(m) => f.write_str(m),
            PlotError::Unavailable => f.write_str(
                "this granhydro was built without plots (the `svg` feature of granhydro-plot; \
                 the CLI's `plot` feature, on by default: `cargo install --path crates/cli \
                 --features plot`)",
            ),
        }
    }
}

impl std::error::Error for PlotError {}
