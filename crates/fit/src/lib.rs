//! # granhydro-fit
//!
//! Fits of steady bed profiles to measured density and temperature profiles, for any closure:
//! the study's joint fit ([`study`]: per data set a floor height z0 and a heat input q0*, one
//! restitution ε shared by all, Huan et al. 2004 §IV.B), the measured-profile files
//! ([`data`]), and synthetic data for twin experiments ([`synth`]). The least-squares engine is
//! `granhydro-lsq`; the profiles come from `granhydro-integrator`.

pub mod data;
pub mod study;
pub mod synth;
