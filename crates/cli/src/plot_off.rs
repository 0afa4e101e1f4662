//! Built without the `plot` feature: every plot is an input error that says how to get one.

use crate::CliError;
use crate::figure::{Curve, PhaseMap, PlotSize, SweepSeries, XyFigure};
use granhydro_fit::study::{Study, StudyFit};

fn unavailable() -> CliError {
    CliError::Input(
        "this granhydro was built without plots; rebuild with `cargo install --path crates/cli \
         --features plot` (the default) to use --plot"
            .into(),
    )
}

pub fn profiles_svg(
    _title: &str,
    _curves: &[Curve],
    _size: Option<PlotSize>,
) -> Result<String, CliError> {
    Err(unavailable())
}

pub fn fit_svg(
    _study: &Study,
    _fits: &[StudyFit],
    _size: Option<PlotSize>,
) -> Result<String, CliError> {
    Err(unavailable())
}

pub fn alpha_svg(_rows: &[serde_json::Value], _size: Option<PlotSize>) -> Result<String, CliError> {
    Err(unavailable())
}

pub fn work_precision_svg(
    _problem: &str,
    _error_label: &str,
    _series: &[SweepSeries],
    _size: Option<PlotSize>,
) -> Result<String, CliError> {
    Err(unavailable())
}

pub fn phase_map_svg(_map: &PhaseMap, _size: Option<PlotSize>) -> Result<String, CliError> {
    Err(unavailable())
}

pub fn xy_svg(_fig: &XyFigure, _size: Option<PlotSize>) -> Result<String, CliError> {
    Err(unavailable())
}
