//! What a fit needs from a model: residuals, optionally their Jacobian.

use nalgebra::DMatrix;
use std::error::Error;
use std::fmt;
use std::sync::Arc;

/// A model evaluation that failed (for example a profile the solver could not compute). The
/// fitter stops with this error; it never substitutes a sentinel cost. It carries the model's
/// own typed error as its [`Error::source`].
#[derive(Debug, Clone)]
pub struct ModelError {
    message: String,
    source: Option<Arc<dyn Error + Send + Sync>>,
}

impl ModelError {
    /// An error with a message only.
    pub fn new(message: impl Into<String>) -> Self {
        ModelError {
            message: message.into(),
            source: None,
        }
    }

    /// An error that says where (`context`) and keeps the model's error as its source.
    pub fn with_source(
        context: impl Into<String>,
        source: impl Error + Send + Sync + 'static,
    ) -> Self {
        ModelError {
            message: format!("{}: {source}", context.into()),
            source: Some(Arc::new(source)),
        }
    }

    /// The message.
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl Error for ModelError {
    fn source(&self) -> Option<&(dyn Error + 'static)> {
        self.source.as_deref().map(|e| e as &(dyn Error + 'static))
    }
}

impl PartialEq for ModelError {
    /// Errors compare by message.
    fn eq(&self, other: &Self) -> bool {
        self.message == other.message
    }
}

/// How a finite-difference Jacobian is formed: step h_i = rel · max(|x_i|, floor).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Difference {
    /// (r(x + h) - r(x))/h: one evaluation per parameter, error O(h) + O(noise/h).
    Forward {
        /// Relative step.
        rel: f64,
        /// Smallest |x| the step is scaled with.
        floor: f64,
    },
    /// (r(x + h) - r(x - h))/(2h): two evaluations per parameter, error O(h²) + O(noise/h).
    Central {
        /// Relative step.
        rel: f64,
        /// Smallest |x| the step is scaled with.
        floor: f64,
    },
}

impl Default for Difference {
    /// Central differences with h = ε^{1/3} |x|: truncation and rounding errors balance for a
    /// model computed to machine precision.
    fn default() -> Self {
        Difference::Central {
            rel: f64::EPSILON.cbrt(),
            floor: 1e-8,
        }
    }
}

/// A least-squares model: parameters x (all of them, fixed ones included) to residuals
/// r(x) = (model - data)/σ. The fit minimizes χ² = Σ r².
pub trait Model {
    /// Number of residuals.
    fn residual_count(&self) -> usize;

    /// Writes r(x) into `out` (length [`Model::residual_count`]).
    fn residuals(&self, x: &[f64], out: &mut [f64]) -> Result<(), ModelError>;

    /// Writes ∂r/∂x (residual_count × x.len()) into `out`, if the model has an analytic
    /// Jacobian; `None` (the default) means finite differences by [`Model::difference`].
    fn jacobian(&self, _x: &[f64], _out: &mut DMatrix<f64>) -> Option<Result<(), ModelError>> {
        None
    }

    /// r(x) in double-double arithmetic ([`crate::dd::Dd`], about 30 digits), for problems whose
    /// residuals lie far below the rounding of the data (NIST's Lanczos1). When given, a fit that
    /// converged ends with Gauss–Newton steps on double-double parameters, so that χ² and the
    /// standard errors are not limited by f64 rounding. Default: not available.
    fn residuals_dd(
        &self,
        _x: &[crate::dd::Dd],
        _out: &mut [crate::dd::Dd],
    ) -> Option<Result<(), ModelError>> {
        None
    }

    /// r(x) at several points, one output slice per point, one result per point: the
    /// finite-difference Jacobian asks for all its points at once, so a model whose points
    /// are independent can evaluate them in parallel or share work between them. The default
    /// calls [`Model::residuals`] point after point.
    fn residuals_batch(
        &self,
        xs: &[Vec<f64>],
        outs: &mut [Vec<f64>],
    ) -> Vec<Result<(), ModelError>> {
        xs.iter()
            .zip(outs.iter_mut())
            .map(|(x, out)| self.residuals(x, out))
            .collect()
    }

    /// The finite-difference scheme (default: central, h = ε^{1/3} |x|).
    fn difference(&self) -> Difference {
        Difference::default()
    }
}
