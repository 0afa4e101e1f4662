//! Built without the `plot` feature: every plot is an input error that says how to get one.

use crate::CliError;
use crate::figure::Curve;
use granhydro_fit::study::{Study, StudyFit};

fn unavailable() -> CliError {
    CliError::Input(
        "this granhydro was built without plots; rebuild with `cargo install --path crates/cli \
         --features plot` (the default) to use --plot"
            .into(),
    )
}

pub fn profiles_svg(_title: &str, _curves: &[Curve]) -> Result<String, CliError> {
    Err(unavailable())
}

pub fn fit_svg(_study: &Study, _fits: &[StudyFit]) -> Result<String, CliError> {
    Err(unavailable())
}

pub fn alpha_svg(_rows: &[serde_json::Value]) -> Result<String, CliError> {
    Err(unavailable())
}

pub fn work_precision_svg(
    _problem: &str,
    _series: &[(&str, Vec<(f64, f64)>)],
) -> Result<String, CliError> {
    Err(unavailable())
}
