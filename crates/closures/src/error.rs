//! Typed errors of the closure layer.

use thiserror::Error;

/// What went wrong when building a closure or evaluating it at a state.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ClosureError {
    /// The normal restitution coefficient lies outside (0, 1] or is not a number.
    #[error("restitution must be a number in (0, 1], got {0}")]
    InvalidRestitution(f64),
    /// The reduced density n* is negative or not finite.
    #[error("density n* must be a finite number >= 0, got {0}")]
    InvalidDensity(f64),
    /// The reduced temperature T* is not strictly positive and finite.
    #[error("temperature T* must be a finite number > 0, got {0}")]
    InvalidTemperature(f64),
    /// The density reaches the packing pole of the pair correlation at contact.
    #[error(
        "density n* = {density} is at or beyond the packing pole n* = {pole} \
         (solid fraction {pole_phi}) of the {model} pair correlation"
    )]
    BeyondPacking {
        /// Requested reduced density.
        density: f64,
        /// Pole of χ in reduced density, n* = 6 φ_pole / π.
        pole: f64,
        /// Pole of χ in solid volume fraction.
        pole_phi: f64,
        /// Name of the pair-correlation model.
        model: &'static str,
    },
    /// A closure produced a value that is not finite (a defect of the closure or an overflow).
    #[error(
        "closure `{closure}` produced a non-finite {quantity} at n* = {density}, T* = {temperature}"
    )]
    NonFinite {
        /// Registry name of the closure.
        closure: &'static str,
        /// Which coefficient.
        quantity: &'static str,
        /// State at which it happened.
        density: f64,
        /// State at which it happened.
        temperature: f64,
    },
    /// A closure returned a finite but non-physical coefficient (a heat conductivity κ ≤ 0, or
    /// a compressibility factor f ≤ 0 or a collisional loss P_c < 0).
    #[error(
        "closure `{closure}` gives {quantity} = {value:?} at n* = {density:?}, T* = \
         {temperature:?}, which is not physical: {expected}"
    )]
    NonPhysical {
        /// Registry name of the closure.
        closure: &'static str,
        /// Which coefficient.
        quantity: &'static str,
        /// Its value.
        value: f64,
        /// State at which it happened.
        density: f64,
        /// State at which it happened.
        temperature: f64,
        /// What a physical value is.
        expected: &'static str,
    },
    /// A closure has no parameter of that name.
    #[error("closure `{closure}` has no parameter `{parameter}`; its parameters: {valid}")]
    UnknownParameter {
        /// Registry name of the closure.
        closure: &'static str,
        /// The name given.
        parameter: String,
        /// Its parameters, comma-separated.
        valid: String,
    },
    /// A closure specification (TOML/JSON) could not be read.
    #[error("invalid closure specification: {0}")]
    Spec(String),
}
