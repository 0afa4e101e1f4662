//! The fit driver: parameters (fixed, bounded) around any [`Model`], the argmin run, and the
//! statistics at the end (covariance, standard errors, correlations, χ², AIC, BIC).

use crate::lm::{LevenbergMarquardt, Termination};
use crate::model::{Difference, Model, ModelError};

use crate::params::Parameter;
use argmin::core::{CostFunction, Error, Executor, Jacobian, Operator};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use std::cell::Cell;
use thiserror::Error;

/// Why a fit failed.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum FitError {
    /// Bad parameters or options.
    #[error("invalid fit setup: {0}")]
    Invalid(String),
    /// The model failed at some parameter vector (named).
    #[error("model evaluation failed at {at}: {source}")]
    Model {
        /// The parameter vector, `name = value` pairs.
        at: String,
        /// The model's error.
        #[source]
        source: ModelError,
    },
    /// A non-finite residual or Jacobian entry.
    #[error("non-finite {what} at {at}")]
    NonFinite {
        /// Residual or Jacobian.
        what: &'static str,
        /// The parameter vector.
        at: String,
    },
    /// The optimizer itself failed.
    #[error("optimizer failed: {0}")]
    Solver(String),
}

/// Options of a fit.
#[derive(Clone, Debug, PartialEq)]
pub struct FitOptions {
    /// [`LevenbergMarquardt::ftol`].
    pub ftol: f64,
    /// [`LevenbergMarquardt::xtol`].
    pub xtol: f64,
    /// [`LevenbergMarquardt::gtol`].
    pub gtol: f64,
    /// Largest number of iterations (Jacobian evaluations).
    pub max_iterations: u64,
    /// Largest number of residual evaluations by the solver.
    pub max_evaluations: usize,
    /// True when the residuals are weighted by known one-sigma errors: the covariance is
    /// (JᵀJ)⁻¹ and AIC/BIC use χ² directly. False (unweighted or relative weights): the
    /// covariance is scaled by χ²/dof (the NIST StRD convention) and AIC/BIC use
    /// n ln(χ²/n).
    pub absolute_sigma: bool,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            ftol: 1e-12,
            xtol: 1e-12,
            gtol: 0.0,
            max_iterations: 500,
            max_evaluations: 5000,
            absolute_sigma: false,
        }
    }
}

/// One fitted parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FittedParameter {
    /// Name.
    pub name: String,
    /// Best-fit value.
    pub value: f64,
    /// Standard error (None for fixed parameters or an unidentifiable direction).
    pub stderr: Option<f64>,
    /// Whether it was held fixed.
    pub fixed: bool,
    /// Whether the value sits at one of its bounds (within 1e-6 of the bounded range, or of
    /// the bound's magnitude for a one-sided bound): the data would pull it further, so its
    /// standard error does not describe its uncertainty.
    pub at_bound: bool,
    /// The profile-likelihood interval, when asked for ([`crate::profile::profile_fit`]).
    #[serde(default)]
    pub interval: Option<crate::profile::Interval>,
}

/// Work of a fit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FitStats {
    /// Residual evaluations, all included (solver steps and finite differences).
    pub residual_evals: usize,
    /// Jacobian evaluations (analytic or finite-difference).
    pub jacobian_evals: usize,
    /// Outer iterations.
    pub iterations: usize,
    /// Trial steps rejected because the model could not be evaluated there (the trust region
    /// shrank instead).
    pub failed_trials: usize,
    /// Restarts from a lower χ² that the profile-likelihood search found
    /// ([`crate::profile::profile_fit`]).
    #[serde(default)]
    pub restarts: usize,
}

