//! The viscosities of the momentum equation: the shear viscosity η and the bulk viscosity
//! η_b, which the time-dependent hydrodynamics needs in the longitudinal stress
//! −(4η/3 + η_b) ∂u/∂z of a one-dimensional flow (docs/physics/closures.md §8). The steady
//! profile needs neither, so no steady solve asks for them ([`crate::Closure::viscosities`]).
//!
//! Dimensionless with m = d = g = k_B = 1 as every coefficient of this crate: η and η_b in
//! units of m (g d)^{1/2} / d² = m g^{1/2} d^{-3/2}, the unit of η0 = (5/16) √(m k T/π) / d²
//! with T = T* m g d.
//!
//! ```text
//! η0    = (5/16) √(T*/π)                                   dilute elastic, first Sonine
//! GD99 (Garzó & Dufty, Phys. Rev. E 59, 5895 (1999), §VII: the shear viscosity η* and the
//! bulk viscosity γ* at first Sonine order; equation numbers not checked here):
//!   ν_η* = χ [1 − (1−ε)²/4] (1 − c/64),   ζ* = (5/12) χ (1−ε²)(1 + 3c/32)
//!   η_k* = [1 − (2/5)(1+ε)(1−3ε) φχ] / (ν_η* − ζ*/2)
//!   γ*   = (128/(5π)) φ² χ (1+ε)(1 − c/32)
//!   η    = η0 {η_k* [1 + (4/5) φχ (1+ε)] + (3/5) γ*},   η_b = η0 γ*
//! Lun, Savage, Jeffrey & Chepurniy (J. Fluid Mech. 140, 223 (1984): the shear viscosity μ and
//! the bulk viscosity λ of their stress, in η0 units), e = (1+ε)/2:
//!   η    = η0 {[1 + (8/5) e φχ][1 + (8/5) e (3e−2) φχ] / (e (2−e) χ) + (768/(25π)) e φ² χ}
//!   η_b  = η0 (256/(5π)) e φ² χ
//! revised Enskog at ε = 1 (Chapman & Cowling §16.41): both of the above with ε = 1, that is
//!   η    = η0 [1/χ + (16/5) φ + (64/25)(1 + 12/π) φ² χ],   η_b = (4/9) √π n*² χ √T*
//! ```
//!
//! Garzó–Dufty at ε = 1 is the revised Enskog result; its dilute limit (χ = 1, φ = 0) is the
//! Brey–Dufty–Kim–Santos η* = 1/(ν_η* − ζ*/2) with no bulk viscosity; Lun's at ε = 1 equals
//! Garzó–Dufty's there. Confidence: the c = 0 parts are high (they also give the elastic
//! Chapman–Cowling form term by term); the Sonine corrections (1 − c/64) and (1 − c/32) are
//! medium-high, as for κ and μ (docs/physics/closures.md §1).

use std::f64::consts::PI;

/// The viscosities of a closure at one state (units in the module docs).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Viscosities {
    /// The shear viscosity η.
    pub shear: f64,
    /// The bulk viscosity η_b (zero in the dilute limit).
    pub bulk: f64,
}

impl Viscosities {
    /// The coefficient of −∂u/∂z in the longitudinal stress of a one-dimensional flow,
    /// 4η/3 + η_b.
    pub fn longitudinal(&self) -> f64 {
        4.0 / 3.0 * self.shear + self.bulk
    }
}

/// η0(T*) = (5/16) √(T*/π): the dilute elastic shear viscosity at first Sonine order
/// (Chapman & Cowling, *The Mathematical Theory of Non-uniform Gases*, 3rd ed., §10.21), with
/// κ0 = (15/4) η0 ([`crate::kappa0`]).
#[inline]
pub fn eta0(temperature: f64) -> f64 {
    5.0 / 16.0 * (temperature / PI).sqrt()
}

/// Garzó–Dufty's reduced viscosities (η*, γ*) at restitution ε, solid fraction φ and contact
/// value χ (module docs): η = η0 η*, η_b = η0 γ*. With χ = 1, φ = 0 the dilute
/// Brey–Dufty–Kim–Santos values.
pub fn garzo_dufty_reduced(e: f64, phi: f64, chi: f64) -> (f64, f64) {
    let c = crate::garzo_dufty::GarzoDufty::sonine_coefficient(e);
    let zeta = 5.0 / 12.0 * chi * (1.0 - e * e) * (1.0 + 3.0 * c / 32.0);
    let nu_eta = chi * (1.0 - 0.25 * (1.0 - e) * (1.0 - e)) * (1.0 - c / 64.0);
    let phichi = phi * chi;
    let eta_k = (1.0 - 0.4 * (1.0 + e) * (1.0 - 3.0 * e) * phichi) / (nu_eta - 0.5 * zeta);
    let gamma = 128.0 / (5.0 * PI) * phi * phichi * (1.0 + e) * (1.0 - c / 32.0);
    (
        eta_k * (1.0 + 0.8 * phichi * (1.0 + e)) + 0.6 * gamma,
        gamma,
    )
}

/// Lun et al.'s reduced viscosities (η/η0, η_b/η0) at restitution ε, solid fraction φ and
/// contact value χ (module docs).
pub fn lun_reduced(restitution: f64, phi: f64, chi: f64) -> (f64, f64) {
    let e = 0.5 * (1.0 + restitution);
    let phichi = phi * chi;
    let shear = (1.0 + 1.6 * e * phichi) * (1.0 + 1.6 * e * (3.0 * e - 2.0) * phichi)
        / (e * (2.0 - e) * chi)
        + 768.0 / (25.0 * PI) * e * phi * phichi;
    (shear, 256.0 / (5.0 * PI) * e * phi * phichi)
}

/// The viscosities from reduced ones at temperature T*.
pub fn from_reduced((shear, bulk): (f64, f64), temperature: f64) -> Viscosities {
    let e0 = eta0(temperature);
    Viscosities {
        shear: e0 * shear,
        bulk: e0 * bulk,
    }
}

/// The registered closures that supply the viscosities (each example instance asked at
/// n* = 0.1, T* = 1), for the message of [`crate::ClosureError::NotSupplied`].
pub fn supplied() -> Vec<&'static str> {
    crate::registered()
        .into_iter()
        .filter(|info| {
            crate::closure_from_parameters(info.name, info.parameters.clone()).is_ok_and(|c| {
                c.evaluate_viscosities(crate::State::new(0.1, 1.0))
                    .is_some()
            })
        })
        .map(|info| info.name)
        .collect()
}
