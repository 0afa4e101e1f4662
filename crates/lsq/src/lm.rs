//! Levenberg–Marquardt as an argmin [`Solver`], in the tradition of MINPACK's `lmder`
//! (J. J. Moré, "The Levenberg–Marquardt algorithm: implementation and theory", in *Numerical
//! Analysis*, Lecture Notes in Mathematics 630, Springer 1978, pp. 105–116; Moré, Garbow &
//! Hillstrom, *User Guide for MINPACK-1*, ANL-80-74, 1980).
//!
//! Each iteration minimizes ½‖J p + r‖² over the trust region ‖D p‖ ≤ Δ, with D the running
//! maximum of the Jacobian's column norms (parameter scaling). The step solves the augmented
//! least-squares problem [J; √λ D] p ≈ [-r; 0] by a QR factorization (the Gauss–Newton step,
//! λ = 0, by an SVD with rank cutoff), never forming (JᵀJ)⁻¹; λ is found by Moré's safeguarded
//! Newton iteration on ‖D p(λ)‖ = Δ. The trust radius follows the ratio of actual to predicted
//! reduction exactly as in `lmder`. Convergence tests: `ftol` (relative reduction of ‖r‖²
//! both actual and predicted), `xtol` (Δ relative to ‖D x‖) and `gtol` (largest cosine between
//! r and a column of J).

use argmin::core::{
    CostFunction, Error, IterState, Jacobian, KV, Operator, Problem, Solver, State,
    TerminationReason, TerminationStatus,
};
use nalgebra::{DMatrix, DVector};

/// Why the iteration stopped (MINPACK's `info`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// Actual and predicted relative reductions of χ² are at most `ftol`.
    Ftol,
    /// The relative change of the scaled parameters is at most `xtol`.
    Xtol,
    /// Both the `ftol` and the `xtol` test hold.
    FtolAndXtol,
    /// The residuals are orthogonal to the Jacobian's columns to `gtol`.
    Gtol,
    /// The residuals vanished.
    ZeroResidual,
    /// The evaluation budget was used up.
    MaxEvaluations,
    /// The iteration limit was reached.
    MaxIterations,
    /// `ftol` is too small: no further reduction of χ² is possible in double precision.
    FtolTooSmall,
    /// `xtol` is too small: no further improvement of x is possible.
    XtolTooSmall,
    /// `gtol` is too small: r is orthogonal to J's columns to machine precision.
    GtolTooSmall,
    /// The model could not be evaluated at any trial step, however short, from the last point
    /// (the fit then ends with the model's error).
    ModelFailed,
}

impl Termination {
    /// The reason in words, for reports: what the test is, not only its MINPACK name.
    pub fn describe(self) -> &'static str {
        match self {
            Termination::Ftol => {
                "converged: the relative reduction of χ², actual and predicted, fell below ftol"
            }
            Termination::Xtol => {
                "converged: the relative change of the scaled parameters fell below xtol"
            }
            Termination::FtolAndXtol => {
                "converged: both the χ² reduction (ftol) and the parameter change (xtol) fell \
                 below their tolerances"
            }
            Termination::Gtol => {
                "converged: the residuals are orthogonal to the Jacobian's columns to gtol"
            }
            Termination::ZeroResidual => "converged: the residuals vanished",
            Termination::MaxEvaluations => "stopped: the budget of model evaluations ran out",
            Termination::MaxIterations => "stopped: the iteration limit was reached",
            Termination::FtolTooSmall => {
                "converged to machine precision: χ² cannot fall further in double precision"
            }
            Termination::XtolTooSmall => {
                "converged to machine precision: the parameters cannot improve further in \
                 double precision"
            }
            Termination::GtolTooSmall => {
                "converged to machine precision: the residuals are orthogonal to the \
                 Jacobian's columns to rounding"
            }
            Termination::ModelFailed => {
                "stopped: the model could not be evaluated at any trial step from the last point"
            }
        }
    }

    /// Whether the reason means convergence (the tolerances were met, or met to machine
    /// precision).
    pub fn converged(self) -> bool {
        !matches!(
            self,
            Termination::MaxEvaluations | Termination::MaxIterations | Termination::ModelFailed
        )
    }
}

/// The solver. Tolerances default to 1e-12 (`ftol`, `xtol`) and 0 (`gtol`); `factor` sets the
/// first trust radius Δ₀ = factor ‖D x₀‖ (100 as in MINPACK).
#[derive(Clone, Debug)]
pub struct LevenbergMarquardt {
    /// Relative χ² reduction tolerance.
    pub ftol: f64,
    /// Relative parameter change tolerance.
    pub xtol: f64,
    /// Gradient orthogonality tolerance.
    pub gtol: f64,
    /// Initial trust-radius factor.
    pub factor: f64,
    /// Largest number of residual evaluations (by the solver; finite-difference Jacobians are
    /// counted separately by the model wrapper).
    pub max_evaluations: usize,
    delta: f64,
    lambda: f64,
    diag: DVector<f64>,
    evaluations: usize,
    failed_trials: usize,
    termination: Option<Termination>,
}

