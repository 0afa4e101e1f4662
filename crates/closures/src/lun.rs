//! Lun, Savage, Jeffrey & Chepurniy 1984: kinetic theory of inelastic, smooth, nearly elastic
//! spheres, J. Fluid Mech. 140, 223 (1984), eqs. (4.14)–(4.18) and (4.23) (with η = (1+ε)/2,
//! g0 = χ); collected in docs/physics/closures.md §3:
//!
//! ```text
//! f   = 1 + 4ηφχ,   df/dn* = (π/6) 4η (χ + φχ')
//! P_c = (48/√π) η(1-η) n φ χ T^{3/2} = 2√π (1-ε²) χ n² T^{3/2}
//! κ   = κ0 · 8/(η(41-33η)) · (1/χ) · { (1 + (12/5)ηφχ)(1 + (12/5)η²(4η-3)φχ)
//!                                     + (64/(25π))(41-33η) η² φ² χ² }
//! μ   = (π/6) λ_φ,
//! λ_φ = κ0 T · 8/(η(41-33η)) · (12/5) η(η-1)(2η-1) (1 + (12/5)ηφχ)(2χ + φχ')/χ
//! ```
//!
//! Lun's μ is negative for 0 < ε < 1 and finite as n → 0 (a collisional-transfer term; the
//! theory has no kinetic μ), so it predicts no temperature inversion — unlike Garzó–Dufty.
//! Confidence (docs/physics/closures.md §3): structure and sign high; the ε-dependence of λ_φ medium.

use crate::{
    Closure, CoefficientDerivatives, Coefficients, PairCorrelation, Restitution, State,
    hard_sphere_derivatives, kappa0,
};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Lun et al. 1984 closure (registry name `lun`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lun {
    restitution: Restitution,
    #[serde(default)]
    pair_correlation: PairCorrelation,
}

impl Lun {
    /// A Lun et al. closure; fails unless ε ∈ (0, 1].
    pub fn new(
        restitution: f64,
        pair_correlation: PairCorrelation,
    ) -> Result<Self, crate::ClosureError> {
        Ok(Lun {
            restitution: Restitution::new(restitution)?,
            pair_correlation,
        })
    }
}

#[typetag::serde(name = "lun")]
impl Closure for Lun {
    fn paper(&self) -> &'static str {
        "Lun, Savage, Jeffrey & Chepurniy, J. Fluid Mech. 140, 223 (1984)"
    }

    /// φ ≤ 0.5 and ε ≥ 0.9: the theory of "slightly inelastic" spheres (title of Lun et al.
    /// 1984) expands about the elastic state; dense as revised Enskog
    /// (docs/physics/closures.md §3, §7).
    fn validity(&self) -> crate::Validity {
        crate::Validity {
            max_solid_fraction: 0.5,
            min_restitution: 0.9,
            basis: "a theory of slightly inelastic spheres",
        }
    }

    fn restitution(&self) -> f64 {
        self.restitution.get()
    }

    fn pair_correlation(&self) -> Option<PairCorrelation> {
        Some(self.pair_correlation)
    }

    /// f = 1 + 4ηφχ, η = (1+ε)/2, and its n*-derivative alone (as in `evaluate`).
    fn equation_of_state(&self, density: f64) -> (f64, f64) {
        let eta = 0.5 * (1.0 + self.restitution.get());
        let phi = PI / 6.0 * density;
        let (chi, dchi) = self.pair_correlation.contact(phi);
        (
            1.0 + 4.0 * eta * phi * chi,
            PI / 6.0 * 4.0 * eta * (chi + phi * dchi),
        )
    }

    fn evaluate(&self, state: State) -> Coefficients {
        let e = self.restitution.get();
        let (n, t) = (state.density, state.temperature);
        let eta = 0.5 * (1.0 + e);
        let phi = state.solid_fraction();
        let (chi, dchi) = self.pair_correlation.contact(phi);
        let phichi = phi * chi;
        let k0 = kappa0(t);
        let pre = 8.0 / (eta * (41.0 - 33.0 * eta));
        let a = 1.0 + 2.4 * eta * phichi;
        let kappa = k0 * pre / chi
            * (a * (1.0 + 2.4 * eta * eta * (4.0 * eta - 3.0) * phichi)
                + 64.0 / (25.0 * PI) * (41.0 - 33.0 * eta) * eta * eta * phichi * phichi);
        let lambda_phi = k0
            * t
            * pre
            * 2.4
            * eta
            * (eta - 1.0)
            * (2.0 * eta - 1.0)
            * a
            * (2.0 * chi + phi * dchi)
            / chi;
        let mu = PI / 6.0 * lambda_phi;
        Coefficients {
            f: 1.0 + 4.0 * eta * phichi,
            dfdn: PI / 6.0 * 4.0 * eta * (chi + phi * dchi),
            pc: crate::haff_loss(e, chi, n, t),
            kappa,
            mu,
            n_mu: n * mu,
        }
    }

    /// Lun et al.'s η and η_b (crate::viscosity: their shear and bulk viscosity, e = (1+ε)/2).
    fn evaluate_viscosities(&self, state: State) -> Option<crate::Viscosities> {
        let phi = state.solid_fraction();
        let (chi, _) = self.pair_correlation.contact(phi);
        let reduced = crate::viscosity::lun_reduced(self.restitution.get(), phi, chi);
        Some(crate::viscosity::from_reduced(reduced, state.temperature))
    }

    fn derivatives(&self, state: State) -> CoefficientDerivatives {
        hard_sphere_derivatives(self, state)
    }
}

crate::register_closure!(Lun);
