//! The exact steady profile of a dilute granular gas (docs/physics/model.md §4.4), and the series of modified
//! Bessel functions it is written with.
//!
//! With dilute coefficients f = 1, κ = k √T, n μ = m T^{3/2}, P_c = Z n² T^{3/2} and the column
//! mass s (grains per unit base area above the height z, s = p) as the independent variable,
//! the steady equations are linear in (√T, q):
//!
//! ```text
//! 2 (k - m) s d√T/ds = q - m √T,      dq/ds = Z s √T,
//! ```
//!
//! whose solution with q → 0 at the free surface (s → 0) is
//! √T(s) = C s^ν I_ν(b s), q(s) = 2 (k - m) C b^{-ν} x^{ν+1} I_{ν+1}(x), x = b s, with
//! ν = -m/(4(k - m)) and b = (Z/(2(k - m)))^{1/2}. All quantities dimensionless (m = d = g = 1).

use crate::ProfileError;
use granhydro_closures::{Closure, DiluteLimit};
use granhydro_ode::brent;
use granhydro_ode::nalgebra::SVector;

/// The power series S_a(x) = Σ_j (x²/4)^j / (j! (a)_j), (a)_j the Pochhammer symbol.
///
/// With a = ν + 1 it is the scaled modified Bessel function Γ(ν+1) (x/2)^{-ν} I_ν(x)
/// (Abramowitz & Stegun 9.6.10), finite and positive for ν > -1; with a = ν it is
/// Γ(ν) (x/2)^{1-ν} I_{ν-1}(x). Summed until the terms fall below 1e-17 of the sum.
pub(crate) fn bessel_series(a: f64, x: f64) -> f64 {
    let y = 0.25 * x * x;
    let mut term = 1.0;
    let mut sum = 1.0;
    for j in 1..2000 {
        let j = j as f64;
        term *= y / (j * (a + j - 1.0));
        sum += term;
        if term.abs() <= 1e-17 * sum.abs() && j > -a {
            break;
        }
    }
    sum
}

/// Checks that a dilute limit admits a free surface and returns (ν, b).
pub(crate) fn exponents(
    limit: &DiluteLimit,
    closure: &'static str,
    restitution: Option<f64>,
) -> Result<(f64, f64), ProfileError> {
    let (k, m, z) = (limit.k, limit.m, limit.z);
    let finite = k.is_finite() && m.is_finite() && z.is_finite();
    if !(finite && k > 0.0 && z > 0.0 && m < 0.8 * k) {
        return Err(ProfileError::NoFreeSurface {
            closure,
            restitution,
            conductivity: k,
            loss: z,
            ratio: m / k,
            nu: limit.nu(),
        });
    }
    Ok((limit.nu(), limit.b()))
}

/// The exact dilute profile for area density n_A* and heat input q0* (docs/physics/model.md §4.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiluteSolution {
    /// The dilute coefficients.
    pub limit: DiluteLimit,
    /// n_A*.
    pub area_density: f64,
    /// q0*.
    pub heat_input: f64,
    nu: f64,
    b: f64,
    /// ln a, with √T ≈ a s^{2ν} at the top.
    ln_amplitude: f64,
}

impl DiluteSolution {
    /// The solution for a dilute limit, n_A* > 0 and q0* > 0.
    pub fn new(
        limit: DiluteLimit,
        area_density: f64,
        heat_input: f64,
    ) -> Result<Self, ProfileError> {
        crate::solve::check_positive("area density n_A*", area_density)?;
        crate::solve::check_positive("heat input q0*", heat_input)?;
        let (nu, b) = exponents(&limit, "dilute", None)?;
        let shape = Shape { limit, nu, b };
        let ln_amplitude = shape.amplitude_for_heat_input(area_density, heat_input);
        Ok(DiluteSolution {
            limit,
            area_density,
            heat_input,
            nu,
            b,
            ln_amplitude,
        })
    }

    /// ν = -m/(4(k - m)).
    pub fn nu(&self) -> f64 {
        self.nu
    }

    /// b = (Z/(2(k - m)))^{1/2}.
    pub fn b(&self) -> f64 {
        self.b
    }

    fn shape(&self) -> Shape {
        Shape {
            limit: self.limit,
            nu: self.nu,
            b: self.b,
        }
    }

    /// T*(s) = [C s^ν I_ν(b s)]² at column mass s (0 < s ≤ n_A*).
    pub fn temperature(&self, s: f64) -> f64 {
        self.shape().ln_temperature(self.ln_amplitude, s.ln()).exp()
    }

