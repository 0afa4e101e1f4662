//! Typed errors of the integrator.

use thiserror::Error;

/// Why an integration stopped before reaching its end point. Each variant carries the time `t`
/// and the state `y` where it happened.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum IntegrationError {
    /// The step size fell below the minimum (`min_step`, or the rounding limit 10 ε_mach |t|).
    #[error("step size underflow at t = {t:e} (h = {h:e}); y = {y:?}")]
    StepSizeUnderflow {
        /// Time reached.
        t: f64,
        /// Last step size tried.
        h: f64,
        /// State at t.
        y: Vec<f64>,
    },
    /// The simplified Newton iteration kept failing even after step reductions.
    #[error(
        "Newton iteration failed to converge at t = {t:e} after {failures} consecutive failures; y = {y:?}"
    )]
    NewtonFailure {
        /// Time reached.
        t: f64,
        /// Consecutive failures.
        failures: usize,
        /// State at t.
        y: Vec<f64>,
    },
    /// More than `max_steps` steps were needed.
    #[error("more than {max_steps} steps needed; stopped at t = {t:e}; y = {y:?}")]
    TooManySteps {
        /// The limit.
        max_steps: usize,
        /// Time reached.
        t: f64,
        /// State at t.
        y: Vec<f64>,
    },
    /// The right-hand side or the state became NaN or infinite.
    #[error("non-finite state or right-hand side at t = {t:e}; y = {y:?}")]
    NonFiniteState {
        /// Time reached.
        t: f64,
        /// State at t (the last finite one).
        y: Vec<f64>,
    },
    /// The iteration matrix is singular at every step size tried.
    #[error("singular iteration matrix at t = {t:e}; y = {y:?}")]
    SingularMatrix {
        /// Time reached.
        t: f64,
        /// State at t.
        y: Vec<f64>,
    },
    /// The explicit method detected stiffness (Hairer's test in Dormand–Prince); use an implicit
    /// method.
    #[error("the problem became stiff at t = {t:e} for the explicit method; use radau5; y = {y:?}")]
    StiffnessDetected {
        /// Time at which stiffness was detected.
        t: f64,
        /// State at the last accepted step before it.
        y: Vec<f64>,
    },
    /// Invalid options or input (tolerances, step sizes, dimensions, time span).
    #[error("invalid input: {0}")]
    InvalidInput(String),
}

impl IntegrationError {
    /// The time and state where the integration stopped (None for invalid input).
    pub fn state(&self) -> Option<(f64, &[f64])> {
        match self {
            IntegrationError::StepSizeUnderflow { t, y, .. }
            | IntegrationError::NewtonFailure { t, y, .. }
            | IntegrationError::TooManySteps { t, y, .. }
            | IntegrationError::NonFiniteState { t, y }
            | IntegrationError::SingularMatrix { t, y }
            | IntegrationError::StiffnessDetected { t, y } => Some((*t, y)),
            IntegrationError::InvalidInput(_) => None,
        }
    }
}
