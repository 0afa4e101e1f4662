//! Built without the `svg` feature: every figure is [`PlotError::Unavailable`].

use crate::PlotError;
use crate::figure::{Curve, PhaseMap, PlotSize, SweepSeries, XyFigure};
use granhydro_fit::study::{Study, StudyFit};

/// See the `svg` build's `profiles_svg`.
pub fn profiles_svg(
    _title: &str,
    _curves: &[Curve],
    _size: Option<PlotSize>,
) -> Result<String, PlotError> {
    Err(PlotError::Unavailable)
}

/// See the `svg` build's `fit_svg`.
pub fn fit_svg(
    _study: &Study,
    _fits: &[StudyFit],
    _size: Option<PlotSize>,
) -> Result<String, PlotError> {
    Err(PlotError::Unavailable)
}

/// See the `svg` build's `alpha_svg`.
pub fn alpha_svg(
    _rows: &[(f64, f64, Option<f64>)],
    _size: Option<PlotSize>,
) -> Result<String, PlotError> {
    Err(PlotError::Unavailable)
}

/// See the `svg` build's `work_precision_svg`.
pub fn work_precision_svg(
    _problem: &str,
    _error_label: &str,
    _series: &[SweepSeries],
    _size: Option<PlotSize>,
) -> Result<String, PlotError> {
    Err(PlotError::Unavailable)
}

/// See the `svg` build's `phase_map_svg`.
pub fn phase_map_svg(_map: &PhaseMap, _size: Option<PlotSize>) -> Result<String, PlotError> {
    Err(PlotError::Unavailable)
}

/// See the `svg` build's `xy_svg`.
pub fn xy_svg(_fig: &XyFigure, _size: Option<PlotSize>) -> Result<String, PlotError> {
    Err(PlotError::Unavailable)
}