    /// q*(s) = 2(k - m) C b^{-ν} x^{ν+1} I_{ν+1}(x), x = b s.
    pub fn heat_flux(&self, s: f64) -> f64 {
        self.shape().ln_heat_flux(self.ln_amplitude, s.ln()).exp()
    }

    /// T*(z* = 0) = q0² I_ν(x_A)² / (4 (k-m)² x_A² I_{ν+1}(x_A)²), x_A = b n_A (docs/physics/model.md §4.4).
    pub fn bottom_temperature(&self) -> f64 {
        self.temperature(self.area_density)
    }

    /// n*(s) = s/T*(s) (f = 1).
    pub fn density(&self, s: f64) -> f64 {
        s / self.temperature(s)
    }

    /// The column mass s_min above the temperature minimum: the first root of I_{ν-1}(b s)
    /// (docs/physics/model.md §4.4), independent of q0*; None when ν ≥ 0 (no minimum).
    pub fn minimum_column_mass(&self) -> Option<f64> {
        minimum_column_mass(self.nu, self.b)
    }
}

/// The dilute solution up to its amplitude a (√T ≈ a s^{2ν} at the top), in logarithms so that
/// neither a hot nor a cold top leaves the f64 range.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Shape {
    pub limit: DiluteLimit,
    pub nu: f64,
    pub b: f64,
}

impl Shape {
    /// ln T*(s) = 2 [ln a + 2ν σ + ln S_{ν+1}(b s)] at σ = ln s (√T = a s^{2ν} S_{ν+1}(b s)).
    pub fn ln_temperature(&self, ln_a: f64, sigma: f64) -> f64 {
        let s = sigma.exp();
        2.0 * (ln_a + 2.0 * self.nu * sigma + bessel_series(self.nu + 1.0, self.b * s).ln())
    }

    /// ln q*(s) = ln a + ln Z + (2ν + 2) σ + ln S_{ν+2}(b s) - ln(2(ν + 1)).
    pub fn ln_heat_flux(&self, ln_a: f64, sigma: f64) -> f64 {
        let s = sigma.exp();
        ln_a + self.limit.z.ln()
            + (2.0 * self.nu + 2.0) * sigma
            + bessel_series(self.nu + 2.0, self.b * s).ln()
            - (2.0 * (self.nu + 1.0)).ln()
    }

    /// ln a such that the solution carries q0 at s = n_A.
    pub fn amplitude_for_heat_input(&self, area_density: f64, heat_input: f64) -> f64 {
        heat_input.ln() - self.ln_heat_flux(0.0, area_density.ln())
    }
}

/// The top of a shot: the state at a small column mass from the dilute solution, for a closure.
///
/// n comes from the closure's own equation of state, n f(n) = s/T. For a dense closure the top
/// must be dilute for the dilute solution to hold: where the nominal top is denser than 1e-6,
/// the top is moved up (n ∝ s^{1-4ν} there) until it is, so a cold bed still starts in its
/// dilute limit; the mass above the mesh is then smaller than the nominal fraction.
pub(crate) struct DiluteTop<'c> {
    pub closure: &'c dyn Closure,
    pub shape: Shape,
    /// σ of the nominal top, ln(top_mass_fraction n_A).
    pub sigma_top: f64,
    /// Whether the closure has a packing pole (a dense theory).
    pub dense: bool,
    /// The sinks' dilute term, if any: c in P_s → c n T^{3/2} (docs/physics/sinks.md §3).
    pub sink: Option<SinkTop>,
}

/// The first-order effect at the top of a sink with dilute form P_s → c n T^{3/2} on the
/// dilute solution √T ≈ a s^{2ν} (docs/physics/sinks.md §3): with dq/ds = P/n and
/// 2(k − m) s d√T/ds = q − m √T, the sink adds
///
/// ```text
/// q_s = c a³ s^{6ν+1}/(6ν + 1),   √T_s = c a³ s^{6ν+1} / ((6ν + 1) (2(k − m)(6ν + 1) + m))
/// ```
///
/// (sinks.md eq. (S7)); the next terms are smaller by c a² s^{4ν+1} and by (b s)².
#[derive(Clone, Copy, Debug)]
pub(crate) struct SinkTop {
    /// c.
    pub c: f64,
    /// 6ν + 1 (> 0: the sink's heat flux through the top is finite).
    pub power: f64,
    /// 2(k − m)(6ν + 1) + m.
    pub denominator: f64,
}

