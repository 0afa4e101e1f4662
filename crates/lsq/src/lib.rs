//! # granhydro-lsq
//!
//! Nonlinear least squares: Levenberg–Marquardt in the MINPACK `lmder` tradition, written as an
//! [argmin](https://argmin-rs.org) `Solver` ([`LevenbergMarquardt`]), and a driver ([`fit()`])
//! with bounds, fixed parameters, analytic or finite-difference Jacobians, optional
//! double-double residuals ([`dd`]) and the statistics of the result (covariance, standard
//! errors, correlations, χ², AIC, BIC). Proven on the NIST StRD nonlinear regression problems
//! (`tests/nist.rs`). The crate knows nothing of granular physics.
//!
//! ```
//! use granhydro_lsq::{FitOptions, Model, ModelError, Parameter, fit};
//!
//! /// y = a e^{-b t} sampled without noise.
//! struct Decay { t: Vec<f64>, y: Vec<f64> }
//! impl Model for Decay {
//!     fn residual_count(&self) -> usize { self.t.len() }
//!     fn residuals(&self, x: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
//!         for ((o, t), y) in out.iter_mut().zip(&self.t).zip(&self.y) {
//!             *o = x[0] * (-x[1] * t).exp() - y;
//!         }
//!         Ok(())
//!     }
//! }
//! let t: Vec<f64> = (0..20).map(|i| 0.25 * i as f64).collect();
//! let y = t.iter().map(|t| 3.0 * (-0.7 * t).exp()).collect();
//! let params = [Parameter::new("a", 1.0), Parameter::new("b", 0.1).bounded(Some(0.0), None)];
//! let r = fit(&Decay { t, y }, &params, &FitOptions::default()).unwrap();
//! assert!((r.value("a").unwrap() - 3.0).abs() < 1e-8);
//! assert!((r.value("b").unwrap() - 0.7).abs() < 1e-8);
//! ```

pub mod dd;
mod fit;
mod lm;
mod model;
mod params;
pub mod profile;
pub mod special;

pub use fit::{FitError, FitOptions, FitResult, FitStats, FittedParameter, fit};
pub use lm::{LevenbergMarquardt, Termination};
pub use model::{Difference, Model, ModelError};
pub use nalgebra;
pub use params::Parameter;
