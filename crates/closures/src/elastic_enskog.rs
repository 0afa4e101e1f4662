//! Elastic hard-sphere Enskog fluid (revised Enskog theory, first Sonine order) with the
//! quasi-elastic Haff loss.
//!
//! Chapman & Cowling, *The Mathematical Theory of Non-uniform Gases*, 3rd ed. (1970), §16.5,
//! eqs. (16.5.2)–(16.5.6) in the revised-Enskog form of van Beijeren & Ernst, Physica 68, 437
//! (1973); collected in docs/physics/closures.md §2:
//!
//! ```text
//! f   = 1 + 4φχ,   df/dn* = (2π/3)(χ + φχ')
//! κ   = κ0 [ (1/χ)(1 + (12/5) φχ)² + (512/(25π)) φ² χ ],   κ0 = (75/64) √(T/π)
//! μ   = 0
//! P_c = 2√π (1-ε²) χ n² T^{3/2}     (Haff 1983 loss with the closure's ε; 0 at ε = 1)
//! ```
//!
//! At ε = 1 (the default) it is the elastic fluid every inelastic theory must reduce to; with
//! ε < 1 it is the quasi-elastic model "elastic transport + Haff loss".

use crate::{
    Closure, CoefficientDerivatives, Coefficients, PairCorrelation, Restitution, State,
    hard_sphere_derivatives, kappa0,
};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Elastic Enskog closure (registry name `elastic-enskog`); restitution defaults to 1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElasticEnskog {
    #[serde(default)]
    restitution: Restitution,
    #[serde(default)]
    pair_correlation: PairCorrelation,
}

impl ElasticEnskog {
    /// An Enskog closure with Haff loss at restitution ε ∈ (0, 1].
    pub fn new(
        restitution: f64,
        pair_correlation: PairCorrelation,
    ) -> Result<Self, crate::ClosureError> {
        Ok(ElasticEnskog {
            restitution: Restitution::new(restitution)?,
            pair_correlation,
        })
    }

    /// The purely elastic fluid (ε = 1).
    pub fn elastic(pair_correlation: PairCorrelation) -> Self {
        ElasticEnskog {
            restitution: Restitution::default(),
            pair_correlation,
        }
    }
}

#[typetag::serde(name = "elastic-enskog")]
impl Closure for ElasticEnskog {
    fn paper(&self) -> &'static str {
        "Chapman & Cowling (1970) §16.5, revised Enskog at ε = 1, + Haff loss"
    }

    /// φ ≤ 0.5 and ε ≥ 0.9: elastic transport (revised Enskog, compared with simulations up
    /// to φ ≈ 0.5) with the Haff loss to first order in 1 - ε²: a quasi-elastic model
    /// (docs/physics/closures.md §2, §7).
    fn validity(&self) -> crate::Validity {
        crate::Validity {
            max_solid_fraction: 0.5,
            min_restitution: 0.9,
            basis: "elastic transport with a first-order Haff loss",
        }
    }

    fn restitution(&self) -> f64 {
        self.restitution.get()
    }

    fn pair_correlation(&self) -> Option<PairCorrelation> {
        Some(self.pair_correlation)
    }

    /// f = 1 + 4φχ and its n*-derivative alone (the same formulas as `evaluate`).
    fn equation_of_state(&self, density: f64) -> (f64, f64) {
        let phi = PI / 6.0 * density;
        let (chi, dchi) = self.pair_correlation.contact(phi);
        (1.0 + 4.0 * phi * chi, 2.0 * PI / 3.0 * (chi + phi * dchi))
    }

    fn evaluate(&self, state: State) -> Coefficients {
        let (n, t) = (state.density, state.temperature);
        let phi = state.solid_fraction();
        let (chi, dchi) = self.pair_correlation.contact(phi);
        let a = 1.0 + 2.4 * phi * chi;
        Coefficients {
            f: 1.0 + 4.0 * phi * chi,
            dfdn: 2.0 * PI / 3.0 * (chi + phi * dchi),
            pc: crate::haff_loss(self.restitution.get(), chi, n, t),
            kappa: kappa0(t) * (a * a / chi + 512.0 / (25.0 * PI) * phi * phi * chi),
            mu: 0.0,
            n_mu: 0.0,
        }
    }

    /// The revised Enskog viscosities of elastic spheres, whatever the closure's ε (its
    /// transport is elastic; the ε enters the Haff loss only): η = η0 [1/χ + (16/5)φ +
    /// (64/25)(1 + 12/π)φ²χ], η_b = η0 (256/(5π)) φ²χ (crate::viscosity, GD99 at ε = 1).
    fn evaluate_viscosities(&self, state: State) -> Option<crate::Viscosities> {
        let phi = state.solid_fraction();
        let (chi, _) = self.pair_correlation.contact(phi);
        let reduced = crate::viscosity::garzo_dufty_reduced(1.0, phi, chi);
        Some(crate::viscosity::from_reduced(reduced, state.temperature))
    }

    fn derivatives(&self, state: State) -> CoefficientDerivatives {
        hard_sphere_derivatives(self, state)
    }
}

crate::register_closure!(ElasticEnskog);
