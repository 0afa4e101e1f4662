//! # granhydro-fit
//!
//! A generic nonlinear least-squares fitter — Levenberg–Marquardt in the MINPACK `lmder`
//! tradition, written as an [argmin](https://argmin-rs.org) `Solver` ([`lm`]) — with bounds,
//! fixed parameters, analytic or finite-difference Jacobians and the usual statistics
//! ([`fit()`]); proven on the NIST StRD nonlinear regression problems (`tests/nist.rs`); and the
//! study's joint fit of measured density and temperature profiles ([`study`]), with synthetic
//! data for twin experiments ([`synth`]).

pub mod analysis;
pub mod data;
pub mod dd;
pub mod fit;
pub mod lm;
pub mod model;
pub mod params;
pub mod study;
pub mod synth;

pub use fit::{FitError, FitOptions, FitResult, FitStats, FittedParameter, fit};
pub use lm::{LevenbergMarquardt, Termination};
pub use model::{Difference, Model, ModelError};
pub use params::Parameter;