/// The result of a fit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitResult {
    /// All parameters, fixed ones included, in the order given.
    pub parameters: Vec<FittedParameter>,
    /// Covariance of the free parameters (in the order they appear).
    pub covariance: DMatrix<f64>,
    /// Correlation matrix of the free parameters.
    pub correlation: DMatrix<f64>,
    /// χ² = Σ r².
    pub chi2: f64,
    /// χ²/dof.
    pub reduced_chi2: f64,
    /// Degrees of freedom: residuals minus free parameters.
    pub dof: usize,
    /// Akaike information criterion (see [`FitOptions::absolute_sigma`] for the form).
    pub aic: f64,
    /// Bayesian information criterion.
    pub bic: f64,
    /// Why the optimizer stopped.
    pub termination: Termination,
    /// Whether that counts as converged.
    pub converged: bool,
    /// Whether the solution was refined in double-double arithmetic ([`Model::residuals_dd`]).
    pub polished: bool,
    /// Rank of the Jacobian at the solution (below the free-parameter count: some
    /// combination is not determined by the data).
    pub rank: usize,
    /// The free parameters the data do not determine (those with a large share, > 0.3, of a
    /// null direction of the Jacobian); empty at full rank.
    pub undetermined: Vec<String>,
    /// P(χ²_dof ≥ χ²) for a weighted fit with dof > 0 (the probability of a χ² this large if the
    /// model is right and the error bars are true); None for unweighted fits.
    pub p_value: Option<f64>,
    /// Work.
    pub stats: FitStats,
}

impl FitResult {
    /// The fitted value of a parameter by name.
    pub fn value(&self, name: &str) -> Option<f64> {
        self.parameters
            .iter()
            .find(|p| p.name == name)
            .map(|p| p.value)
    }
    /// The standard error of a parameter by name.
    pub fn stderr(&self, name: &str) -> Option<f64> {
        self.parameters
            .iter()
            .find(|p| p.name == name)
            .and_then(|p| p.stderr)
    }
}

/// The model seen by argmin: internal (unbounded) free-parameter vector to residuals.
struct Internal<'a, M: Model + ?Sized> {
    model: &'a M,
    params: &'a [Parameter],
    free: Vec<usize>,
    residual_evals: Cell<usize>,
    jacobian_evals: Cell<usize>,
    failure: std::cell::RefCell<Option<FitError>>,
}

impl<'a, M: Model + ?Sized> Internal<'a, M> {
    fn new(model: &'a M, params: &'a [Parameter], free: Vec<usize>) -> Self {
        Internal {
            model,
            params,
            free,
            residual_evals: Cell::new(0),
            jacobian_evals: Cell::new(0),
            failure: std::cell::RefCell::new(None),
        }
    }

    fn external(&self, u: &DVector<f64>) -> (Vec<f64>, Vec<f64>) {
        let mut x: Vec<f64> = self.params.iter().map(|p| p.value).collect();
        let mut dxdu = vec![1.0; self.free.len()];
        for (k, &i) in self.free.iter().enumerate() {
            let (xi, d) = self.params[i].external(u[k]);
            x[i] = xi;
            dxdu[k] = d;
        }
        (x, dxdu)
    }