/// The outcome of one trial step: actual and predicted relative reductions of ‖r‖², the
/// directional derivative, their ratio, whether ‖r‖ grew tenfold, and the scaled step length.
#[derive(Clone, Copy)]
struct Reduction {
    actred: f64,
    prered: f64,
    dirder: f64,
    ratio: f64,
    grew_tenfold: bool,
    pnorm: f64,
}

impl LevenbergMarquardt {
    /// MINPACK lmder's trust-region update from the ratio of actual to predicted reduction.
    fn update_radius(&mut self, t: Reduction) {
        if t.ratio <= 0.25 {
            let mut temp = if t.actred >= 0.0 {
                0.5
            } else {
                0.5 * t.dirder / (t.dirder + 0.5 * t.actred)
            };
            if t.grew_tenfold || temp < 0.1 {
                temp = 0.1;
            }
            self.delta = temp * self.delta.min(t.pnorm / 0.1);
            self.lambda /= temp;
        } else if self.lambda == 0.0 || t.ratio >= 0.75 {
            self.delta = t.pnorm / 0.5;
            self.lambda *= 0.5;
        }
    }

    /// The model is undefined at the trial point (a failed or non-finite evaluation): the step
    /// was too long. Shrink the trust region as for a step that made ‖r‖ grow tenfold; when the
    /// evaluation budget is spent or the region cannot shrink further, the model has failed.
    fn reject_failed_trial(&mut self, pnorm: f64, xnorm: f64) {
        self.failed_trials += 1;
        self.update_radius(Reduction {
            actred: -1.0,
            prered: 1.0,
            dirder: -1.0,
            ratio: 0.0,
            grew_tenfold: true,
            pnorm,
        });
        if self.evaluations >= self.max_evaluations || self.delta <= f64::EPSILON * xnorm {
            self.termination = Some(Termination::ModelFailed);
        }
    }

    /// MINPACK lmder's convergence tests after a trial step (in its order), if one holds.
    fn convergence(&self, t: Reduction, fnorm: f64, xnorm: f64, gnorm: f64) -> Option<Termination> {
        let eps = f64::EPSILON;
        let f_ok = t.actred.abs() <= self.ftol && t.prered <= self.ftol && 0.5 * t.ratio <= 1.0;
        let x_ok = self.delta <= self.xtol * xnorm;
        if fnorm == 0.0 {
            Some(Termination::ZeroResidual)
        } else if f_ok && x_ok {
            Some(Termination::FtolAndXtol)
        } else if f_ok {
            Some(Termination::Ftol)
        } else if x_ok {
            Some(Termination::Xtol)
        } else if self.evaluations >= self.max_evaluations {
            Some(Termination::MaxEvaluations)
        } else if t.actred.abs() <= eps && t.prered <= eps && 0.5 * t.ratio <= 1.0 {
            Some(Termination::FtolTooSmall)
        } else if self.delta <= eps * xnorm {
            Some(Termination::XtolTooSmall)
        } else if gnorm <= eps {
            Some(Termination::GtolTooSmall)
        } else {
            None
        }
    }
}

impl Default for LevenbergMarquardt {
    fn default() -> Self {
        LevenbergMarquardt {
            ftol: 1e-12,
            xtol: 1e-12,
            gtol: 0.0,
            factor: 100.0,
            max_evaluations: 2000,
            delta: 0.0,
            lambda: 0.0,
            diag: DVector::zeros(0),
            evaluations: 0,
            failed_trials: 0,
            termination: None,
        }
    }
}

impl LevenbergMarquardt {
    /// A solver with the given tolerances and evaluation budget (trust-region factor 100).
    pub fn new(ftol: f64, xtol: f64, gtol: f64, max_evaluations: usize) -> Self {
        LevenbergMarquardt {
            ftol,
            xtol,
            gtol,
            max_evaluations,
            ..LevenbergMarquardt::default()
        }
    }

    /// Why it stopped (None while running).
    pub fn termination(&self) -> Option<Termination> {
        self.termination
    }

    /// Trial steps rejected because the model could not be evaluated there.
    pub fn failed_trials(&self) -> usize {
        self.failed_trials
    }

    /// Residual evaluations made by the solver.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }
}

type LmState = IterState<DVector<f64>, (), DMatrix<f64>, (), DVector<f64>, f64>;

