//! Shape fits with the generic fitter: stretched-exponential velocity distributions (paper
//! eq. (4)) and the horizontal density profile of a cylinder (Huan et al. 2004 Appendix A, eq. (A2)).

use granhydro_lsq::{FitError, FitOptions, FitResult, Model, ModelError, Parameter, fit};

/// Γ(x) for x > 0 (the Lanczos approximation of `granhydro_lsq::special`).
pub use granhydro_lsq::special::gamma as gamma_fn;

/// RMS of the distribution p ∝ exp(-|v/σ|^α): σ (Γ(3/α)/Γ(1/α))^{1/2}.
pub fn stretched_rms(sigma: f64, alpha: f64) -> f64 {
    sigma * (gamma_fn(3.0 / alpha) / gamma_fn(1.0 / alpha)).sqrt()
}

/// Samples (x, y, optional σ_y) of a 1D curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Abscissae.
    pub x: Vec<f64>,
    /// Values.
    pub y: Vec<f64>,
    /// One-sigma errors (None: unweighted).
    pub err: Option<Vec<f64>>,
}

struct Shape<'a, F: Fn(&[f64], f64) -> f64> {
    curve: &'a Curve,
    f: F,
}

impl<F: Fn(&[f64], f64) -> f64> Model for Shape<'_, F> {
    fn residual_count(&self) -> usize {
        self.curve.x.len()
    }
    fn residuals(&self, p: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
        for i in 0..self.curve.x.len() {
            let s = self.curve.err.as_ref().map_or(1.0, |e| e[i]);
            out[i] = ((self.f)(p, self.curve.x[i]) - self.curve.y[i]) / s;
        }
        Ok(())
    }
}

fn options(curve: &Curve) -> FitOptions {
    FitOptions {
        absolute_sigma: curve.err.is_some(),
        ftol: 1e-14,
        xtol: 1e-12,
        ..FitOptions::default()
    }
}

fn moments(curve: &Curve) -> (f64, f64, f64) {
    let w: f64 = curve.y.iter().map(|y| y.max(0.0)).sum();
    let mean = curve
        .x
        .iter()
        .zip(&curve.y)
        .map(|(x, y)| x * y.max(0.0))
        .sum::<f64>()
        / w;
    let var = curve
        .x
        .iter()
        .zip(&curve.y)
        .map(|(x, y)| (x - mean).powi(2) * y.max(0.0))
        .sum::<f64>()
        / w;
    let peak = curve.y.iter().cloned().fold(f64::MIN, f64::max);
    (peak, mean, var.sqrt())
}

/// Fits p(v) = a exp(-|(v - c)/σ_α|^α) (Huan et al. 2004 eq. (4), with amplitude a and centre c):
/// parameters `amplitude`, `center`, `sigma`, `alpha` (σ_α > 0, 0.2 < α < 6). The start is
/// Gaussian (α = 2) with the curve's mean and RMS width.
pub fn fit_stretched_exponential(curve: &Curve) -> Result<FitResult, FitError> {
    let (peak, mean, rms) = moments(curve);
    if !(peak > 0.0 && rms > 0.0) {
        return Err(FitError::Invalid(
            "the distribution has no positive peak".into(),
        ));
    }
    let params = vec![
        Parameter::new("amplitude", peak).bounded(Some(0.0), None),
        Parameter::new("center", mean),
        Parameter::new("sigma", rms * 2f64.sqrt()).bounded(Some(0.0), None),
        Parameter::new("alpha", 2.0).bounded(Some(0.2), Some(6.0)),
    ];
    let model = Shape {
        curve,
        f: |p: &[f64], v: f64| p[0] * (-((v - p[1]) / p[2]).abs().powf(p[3])).exp(),
    };
    fit(&model, &params, &options(curve))
}

/// 16-point Gauss–Legendre nodes and weights on [-1, 1].
const GL16: [(f64, f64); 8] = [
    (0.095_012_509_837_637_44, 0.189_450_610_455_068_5),
    (0.281_603_550_779_258_9, 0.182_603_415_044_923_6),
    (0.458_016_777_657_227_4, 0.169_156_519_395_002_5),
    (0.617_876_244_402_643_7, 0.149_595_988_816_576_7),
    (0.755_404_408_355_003, 0.124_628_971_255_533_9),
    (0.865_631_202_387_831_7, 0.095_158_511_682_492_78),
    (0.944_575_023_073_232_6, 0.062_253_523_938_647_89),
    (0.989_400_934_991_649_9, 0.027_152_459_411_754_09),
];

/// The cylinder profile f [1 - (2(x - x0)/D)²]^{1/2} (0 outside), convolved with the projected
/// profile of a uniform sphere of diameter δ, ∝ 1 - (2s/δ)² (δ = 0: point sources), by
/// 4 × 16-point Gauss–Legendre over s.
pub fn cylinder_profile(x: f64, f: f64, d: f64, x0: f64, delta: f64) -> f64 {
    let p0 = |x: f64| {
        let u = 2.0 * (x - x0) / d;
        if u.abs() < 1.0 {
            f * (1.0 - u * u).sqrt()
        } else {
            0.0
        }
    };
    if delta <= 0.0 {
        return p0(x);
    }
    let half = delta / 2.0;
    let (mut num, mut den) = (0.0, 0.0);
    for piece in 0..4 {
        let (a, b) = (
            -half + piece as f64 * half / 2.0,
            -half + (piece + 1) as f64 * half / 2.0,
        );
        let (mid, h) = (0.5 * (a + b), 0.5 * (b - a));
        for &(t, w) in &GL16 {
            for s in [mid - h * t, mid + h * t] {
                let k = 1.0 - (s / half).powi(2);
                num += w * h * k * p0(x - s);
                den += w * h * k;
            }
        }
    }
    num / den
}

/// Fits the horizontal profile p(x) to the cylinder model: parameters `amplitude` f,
/// `diameter` D, `center` x0, with the signal sphere diameter δ held fixed (0 for point
/// sources; Huan et al. 2004 Appendix A, eq. (A2)).
pub fn fit_cylinder(curve: &Curve, sphere_diameter: f64) -> Result<FitResult, FitError> {
    let (peak, mean, rms) = moments(curve);
    if !(peak > 0.0 && rms > 0.0) {
        return Err(FitError::Invalid("the profile has no positive peak".into()));
    }
    if !(sphere_diameter.is_finite() && sphere_diameter >= 0.0) {
        return Err(FitError::Invalid(format!(
            "sphere diameter δ must be finite and ≥ 0, got {sphere_diameter}"
        )));
    }
    // For a uniform half-disc profile the RMS width is D/4.
    let params = vec![
        Parameter::new("amplitude", peak).bounded(Some(0.0), None),
        Parameter::new("diameter", 4.0 * rms).bounded(Some(0.0), None),
        Parameter::new("center", mean),
    ];
    let model = Shape {
        curve,
        f: |p: &[f64], x: f64| cylinder_profile(x, p[0], p[1], p[2], sphere_diameter),
    };
    fit(&model, &params, &options(curve))
}