    fn describe(&self, x: &[f64]) -> String {
        self.params
            .iter()
            .zip(x)
            .map(|(p, v)| format!("{} = {v:?}", p.name))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The failure recorded by the model wrapper, or the optimizer's own error.
    fn take_failure(&self, e: Error) -> FitError {
        self.failure
            .borrow_mut()
            .take()
            .unwrap_or_else(|| FitError::Solver(e.to_string()))
    }

    fn fail(&self, e: FitError) -> Error {
        let msg = e.to_string();
        *self.failure.borrow_mut() = Some(e);
        Error::msg(msg)
    }

    /// The residuals at one point ([`Model::residuals`]: a model may keep its state, such as
    /// caches and warm starts, from this point for the next).
    fn eval(&self, x: &[f64]) -> Result<DVector<f64>, Error> {
        // only the latest failure is reported (an earlier one was a rejected trial step)
        self.failure.borrow_mut().take();
        let mut out = vec![0.0; self.model.residual_count()];
        self.residual_evals.set(self.residual_evals.get() + 1);
        let result = self.model.residuals(x, &mut out);
        self.checked(x, out, result)
    }

    /// The residuals at several points through [`Model::residuals_batch`] (the points of a
    /// finite-difference Jacobian); the first failure, in the order of the points, is the
    /// error.
    fn eval_batch(&self, xs: &[Vec<f64>]) -> Result<Vec<DVector<f64>>, Error> {
        self.failure.borrow_mut().take();
        let m = self.model.residual_count();
        let mut outs = vec![vec![0.0; m]; xs.len()];
        self.residual_evals
            .set(self.residual_evals.get() + xs.len());
        let results = self.model.residuals_batch(xs, &mut outs);
        xs.iter()
            .zip(outs)
            .zip(results)
            .map(|((x, out), result)| self.checked(x, out, result))
            .collect()
    }

    /// The residuals `out` at x as the model returned them with `result`, checked finite.
    fn checked(
        &self,
        x: &[f64],
        out: Vec<f64>,
        result: Result<(), ModelError>,
    ) -> Result<DVector<f64>, Error> {
        result.map_err(|source| {
            self.fail(FitError::Model {
                at: self.describe(x),
                source,
            })
        })?;
        if out.iter().any(|v| !v.is_finite()) {
            return Err(self.fail(FitError::NonFinite {
                what: "residual",
                at: self.describe(x),
            }));
        }
        Ok(DVector::from_vec(out))
    }

    /// ∂r/∂x for the free parameters (external coordinates).
    fn jacobian_external(&self, x: &[f64]) -> Result<DMatrix<f64>, Error> {
        self.jacobian_evals.set(self.jacobian_evals.get() + 1);
        let m = self.model.residual_count();
        let mut full = DMatrix::<f64>::zeros(m, x.len());
        match self.model.jacobian(x, &mut full) {
            Some(Ok(())) => {
                return Ok(DMatrix::from_fn(m, self.free.len(), |r, k| {
                    full[(r, self.free[k])]
                }));
            }
            Some(Err(source)) => {
                return Err(self.fail(FitError::Model {
                    at: self.describe(x),
                    source,
                }));
            }
            None => {}
        }
        // every point of the difference quotients, asked for in one batch
        let difference = self.model.difference();
        let mut points = Vec::with_capacity(2 * self.free.len() + 1);
        if let Difference::Forward { .. } = difference {
            points.push(x.to_vec());
        }
        let mut steps = Vec::with_capacity(self.free.len());
        for &i in &self.free {
            let (rel, floor) = match difference {
                Difference::Forward { rel, floor } | Difference::Central { rel, floor } => {
                    (rel, floor)
                }
            };
            let h = rel * x[i].abs().max(floor);
            let mut xp = x.to_vec();
            xp[i] = x[i] + h;
            let up = xp[i];
            points.push(xp);
            let down = match difference {
                Difference::Forward { .. } => x[i],
                Difference::Central { .. } => {
                    let mut xm = x.to_vec();
                    xm[i] = x[i] - h;
                    let down = xm[i];
                    points.push(xm);
                    down
                }
            };
            steps.push(up - down);
        }
        let r = self.eval_batch(&points)?;
        let mut jac = DMatrix::<f64>::zeros(m, self.free.len());
        for (k, h) in steps.iter().enumerate() {
            let (plus, minus) = match difference {
                Difference::Forward { .. } => (&r[k + 1], &r[0]),
                Difference::Central { .. } => (&r[2 * k], &r[2 * k + 1]),
            };
            jac.set_column(k, &((plus - minus) / *h));
        }
        Ok(jac)
    }
}

impl<M: Model + ?Sized> Operator for &Internal<'_, M> {
    type Param = DVector<f64>;
    type Output = DVector<f64>;
    fn apply(&self, u: &DVector<f64>) -> Result<DVector<f64>, Error> {
        self.eval(&self.external(u).0)
    }
}

