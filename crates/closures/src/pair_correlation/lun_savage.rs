//! Lun–Savage contact value, Acta Mech. 63, 15 (1986), eq. (2.6).

use super::ContactValue;

/// χ = (1 - φ/φ_max)^(-2.5 φ_max), φ_max = 0.64. Simple and singular at φ_max, but poor at
/// moderate φ (it is 11 % above Carnahan–Starling at φ = 0.3).
#[derive(Clone, Copy, Debug)]
pub struct LunSavage;

const PHI_MAX: f64 = 0.64;

impl ContactValue for LunSavage {
    fn name(&self) -> &'static str {
        "lun-savage"
    }

    fn citation(&self) -> &'static str {
        "Lun & Savage, Acta Mech. 63, 15 (1986)"
    }

    fn pole(&self) -> f64 {
        PHI_MAX
    }

    #[inline]
    fn chi(&self, phi: f64) -> f64 {
        (1.0 - phi / PHI_MAX).powf(-2.5 * PHI_MAX)
    }

    /// χ' = 2.5 (1 - φ/φ_max)^(-2.5 φ_max - 1).
    #[inline]
    fn dchi(&self, phi: f64) -> f64 {
        2.5 * (1.0 - phi / PHI_MAX).powf(-2.5 * PHI_MAX - 1.0)
    }

    /// χ and χ' = 2.5 χ/(1 - φ/φ_max) with one power.
    #[inline]
    fn contact(&self, phi: f64) -> (f64, f64) {
        let b = 1.0 - phi / PHI_MAX;
        let chi = b.powf(-2.5 * PHI_MAX);
        (chi, 2.5 * chi / b)
    }
}

inventory::submit! {
    super::Registration(super::PairCorrelation::LUN_SAVAGE)
}
