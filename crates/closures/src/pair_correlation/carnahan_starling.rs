//! Carnahan–Starling contact value, J. Chem. Phys. 51, 635 (1969), eq. (10) via p = 1 + 4φχ.

use super::ContactValue;

/// χ(φ) = (1 - φ/2)/(1 - φ)³ (Carnahan & Starling 1969); pole at φ = 1 (unphysical, beyond
/// random close packing φ ≈ 0.64).
#[derive(Clone, Copy, Debug)]
pub struct CarnahanStarling;

impl ContactValue for CarnahanStarling {
    fn name(&self) -> &'static str {
        "carnahan-starling"
    }

    fn citation(&self) -> &'static str {
        "Carnahan & Starling, J. Chem. Phys. 51, 635 (1969)"
    }

    fn pole(&self) -> f64 {
        1.0
    }

    /// Random close packing: the pole at φ = 1 lies beyond any packing of spheres.
    fn max_solid_fraction(&self) -> f64 {
        super::RANDOM_CLOSE_PACKING
    }

    /// χ = (1 - φ/2)/(1 - φ)³.
    #[inline]
    fn chi(&self, phi: f64) -> f64 {
        let a = 1.0 - phi;
        (1.0 - 0.5 * phi) / (a * a * a)
    }

    /// χ' = (5/2 - φ)/(1 - φ)⁴.
    #[inline]
    fn dchi(&self, phi: f64) -> f64 {
        let a = 1.0 - phi;
        let a2 = a * a;
        (2.5 - phi) / (a2 * a2)
    }
}

inventory::submit! {
    super::Registration(super::PairCorrelation::CARNAHAN_STARLING)
}
