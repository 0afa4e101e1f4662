//! The steady equations in the column-mass coordinate.
//!
//! Independent variable σ = ln s, s = p* the column mass above the height (grains per d²);
//! unknowns ℓ = ln n* and λ = ln q*; the height follows by quadrature, dz*/dσ = -s/n*. From
//! dp/dz = -n (docs/physics/model.md §1.2; Huan et al. 2004 eq. (5)), q = -κ dT/dz - μ dn/dz, dq/dz = -P_c and
//! p = n T f(n) with d/dz = -n d/ds:
//!
//! ```text
//! dn/ds = (κ/f - q) / (κ T (1 + n f'/f) - n μ)     (Huan et al. 2004 eq. (10) divided by -n)
//! dq/ds = (P_c + P_s) / n
//! ```
//!
//! with P_s the model's energy sinks (docs/physics/sinks.md eq. (S1); none in the study's
//! model), so dℓ/dσ = (s/n) dn/ds, dλ/dσ = s (P_c + P_s)/(n q), and d ln T/dσ = 1 - (1 + n f'/f) dℓ/dσ.
//! n μ is used instead of μ, so the top (n → 0) is regular; in the dilute limit the right-hand
//! side tends to constants (power laws in s are straight lines in σ).

use crate::Sinks;
use granhydro_closures::{Closure, ClosureError, Domain, State};
use granhydro_ode::OdeSystem;
use granhydro_ode::nalgebra::{Const, OVector};
use std::cell::Cell;

/// Everything the equations give at one point.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Local {
    pub t: f64,
    /// [dℓ/dσ, dλ/dσ, d ln T/dσ].
    pub d: [f64; 3],
}

/// Where the equations met a state the closure does not describe: a coefficient outside its
/// physical range ([`granhydro_closures::Coefficients::unphysical`]) or a state outside the
/// closure's declared [`Domain`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Fault {
    /// A coefficient broke its rule.
    Coefficient {
        quantity: &'static str,
        value: f64,
        density: f64,
        temperature: f64,
        rule: &'static str,
    },
    /// The state broke a bound of the closure's domain.
    Domain {
        quantity: &'static str,
        bound: f64,
        density: f64,
        temperature: f64,
        basis: &'static str,
    },
}

impl Fault {
    /// The typed error of the closure `name`.
    pub fn error(self, closure: &'static str) -> ClosureError {
        match self {
            Fault::Coefficient {
                quantity,
                value,
                density,
                temperature,
                rule,
            } => ClosureError::NonPhysical {
                closure,
                quantity,
                value,
                density,
                temperature,
                expected: rule,
            },
            Fault::Domain {
                quantity,
                bound,
                density,
                temperature,
                basis,
            } => ClosureError::OutsideDomain {
                closure,
                quantity,
                bound,
                density,
                temperature,
                basis,
            },
        }
    }
}

/// The profile equations for one closure and its sinks.
pub(crate) struct ProfileOde<'c> {
    pub closure: &'c dyn Closure,
    /// The model's energy sinks (empty: the collisional cooling alone).
    pub sinks: &'c Sinks,
    /// Densities at or above this make the right-hand side fail (the packing pole).
    pub n_max: f64,
    /// The closure's declared domain (`closure.domain()`, read once).
    pub domain: Domain,
    /// The last state where the closure gave a non-physical coefficient (the right-hand side
    /// is undefined there), for the shot that met it to be classified and reported.
    pub fault: Cell<Option<Fault>>,
}

impl ProfileOde<'_> {
    /// The local state and derivatives at (σ, ℓ, λ); None where undefined (beyond the pole,
    /// T ≤ 0, a state outside the closure's domain or a non-physical coefficient of it, both
    /// recorded in `fault`, vanishing
    /// denominator, non-finite values).
    #[inline]
    pub fn local(&self, sigma: f64, l: f64, lam: f64) -> Option<Local> {
        let s = sigma.exp();
        let n = l.exp();
        let q = lam.exp();
        if n.is_nan() || n >= self.n_max {
            return None;
        }
        let (f, dfdn) = self.closure.equation_of_state(n);
        let t = s / (n * f);
        let state = State::new(n, t);
        if t > 0.0
            && let Some((quantity, bound)) = self.domain.violation(state)
        {
            self.fault.set(Some(Fault::Domain {
                quantity,
                bound,
                density: n,
                temperature: t,
                basis: self.domain.basis,
            }));
            return None;
        }
        let c = self.closure.evaluate(state);
        if t > 0.0
            && let Some((quantity, value, rule)) = c.unphysical()
        {
            self.fault.set(Some(Fault::Coefficient {
                quantity,
                value,
                density: n,
                temperature: t,
                rule,
            }));
            return None;
        }
        let g = 1.0 + n * dfdn / f;
        let den = c.kappa * t * g - c.n_mu;
        let num = c.kappa / f - q;
        let dl = (s / n) * num / den;
        let loss = if self.sinks.is_empty() {
            c.pc
        } else {
            c.pc + self.sinks.loss(self.closure, state)
        };
        let dlam = s * loss / (n * q);
        let dtheta = 1.0 - g * dl;
        let ok = den > 0.0 && t > 0.0 && dl.is_finite() && dlam.is_finite() && dtheta.is_finite();
        ok.then_some(Local {
            t,
            d: [dl, dlam, dtheta],
        })
    }
}

impl OdeSystem<Const<2>> for ProfileOde<'_> {
    #[inline]
    fn rhs(&self, t: f64, y: &OVector<f64, Const<2>>, dy: &mut OVector<f64, Const<2>>) {
        match self.local(t, y[0], y[1]) {
            Some(p) => {
                dy[0] = p.d[0];
                dy[1] = p.d[1];
            }
            None => dy.fill(f64::NAN),
        }
    }
}

/// The isothermal atmosphere (ε = 1, q = 0, T fixed): d ln n/d ln s = 1/(1 + n f'/f).
pub(crate) struct AtmosphereOde<'c> {
    pub closure: &'c dyn Closure,
    pub n_max: f64,
}

impl AtmosphereOde<'_> {
    #[inline]
    pub fn slope(&self, l: f64) -> Option<f64> {
        let n = l.exp();
        if n.is_nan() || n >= self.n_max {
            return None;
        }
        let (f, dfdn) = self.closure.equation_of_state(n);
        let d = 1.0 / (1.0 + n * dfdn / f);
        d.is_finite().then_some(d)
    }
}

impl OdeSystem<Const<2>> for AtmosphereOde<'_> {
    #[inline]
    fn rhs(&self, _t: f64, y: &OVector<f64, Const<2>>, dy: &mut OVector<f64, Const<2>>) {
        dy[0] = self.slope(y[0]).unwrap_or(f64::NAN);
        dy[1] = 0.0;
    }
}
