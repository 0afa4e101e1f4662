//! The study's analysis toolkit besides the hydrodynamic profile (Huan et al. 2004, §§II–IV
//! and appendices; model.md §3): derived quantities of an experiment, the mean free path, NMR
//! q-space reduction, velocity-distribution and horizontal-profile fits.

pub mod derived;
pub mod mfp;
pub mod nmr;
pub mod shapes;

/// Standard gravity g = 9.80665 m/s² (CGPM 1901), used for every conversion to SI.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// An invalid input to the analysis functions: what and what is valid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid {name} = {value}: must be {expected}")]
pub struct InvalidInput {
    /// The quantity.
    pub name: &'static str,
    /// The value given.
    pub value: f64,
    /// The valid range.
    pub expected: &'static str,
}

pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, InvalidInput> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(InvalidInput {
            name,
            value,
            expected: "finite and > 0",
        })
    }
}
