//! The mean free path and the ballistic/diffusive crossover time (Huan et al. 2004
//! Appendix B, eq. (B1); docs/physics/model.md §3.5).
//!
//! λ* = λ/d = A (n0* - n*) / (n* (B - n*)), n0* = (6/π) φ0, with A and B fixed by the dilute
//! limit λ* → 1/(π √2 n*) and the heuristic dense limit λ* → (1 - n*/n0*)/3:
//! A = n0*/(π √2 n0* - 3), B = n0* + 3A (A = 0.5479785165, B = 2.7898511398 at φ0 = 0.60).
//!
//! Crossover time t_cr = (32/(3π))^{1/2} λ/v_rms with v_rms = (3 T* g d)^{1/2}.
//!
//! A known inconsistency of the source: appendix B quotes t_cr = 6.3 ms at n* = 0.41,
//! T* = 0.5 (d = 1.84 mm), but its own formulas give λ* = 0.413 and t_cr = 8.5 ms there. The
//! formulas are implemented as written; λ* ≈ 0.10 at n* = 0.85 (0.0983) does check out.

use crate::{InvalidInput, STANDARD_GRAVITY, positive};
use std::f64::consts::PI;

/// The densest packing of equal spheres, π/(3√2) ≈ 0.7405 (Kepler's conjecture, proved by
/// Hales 2005): the largest contact packing fraction φ0 [`mean_free_path`] accepts.
pub const CLOSE_PACKING: f64 = PI / (3.0 * std::f64::consts::SQRT_2);

/// A and B of eq. (B1) for contact packing fraction φ0.
pub fn coefficients(packing_fraction: f64) -> (f64, f64) {
    let n0 = 6.0 / PI * packing_fraction;
    let a = n0 / (PI * 2f64.sqrt() * n0 - 3.0);
    (a, n0 + 3.0 * a)
}

/// λ* = λ/d at reduced density n* (0 < n* < n0*), contact packing fraction φ0.
pub fn mean_free_path(density: f64, packing_fraction: f64) -> Result<f64, InvalidInput> {
    let n = positive("density n*", density)?;
    let n0 = 6.0 / PI * packing_fraction;
    if !(PI * 2f64.sqrt() * n0 > 3.0 && packing_fraction <= CLOSE_PACKING) {
        return Err(InvalidInput {
            name: "packing fraction φ0",
            value: packing_fraction,
            expected: "above 3/(6√2) ≈ 0.354 so that A > 0, and at most the close packing of \
                       spheres π/(3√2) ≈ 0.7405"
                .into(),
        });
    }
    if n >= n0 {
        return Err(InvalidInput {
            name: "density n*",
            value: n,
            expected: format!(
                "below the contact density n0* = (6/π) φ0 = {n0:.4} (φ0 = \
                 {packing_fraction})"
            )
            .into(),
        });
    }
    let (a, b) = coefficients(packing_fraction);
    Ok(a * (n0 - n) / (n * (b - n)))
}

/// t_cr in ms for λ* at temperature T* and grain diameter d in mm.
pub fn crossover_time_ms(
    lambda_star: f64,
    temperature: f64,
    grain_diameter_mm: f64,
) -> Result<f64, InvalidInput> {
    let t = positive("temperature T*", temperature)?;
    let d = positive("grain diameter d [mm]", grain_diameter_mm)? * 1e-3;
    let v_rms = (3.0 * t * STANDARD_GRAVITY * d).sqrt();
    Ok((32.0 / (3.0 * PI)).sqrt() * lambda_star * d / v_rms * 1e3)
}

/// The local Knudsen number Kn = λ*/H_p: the mean free path of eq. (B1) (Huan et al. 2004,
/// Appendix B) over the pressure scale height H_p = p/|dp/dz| = p*/n* (in d; dp/dz = -n, Huan
/// et al. 2004 eq. (5)), at reduced density n* and pressure p* (the column mass above the point,
/// grains per d²), contact packing fraction φ0 (docs/physics/model.md §6). Dimensionless.
///
/// H_p is used rather than the density scale height n/|dn/dz| because it is defined at every
/// height, the density peak included.
pub fn knudsen_number(
    density: f64,
    pressure: f64,
    packing_fraction: f64,
) -> Result<f64, InvalidInput> {
    let p = positive("pressure p*", pressure)?;
    Ok(mean_free_path(density, packing_fraction)? * density / p)
}
