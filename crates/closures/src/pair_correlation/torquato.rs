//! Torquato contact value, Phys. Rev. E 51, 3170 (1995), eq. (61).

use super::{CarnahanStarling, ContactValue};

/// Carnahan–Starling up to the freezing point φ_f = 0.49; above it
/// χ = χ_CS(φ_f) (φ_c - φ_f)/(φ_c - φ), φ_c = 0.64 (random close packing).
#[derive(Clone, Copy, Debug)]
pub struct Torquato;

const PHI_FREEZE: f64 = 0.49;
const PHI_CLOSE: f64 = 0.64;

impl ContactValue for Torquato {
    fn name(&self) -> &'static str {
        "torquato"
    }

    fn citation(&self) -> &'static str {
        "Torquato, Phys. Rev. E 51, 3170 (1995)"
    }

    fn pole(&self) -> f64 {
        PHI_CLOSE
    }

    #[inline]
    fn chi(&self, phi: f64) -> f64 {
        if phi <= PHI_FREEZE {
            CarnahanStarling.chi(phi)
        } else {
            CarnahanStarling.chi(PHI_FREEZE) * (PHI_CLOSE - PHI_FREEZE) / (PHI_CLOSE - phi)
        }
    }

    /// χ' = χ_CS(φ_f)(φ_c - φ_f)/(φ_c - φ)² above φ_f (χ' jumps at φ_f; χ is continuous).
    #[inline]
    fn dchi(&self, phi: f64) -> f64 {
        if phi <= PHI_FREEZE {
            CarnahanStarling.dchi(phi)
        } else {
            let a = PHI_CLOSE - phi;
            CarnahanStarling.chi(PHI_FREEZE) * (PHI_CLOSE - PHI_FREEZE) / (a * a)
        }
    }
}

inventory::submit! {
    super::Registration(super::PairCorrelation::TORQUATO)
}