/// The Gauss–Newton step p = -J⁺ r by SVD (rank-revealing), with its rank.
pub(crate) fn gauss_newton(j: &DMatrix<f64>, r: &DVector<f64>) -> (DVector<f64>, usize) {
    let svd = j.clone().svd(true, true);
    let smax = svd.singular_values.max();
    let eps = f64::EPSILON * j.nrows().max(j.ncols()) as f64 * smax;
    let rank = svd.singular_values.iter().filter(|s| **s > eps).count();
    let p = svd
        .solve(&(-r), eps)
        .map(|m| m.column(0).into_owned())
        .unwrap_or_else(|_| DVector::zeros(j.ncols()));
    (p, rank)
}

/// Solves min ‖[J; √λ D] p + [r; 0]‖ by QR; returns p and R (n × n).
fn damped_step(
    j: &DMatrix<f64>,
    r: &DVector<f64>,
    diag: &DVector<f64>,
    lambda: f64,
) -> Option<(DVector<f64>, DMatrix<f64>)> {
    let (m, n) = j.shape();
    let mut a = DMatrix::<f64>::zeros(m + n, n);
    a.view_mut((0, 0), (m, n)).copy_from(j);
    let sl = lambda.sqrt();
    for k in 0..n {
        a[(m + k, k)] = sl * diag[k];
    }
    let mut b = DVector::<f64>::zeros(m + n);
    b.rows_mut(0, m).copy_from(&(-r));
    let qr = a.qr();
    let q = qr.q();
    let rr = qr.r();
    let qtb = q.transpose() * b;
    let p = rr.solve_upper_triangular(&qtb)?;
    Some((p, rr))
}

/// ‖R⁻ᵀ w‖² (w = D² p/‖D p‖), the derivative term of Moré's λ iteration.
fn rt_inv_norm2(rr: &DMatrix<f64>, w: &DVector<f64>) -> Option<f64> {
    rr.transpose()
        .solve_lower_triangular(w)
        .map(|v| v.norm_squared())
}

/// Moré's λ: the step p with ‖D p‖ within 10 % of Δ (or the Gauss–Newton step if shorter).
fn lmpar(
    j: &DMatrix<f64>,
    r: &DVector<f64>,
    diag: &DVector<f64>,
    delta: f64,
    lambda0: f64,
) -> (DVector<f64>, f64) {
    let n = j.ncols();
    let dwarf = f64::MIN_POSITIVE;
    let (p_gn, rank) = gauss_newton(j, r);
    let dp = p_gn.component_mul(diag);
    let mut dxnorm = dp.norm();
    let mut fp = dxnorm - delta;
    if fp <= 0.1 * delta {
        return (p_gn, 0.0);
    }
    // Lower bound from the Newton step at λ = 0 (full rank only).
    let mut parl = 0.0;
    if rank == n {
        let w = diag.component_mul(&dp) / dxnorm;
        if let Some((_, rr0)) = damped_step(j, r, diag, 0.0)
            && let Some(t) = rt_inv_norm2(&rr0, &w)
            && t > 0.0
        {
            parl = fp / (delta * t);
        }
    }
    // Upper bound ‖D⁻¹ Jᵀ r‖/Δ.
    let g = (j.transpose() * r).component_div(diag);
    let gnorm = g.norm();
    let mut paru = gnorm / delta;
    if paru == 0.0 {
        paru = dwarf / delta.min(0.1);
    }
    let mut par = lambda0.max(parl).min(paru);
    if par == 0.0 {
        par = gnorm / dxnorm;
    }
    let mut best = p_gn;
    for iter in 0..10 {
        if par == 0.0 {
            par = dwarf.max(0.001 * paru);
        }
        let Some((p, rr)) = damped_step(j, r, diag, par) else {
            break;
        };
        let dp = p.component_mul(diag);
        dxnorm = dp.norm();
        let fp_old = fp;
        fp = dxnorm - delta;
        best = p;
        if fp.abs() <= 0.1 * delta || (parl == 0.0 && fp <= fp_old && fp_old < 0.0) || iter == 9 {
            break;
        }
        let w = diag.component_mul(&dp) / dxnorm;
        let Some(t) = rt_inv_norm2(&rr, &w) else {
            break;
        };
        let parc = fp / (delta * t);
        if fp > 0.0 {
            parl = parl.max(par);
        }
        if fp < 0.0 {
            paru = paru.min(par);
        }
        par = parl.max(par + parc);
    }
    (best, par)
}

