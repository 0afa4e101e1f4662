//! Profile-likelihood confidence intervals.
//!
//! The standard errors of [`fit()`](crate::fit()) come from the curvature of χ² at its minimum
//! (the Wald approximation): they describe the uncertainty only where χ² is close to a quadratic
//! over the whole confidence region. When the data constrain a parameter weakly (a strong
//! correlation, data that cover only part of the range the model needs, several nearby minima),
//! χ² is skewed or flat on one side and the Wald interval undercovers.
//!
//! The profile likelihood does not assume a quadratic: for parameter θ_k it minimizes χ² over
//! all other free parameters at fixed θ_k, χ²_p(θ_k) = min χ²(θ_k, ·), and the interval is where
//! χ²_p − χ²_min ≤ Δ, with Δ = s² for an s-σ interval (Wilks' theorem; Venzon & Moolgavkar,
//! Appl. Statist. 37, 87 (1988); the MINOS errors of MINUIT, James & Roos, Comput. Phys. Commun.
//! 10, 343 (1975)). For fits with unknown σ (relative weights) Δ is scaled by χ²_min/dof.
//!
//! The search walks outward from the minimum, each constrained fit starting from the previous
//! one's parameters (so it follows the valley), with steps predicted from a quadratic through
//! the points so far; a crossing once bracketed is refined by the Illinois variant of regula
//! falsi on √(χ²_p − χ²_min), which is linear in θ_k for a quadratic profile. Along the way it
//! watches for a χ² below the fit's minimum: then the fit stopped in a local minimum, and
//! [`profile_fit`] restarts it from the better point.

use crate::fit::{FitError, FitOptions, FitResult, fit, minimum};
use crate::model::Model;
use crate::params::Parameter;
use serde::{Deserialize, Serialize};

/// One end of a profile-likelihood interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", content = "value", rename_all = "snake_case")]
pub enum Limit {
    /// The profile χ² rises by the threshold here.
    Found(f64),
    /// The parameter's bound, reached before the profile rose by the threshold: the interval
    /// is open on this side.
    Bound(f64),
    /// The model could not be evaluated beyond this value (the last one evaluated) before the
    /// profile rose by the threshold: the interval is open on this side.
    ModelFails(f64),
    /// The search budget ended at this value before the profile rose by the threshold.
    Unreached(f64),
}

impl Limit {
    /// The value, found or not.
    pub fn value(&self) -> f64 {
        match *self {
            Limit::Found(v) | Limit::Bound(v) | Limit::ModelFails(v) | Limit::Unreached(v) => v,
        }
    }

    /// Whether the profile rose by the threshold on this side.
    pub fn is_found(&self) -> bool {
        matches!(self, Limit::Found(_))
    }
}

/// The profile-likelihood interval of one free parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// Number of standard deviations the interval stands for (Δχ² = s²).
    pub sigmas: f64,
    /// Lower end.
    pub lower: Limit,
    /// Upper end.
    pub upper: Limit,
    /// Constrained fits run to find it.
    pub fits: usize,
}

impl Interval {
    /// Whether `x` lies inside.
    pub fn contains(&self, x: f64) -> bool {
        self.lower.value() <= x && x <= self.upper.value()
    }
}

/// Options of the interval search.
#[derive(Clone, Debug, PartialEq)]
pub struct IntervalOptions {
    /// The interval's width in standard deviations, s (Δχ² = s²): 1 for 68.3 %, 2 for 95.4 %.
    pub sigmas: f64,
    /// Largest number of constrained fits per side.
    pub max_fits: usize,
    /// Accuracy of the crossing, in units of χ²: |χ²_p − χ²_min − Δ| ≤ this.
    pub chi2_tolerance: f64,
}

impl Default for IntervalOptions {
    fn default() -> Self {
        IntervalOptions {
            sigmas: 1.0,
            max_fits: 24,
            chi2_tolerance: 0.01,
        }
    }
}

/// A point of the profile: the parameter, χ² there and all parameters of the constrained fit.
#[derive(Clone, Debug)]
struct Point {
    theta: f64,
    chi2: f64,
    x: Vec<f64>,
}

/// A parameter vector with a χ² below the fit's minimum, found by the profile search.
#[derive(Clone, Debug, PartialEq)]
pub struct BetterMinimum {
    /// χ² there.
    pub chi2: f64,
    /// All parameters there.
    pub parameters: Vec<f64>,
}

