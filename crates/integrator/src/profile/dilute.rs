//! The exact steady profile of a dilute granular gas (model.md §4.4), and the series of modified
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

use super::ProfileError;
use crate::roots::brent;
use granhydro_closures::DiluteLimit;

/// The power series S_a(x) = Σ_j (x²/4)^j / (j! (a)_j), (a)_j the Pochhammer symbol.
///
/// With a = ν + 1 it is the scaled modified Bessel function Γ(ν+1) (x/2)^{-ν} I_ν(x)
/// (Abramowitz & Stegun 9.6.10), finite and positive for ν > -1; with a = ν it is
/// Γ(ν) (x/2)^{1-ν} I_{ν-1}(x). Summed until the terms fall below 1e-17 of the sum.
pub fn bessel_series(a: f64, x: f64) -> f64 {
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
    restitution: f64,
) -> Result<(f64, f64), ProfileError> {
    let (k, m, z) = (limit.k, limit.m, limit.z);
    let finite = k.is_finite() && m.is_finite() && z.is_finite();
    if !(finite && k > 0.0 && z > 0.0 && m < 0.8 * k) {
        return Err(ProfileError::NoFreeSurface {
            closure,
            restitution,
            ratio: m / k,
            nu: limit.nu(),
        });
    }
    Ok((limit.nu(), limit.b()))
}

/// The exact dilute profile for area density n_A* and heat input q0* (model.md §4.4).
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
        super::check_positive("area density n_A*", area_density)?;
        super::check_positive("heat input q0*", heat_input)?;
        let (nu, b) = exponents(&limit, "dilute", f64::NAN)?;
        let ln_amplitude = amplitude_for_heat_input(&limit, nu, b, area_density, heat_input);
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

    /// T*(s) = [C s^ν I_ν(b s)]² at column mass s (0 < s ≤ n_A*).
    pub fn temperature(&self, s: f64) -> f64 {
        let sqrt_t = (self.ln_amplitude + 2.0 * self.nu * s.ln()).exp()
            * bessel_series(self.nu + 1.0, self.b * s);
        sqrt_t * sqrt_t
    }

    /// q*(s) = 2(k - m) C b^{-ν} x^{ν+1} I_{ν+1}(x), x = b s.
    pub fn heat_flux(&self, s: f64) -> f64 {
        heat_flux_scaled(&self.limit, self.nu, self.b, s) * self.ln_amplitude.exp()
    }

    /// T*(z* = 0) = q0² I_ν(x_A)² / (4 (k-m)² x_A² I_{ν+1}(x_A)²), x_A = b n_A (model.md §4.4).
    pub fn bottom_temperature(&self) -> f64 {
        self.temperature(self.area_density)
    }

    /// n*(s) = s/T*(s) (f = 1).
    pub fn density(&self, s: f64) -> f64 {
        s / self.temperature(s)
    }

    /// The column mass s_min above the temperature minimum: the first root of I_{ν-1}(b s)
    /// (model.md §4.4), independent of q0*; None when ν ≥ 0 (no minimum).
    pub fn minimum_column_mass(&self) -> Option<f64> {
        minimum_column_mass(self.nu, self.b)
    }
}

/// q(s)/a for amplitude a = 1: Z s^{2ν+2} S_{ν+2}(b s) / (2(ν+1)).
fn heat_flux_scaled(limit: &DiluteLimit, nu: f64, b: f64, s: f64) -> f64 {
    limit.z * s.powf(2.0 * nu + 2.0) * bessel_series(nu + 2.0, b * s) / (2.0 * (nu + 1.0))
}

/// ln a such that the dilute solution carries q0 at s = n_A.
pub(crate) fn amplitude_for_heat_input(
    limit: &DiluteLimit,
    nu: f64,
    b: f64,
    area_density: f64,
    heat_input: f64,
) -> f64 {
    heat_input.ln() - heat_flux_scaled(limit, nu, b, area_density).ln()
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
