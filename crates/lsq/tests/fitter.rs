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
    let model = Decay {
        fail_above_k: Some(0.5),
        ..Decay::new()
    };
    let err = fit(&model, &start(), &FitOptions::default()).unwrap_err();
    let FitError::Model { at, source } = &err else {
        panic!("{err}")
    };
    assert!(
        source.message().contains("out of the model's range") && at.contains("k = "),
        "{err}"
    );
    // the model's error is the fit error's source
    let cause = std::error::Error::source(&err).expect("a source");
    assert!(cause.to_string().contains("out of the model's range"));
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
