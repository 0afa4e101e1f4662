//! The fitter's contract beyond NIST: bounds, fixed parameters, finite differences, failures.

use granhydro_lsq::nalgebra::DMatrix;
use granhydro_lsq::{Difference, FitError, FitOptions, Model, ModelError, Parameter, fit};

/// y = a exp(-k x) + c on 30 points, exact data from (a, k, c) = (2, 0.7, 0.3) plus a fixed
/// pseudo-random perturbation.
struct Decay {
    x: Vec<f64>,
    y: Vec<f64>,
    analytic: bool,
    fail_above_k: Option<f64>,
}

impl Decay {
    fn new() -> Self {
        let x: Vec<f64> = (0..30).map(|i| i as f64 * 0.2).collect();
        let y = x
            .iter()
            .enumerate()
            .map(|(i, &x)| 2.0 * (-0.7 * x).exp() + 0.3 + 1e-3 * ((i * 7919 % 13) as f64 - 6.0))
            .collect();
        Decay {
            x,
            y,
            analytic: true,
            fail_above_k: None,
        }
    }
}

impl Model for Decay {
    fn residual_count(&self) -> usize {
        self.x.len()
    }
    fn residuals(&self, p: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
        if self.fail_above_k.is_some_and(|k| p[1] > k) {
            return Err(ModelError::new(format!(
                "k = {} is out of the model's range",
                p[1]
            )));
        }
        for (i, (&x, &y)) in self.x.iter().zip(&self.y).enumerate() {
            out[i] = p[0] * (-p[1] * x).exp() + p[2] - y;
        }
        Ok(())
    }
    fn jacobian(&self, p: &[f64], out: &mut DMatrix<f64>) -> Option<Result<(), ModelError>> {
        if !self.analytic {
            return None;
        }
        for (i, &x) in self.x.iter().enumerate() {
            let e = (-p[1] * x).exp();
            out[(i, 0)] = e;
            out[(i, 1)] = -p[0] * x * e;
            out[(i, 2)] = 1.0;
        }
        Some(Ok(()))
    }
    fn difference(&self) -> Difference {
        Difference::Central {
            rel: 1e-6,
            floor: 1e-6,
        }
    }
}

fn start() -> Vec<Parameter> {
    vec![
        Parameter::new("a", 1.0),
        Parameter::new("k", 0.3),
        Parameter::new("c", 0.0),
    ]
}

#[test]
fn finite_differences_agree_with_the_analytic_jacobian() {
    let exact = fit(&Decay::new(), &start(), &FitOptions::default()).unwrap();
    let fd_model = Decay {
        analytic: false,
        ..Decay::new()
    };
    let fd = fit(&fd_model, &start(), &FitOptions::default()).unwrap();
    assert!(exact.converged && fd.converged);
    for (a, b) in exact.parameters.iter().zip(&fd.parameters) {
        assert!(
            (a.value - b.value).abs() < 1e-8 * a.value.abs().max(1.0),
            "{a:?} {b:?}"
        );
        let (sa, sb) = (a.stderr.unwrap(), b.stderr.unwrap());
        assert!((sa - sb).abs() < 1e-5 * sa);
    }
    assert!((exact.value("k").unwrap() - 0.7).abs() < 0.01);
    assert_eq!(exact.dof, 27);
    // Correlation matrix: unit diagonal, symmetric, entries in [-1, 1].
    for i in 0..3 {
        assert!((exact.correlation[(i, i)] - 1.0).abs() < 1e-12);
        for j in 0..3 {
            assert!((exact.correlation[(i, j)] - exact.correlation[(j, i)]).abs() < 1e-12);
            assert!(exact.correlation[(i, j)].abs() <= 1.0 + 1e-12);
        }
    }
    assert!(fd.stats.residual_evals > exact.stats.residual_evals);
}

#[test]
fn fixed_parameters_stay_and_bounds_hold() {
    let mut p = start();
    p[2] = Parameter::new("c", 0.25).fixed();
    let r = fit(&Decay::new(), &p, &FitOptions::default()).unwrap();
    assert_eq!(r.value("c"), Some(0.25));
    assert_eq!(r.stderr("c"), None);
    assert_eq!(r.dof, 28);
    // An upper bound below the optimum k ≈ 0.7: the fit ends on the bound.
    let mut p = start();
    p[1] = Parameter::new("k", 0.3).bounded(Some(0.1), Some(0.5));
    let r = fit(&Decay::new(), &p, &FitOptions::default()).unwrap();
    let k = r.value("k").unwrap();
    assert!((0.1..=0.5).contains(&k) && (k - 0.5).abs() < 1e-6, "{k}");
}

#[test]
fn a_failed_model_evaluation_is_an_error_not_a_sentinel() {
    // where the fit stands (the start point), a failed evaluation ends it with the model's error
    let model = Decay {
        fail_above_k: Some(0.5),
        ..Decay::new()
    };
    let mut p = start();
    p[1] = Parameter::new("k", 0.6);
    let err = fit(&model, &p, &FitOptions::default()).unwrap_err();
    let FitError::Model { at, source } = &err else {
        panic!("{err}")
    };
    assert!(
        source.message().contains("out of the model's range") && at.contains("k = 0.6"),
        "{err}"
    );
    // the model's error is the fit error's source
    let cause = std::error::Error::source(&err).expect("a source");
    assert!(cause.to_string().contains("out of the model's range"));
}

