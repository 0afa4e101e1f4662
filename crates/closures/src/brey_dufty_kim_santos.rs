//! Brey, Dufty, Kim & Santos 1998: hydrodynamics of a dilute granular gas (Boltzmann level,
//! first Sonine order), Phys. Rev. E 58, 4638 (1998), eqs. (37)–(41) and Table I.
//!
//! It is the n* → 0 limit of Garzó–Dufty 1999 at any ε (f = 1, χ = 1, φ → 0):
//!
//! ```text
//! f = 1, df/dn* = 0
//! P_c  = 2√π (1-ε²) n² T^{3/2} (1 + 3c/32)
//! κ*   = (2/3)(1 + c)/(ν0* - 2ζ0*),   μ* = 2 (ζ0* κ* + c/3)/(2ν0* - 3ζ0*)
//! ζ0*  = (5/12)(1-ε²)(1 + 3c/32),    ν0* = (1+ε)/3 [1 + (33/16)(1-ε) + (19-3ε) c/1024]
//! κ = κ0 κ*,  μ = T κ0 μ*/n
//! ```
//!
//! These dilute coefficients admit the exact steady profile of docs/physics/model.md §4.4,
//! which makes this closure the reference case of the profile solver.

use crate::{
    Closure, CoefficientDerivatives, Coefficients, Restitution, State, garzo_dufty::GarzoDufty,
    hard_sphere_derivatives, kappa0,
};
use serde::{Deserialize, Serialize};

/// Dilute Garzó–Dufty / Brey–Dufty–Kim–Santos closure (registry name `brey-dufty-kim-santos`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BreyDuftyKimSantos {
    restitution: Restitution,
}

impl BreyDuftyKimSantos {
    /// A dilute closure; fails unless ε ∈ (0, 1].
    pub fn new(restitution: f64) -> Result<Self, crate::ClosureError> {
        Ok(BreyDuftyKimSantos {
            restitution: Restitution::new(restitution)?,
        })
    }

    /// The reduced dilute coefficients (κ*, μ*) = (k/κ0, m/κ0) of docs/physics/model.md §4.4.
    pub fn reduced_coefficients(restitution: f64) -> (f64, f64) {
        GarzoDufty::reduced_transport(restitution, 0.0, 1.0, 0.0)
    }

    /// The constants (k, m, Z) of the dilute forms κ = k √T, n μ = m T^{3/2},
    /// P_c = Z n² T^{3/2} (docs/physics/model.md §4.4).
    pub fn dilute_constants(restitution: f64) -> (f64, f64, f64) {
        let (ks, ms) = Self::reduced_coefficients(restitution);
        let k0 = kappa0(1.0);
        let c = GarzoDufty::sonine_coefficient(restitution);
        let z = crate::haff_loss(restitution, 1.0, 1.0, 1.0) * (1.0 + 3.0 * c / 32.0);
        (k0 * ks, k0 * ms, z)
    }
}

#[typetag::serde(name = "brey-dufty-kim-santos")]
impl Closure for BreyDuftyKimSantos {
    fn paper(&self) -> &'static str {
        "Brey, Dufty, Kim & Santos, Phys. Rev. E 58, 4638 (1998): dilute Garzó–Dufty"
    }

    /// φ ≤ 0.1 and ε ≥ 0.5: the dilute (Boltzmann) limit of Garzó–Dufty, first Sonine order
    /// (Brey, Dufty, Kim & Santos 1998; docs/physics/closures.md §1.4, §7).
    fn validity(&self) -> crate::Validity {
        crate::Validity {
            max_solid_fraction: 0.1,
            min_restitution: 0.5,
            basis: "a dilute theory",
        }
    }

    fn restitution(&self) -> f64 {
        self.restitution.get()
    }

    fn dilute_limit(&self) -> crate::DiluteLimit {
        let (k, m, z) = Self::dilute_constants(self.restitution.get());
        crate::DiluteLimit { k, m, z }
    }

    fn evaluate(&self, state: State) -> Coefficients {
        let e = self.restitution.get();
        let (n, t) = (state.density, state.temperature);
        let c = GarzoDufty::sonine_coefficient(e);
        let (kappa_star, mu_star) = Self::reduced_coefficients(e);
        let k0 = kappa0(t);
        let n_mu = t * k0 * mu_star;
        Coefficients {
            f: 1.0,
            dfdn: 0.0,
            pc: crate::haff_loss(e, 1.0, n, t) * (1.0 + 3.0 * c / 32.0),
            kappa: k0 * kappa_star,
            mu: n_mu / n,
            n_mu,
        }
    }

    /// The dilute Garzó–Dufty viscosity η = η0/(ν_η* − ζ*/2) at χ = 1 and no bulk viscosity
    /// (crate::viscosity, GD99 at φ = 0).
    fn evaluate_viscosities(&self, state: State) -> Option<crate::Viscosities> {
        let reduced = crate::viscosity::garzo_dufty_reduced(self.restitution.get(), 0.0, 1.0);
        Some(crate::viscosity::from_reduced(reduced, state.temperature))
    }

    fn derivatives(&self, state: State) -> CoefficientDerivatives {
        hard_sphere_derivatives(self, state)
    }
}

crate::register_closure!(BreyDuftyKimSantos);