impl SinkTop {
    /// The top term of sinks with dilute coefficient c > 0 on the dilute solution `shape`; an
    /// error where the sink's flux diverges at the free surface (ν ≤ -1/6), or for c < 0 (a
    /// source, which the top's logarithms do not describe).
    pub fn new(c: f64, shape: &Shape, closure: &'static str) -> Result<SinkTop, ProfileError> {
        if !(c.is_finite() && c > 0.0) {
            return Err(ProfileError::InvalidInput {
                name: "sinks' dilute coefficient c",
                value: c,
                expected: "finite and ≥ 0 (a sink takes energy: P_s → c n T^(3/2) at the top)",
            });
        }
        let power = 6.0 * shape.nu + 1.0;
        if power <= 0.0 {
            return Err(ProfileError::SinkAtTop {
                closure,
                nu: shape.nu,
            });
        }
        // 2(k − m)(6ν + 1) + m = 2(k − 2m) ≥ 0.2 k > 0 where 6ν + 1 > 0 (m < 0.4 k), so its
        // logarithm in `add` is finite
        let (k, m) = (shape.limit.k, shape.limit.m);
        Ok(SinkTop {
            c,
            power,
            denominator: 2.0 * (k - m) * power + m,
        })
    }

    /// (ln T, ln q) at σ for amplitude ln a, from the sink-free (ln T0, ln q0).
    fn add(&self, ln_a: f64, sigma: f64, ln_t0: f64, ln_q0: f64) -> (f64, f64) {
        // ln(c a³ s^{6ν+1}/(6ν+1))
        let ln_qs = self.c.ln() + 3.0 * ln_a + self.power * sigma - self.power.ln();
        let ln_q = ln_q0.max(ln_qs) + (-(ln_q0 - ln_qs).abs()).exp().ln_1p();
        // √T = √T0 (1 + √T_s/√T0)
        let ratio = (ln_qs - self.denominator.ln() - 0.5 * ln_t0).exp();
        (ln_t0 + 2.0 * ratio.ln_1p(), ln_q)
    }
}

/// A top state that is not a positive finite density (the value reached).
#[derive(Clone, Copy, Debug)]
pub(crate) struct TopOutOfRange {
    pub density: f64,
}

impl DiluteTop<'_> {
    /// Density below which a dense closure's top counts as dilute.
    const DILUTE_DENSITY: f64 = 1e-6;

    /// (ln T*, ln q*) of the dilute solution at σ for amplitude ln a, with the sinks' top term.
    fn ln_top(&self, ln_a: f64, sigma: f64) -> (f64, f64) {
        let ln_t = self.shape.ln_temperature(ln_a, sigma);
        let ln_q = self.shape.ln_heat_flux(ln_a, sigma);
        match &self.sink {
            None => (ln_t, ln_q),
            Some(sink) => sink.add(ln_a, sigma, ln_t, ln_q),
        }
    }

    /// (σ, [ln n*, ln q*]) at the top for amplitude ln a.
    pub fn state(&self, ln_a: f64) -> Result<(f64, SVector<f64, 2>), TopOutOfRange> {
        let n_dilute = Self::DILUTE_DENSITY;
        let mut sigma = self.sigma_top;
        let mut n = f64::NAN;
        for _ in 0..6 {
            let (ln_t, ln_q) = self.ln_top(ln_a, sigma);
            let target = (sigma - ln_t).exp(); // n f(n)
            n = target;
            if !(n.is_finite() && n > 0.0) {
                return Err(TopOutOfRange { density: n });
            }
            if n <= 10.0 * n_dilute || !self.dense {
                // n f(n) = target: the fixed point converges fast where f ≈ 1 + O(n).
                for _ in 0..8 {
                    n = target / self.closure.equation_of_state(n).0;
                }
                if !(n.is_finite() && n > 0.0) {
                    return Err(TopOutOfRange { density: n });
                }
            }
            if !self.dense || n <= n_dilute {
                return Ok((sigma, SVector::<f64, 2>::new(n.ln(), ln_q)));
            }
            sigma += (n_dilute / n).ln() / (1.0 - 4.0 * self.shape.nu) - 1.0;
            if sigma < -600.0 {
                break;
            }
        }
        Err(TopOutOfRange { density: n })
    }
}

/// The first positive root of S_ν(b s) (∝ I_{ν-1}), or None for ν ≥ 0.
pub(crate) fn minimum_column_mass(nu: f64, b: f64) -> Option<f64> {
    if nu >= 0.0 {
        return None;
    }
    let g = |x: f64| bessel_series(nu, x);
    let mut lo = 0.0;
    let mut hi = 2.0 * (-nu).sqrt();
    let mut g_hi = g(hi);
    let mut tries = 0;
    while g_hi > 0.0 {
        lo = hi;
        hi *= 1.5;
        g_hi = g(hi);
        tries += 1;
        if tries > 100 {
            return None;
        }
    }
    brent(g, lo, hi, g(lo), g_hi, 1e-15, 200).map(|r| r.x / b)
}
