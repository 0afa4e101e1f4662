//! # granhydro-experiment
//!
//! The experiment side of a vibrofluidized-bed study besides the hydrodynamic profile (Huan et
//! al. 2004, §§II–IV and appendices; docs/physics/model.md §3): measured data tables
//! ([`table`]), derived quantities of an experiment ([`derived`]), the mean free path
//! ([`mfp`]), NMR q-space reduction ([`nmr`]), velocity-distribution and horizontal-profile fits
//! ([`shapes`]), and a seedable generator for synthetic data ([`rng`]). Plain formulas and
//! small fits: no closure, no profile solver.
//!
//! ```
//! use granhydro_experiment::derived::Experiment;
//! // the study's N = 60 bed in a 9 mm tube (Huan et al. 2004, Table II)
//! let e = Experiment {
//!     particles: 60.0,
//!     grain_diameter_mm: 1.84,
//!     grain_mass_mg: 4.98,
//!     tube_diameter_mm: 9.0,
//!     frequency_hz: 50.0,
//!     gamma: 15.0,
//!     restitution: 0.87,
//!     packing_fraction: 0.6,
//! };
//! let d = e.derive(None).unwrap();
//! assert!((d.area_density - 60.0 * 1.84f64.powi(2) / (std::f64::consts::PI * 81.0 / 4.0)).abs() < 1e-12);
//! ```

pub mod derived;
pub mod mfp;
pub mod nmr;
pub mod rng;
pub mod shapes;
pub mod table;

/// Standard gravity g = 9.80665 m/s² (CGPM 1901), used for every conversion to SI.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// An invalid input to the analysis functions: what and what is valid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid {name} = {value:?}: must be {expected}")]
#[non_exhaustive]
pub struct InvalidInput {
    /// The quantity.
    pub name: &'static str,
    /// The value given.
    pub value: f64,
    /// The valid range, with its numbers where they depend on other inputs.
    pub expected: std::borrow::Cow<'static, str>,
}

/// `value` if it is finite and > 0, else an [`InvalidInput`] naming it.
pub fn positive(name: &'static str, value: f64) -> Result<f64, InvalidInput> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(InvalidInput {
            name,
            value,
            expected: "finite and > 0".into(),
        })
    }
}
