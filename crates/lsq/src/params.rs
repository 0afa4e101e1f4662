//! Fit parameters: names, start values, bounds and fixed flags, and the bound transformations.

use serde::{Deserialize, Serialize};

/// One parameter of a fit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Parameter {
    /// Name, e.g. `restitution` or `N60 G15/heat_input`.
    pub name: String,
    /// Start value.
    pub value: f64,
    /// Lower bound.
    #[serde(default)]
    pub lower: Option<f64>,
    /// Upper bound.
    #[serde(default)]
    pub upper: Option<f64>,
    /// Held at its value.
    #[serde(default)]
    pub fixed: bool,
}

impl Parameter {
    /// A free, unbounded parameter.
    pub fn new(name: impl Into<String>, value: f64) -> Self {
        Parameter {
            name: name.into(),
            value,
            lower: None,
            upper: None,
            fixed: false,
        }
    }

    /// With bounds (either may be None).
    pub fn bounded(mut self, lower: Option<f64>, upper: Option<f64>) -> Self {
        self.lower = lower;
        self.upper = upper;
        self
    }

    /// Held fixed.
    pub fn fixed(mut self) -> Self {
        self.fixed = true;
        self
    }

    /// Checks the start value against the bounds.
    pub(crate) fn check(&self) -> Result<(), crate::FitError> {
        self.check_bounds().map_err(crate::FitError::Invalid)
    }

    fn check_bounds(&self) -> Result<(), String> {
        let v = self.value;
        if !v.is_finite() {
            return Err(format!(
                "parameter `{}`: start value {v} is not finite",
                self.name
            ));
        }
        if let (Some(lo), Some(hi)) = (self.lower, self.upper)
            && (lo.is_nan() || hi.is_nan() || lo >= hi)
        {
            return Err(format!(
                "parameter `{}`: lower bound {lo} is not below upper bound {hi}",
                self.name
            ));
        }
        if self.lower.is_some_and(|lo| v < lo) || self.upper.is_some_and(|hi| v > hi) {
            return Err(format!(
                "parameter `{}`: start value {v} is outside its bounds [{}, {}]",
                self.name,
                self.lower.map_or("-inf".into(), |x| x.to_string()),
                self.upper.map_or("inf".into(), |x| x.to_string())
            ));
        }
        Ok(())
    }

    /// External value x and dx/du from the internal (unbounded) variable u.
    ///
    /// Bounds by transformation (F. James, *MINUIT Reference Manual*, CERN D506, §1.2.1):
    /// both bounds x = lo + (hi - lo)(sin u + 1)/2; lower only x = lo - 1 + √(u² + 1);
    /// upper only x = hi + 1 - √(u² + 1); none x = u.
    pub(crate) fn external(&self, u: f64) -> (f64, f64) {
        match (self.lower, self.upper) {
            (Some(lo), Some(hi)) => (
                lo + (hi - lo) * (u.sin() + 1.0) / 2.0,
                (hi - lo) * u.cos() / 2.0,
            ),
            (Some(lo), None) => {
                let r = (u * u + 1.0).sqrt();
                (lo - 1.0 + r, u / r)
            }
            (None, Some(hi)) => {
                let r = (u * u + 1.0).sqrt();
                (hi + 1.0 - r, -u / r)
            }
            (None, None) => (u, 1.0),
        }
    }

    /// The internal u of an external value (inverse of [`Parameter::external`]).
    pub(crate) fn internal(&self, x: f64) -> f64 {
        match (self.lower, self.upper) {
            (Some(lo), Some(hi)) => (2.0 * (x - lo) / (hi - lo) - 1.0).clamp(-1.0, 1.0).asin(),
            (Some(lo), None) => ((x - lo + 1.0).powi(2) - 1.0).max(0.0).sqrt(),
            (None, Some(hi)) => ((hi - x + 1.0).powi(2) - 1.0).max(0.0).sqrt(),
            (None, None) => x,
        }
    }
}
