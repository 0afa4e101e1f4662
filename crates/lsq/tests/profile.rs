//! Profile-likelihood intervals against exact answers: a model whose profile χ² is known in
//! closed form (skewed, with a nuisance parameter), a linear model (where the profile interval
//! is the Wald interval), bounds, and a fit that stopped in a local minimum.

use granhydro_lsq::profile::{IntervalOptions, Limit, intervals, profile_fit};
use granhydro_lsq::{FitOptions, Model, ModelError, Parameter, fit};

/// y_i = e^θ + c t_i with Σ t_i = 0 and unit σ: c decouples, and the profile χ² of θ is
/// n (e^θ − ȳ)² + const, so the s-σ interval is exactly ln(ȳ ± s/√n).
struct Exponential {
    t: Vec<f64>,
    y: Vec<f64>,
}

impl Model for Exponential {
    fn residual_count(&self) -> usize {
        self.t.len()
    }
    fn residuals(&self, x: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
        for ((o, t), y) in out.iter_mut().zip(&self.t).zip(&self.y) {
            *o = x[0].exp() + x[1] * t - y;
        }
        Ok(())
    }
}

fn exponential() -> Exponential {
    // deterministic "noise" with mean zero over the symmetric t grid
    let t: Vec<f64> = (-4..=4).map(f64::from).collect();
    let y = t
        .iter()
        .map(|t| 0.8 + 0.3 * t + 0.5 * (1.7 * t).sin() + if *t == 0.0 { 0.2 } else { 0.0 })
        .collect();
    Exponential { t, y }
}

fn weighted() -> FitOptions {
    FitOptions {
        absolute_sigma: true,
        ..FitOptions::default()
    }
}

#[test]
fn a_skewed_profile_gives_the_exact_asymmetric_interval() {
    let m = exponential();
    let params = [Parameter::new("theta", 0.0), Parameter::new("c", 0.0)];
    let best = fit(&m, &params, &weighted()).unwrap();
    let n = m.t.len() as f64;
    let ybar = m.y.iter().sum::<f64>() / n;
    for sigmas in [1.0, 2.0] {
        let options = IntervalOptions {
            sigmas,
            chi2_tolerance: 1e-6,
            ..IntervalOptions::default()
        };
        let (found, better) = intervals(&m, &params, &best, &weighted(), &options).unwrap();
        assert!(better.is_none());
        let theta = found[0].as_ref().unwrap();
        let (lo, hi) = (
            (ybar - sigmas / n.sqrt()).ln(),
            (ybar + sigmas / n.sqrt()).ln(),
        );
        let (Limit::Found(a), Limit::Found(b)) = (theta.lower, theta.upper) else {
            panic!("{theta:?}");
        };
        // |Δχ² error| ≤ 1e-6 moves the crossing by ≤ 1e-6 / |dχ²/dθ| ≈ 1e-6
        assert!(
            (a - lo).abs() < 1e-6 && (b - hi).abs() < 1e-6,
            "{a} {b} vs {lo} {hi}"
        );
        // the Wald interval is symmetric, the true one is not
        assert!((best.parameters[0].value - a) > 1.2 * (b - best.parameters[0].value));
        assert!(theta.fits <= 16, "{} constrained fits", theta.fits);
    }
}

/// A straight line y = a + b t: χ² is exactly quadratic, so the profile interval is the Wald
/// interval a ± s σ_a.
struct Line {
    t: Vec<f64>,
    y: Vec<f64>,
}

impl Model for Line {
    fn residual_count(&self) -> usize {
        self.t.len()
    }
    fn residuals(&self, x: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
        for ((o, t), y) in out.iter_mut().zip(&self.t).zip(&self.y) {
            *o = (x[0] + x[1] * t - y) / 0.1;
        }
        Ok(())
    }
}