impl<O> Solver<O, LmState> for LevenbergMarquardt
where
    O: Operator<Param = DVector<f64>, Output = DVector<f64>>
        + Jacobian<Param = DVector<f64>, Jacobian = DMatrix<f64>>
        + CostFunction<Param = DVector<f64>, Output = f64>,
{
    fn name(&self) -> &str {
        "Levenberg-Marquardt (MINPACK lmder)"
    }

    fn init(
        &mut self,
        problem: &mut Problem<O>,
        mut state: LmState,
    ) -> Result<(LmState, Option<KV>), Error> {
        let x = state
            .take_param()
            .ok_or_else(|| Error::msg("Levenberg-Marquardt needs a start vector"))?;
        let r = problem.apply(&x)?;
        self.evaluations = 1;
        self.termination = None;
        self.diag = DVector::zeros(0);
        self.lambda = 0.0;
        let cost = r.norm_squared();
        if cost == 0.0 {
            self.termination = Some(Termination::ZeroResidual);
        }
        Ok((state.param(x).residuals(r).cost(cost), None))
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<O>,
        mut state: LmState,
    ) -> Result<(LmState, Option<KV>), Error> {
        let mut x = state
            .take_param()
            .ok_or_else(|| Error::msg("Levenberg–Marquardt: no parameters (init not run)"))?;
        let mut r = state
            .take_residuals()
            .ok_or_else(|| Error::msg("Levenberg–Marquardt: no residuals (init not run)"))?;
        let j = problem.jacobian(&x)?;
        let n = x.len();
        let mut fnorm = r.norm();
        let col_norms = DVector::from_iterator(n, j.column_iter().map(|c| c.norm()));
        let first = self.diag.len() != n;
        if first {
            self.diag = col_norms.map(|c| if c == 0.0 { 1.0 } else { c });
            let xnorm = x.component_mul(&self.diag).norm();
            self.delta = if xnorm == 0.0 {
                self.factor
            } else {
                self.factor * xnorm
            };
        } else {
            for k in 0..n {
                self.diag[k] = self.diag[k].max(col_norms[k]);
            }
        }
        let mut xnorm = x.component_mul(&self.diag).norm();
        // Gradient test: largest cosine between r and a column of J.
        let jtr = j.transpose() * &r;
        let gnorm = (0..n)
            .filter(|&k| col_norms[k] != 0.0 && fnorm != 0.0)
            .map(|k| (jtr[k] / (col_norms[k] * fnorm)).abs())
            .fold(0.0, f64::max);
        if gnorm <= self.gtol {
            self.termination = Some(Termination::Gtol);
        }
        while self.termination.is_none() {
            let (p, lambda) = lmpar(&j, &r, &self.diag, self.delta, self.lambda);
            self.lambda = lambda;
            let pnorm = p.component_mul(&self.diag).norm();
            if first && state.get_iter() == 0 {
                self.delta = self.delta.min(pnorm);
            }
            let x1 = &x + &p;
            self.evaluations += 1;
            let Ok(r1) = problem.apply(&x1) else {
                self.reject_failed_trial(pnorm, xnorm);
                continue;
            };
            let fnorm1 = r1.norm();
            let actred = if 0.1 * fnorm1 < fnorm {
                1.0 - (fnorm1 / fnorm).powi(2)
            } else {
                -1.0
            };
            let jp = &j * &p;
            let temp1 = jp.norm() / fnorm;
            let temp2 = lambda.sqrt() * pnorm / fnorm;
            let prered = temp1 * temp1 + temp2 * temp2 / 0.5;
            let dirder = -(temp1 * temp1 + temp2 * temp2);
            let ratio = if prered != 0.0 { actred / prered } else { 0.0 };
            self.update_radius(Reduction {
                actred,
                prered,
                dirder,
                ratio,
                grew_tenfold: 0.1 * fnorm1 >= fnorm,
                pnorm,
            });
            let accepted = ratio >= 1e-4;
            if accepted {
                x = x1;
                r = r1;
                fnorm = fnorm1;
                xnorm = x.component_mul(&self.diag).norm();
            }
            self.termination = self.convergence(
                Reduction {
                    actred,
                    prered,
                    dirder,
                    ratio,
                    grew_tenfold: false,
                    pnorm,
                },
                fnorm,
                xnorm,
                gnorm,
            );
            if accepted {
                break;
            }
        }
        let cost = r.norm_squared();
        Ok((state.param(x).residuals(r).jacobian(j).cost(cost), None))
    }

    fn terminate(&mut self, _state: &LmState) -> TerminationStatus {
        match self.termination {
            None => TerminationStatus::NotTerminated,
            Some(t) if t.converged() => {
                TerminationStatus::Terminated(TerminationReason::SolverConverged)
            }
            Some(t) => {
                TerminationStatus::Terminated(TerminationReason::SolverExit(format!("{t:?}")))
            }
        }
    }
}
