//! Solver options with validation.

use crate::IntegrationError;

/// Absolute tolerance: one value for all components or one per component.
#[derive(Clone, Debug, PartialEq)]
pub enum Tolerance {
    /// Same value for every component.
    Scalar(f64),
    /// One value per component.
    PerComponent(Vec<f64>),
}

impl Tolerance {
    /// The tolerance of component `i`.
    #[inline]
    pub fn get(&self, i: usize) -> f64 {
        match self {
            Tolerance::Scalar(v) => *v,
            Tolerance::PerComponent(v) => v[i],
        }
    }
    fn check(&self, name: &str, n: usize, positive: bool) -> Result<(), IntegrationError> {
        let values: &[f64] = match self {
            Tolerance::Scalar(v) => std::slice::from_ref(v),
            Tolerance::PerComponent(v) => {
                if v.len() != n {
                    return Err(IntegrationError::InvalidInput(format!(
                        "{name} has {} components, the system has {n}",
                        v.len()
                    )));
                }
                v
            }
        };
        for &v in values {
            let ok = v.is_finite() && if positive { v > 0.0 } else { v >= 0.0 };
            if !ok {
                let range = if positive { "> 0" } else { ">= 0" };
                return Err(IntegrationError::InvalidInput(format!(
                    "{name} must be finite and {range}, got {v}"
                )));
            }
        }
        Ok(())
    }
}

impl From<f64> for Tolerance {
    fn from(v: f64) -> Self {
        Tolerance::Scalar(v)
    }
}

impl From<Vec<f64>> for Tolerance {
    fn from(v: Vec<f64>) -> Self {
        Tolerance::PerComponent(v)
    }
}

/// Options of a solve. Defaults: rtol = 1e-6, atol = 1e-6, initial step chosen by the method
/// (1e-6 for Radau IIA, as RADAU5), no step bounds beyond the span, 100 000 steps.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Relative tolerance, per component or scalar.
    pub rtol: Tolerance,
    /// Absolute tolerance, per component or scalar.
    pub atol: Tolerance,
    /// Initial step size (None: the method's default).
    pub initial_step: Option<f64>,
    /// Largest step size (None: the whole span).
    pub max_step: Option<f64>,
    /// Smallest step size before [`IntegrationError::StepSizeUnderflow`] (default 0: only the
    /// rounding limit).
    pub min_step: f64,
    /// Largest number of steps (accepted + rejected).
    pub max_steps: usize,
    /// Record every accepted step in [`crate::Solution::t`] / [`crate::Solution::y`].
    pub save_steps: bool,
    /// Keep the dense output of every step (for [`crate::Solution::eval`]).
    pub dense_output: bool,
    /// Absolute tolerance on event times.
    pub event_tolerance: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            rtol: Tolerance::Scalar(1e-6),
            atol: Tolerance::Scalar(1e-6),
            initial_step: None,
            max_step: None,
            min_step: 0.0,
            max_steps: 100_000,
            save_steps: false,
            dense_output: false,
            event_tolerance: 1e-12,
        }
    }
}

impl Options {
    /// Options with the given tolerances and defaults otherwise.
    pub fn with_tolerances(rtol: impl Into<Tolerance>, atol: impl Into<Tolerance>) -> Self {
        Options {
            rtol: rtol.into(),
            atol: atol.into(),
            ..Options::default()
        }
    }

    /// Checks the options and the problem: the span [t0, t_end] finite and non-empty, y0 finite.
    pub fn validate_problem(
        &self,
        t0: f64,
        t_end: f64,
        y0: &[f64],
    ) -> Result<(), IntegrationError> {
        self.validate(y0.len())?;
        if !(t0.is_finite() && t_end.is_finite()) || t0 == t_end {
            return Err(IntegrationError::InvalidInput(format!(
                "the time span must be finite and non-empty, got [{t0}, {t_end}]"
            )));
        }
        if y0.iter().any(|v| !v.is_finite()) {
            return Err(IntegrationError::InvalidInput(format!(
                "y0 is not finite: {y0:?}"
            )));
        }
        Ok(())
    }

    /// Checks every option against a system of dimension `n`.
    pub fn validate(&self, n: usize) -> Result<(), IntegrationError> {
        self.rtol.check("rtol", n, true)?;
        let rtol: &[f64] = match &self.rtol {
            Tolerance::Scalar(v) => std::slice::from_ref(v),
            Tolerance::PerComponent(v) => v,
        };
        if let Some(v) = rtol.iter().find(|&&v| v >= 1.0) {
            return Err(IntegrationError::InvalidInput(format!(
                "rtol must be below 1 (a relative tolerance of 1 asks for no correct digit), got {v}"
            )));
        }
        self.atol.check("atol", n, false)?;
        if let Some(h) = self.initial_step.filter(|h| !(h.is_finite() && *h > 0.0)) {
            return Err(IntegrationError::InvalidInput(format!(
                "initial_step must be finite and > 0, got {h}"
            )));
        }
        if let Some(h) = self.max_step.filter(|h| h.is_nan() || *h <= 0.0) {
            return Err(IntegrationError::InvalidInput(format!(
                "max_step must be > 0, got {h}"
            )));
        }
        if !(self.min_step.is_finite() && self.min_step >= 0.0) {
            return Err(IntegrationError::InvalidInput(format!(
                "min_step must be finite and >= 0, got {}",
                self.min_step
            )));
        }
        if self.event_tolerance.is_nan() || self.event_tolerance <= 0.0 {
            return Err(IntegrationError::InvalidInput(
                "event_tolerance must be > 0".into(),
            ));
        }
        Ok(())
    }
}