impl<M: Model + ?Sized> CostFunction for &Internal<'_, M> {
    type Param = DVector<f64>;
    type Output = f64;
    fn cost(&self, u: &DVector<f64>) -> Result<f64, Error> {
        Ok(self.apply(u)?.norm_squared())
    }
}

impl<M: Model + ?Sized> Jacobian for &Internal<'_, M> {
    type Param = DVector<f64>;
    type Jacobian = DMatrix<f64>;
    fn jacobian(&self, u: &DVector<f64>) -> Result<DMatrix<f64>, Error> {
        let (x, dxdu) = self.external(u);
        let mut j = self.jacobian_external(&x)?;
        for (k, d) in dxdu.iter().enumerate() {
            j.column_mut(k).scale_mut(*d);
        }
        if j.iter().any(|v| !v.is_finite()) {
            return Err(self.fail(FitError::NonFinite {
                what: "Jacobian",
                at: self.describe(&x),
            }));
        }
        Ok(j)
    }
}

/// Gauss–Newton refinement on double-double parameters with double-double residuals, for
/// models that provide them; free parameters must be unbounded. Returns the refined parameters
/// (rounded to f64) and χ² (accurate to the double-double residuals), or None when the model
/// has no double-double residuals, a bound applies, or the refinement does not lower χ².
fn polish<M: Model + ?Sized>(internal: &Internal<'_, M>, x: &[f64]) -> Option<(Vec<f64>, f64)> {
    use crate::dd::Dd;
    let model = internal.model;
    if internal
        .free
        .iter()
        .any(|&i| internal.params[i].lower.is_some() || internal.params[i].upper.is_some())
    {
        return None;
    }
    let m = model.residual_count();
    let mut xd: Vec<Dd> = x.iter().map(|&v| Dd::from_f64(v)).collect();
    let mut r = vec![Dd::default(); m];
    let eval = |xd: &[Dd], r: &mut [Dd]| -> Option<Dd> {
        internal
            .residual_evals
            .set(internal.residual_evals.get() + 1);
        model.residuals_dd(xd, r)?.ok()?;
        Some(r.iter().fold(Dd::default(), |acc, v| acc + *v * *v))
    };
    let chi2_start = eval(&xd, &mut r)?;
    let mut chi2 = chi2_start;
    for _ in 0..8 {
        let xf: Vec<f64> = xd.iter().map(|v| v.to_f64()).collect();
        let j = internal.jacobian_external(&xf).ok()?;
        let rf = DVector::from_iterator(m, r.iter().map(|v| v.to_f64()));
        let (step, _) = crate::lm::gauss_newton(&j, &rf);
        let mut trial = xd.clone();
        for (k, &i) in internal.free.iter().enumerate() {
            trial[i] = trial[i] + Dd::from_f64(step[k]);
        }
        let mut rt = vec![Dd::default(); m];
        let c = eval(&trial, &mut rt)?;
        if c.to_f64() > chi2.to_f64() {
            break;
        }
        let small = internal
            .free
            .iter()
            .enumerate()
            .all(|(k, &i)| step[k].abs() <= 1e-28 * xd[i].to_f64().abs().max(1e-300));
        xd = trial;
        r = rt;
        chi2 = c;
        if small {
            break;
        }
    }
    (chi2.to_f64() <= chi2_start.to_f64())
        .then(|| (xd.iter().map(|v| v.to_f64()).collect(), chi2.to_f64()))
}