#[test]
fn a_trial_step_where_the_model_fails_shrinks_the_trust_region() {
    // the data want k = 0.7, the model is undefined above k = 0.5: trial steps beyond fail,
    // each is rejected (no sentinel cost enters χ²), and the fit stays where it is defined
    let model = Decay {
        fail_above_k: Some(0.5),
        ..Decay::new()
    };
    let r = fit(&model, &start(), &FitOptions::default()).unwrap();
    let k = r.value("k").unwrap();
    println!(
        "k = {k}, failed trials {}, {:?}",
        r.stats.failed_trials, r.termination
    );
    assert!(r.stats.failed_trials > 0);
    assert!(k <= 0.5 && k > 0.3, "{k}");
    assert!(r.chi2.is_finite());
    // without the limit the same start reaches the data's k
    let free = fit(&Decay::new(), &start(), &FitOptions::default()).unwrap();
    assert!((free.value("k").unwrap() - 0.7).abs() < 0.01);
    assert_eq!(free.stats.failed_trials, 0);
}

#[test]
fn invalid_setups_are_rejected() {
    let mut p = start();
    p[0] = Parameter::new("a", 5.0).bounded(Some(0.0), Some(1.0));
    assert!(matches!(
        fit(&Decay::new(), &p, &FitOptions::default()),
        Err(FitError::Invalid(_))
    ));
    let p: Vec<Parameter> = start().into_iter().map(|q| q.fixed()).collect();
    assert!(matches!(
        fit(&Decay::new(), &p, &FitOptions::default()),
        Err(FitError::Invalid(_))
    ));
    let mut p = start();
    p[0].value = f64::NAN;
    let err = fit(&Decay::new(), &p, &FitOptions::default()).unwrap_err();
    assert!(err.to_string().contains("not finite"));
}

/// y = (a + b) x: only a + b is determined.
struct Degenerate;
impl Model for Degenerate {
    fn residual_count(&self) -> usize {
        10
    }
    fn residuals(&self, x: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
        for (i, o) in out.iter_mut().enumerate() {
            let t = i as f64;
            *o = (x[0] + x[1]) * t - 3.0 * t + 0.1 * (i % 3) as f64 - 0.1;
        }
        Ok(())
    }
}

#[test]
fn the_result_says_what_is_not_determined_at_a_bound_or_rejected() {
    // a + b only: both are undetermined, and have no standard error
    let p = [Parameter::new("a", 1.0), Parameter::new("b", 1.0)];
    let r = fit(&Degenerate, &p, &FitOptions::default()).unwrap();
    assert_eq!(r.undetermined, ["a", "b"]);
    assert!(r.parameters.iter().all(|p| p.stderr.is_none()));
    // a bound the data push against is reported
    let p = [
        Parameter::new("a", 0.5).bounded(Some(0.0), Some(1.0)),
        Parameter::new("b", 0.5).bounded(Some(0.0), Some(1.0)),
    ];
    let r = fit(&Degenerate, &p, &FitOptions::default()).unwrap();
    assert!(
        r.parameters.iter().all(|p| p.at_bound),
        "{:?}",
        r.parameters
    );
    // weighted residuals of size 0.1 with σ = 1 fit well (p near 1); with σ = 0.001 they reject
    // the model (p tiny); unweighted fits have no p-value
    let weighted = FitOptions {
        absolute_sigma: true,
        ..FitOptions::default()
    };
    let p = [Parameter::new("a", 1.0), Parameter::new("b", 1.0).fixed()];
    let r = fit(&Degenerate, &p, &weighted).unwrap();
    assert!(r.undetermined.is_empty() && r.p_value.unwrap() > 0.99);
    struct Tight;
    impl Model for Tight {
        fn residual_count(&self) -> usize {
            10
        }
        fn residuals(&self, x: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
            Degenerate.residuals(&[x[0], 1.0], out)?;
            out.iter_mut().for_each(|o| *o *= 1e3);
            Ok(())
        }
    }
    let r = fit(&Tight, &[Parameter::new("a", 1.0)], &weighted).unwrap();
    assert!(r.p_value.unwrap() < 1e-100, "{:?}", r.p_value);
    let r = fit(&Tight, &[Parameter::new("a", 1.0)], &FitOptions::default()).unwrap();
    assert_eq!(r.p_value, None);
}

#[test]
fn a_model_that_fails_at_every_step_ends_the_fit_with_its_error() {
    // defined only exactly at the start point: every trial step fails, however short
    struct Island;
    impl Model for Island {
        fn residual_count(&self) -> usize {
            3
        }
        fn residuals(&self, x: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
            if x[0] != 1.0 {
                return Err(ModelError::new("undefined off the island"));
            }
            out.copy_from_slice(&[1.0, 2.0, 3.0]);
            Ok(())
        }
        fn jacobian(&self, _x: &[f64], out: &mut DMatrix<f64>) -> Option<Result<(), ModelError>> {
            out.fill(1.0);
            Some(Ok(()))
        }
    }
    let err = fit(&Island, &[Parameter::new("a", 1.0)], &FitOptions::default()).unwrap_err();
    assert!(
        matches!(&err, FitError::Model { source, .. } if source.message().contains("island")),
        "{err}"
    );
}