#[test]
fn a_quadratic_chi2_gives_the_wald_interval() {
    let t: Vec<f64> = (0..12).map(|i| 0.5 * f64::from(i)).collect();
    let y = t
        .iter()
        .map(|t| 1.0 + 2.0 * t + 0.05 * (3.1 * t).cos())
        .collect();
    let m = Line { t, y };
    let params = [Parameter::new("a", 0.0), Parameter::new("b", 0.0)];
    let best = fit(&m, &params, &weighted()).unwrap();
    let options = IntervalOptions {
        sigmas: 2.0,
        chi2_tolerance: 1e-8,
        ..IntervalOptions::default()
    };
    let (found, _) = intervals(&m, &params, &best, &weighted(), &options).unwrap();
    for (k, iv) in found.iter().enumerate() {
        let iv = iv.as_ref().unwrap();
        let (v, s) = (best.parameters[k].value, best.parameters[k].stderr.unwrap());
        assert!(
            (iv.lower.value() - (v - 2.0 * s)).abs() < 1e-6 * s,
            "{iv:?}"
        );
        assert!(
            (iv.upper.value() - (v + 2.0 * s)).abs() < 1e-6 * s,
            "{iv:?}"
        );
        // the quadratic prediction brackets at once: one trial and one refinement per side
        assert!(iv.fits <= 6, "{} fits", iv.fits);
    }
}

#[test]
fn a_bound_inside_the_interval_leaves_it_open() {
    let m = exponential();
    let params = [
        Parameter::new("theta", 0.0).bounded(Some(-0.3), None),
        Parameter::new("c", 0.0),
    ];
    let best = fit(&m, &params, &weighted()).unwrap();
    let options = IntervalOptions {
        sigmas: 3.0,
        ..IntervalOptions::default()
    };
    let (found, _) = intervals(&m, &params, &best, &weighted(), &options).unwrap();
    let theta = found[0].as_ref().unwrap();
    assert_eq!(theta.lower, Limit::Bound(-0.3));
    assert!(theta.upper.is_found());
    assert!(theta.contains(-0.3) && !theta.contains(-0.31));
}

/// χ² = ¼(θ² − 1)² + 0.1 θ + 1 + (b − 2)²: a local minimum near θ = 1 (χ² ≈ 1.1) and the
/// global one near θ = −1 (χ² ≈ 0.9), with a barrier of 1.25 between them.
struct TwoMinima;

impl Model for TwoMinima {
    fn residual_count(&self) -> usize {
        3
    }
    fn residuals(&self, x: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
        let r2 = 0.1 * x[0] + 1.0;
        if r2 < 0.0 {
            return Err(ModelError::new("θ below −10"));
        }
        out[0] = 0.5 * (x[0] * x[0] - 1.0);
        out[1] = r2.sqrt();
        out[2] = x[1] - 2.0;
        Ok(())
    }
}

#[test]
fn the_profile_search_finds_a_lower_minimum_and_the_fit_moves_there() {
    let params = [Parameter::new("theta", 1.2), Parameter::new("b", 0.0)];
    let local = fit(&TwoMinima, &params, &weighted()).unwrap();
    assert!((local.parameters[0].value - 1.0).abs() < 0.1, "{local:?}");
    let (_, better) = intervals(
        &TwoMinima,
        &params,
        &local,
        &weighted(),
        &IntervalOptions::default(),
    )
    .unwrap();
    let better = better.expect("the lower minimum is within Δχ² = 1 of the local one");
    assert!(better.chi2 < local.chi2 - 0.1);
    let global = profile_fit(
        &TwoMinima,
        &params,
        &weighted(),
        &IntervalOptions::default(),
        2,
    )
    .unwrap();
    assert_eq!(global.stats.restarts, 1);
    assert!((global.parameters[0].value + 1.0).abs() < 0.1, "{global:?}");
    assert!(global.chi2 < local.chi2 - 0.1);
    // the interval of θ around the global minimum reaches over the barrier to the local one
    let theta = global.parameters[0].interval.as_ref().unwrap();
    assert!(theta.contains(-1.0) && theta.contains(1.0), "{theta:?}");
}

#[test]
fn a_width_that_is_not_positive_is_refused() {
    let m = exponential();
    let params = [Parameter::new("theta", 0.0), Parameter::new("c", 0.0)];
    let best = fit(&m, &params, &weighted()).unwrap();
    let options = IntervalOptions {
        sigmas: 0.0,
        ..IntervalOptions::default()
    };
    let err = intervals(&m, &params, &best, &weighted(), &options).unwrap_err();
    assert!(err.to_string().contains("positive"), "{err}");
}