/// The search of one parameter's profile.
struct Search<'a, M: Model + ?Sized> {
    model: &'a M,
    params: &'a [Parameter],
    fit_options: &'a FitOptions,
    options: &'a IntervalOptions,
    k: usize,
    best: Point,
    /// Δχ² of the interval (scaled for unknown σ).
    delta: f64,
    /// χ² tolerance of the crossing (scaled alike).
    tolerance: f64,
    fits: usize,
    better: Option<BetterMinimum>,
}

impl<M: Model + ?Sized> Search<'_, M> {
    /// The constrained fit at θ_k = `theta`, started on the line through `a` and `b` (the
    /// valley's direction; `b` alone when they coincide in θ_k).
    fn at(&mut self, theta: f64, a: &Point, b: &Point) -> Result<Point, FitError> {
        self.fits += 1;
        let w = if a.theta == b.theta {
            1.0
        } else {
            (theta - a.theta) / (b.theta - a.theta)
        };
        let mut p: Vec<Parameter> = self.params.to_vec();
        for (i, q) in p.iter_mut().enumerate() {
            q.value = clamp_to_bounds(q, a.x[i] + w * (b.x[i] - a.x[i]));
        }
        p[self.k].value = theta;
        p[self.k].fixed = true;
        // χ² to a hundredth of the crossing's tolerance is all a profile point needs
        let options = FitOptions {
            ftol: self
                .fit_options
                .ftol
                .max(0.01 * self.tolerance / self.best.chi2.max(1.0)),
            ..self.fit_options.clone()
        };
        let (x, chi2) = minimum(self.model, &p, &options)?;
        let margin = 1e-9 * self.best.chi2.max(1.0);
        if chi2 < self.best.chi2 - margin && self.better.as_ref().is_none_or(|b| chi2 < b.chi2) {
            self.better = Some(BetterMinimum {
                chi2,
                parameters: x.clone(),
            });
        }
        Ok(Point { theta, chi2, x })
    }

    /// The end of the interval in direction `dir` (±1).
    fn side(&mut self, dir: f64, step: f64) -> Result<Limit, FitError> {
        let target = self.best.chi2 + self.delta;
        let bound = if dir > 0.0 {
            self.params[self.k].upper
        } else {
            self.params[self.k].lower
        };
        let mut inner = self.best.clone();
        let mut previous = self.best.clone();
        let mut theta = self.best.theta + dir * step;
        for _ in 0..self.options.max_fits {
            if let Some(b) = bound
                && dir * (theta - b) >= 0.0
            {
                if inner.theta == b {
                    return Ok(Limit::Bound(b));
                }
                theta = b;
            }
            let (a, b) = (previous.clone(), inner.clone());
            let outer = match self.at(theta, &a, &b) {
                Ok(p) => p,
                Err(FitError::Model { .. } | FitError::NonFinite { .. }) => {
                    return Ok(Limit::ModelFails(inner.theta));
                }
                Err(e) => return Err(e),
            };
            if outer.chi2 >= target {
                return self.refine(inner, outer).map(Limit::Found);
            }
            theta = self.next_trial(&outer, dir);
            previous = std::mem::replace(&mut inner, outer);
        }
        Ok(Limit::Unreached(inner.theta))
    }

    /// The next trial beyond `p`: where a quadratic through the minimum and `p` reaches the
    /// threshold (5 % beyond, to bracket it), at most three times as far out as `p`.
    fn next_trial(&self, p: &Point, dir: f64) -> f64 {
        let d = (p.theta - self.best.theta).abs();
        let rise = p.chi2 - self.best.chi2;
        let predicted = if rise > 0.0 {
            1.05 * d * (self.delta / rise).sqrt()
        } else {
            3.0 * d
        };
        self.best.theta + dir * predicted.clamp(1.1 * d, 3.0 * d)
    }

    /// The crossing χ²_p = χ²_min + Δ between `inner` (below) and `outer` (above), by the
    /// Illinois regula falsi on g = √(χ²_p − χ²_min) − √Δ.
    fn refine(&mut self, mut inner: Point, mut outer: Point) -> Result<f64, FitError> {
        let g = |p: &Point, s: &Self| (p.chi2 - s.best.chi2).max(0.0).sqrt() - s.delta.sqrt();
        let (mut gi, mut go) = (g(&inner, self), g(&outer, self));
        let target = self.best.chi2 + self.delta;
        let mut last_side = 0i8;
        for _ in 0..self.options.max_fits {
            if (outer.chi2 - target).abs() <= self.tolerance {
                return Ok(outer.theta);
            }
            let t = inner.theta + (outer.theta - inner.theta) * gi / (gi - go);
            let (a, b) = (inner.clone(), outer.clone());
            let p = match self.at(t, &a, &b) {
                Ok(p) => p,
                // no evaluation between the bracket's ends: the last good one stands
                Err(FitError::Model { .. } | FitError::NonFinite { .. }) => return Ok(t),
                Err(e) => return Err(e),
            };
            let gp = g(&p, self);
            if (p.chi2 - target).abs() <= self.tolerance {
                return Ok(p.theta);
            }
            if gp < 0.0 {
                (inner, gi) = (p, gp);
                if last_side == -1 {
                    go *= 0.5;
                }
                last_side = -1;
            } else {
                (outer, go) = (p, gp);
                if last_side == 1 {
                    gi *= 0.5;
                }
                last_side = 1;
            }
        }
        Ok(0.5 * (inner.theta + outer.theta))
    }
}

