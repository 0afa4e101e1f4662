//! Typed errors of the closure layer.

use granhydro_text::short_number;
use thiserror::Error;

/// What went wrong when building a closure or evaluating it at a state.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ClosureError {
    /// The normal restitution coefficient lies outside (0, 1] or is not a number.
    #[error("restitution must be a number in (0, 1], got {}", short_number(*.0))]
    InvalidRestitution(f64),
    /// The reduced density n* is negative or not finite.
    #[error("density n* must be a finite number >= 0, got {}", short_number(*.0))]
    InvalidDensity(f64),
    /// The reduced temperature T* is not strictly positive and finite.
    #[error("temperature T* must be a finite number > 0, got {}", short_number(*.0))]
    InvalidTemperature(f64),
    /// The density reaches the packing pole of the pair correlation at contact.
    #[error(
        "density n* = {} is at or beyond the packing pole n* = {pole} \
         (solid fraction {pole_phi}) of the {model} pair correlation",
        short_number(*density)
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
        "closure `{closure}` produced a non-finite {quantity} at n* = {}, T* = {}",
        short_number(*density), short_number(*temperature)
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
        "closure `{closure}` gives {quantity} = {} at n* = {}, T* = {}, which is not physical: \
         {expected}",
        short_number(*value), short_number(*density), short_number(*temperature)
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
    /// A state outside the range the closure declares its formulas hold in at all
    /// ([`crate::Closure::domain`]), a hard range, unlike the soft [`crate::Validity`].
    #[error(
        "closure `{closure}` is not defined at n* = {}, T* = {}: its formulas hold for {} \
         ({basis})",
        short_number(*density), short_number(*temperature), bound_text(quantity, *bound)
    )]
    OutsideDomain {
        /// Registry name of the closure.
        closure: &'static str,
        /// Which bound: "n*" (an upper bound) or "T*" (a lower bound).
        quantity: &'static str,
        /// The bound.
        bound: f64,
        /// State at which it happened.
        density: f64,
        /// State at which it happened.
        temperature: f64,
        /// Where the range comes from.
        basis: &'static str,
    },
    /// A closure that does not supply a coefficient a computation asks for (e.g. the
    /// viscosities of the time-dependent hydrodynamics from a theory without them).
    #[error(
        "closure `{closure}` does not supply {quantity}: choose a closure that does \
         ({supplied})"
    )]
    NotSupplied {
        /// Registry name of the closure.
        closure: &'static str,
        /// What was asked for.
        quantity: &'static str,
        /// The registered closures that supply it, comma-separated.
        supplied: String,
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
    /// A closure specification lacks a parameter that has no default (e.g. the restitution of a
    /// theory of inelastic grains).
    #[error(
        "closure `{closure}` needs `{parameter}` (it has no default), e.g. \
         {{ type = \"{closure}\", {parameter} = ... }}"
    )]
    MissingParameter {
        /// Registry name of the closure.
        closure: String,
        /// The parameter that must be given.
        parameter: String,
    },
    /// A closure specification (TOML/JSON) could not be read.
    #[error("invalid closure specification: {0}")]
    Spec(String),
}

/// "n* ≤ 0.25" or "T* ≥ 0.01".
fn bound_text(quantity: &str, bound: f64) -> String {
    let relation = if quantity == "T*" { "≥" } else { "≤" };
    format!("{quantity} {relation} {}", short_number(bound))
}
