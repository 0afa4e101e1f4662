//! Ma–Ahmadi contact value, J. Chem. Phys. 84, 3449 (1986), eq. (8).
//!
//! Erratum of other sources: the MFiX code prints the φ² coefficient as 4.5094; 4.5904 is the one
//! that reproduces the hard-sphere virial coefficients and is used here.

use super::ContactValue;

/// χ = [1 + 2.5φ + 4.5904φ² + 4.515439φ³] / [1 - (φ/φ_m)³]^0.678021, φ_m = 0.64356.
#[derive(Clone, Copy, Debug)]
pub struct MaAhmadi;

const PHI_MAX: f64 = 0.64356;
const EXPONENT: f64 = 0.678021;

#[inline]
fn numerator(phi: f64) -> (f64, f64) {
    let n = 1.0 + phi * (2.5 + phi * (4.5904 + phi * 4.515439));
    let dn = 2.5 + phi * (2.0 * 4.5904 + phi * 3.0 * 4.515439);
    (n, dn)
}

impl ContactValue for MaAhmadi {
    fn name(&self) -> &'static str {
        "ma-ahmadi"
    }

    fn citation(&self) -> &'static str {
        "Ma & Ahmadi, J. Chem. Phys. 84, 3449 (1986)"
    }

    fn pole(&self) -> f64 {
        PHI_MAX
    }

    #[inline]
    fn chi(&self, phi: f64) -> f64 {
        let x = phi / PHI_MAX;
        numerator(phi).0 / (1.0 - x * x * x).powf(EXPONENT)
    }

    /// χ' = [N' + N · 3a φ²/(φ_m³ (1 - (φ/φ_m)³))] / (1 - (φ/φ_m)³)^a, by the quotient rule.
    #[inline]
    fn dchi(&self, phi: f64) -> f64 {
        let x = phi / PHI_MAX;
        let w = 1.0 - x * x * x;
        let (n, dn) = numerator(phi);
        let dlnw = -3.0 * x * x / PHI_MAX / w; // d ln w / dφ
        (dn - n * EXPONENT * dlnw) / w.powf(EXPONENT)
    }

    /// χ and χ' with one power w^a.
    #[inline]
    fn contact(&self, phi: f64) -> (f64, f64) {
        let x = phi / PHI_MAX;
        let w = 1.0 - x * x * x;
        let (n, dn) = numerator(phi);
        let wa = w.powf(EXPONENT);
        let dlnw = -3.0 * x * x / PHI_MAX / w;
        (n / wa, (dn - n * EXPONENT * dlnw) / wa)
    }
}

inventory::submit! {
    super::Registration(super::PairCorrelation::MA_AHMADI)
}