/// The start value of a constrained fit: `x` moved inside the bounds of `p` (a bounded
/// parameter's internal transform needs a value strictly inside).
fn clamp_to_bounds(p: &Parameter, x: f64) -> f64 {
    let lo = p.lower.unwrap_or(f64::NEG_INFINITY);
    let hi = p.upper.unwrap_or(f64::INFINITY);
    x.clamp(lo, hi)
}

/// The profile-likelihood intervals of the free parameters of `best` (a fit of `model` over
/// `params` with `fit_options`), None for fixed parameters; and a better minimum, if the search
/// found one (then the intervals belong to a local minimum: refit from there, as
/// [`profile_fit`] does).
pub fn intervals<M: Model + ?Sized>(
    model: &M,
    params: &[Parameter],
    best: &FitResult,
    fit_options: &FitOptions,
    options: &IntervalOptions,
) -> Result<(Vec<Option<Interval>>, Option<BetterMinimum>), FitError> {
    if !(options.sigmas.is_finite() && options.sigmas > 0.0) {
        return Err(FitError::Invalid(format!(
            "interval width {} σ: must be a positive number",
            options.sigmas
        )));
    }
    let scale = if fit_options.absolute_sigma || best.dof == 0 {
        1.0
    } else {
        best.chi2 / best.dof as f64
    };
    let x: Vec<f64> = best.parameters.iter().map(|p| p.value).collect();
    let mut out = Vec::with_capacity(params.len());
    let mut better: Option<BetterMinimum> = None;
    for (k, p) in params.iter().enumerate() {
        if p.fixed {
            out.push(None);
            continue;
        }
        let mut search = Search {
            model,
            params,
            fit_options,
            options,
            k,
            best: Point {
                theta: x[k],
                chi2: best.chi2,
                x: x.clone(),
            },
            delta: options.sigmas * options.sigmas * scale,
            tolerance: options.chi2_tolerance * scale,
            fits: 0,
            better: None,
        };
        let sigma = best.parameters[k].stderr.unwrap_or(0.0);
        let step = if sigma > 0.0 {
            options.sigmas * sigma
        } else {
            1e-3 * x[k].abs().max(1e-3)
        };
        let lower = search.side(-1.0, step)?;
        let upper = search.side(1.0, step)?;
        if let Some(b) = search.better.take()
            && better.as_ref().is_none_or(|c| b.chi2 < c.chi2)
        {
            better = Some(b);
        }
        out.push(Some(Interval {
            sigmas: options.sigmas,
            lower,
            upper,
            fits: search.fits,
        }));
    }
    Ok((out, better))
}

/// A fit with profile-likelihood intervals: fits, searches the intervals, and while the search
/// finds a lower χ² (at most `restarts` times) fits again from there. The intervals, in
/// [`FittedParameter::interval`](crate::FittedParameter::interval), belong to the returned fit;
/// [`FitStats::restarts`](crate::FitStats::restarts) counts the restarts.
pub fn profile_fit<M: Model + ?Sized>(
    model: &M,
    params: &[Parameter],
    fit_options: &FitOptions,
    options: &IntervalOptions,
    restarts: usize,
) -> Result<FitResult, FitError> {
    let mut start: Vec<Parameter> = params.to_vec();
    let mut result = fit(model, &start, fit_options)?;
    let mut tries = 0;
    loop {
        let (found, better) = intervals(model, &start, &result, fit_options, options)?;
        match better {
            Some(b) if tries < restarts => {
                tries += 1;
                for (p, v) in start.iter_mut().zip(&b.parameters) {
                    p.value = clamp_to_bounds(p, *v);
                }
                let refit = fit(model, &start, fit_options)?;
                if refit.chi2 < result.chi2 {
                    result = refit;
                }
            }
            _ => {
                for (p, iv) in result.parameters.iter_mut().zip(found) {
                    p.interval = iv;
                }
                result.stats.restarts = tries;
                return Ok(result);
            }
        }
    }
}
