//! Garzó & Dufty 1999: revised Enskog theory of a moderately dense granular gas at first
//! Sonine order, Phys. Rev. E 59, 5895 (1999).
//!
//! Formulas as collected in docs/physics/closures.md §1.1 (reduced forms of GD99 eqs. (7.5),
//! (7.8)–(7.13), (7.17)–(7.20) and Table I). In the dimensionless units of this crate:
//!
//! ```text
//! c    = 32 (1-ε)(1-2ε²) / (81 - 17ε + 30ε²(1-ε))              Sonine coefficient (c = 2 a₂)
//! f    = p* = 1 + 2(1+ε) φχ,   df/dn* = (π/6) 2(1+ε)(χ + φχ')
//! ζ*   = (5/12) χ (1-ε²)(1 + 3c/32)
//! P_c  = (3/2) n T ζ = 2√π (1-ε²) χ n² T^{3/2} (1 + 3c/32)
//! ν*   = (χ/3)(1+ε) [1 + (33/16)(1-ε) + (19-3ε) c/1024]          (ν_κ* = ν_μ*)
//! κ_k* = (2/3) [1 + c + (3/5) φχ (1+ε)² (2ε - 1 + (c/2)(1+ε))] / (ν* - 2ζ*)
//! κ*   = κ_k* [1 + (6/5) φχ (1+ε)] + (256/(25π)) φ² χ (1+ε)(1 + 7c/32)
//! μ_k* = 2 [ζ* κ_k* (1+L) + (c/3)(p* + φ dp*/dφ)
//!          - (4/5) φχ (1 + L/2)(1+ε)(ε(1-ε) + (c/4)(4/3 + ε(1-ε)))] / (2ν* - 3ζ*)
//! μ*   = μ_k* [1 + (6/5) φχ (1+ε)]
//! κ    = κ0 κ*,   μ = T κ0 μ*/n,   κ0 = (75/64) √(T/π),   L = φ χ'/χ
//! ```
//!
//! Erratum of another source: the MFiX routine `GD_99` writes (1 + φχ') and (1 + φχ'/2) in μ_k*
//! where the theory has (1 + L) and (1 + L/2) with L = φ ∂ln χ/∂φ; with the MFiX reading μ at
//! n* = 0.85 is six times too large. GD99 prints the κ_k* numerator as
//! 1 + ½(1+p*)c + (3/5)φχ(1+ε)²[2ε - 1 + ((1+ε)/2 - 5/(3(1+ε)))c], which equals the line above
//! identically once p* is substituted.

