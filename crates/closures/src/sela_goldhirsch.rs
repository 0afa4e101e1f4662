//! Sela & Goldhirsch 1998: hydrodynamic equations for rapid flows of smooth inelastic spheres to
//! Burnett order, J. Fluid Mech. 361, 41 (1998) — here only its Navier–Stokes-order transport,
//! to first order in ε̃ = 1 - ε², for the dilute gas:
//!
//! ```text
//! f   = 1,  df/dn* = 0
//! κ   = κ0 (1 + (57/256) ε̃)
//! μ   = (κ0 T / n)(ε̃/2)
//! P_c = 2√π ε̃ n² T^{3/2} (1 - 3ε̃/128)
//! ```
//!
//! **Confidence: medium.** The paper's text was not available when this was written. These are
//! the first-Sonine Chapman–Enskog (Brey–Dufty–Kim–Santos) coefficients expanded to O(ε̃), which
//! the Sela–Goldhirsch expansion about the elastic Maxwellian is expected to match at that order
//! (docs/physics/closures.md §4). The Burnett-order terms (∇²T, (∇T)², …) are beyond
//! Navier–Stokes order and are not part of this closure. The O(ε̃) coefficients are the four
//! constants below, kept in one place for revision.

use crate::{
    Closure, CoefficientDerivatives, Coefficients, Restitution, State, hard_sphere_derivatives,
    kappa0,
};
use serde::{Deserialize, Serialize};

/// O(ε̃) coefficient of κ/κ0.
const KAPPA_SLOPE: f64 = 57.0 / 256.0;
/// O(ε̃) coefficient of n μ/(κ0 T).
const MU_SLOPE: f64 = 0.5;
/// Relative O(ε̃) correction of the loss.
const LOSS_CORRECTION: f64 = -3.0 / 128.0;

/// Sela–Goldhirsch 1998 closure, first order in 1 - ε² (registry name `sela-goldhirsch`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SelaGoldhirsch {
    restitution: Restitution,
}

impl SelaGoldhirsch {
    /// A Sela–Goldhirsch closure; fails unless ε ∈ (0, 1].
    pub fn new(restitution: f64) -> Result<Self, crate::ClosureError> {
        Ok(SelaGoldhirsch {
            restitution: Restitution::new(restitution)?,
        })
    }
}

#[typetag::serde(name = "sela-goldhirsch")]
impl Closure for SelaGoldhirsch {
    fn paper(&self) -> &'static str {
        "Sela & Goldhirsch, J. Fluid Mech. 361, 41 (1998): dilute, first order in 1-ε²"
    }

    /// φ ≤ 0.1 and ε ≥ 0.9: a dilute (Boltzmann-level) theory, first order in 1 - ε²
    /// (Sela & Goldhirsch 1998; Huan et al. 2004 §IV.B; docs/physics/closures.md §4, §7).
    fn validity(&self) -> crate::Validity {
        crate::Validity {
            max_solid_fraction: 0.1,
            min_restitution: 0.9,
            basis: "a dilute theory, first order in 1 - ε²",
        }
    }

    fn restitution(&self) -> f64 {
        self.restitution.get()
    }

    fn evaluate(&self, state: State) -> Coefficients {
        let e = self.restitution.get();
        let (n, t) = (state.density, state.temperature);
        let et = 1.0 - e * e;
        let k0 = kappa0(t);
        let n_mu = k0 * t * MU_SLOPE * et;
        Coefficients {
            f: 1.0,
            dfdn: 0.0,
            pc: crate::haff_loss(e, 1.0, n, t) * (1.0 + LOSS_CORRECTION * et),
            kappa: k0 * (1.0 + KAPPA_SLOPE * et),
            mu: n_mu / n,
            n_mu,
        }
    }

    fn derivatives(&self, state: State) -> CoefficientDerivatives {
        hard_sphere_derivatives(self, state)
    }
}

crate::register_closure!(SelaGoldhirsch);
