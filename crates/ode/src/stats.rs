//! Work counters returned with every solve.

use serde::{Deserialize, Serialize};
use std::ops::AddAssign;

/// What a solve cost. Counted by the solver's wrappers, not by hand in the method.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Stats {
    /// Right-hand-side evaluations, excluding those spent on finite-difference Jacobians
    /// (the convention of Hairer's RADAU5, so counts compare).
    pub rhs_evals: usize,
    /// Right-hand-side evaluations spent on finite-difference Jacobians.
    pub rhs_evals_jacobian: usize,
    /// Jacobian evaluations (analytic or by finite differences).
    pub jacobian_evals: usize,
    /// LU decompositions of the iteration matrix (for Radau IIA: one real and one complex
    /// factorization count as one, as in RADAU5).
    pub lu_decompositions: usize,
    /// Forward/back substitutions with the factorized matrix.
    pub linear_solves: usize,
    /// Accepted steps.
    pub steps_accepted: usize,
    /// Steps rejected by the error test (after the first accepted step, as RADAU5 counts).
    pub steps_rejected: usize,
    /// Step attempts abandoned because the Newton iteration diverged or converged too slowly.
    pub newton_failures: usize,
    /// Newton iterations, summed over all steps.
    pub newton_iterations: usize,
}

impl AddAssign for Stats {
    fn add_assign(&mut self, o: Stats) {
        self.rhs_evals += o.rhs_evals;
        self.rhs_evals_jacobian += o.rhs_evals_jacobian;
        self.jacobian_evals += o.jacobian_evals;
        self.lu_decompositions += o.lu_decompositions;
        self.linear_solves += o.linear_solves;
        self.steps_accepted += o.steps_accepted;
        self.steps_rejected += o.steps_rejected;
        self.newton_failures += o.newton_failures;
        self.newton_iterations += o.newton_iterations;
    }
}