use crate::{
    Closure, CoefficientDerivatives, Coefficients, PairCorrelation, Restitution, State,
    hard_sphere_derivatives, kappa0,
};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Garzó–Dufty 1999 closure (registry name `garzo-dufty`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GarzoDufty {
    restitution: Restitution,
    #[serde(default)]
    pair_correlation: PairCorrelation,
}

impl GarzoDufty {
    /// A Garzó–Dufty closure; fails unless ε ∈ (0, 1].
    pub fn new(
        restitution: f64,
        pair_correlation: PairCorrelation,
    ) -> Result<Self, crate::ClosureError> {
        Ok(GarzoDufty {
            restitution: Restitution::new(restitution)?,
            pair_correlation,
        })
    }

    /// Sonine coefficient c(ε) = 32 (1-ε)(1-2ε²)/(81 - 17ε + 30ε²(1-ε)) (GD99 eq. (7.5)
    /// with c = 2 a₂).
    pub fn sonine_coefficient(restitution: f64) -> f64 {
        let e = restitution;
        32.0 * (1.0 - e) * (1.0 - 2.0 * e * e) / (81.0 - 17.0 * e + 30.0 * e * e * (1.0 - e))
    }

    /// Reduced coefficients (κ*, μ*) at solid fraction φ with χ, χ' given: the core of the
    /// theory, shared with the dilute limit (χ = 1, χ' = 0, φ = 0).
    #[inline]
    pub(crate) fn reduced_transport(e: f64, phi: f64, chi: f64, dchi: f64) -> (f64, f64) {
        let c = Self::sonine_coefficient(e);
        let one_e = 1.0 + e;
        let zeta = 5.0 / 12.0 * chi * (1.0 - e * e) * (1.0 + 3.0 * c / 32.0);
        let nu =
            chi / 3.0 * one_e * (1.0 + 33.0 / 16.0 * (1.0 - e) + (19.0 - 3.0 * e) * c / 1024.0);
        let phichi = phi * chi;
        let kappa_k = 2.0 / 3.0
            * (1.0 + c + 0.6 * phichi * one_e * one_e * (2.0 * e - 1.0 + 0.5 * c * one_e))
            / (nu - 2.0 * zeta);
        let collisional = 1.0 + 1.2 * phichi * one_e;
        let kappa_star = kappa_k * collisional
            + 256.0 / (25.0 * PI) * phi * phichi * one_e * (1.0 + 7.0 * c / 32.0);
        let l = phi * dchi / chi;
        let p_plus = 1.0 + 2.0 * one_e * phi * (2.0 * chi + phi * dchi);
        let mu_k = 2.0
            * (zeta * kappa_k * (1.0 + l) + c / 3.0 * p_plus
                - 0.8
                    * phichi
                    * (1.0 + 0.5 * l)
                    * one_e
                    * (e * (1.0 - e) + 0.25 * c * (4.0 / 3.0 + e * (1.0 - e))))
            / (2.0 * nu - 3.0 * zeta);
        (kappa_star, mu_k * collisional)
    }
}

#[typetag::serde(name = "garzo-dufty")]
impl Closure for GarzoDufty {
    fn paper(&self) -> &'static str {
        "Garzó & Dufty, Phys. Rev. E 59, 5895 (1999): revised Enskog, first Sonine"
    }

    /// φ ≤ 0.5 and ε ≥ 0.5: revised Enskog theory has been compared with simulations up to
    /// φ ≈ 0.5, and the first Sonine approximation loses accuracy at strong dissipation
    /// (docs/physics/closures.md §1.5 and §7; Garzó & Dufty 1999 §VII).
    fn validity(&self) -> crate::Validity {
        crate::Validity {
            max_solid_fraction: 0.5,
            min_restitution: 0.5,
            basis: "revised Enskog theory at first Sonine order",
        }
    }

    fn restitution(&self) -> f64 {
        self.restitution.get()
    }

    fn pair_correlation(&self) -> Option<PairCorrelation> {
        Some(self.pair_correlation)
    }

    /// The dilute limit of Garzó–Dufty is Brey–Dufty–Kim–Santos (docs/physics/closures.md §1.4; checked in the
    /// harness to 1e-8 at n* = 1e-9).
    fn dilute_limit(&self) -> crate::DiluteLimit {
        let (k, m, z) = crate::brey_dufty_kim_santos::BreyDuftyKimSantos::dilute_constants(
            self.restitution.get(),
        );
        crate::DiluteLimit { k, m, z }
    }

    /// f = 1 + 2(1+ε)φχ and its n*-derivative alone (the same formulas as `evaluate`).
    fn equation_of_state(&self, density: f64) -> (f64, f64) {
        let e = self.restitution.get();
        let phi = PI / 6.0 * density;
        let (chi, dchi) = self.pair_correlation.contact(phi);
        (
            1.0 + 2.0 * (1.0 + e) * phi * chi,
            PI / 6.0 * 2.0 * (1.0 + e) * (chi + phi * dchi),
        )
    }

    fn evaluate(&self, state: State) -> Coefficients {
        let e = self.restitution.get();
        let n = state.density;
        let t = state.temperature;
        let phi = state.solid_fraction();
        let (chi, dchi) = self.pair_correlation.contact(phi);
        let c = Self::sonine_coefficient(e);
        let (kappa_star, mu_star) = Self::reduced_transport(e, phi, chi, dchi);
        let k0 = kappa0(t);
        let n_mu = t * k0 * mu_star;
        Coefficients {
            f: 1.0 + 2.0 * (1.0 + e) * phi * chi,
            dfdn: PI / 6.0 * 2.0 * (1.0 + e) * (chi + phi * dchi),
            pc: crate::haff_loss(e, chi, n, t) * (1.0 + 3.0 * c / 32.0),
            kappa: k0 * kappa_star,
            mu: n_mu / n,
            n_mu,
        }
    }

    /// η = η0 {η_k* [1 + (4/5)φχ(1+ε)] + (3/5)γ*}, η_b = η0 γ* (crate::viscosity).
    fn evaluate_viscosities(&self, state: State) -> Option<crate::Viscosities> {
        let phi = state.solid_fraction();
        let (chi, _) = self.pair_correlation.contact(phi);
        let reduced = crate::viscosity::garzo_dufty_reduced(self.restitution.get(), phi, chi);
        Some(crate::viscosity::from_reduced(reduced, state.temperature))
    }

    fn derivatives(&self, state: State) -> CoefficientDerivatives {
        hard_sphere_derivatives(self, state)
    }
}

crate::register_closure!(GarzoDufty);