/// Fits `model` over `params` (start values, bounds, fixed flags).
pub fn fit<M: Model + ?Sized>(
    model: &M,
    params: &[Parameter],
    options: &FitOptions,
) -> Result<FitResult, FitError> {
    let free = check_setup(model, params)?;
    let internal = Internal::new(model, params, free.clone());
    let (u, termination, iterations, failed_trials) = minimize(&internal, options)?;
    let (mut x, _) = internal.external(&u);
    let r = internal
        .eval(&x)
        .map_err(|e| FitError::Solver(e.to_string()))?;
    let mut chi2 = r.norm_squared();
    let mut polished = false;
    if termination.converged()
        && let Some((xd, chi2_dd)) = polish(&internal, &x)
    {
        x = xd;
        chi2 = chi2_dd;
        polished = true;
    }
    let j = internal
        .jacobian_external(&x)
        .map_err(|e| internal.take_failure(e))?;
    let m = model.residual_count();
    let dof = m - free.len();
    let scale = if options.absolute_sigma || dof == 0 {
        1.0
    } else {
        chi2 / dof as f64
    };
    let (cov, rank, null) = covariance(&j, scale);
    let identifiable = rank == free.len();
    let correlation = DMatrix::from_fn(cov.nrows(), cov.ncols(), |a, b| {
        let d = (cov[(a, a)] * cov[(b, b)]).sqrt();
        if d > 0.0 { cov[(a, b)] / d } else { f64::NAN }
    });
    let parameters = params
        .iter()
        .enumerate()
        .map(|(i, p)| FittedParameter {
            name: p.name.clone(),
            value: x[i],
            stderr: free
                .iter()
                .position(|&f| f == i)
                .filter(|_| identifiable)
                .map(|kk| cov[(kk, kk)].sqrt()),
            fixed: p.fixed,
            at_bound: !p.fixed && at_bound(p, x[i]),
            interval: None,
        })
        .collect();
    let undetermined = null.iter().map(|&k| params[free[k]].name.clone()).collect();
    let (aic, bic) = information_criteria(chi2, m, free.len(), options.absolute_sigma);
    Ok(FitResult {
        parameters,
        covariance: cov,
        correlation,
        chi2,
        reduced_chi2: if dof > 0 { chi2 / dof as f64 } else { f64::NAN },
        dof,
        aic,
        bic,
        termination,
        converged: termination.converged(),
        polished,
        rank,
        undetermined,
        p_value: (options.absolute_sigma && dof > 0)
            .then(|| crate::special::chi2_survival(chi2, dof)),
        stats: FitStats {
            residual_evals: internal.residual_evals.get(),
            jacobian_evals: internal.jacobian_evals.get(),
            iterations,
            failed_trials,
            restarts: 0,
        },
    })
}

/// The minimum of χ² from the start values of `params`: all parameters there and χ² (no
/// covariance, no refinement): the constrained fits of [`crate::profile`].
pub(crate) fn minimum<M: Model + ?Sized>(
    model: &M,
    params: &[Parameter],
    options: &FitOptions,
) -> Result<(Vec<f64>, f64), FitError> {
    let internal = Internal::new(model, params, check_setup(model, params)?);
    let (u, _, _, _) = minimize(&internal, options)?;
    let (x, _) = internal.external(&u);
    let r = internal.eval(&x).map_err(|e| internal.take_failure(e))?;
    Ok((x, r.norm_squared()))
}

/// Checks the parameters and the problem size; returns the indices of the free parameters.
fn check_setup<M: Model + ?Sized>(model: &M, params: &[Parameter]) -> Result<Vec<usize>, FitError> {
    for p in params {
        p.check()?;
    }
    let free: Vec<usize> = (0..params.len()).filter(|&i| !params[i].fixed).collect();
    let m = model.residual_count();
    if free.is_empty() {
        return Err(FitError::Invalid("no free parameters".into()));
    }
    if m < free.len() {
        return Err(FitError::Invalid(format!(
            "{m} residuals cannot determine {} free parameters",
            free.len()
        )));
    }
    Ok(free)
}

/// Runs Levenberg–Marquardt from the start values: the internal parameters at the end, why it
/// stopped, the iterations taken and the trial steps rejected for a failed evaluation; the
/// model's error when no trial step from the last point could be evaluated.
fn minimize<M: Model + ?Sized>(
    internal: &Internal<'_, M>,
    options: &FitOptions,
) -> Result<(DVector<f64>, Termination, usize, usize), FitError> {
    let (params, free) = (internal.params, &internal.free);
    let u0 = DVector::from_iterator(
        free.len(),
        free.iter().map(|&i| params[i].internal(params[i].value)),
    );
    let solver = LevenbergMarquardt::new(
        options.ftol,
        options.xtol,
        options.gtol,
        options.max_evaluations,
    );
    let mut result = Executor::new(internal, solver)
        .configure(|s| s.param(u0).max_iters(options.max_iterations))
        .run()
        .map_err(|e| internal.take_failure(e))?;
    let iterations = result.state.iter as usize;
    let termination = result
        .solver
        .termination()
        .unwrap_or(Termination::MaxIterations);
    if termination == Termination::ModelFailed {
        // the last trial's error is the fit's (no step from the last point could be evaluated)
        return Err(internal
            .failure
            .borrow_mut()
            .take()
            .unwrap_or_else(|| FitError::Solver("the model failed at every trial step".into())));
    }
    let u = result
        .state
        .take_param()
        .ok_or_else(|| FitError::Solver("no parameters returned".into()))?;
    Ok((u, termination, iterations, result.solver.failed_trials()))
}

/// The covariance s² V Σ⁻² Vᵀ of the parameters from the Jacobian J = U Σ Vᵀ (SVD, singular
/// values below ε_mach max(m, k) σ_max dropped), with s² = `scale`; the rank of J; and the
/// (free) parameters with a share above 0.3 in a dropped direction.
fn covariance(j: &DMatrix<f64>, scale: f64) -> (DMatrix<f64>, usize, Vec<usize>) {
    let (m, k) = j.shape();
    let svd = j.clone().svd(false, true);
    let mut cov = DMatrix::<f64>::zeros(k, k);
    let Some(v_t) = svd.v_t else {
        return (cov, 0, (0..k).collect());
    };
    let smax = svd.singular_values.max();
    let cutoff = f64::EPSILON * m.max(k) as f64 * smax;
    let rank = svd.singular_values.iter().filter(|s| **s > cutoff).count();
    let mut null = Vec::new();
    for (i, s) in svd.singular_values.iter().enumerate() {
        let v = v_t.row(i).transpose();
        if *s > cutoff {
            cov += (&v * v.transpose()) * (scale / (s * s));
        } else {
            null.extend((0..k).filter(|&p| v[p].abs() > 0.3));
        }
    }
    null.sort_unstable();
    null.dedup();
    (cov, rank, null)
}

/// Whether x sits at a bound of p: within 1e-6 of the range for two bounds, of max(1, |bound|)
/// for one.
fn at_bound(p: &Parameter, x: f64) -> bool {
    let tol = match (p.lower, p.upper) {
        (Some(lo), Some(hi)) => 1e-6 * (hi - lo),
        (Some(b), None) | (None, Some(b)) => 1e-6 * b.abs().max(1.0),
        (None, None) => return false,
    };
    p.lower.is_some_and(|lo| x - lo <= tol) || p.upper.is_some_and(|hi| hi - x <= tol)
}

/// AIC = χ² + 2k and BIC = χ² + k ln n for known σ (Akaike 1974; Schwarz 1978); with unknown σ
/// the χ² term is n ln(χ²/n) (Gaussian likelihood at the fitted variance).
fn information_criteria(chi2: f64, n: usize, k: usize, absolute_sigma: bool) -> (f64, f64) {
    let (n, kf) = (n as f64, k as f64);
    let l = if absolute_sigma {
        chi2
    } else {
        n * (chi2 / n).ln()
    };
    (l + 2.0 * kf, l + kf * n.ln())
}
