//! # granhydro-closures
//!
//! Kinetic-theory closures of steady granular hydrodynamics for hard smooth spheres in 3D.
//!
//! A closure supplies, for a state (n*, T*) and a normal restitution coefficient ε:
//!
//! | symbol | meaning | field |
//! |---|---|---|
//! | f(n*) = p/(nT) | equation of state | [`Coefficients::f`] |
//! | df/dn* | its density derivative | [`Coefficients::dfdn`] |
//! | P_c(n*, T*) | collisional energy loss per unit volume and time | [`Coefficients::pc`] |
//! | κ(n*, T*) | coefficient of dT/dz in the heat flux | [`Coefficients::kappa`] |
//! | μ(n*, T*) | coefficient of dn/dz in the heat flux | [`Coefficients::mu`] |
//! | n μ | finite as n* → 0 (μ grows like 1/n*) | [`Coefficients::n_mu`] |
//!
//! with the heat flux q = -κ dT/dz - μ dn/dz; for time-dependent flows [`Closure::viscosities`]
//! adds the shear and bulk viscosities ([`viscosity`]). All quantities are dimensionless with the grain
//! diameter d, the grain mass m and gravity g (m = d = g = k_B = 1): n* = n d³, T* = T/(m g d),
//! φ = (π/6) n* is the solid volume fraction.
//!
//! The built-in theories (one file each, named after the paper):
//!
//! | name | paper |
//! |---|---|
//! | `garzo-dufty` | Garzó & Dufty, Phys. Rev. E 59, 5895 (1999) |
//! | `lun` | Lun, Savage, Jeffrey & Chepurniy, J. Fluid Mech. 140, 223 (1984) |
//! | `sela-goldhirsch` | Sela & Goldhirsch, J. Fluid Mech. 361, 41 (1998) |
//! | `elastic-enskog` | Chapman & Cowling (revised Enskog, first Sonine) + Haff loss |
//! | `brey-dufty-kim-santos` | Brey, Dufty, Kim & Santos, Phys. Rev. E 58, 4638 (1998) |
//!
//! Closures are trait objects registered by name through `typetag`, so a closure written in any
//! crate (de)serializes the same way:
//!
//! ```
//! use granhydro_closures::{Closure, State};
//! let closure: Box<dyn Closure> = toml::from_str(
//!     r#"type = "garzo-dufty"
//!        restitution = 0.87
//!        pair_correlation = "carnahan-starling""#,
//! ).unwrap();
//! let c = closure.coefficients(State::new(0.5, 1.0)).unwrap();
//! assert!(c.f > 1.0 && c.kappa > 0.0 && c.mu > 0.0);
//! ```
//!
//! # A closure in another crate
//!
//! Implement [`Closure`] under `#[typetag::serde(name = "...")]` (the one place its name is
//! written) and register it for the catalogue with [`register_closure!`]; it is then found by
//! name, listed, and rebuilt with new parameters like the built-ins:
//!
//! ```
//! use granhydro_closures::{Closure, Coefficients, Restitution, State, haff_loss, kappa0};
//! use serde::{Deserialize, Serialize};
//!
//! /// Elastic dilute transport with a Haff loss scaled by `loss_factor`.
//! #[derive(Debug, Default, Serialize, Deserialize)]
//! struct ScaledHaff {
//!     restitution: Restitution,
//!     #[serde(default)]
//!     loss_factor: f64,
//! }
//!
//! #[typetag::serde(name = "scaled-haff")]
//! impl Closure for ScaledHaff {
//!     fn paper(&self) -> &'static str {
//!         "Haff, J. Fluid Mech. 134, 401 (1983), with a tunable prefactor"
//!     }
//!     fn restitution(&self) -> f64 {
//!         self.restitution.get()
//!     }
//!     fn evaluate(&self, s: State) -> Coefficients {
//!         let k0 = kappa0(s.temperature);
//!         Coefficients {
//!             f: 1.0,
//!             dfdn: 0.0,
//!             pc: self.loss_factor * haff_loss(self.restitution(), 1.0, s.density, s.temperature),
//!             kappa: k0,
//!             mu: 0.0,
//!             n_mu: 0.0,
//!         }
//!     }
//! }
//! granhydro_closures::register_closure!(ScaledHaff);
//!
//! let c = granhydro_closures::closure_from_toml(
//!     "type = \"scaled-haff\"\nrestitution = 0.9\nloss_factor = 2.0",
//! ).unwrap();
//! assert_eq!(c.name(), "scaled-haff");
//! // rebuilt at another ε, it keeps its own parameter
//! let c2 = c.with_restitution(0.8).unwrap();
//! assert_eq!(c2.parameters()["loss_factor"], 2.0);
//! assert!(granhydro_closures::registered().iter().any(|i| i.name == "scaled-haff"));
//! ```

pub mod brey_dufty_kim_santos;
pub mod elastic_enskog;
mod error;
pub mod garzo_dufty;
pub mod lun;
pub mod pair_correlation;
mod registry;
pub mod sela_goldhirsch;
pub mod viscosity;

pub use error::ClosureError;
pub use pair_correlation::PairCorrelation;
#[doc(hidden)]
pub use registry::Registration;
pub use registry::{
    ClosureInfo, closure_by_name, closure_field, closure_from_json, closure_from_parameters,
    closure_from_toml, closure_like, registered,
};
pub use viscosity::Viscosities;

/// Re-exported for the registration macros.
#[doc(hidden)]
pub use inventory;

/// A closure with its parameters in words: "garzo-dufty (ε = 0.87, pair correlation
/// carnahan-starling)", the pair correlation named for dense closures.
pub fn describe(closure: &dyn Closure) -> String {
    let pair = closure
        .pair_correlation()
        .map(|m| format!(", pair correlation {m}"))
        .unwrap_or_default();
    format!("{} (ε = {}{pair})", closure.name(), closure.restitution())
}

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A thermodynamic state: reduced density n* = n d³ and reduced temperature T* = T/(m g d).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// n* = n d³ (dimensionless).
    pub density: f64,
    /// T* = T/(m g d) (dimensionless).
    pub temperature: f64,
}

impl State {
    /// A state from reduced density and temperature.
    pub const fn new(density: f64, temperature: f64) -> Self {
        State {
            density,
            temperature,
        }
    }

    /// Solid volume fraction φ = (π/6) n*.
    #[inline]
    pub fn solid_fraction(&self) -> f64 {
        PI / 6.0 * self.density
    }
}

/// Everything a profile solver needs at one state, from one call.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Coefficients {
    /// Equation of state f = p/(n T) (dimensionless).
    pub f: f64,
    /// df/dn*.
    pub dfdn: f64,
    /// Collisional energy loss per unit volume and time P_c, in units of m g^{3/2} d^{-5/2}.
    pub pc: f64,
    /// Thermal conductivity κ (coefficient of -dT/dz in q), in units of g^{1/2} d^{-3/2} (k_B = 1).
    pub kappa: f64,
    /// Density-gradient coefficient μ (coefficient of -dn/dz in q), in units of
    /// m g^{3/2} d^{5/2}. Infinite at n* = 0 for
    /// theories where μ ∝ 1/n*; use [`Coefficients::n_mu`] there.
    pub mu: f64,
    /// n* μ, finite as n* → 0.
    pub n_mu: f64,
}

impl Coefficients {
    /// The first coefficient outside its physical range, as (name, value, the rule): the heat
    /// conductivity κ > 0, the compressibility factor f = p/(nT) > 0, the collisional loss
    /// P_c ≥ 0 (a NaN breaks each rule). The one rule, used by [`Closure::coefficients`] and
    /// the profile solver.
    pub fn unphysical(&self) -> Option<(&'static str, f64, &'static str)> {
        let rules = [
            (
                "kappa",
                self.kappa,
                self.kappa > 0.0,
                "the heat conductivity κ must be > 0",
            ),
            (
                "f",
                self.f,
                self.f > 0.0,
                "the compressibility factor f = p/(nT) must be > 0",
            ),
            (
                "pc",
                self.pc,
                self.pc >= 0.0,
                "the collisional loss P_c must be ≥ 0",
            ),
        ];
        rules
            .into_iter()
            .find(|r| !r.2)
            .map(|(name, value, _, rule)| (name, value, rule))
    }

    /// The quantities as (name, value) pairs, in declaration order.
    pub fn fields(&self) -> [(&'static str, f64); 6] {
        [
            ("f", self.f),
            ("dfdn", self.dfdn),
            ("pc", self.pc),
            ("kappa", self.kappa),
            ("mu", self.mu),
            ("n_mu", self.n_mu),
        ]
    }

    fn map2(a: &Self, b: &Self, op: impl Fn(f64, f64) -> f64) -> Self {
        Coefficients {
            f: op(a.f, b.f),
            dfdn: op(a.dfdn, b.dfdn),
            pc: op(a.pc, b.pc),
            kappa: op(a.kappa, b.kappa),
            mu: op(a.mu, b.mu),
            n_mu: op(a.n_mu, b.n_mu),
        }
    }
}

/// Partial derivatives of every coefficient with respect to n* and to T*.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CoefficientDerivatives {
    /// ∂/∂n* at fixed T* of each field of [`Coefficients`] (so `d_density.f` = df/dn*).
    pub d_density: Coefficients,
    /// ∂/∂T* at fixed n* of each field of [`Coefficients`].
    pub d_temperature: Coefficients,
}

/// A kinetic-theory closure.
///
/// Implementors supply [`Closure::evaluate`] (formulas, no checks) and identify themselves;
/// everything else has defaults. [`Closure::coefficients`] is the checked entry point; solvers
/// that have already validated their state may call `evaluate` in the hot loop.
///
/// To add a closure in any crate, implement this trait with `#[typetag::serde(name = "...")]`
/// and register it with [`register_closure!`]; it then deserializes by name and is listed like
/// the built-ins (see the crate docs and `tests/external_closure.rs`).
#[typetag::serde(tag = "type")]
pub trait Closure: std::fmt::Debug + Send + Sync {
    /// Registry name, e.g. `"garzo-dufty"`: the name of the `#[typetag::serde(name = ...)]`
    /// attribute, written there only.
    fn name(&self) -> &'static str {
        self.typetag_name()
    }

    /// The paper the closure's formulas come from, with its journal reference.
    fn paper(&self) -> &'static str;

    /// The normal restitution coefficient ε ∈ (0, 1].
    fn restitution(&self) -> f64;

    /// The pair-correlation model, for dense closures.
    fn pair_correlation(&self) -> Option<PairCorrelation> {
        None
    }

    /// Reduced density at which the closure diverges (packing pole), +∞ for dilute theories.
    fn max_density(&self) -> f64 {
        self.pair_correlation()
            .map_or(f64::INFINITY, |m| m.pole_density())
    }

    /// Reduced density of the densest fluid state the closure describes: random close packing
    /// or the pair correlation's pole if that lies below (+∞ for dilute theories). Profiles
    /// denser than this are not fluid.
    fn packing_density(&self) -> f64 {
        self.pair_correlation().map_or(f64::INFINITY, |m| {
            6.0 * m.max_solid_fraction().min(m.pole()) / PI
        })
    }

    /// The range of states and restitutions the theory is meant for (see [`Validity`]).
    /// Default: none declared (every state the formulas accept).
    fn validity(&self) -> Validity {
        Validity::undeclared()
    }

    /// The states the closure's formulas hold in at all (see [`Domain`]): a hard range,
    /// outside which its coefficients are an error ([`ClosureError::OutsideDomain`]), where
    /// [`Closure::validity`] is the soft range that only warns. Default: everywhere.
    fn domain(&self) -> Domain {
        Domain::EVERYWHERE
    }

    /// The coefficients at a state, without validation (hot path).
    fn evaluate(&self, state: State) -> Coefficients;

    /// The shear and bulk viscosities at a state without validation ([`viscosity`]), or `None`
    /// for a theory that does not supply them (the default). Only the time-dependent
    /// hydrodynamics asks; a steady profile never calls it.
    fn evaluate_viscosities(&self, _state: State) -> Option<Viscosities> {
        None
    }

    /// Checked viscosities: the state validated as for [`Closure::coefficients`], both
    /// finite, η > 0 and η_b ≥ 0; [`ClosureError::NotSupplied`] (naming the closures that do
    /// supply them) for a theory without them.
    fn viscosities(&self, state: State) -> Result<Viscosities, ClosureError> {
        check_in_domain(self, state)?;
        let Some(v) = self.evaluate_viscosities(state) else {
            return Err(ClosureError::NotSupplied {
                closure: self.name(),
                quantity: "the shear and bulk viscosities",
                supplied: viscosity::supplied().join(", "),
            });
        };
        let rules = [
            ("shear viscosity", v.shear, v.shear > 0.0, "η > 0"),
            ("bulk viscosity", v.bulk, v.bulk >= 0.0, "η_b ≥ 0"),
        ];
        match rules.iter().find(|r| !(r.2 && r.1.is_finite())) {
            Some(&(quantity, value, _, expected)) => {
                Err(non_physical(self.name(), quantity, value, state, expected))
            }
            None => Ok(v),
        }
    }

    /// ∂/∂n* and ∂/∂T* of the coefficients. Default: central differences with step
    /// h = ε_mach^{1/3} · max(|x|, 1e-3). Closures override this with analytic forms.
    fn derivatives(&self, state: State) -> CoefficientDerivatives {
        central_difference_derivatives(self, state)
    }

    /// The equation of state f(n*) and df/dn* alone (hard-sphere f does not depend on T*).
    /// Default: [`Closure::evaluate`] at T* = 1.
    fn equation_of_state(&self, density: f64) -> (f64, f64) {
        let c = self.evaluate(State::new(density, 1.0));
        (c.f, c.dfdn)
    }

    /// The closure's dilute limit n* → 0 (see [`DiluteLimit`]). Default: κ and n μ evaluated at
    /// n* = 0, T* = 1, and Z from P_c at n* = 1e-8 (relative error O(1e-8)); closures with
    /// closed forms override it.
    fn dilute_limit(&self) -> DiluteLimit {
        let c0 = self.evaluate(State::new(0.0, 1.0));
        let n = 1e-8;
        let c1 = self.evaluate(State::new(n, 1.0));
        DiluteLimit {
            k: c0.kappa,
            m: c0.n_mu,
            z: c1.pc / (n * n),
        }
    }

    /// Checked evaluation: validates the state, that it lies in the closure's [`Domain`]
    /// ([`ClosureError::OutsideDomain`] otherwise), that every returned value is finite and that
    /// κ > 0, f > 0 and P_c ≥ 0 ([`ClosureError::NonPhysical`] names the coefficient, value and
    /// state otherwise); every returned value finite
    /// (`mu` may be +∞ only at n* = 0, where `n_mu` carries the finite information).
    fn coefficients(&self, state: State) -> Result<Coefficients, ClosureError> {
        check_in_domain(self, state)?;
        let c = self.evaluate(state);
        for (quantity, v) in c.fields() {
            let allowed_infinite = quantity == "mu" && state.density == 0.0 && v == f64::INFINITY;
            if !v.is_finite() && !allowed_infinite {
                return Err(ClosureError::NonFinite {
                    closure: self.name(),
                    quantity,
                    density: state.density,
                    temperature: state.temperature,
                });
            }
        }
        match c.unphysical() {
            Some((quantity, value, expected)) => {
                Err(non_physical(self.name(), quantity, value, state, expected))
            }
            None => Ok(c),
        }
    }
}

/// The checks every checked evaluation starts with: a valid state ([`check_state`]) inside the
/// closure's [`Domain`].
fn check_in_domain<C: Closure + ?Sized>(closure: &C, state: State) -> Result<(), ClosureError> {
    check_state(state, closure.max_density(), closure.pair_correlation())?;
    match closure.domain().check(closure.name(), state) {
        Some(error) => Err(error),
        None => Ok(()),
    }
}

/// [`ClosureError::NonPhysical`] for `quantity` = `value` at `state`, `expected` the rule.
fn non_physical(
    closure: &'static str,
    quantity: &'static str,
    value: f64,
    state: State,
    expected: &'static str,
) -> ClosureError {
    ClosureError::NonPhysical {
        closure,
        quantity,
        value,
        density: state.density,
        temperature: state.temperature,
        expected,
    }
}

/// The states a closure's formulas hold in at all, as the closure declares them: densities up
/// to `max_density`, temperatures from `min_temperature`. A hard range: a state outside it is a
/// [`ClosureError::OutsideDomain`] naming the closure, the bound and the state, from
/// [`Closure::coefficients`] and from the profile solver, which treats a trial shot that
/// enters it like one that meets a non-physical coefficient (on the cold side: it narrows the
/// bracket, and the solve fails only if the profile itself must go there).
///
/// Both bounds are on the dense, cold side, where theories of granular gases break down and a
/// hotter top moves a profile away from them; the soft [`Validity`] (a warning) is the range
/// the theory is meant for, this one the range where it is defined. The default is
/// [`Domain::EVERYWHERE`]; the packing pole ([`Closure::max_density`]) is checked apart.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Domain {
    /// The largest density n* at which the formulas hold (+∞: no bound).
    pub max_density: f64,
    /// The smallest temperature T* at which they hold (0: no bound beyond T* > 0).
    pub min_temperature: f64,
    /// Where the range comes from (paper and reasoning), for messages.
    pub basis: &'static str,
}

impl Domain {
    /// No range declared: every state with n* ≥ 0 and T* > 0.
    pub const EVERYWHERE: Domain = Domain {
        max_density: f64::INFINITY,
        min_temperature: 0.0,
        basis: "no range declared",
    };

    /// The bound a state breaks, as ("n*", max_density) or ("T*", min_temperature); None
    /// inside the range (a NaN lies outside).
    #[inline]
    pub fn violation(&self, state: State) -> Option<(&'static str, f64)> {
        if state.density.is_nan() || state.density > self.max_density {
            Some(("n*", self.max_density))
        } else if state.temperature.is_nan() || state.temperature < self.min_temperature {
            Some(("T*", self.min_temperature))
        } else {
            None
        }
    }

    /// The error of the closure `closure` at `state` if the state lies outside the range,
    /// else None.
    pub fn check(&self, closure: &'static str, state: State) -> Option<ClosureError> {
        let (quantity, bound) = self.violation(state)?;
        Some(ClosureError::OutsideDomain {
            closure,
            quantity,
            bound,
            density: state.density,
            temperature: state.temperature,
            basis: self.basis,
        })
    }
}

/// The range a closure's theory is meant for, as its paper states or implies: solid fractions up
/// to `max_solid_fraction`, restitutions from `min_restitution` to 1. Outside it the formulas
/// still evaluate, but the result is not the theory's prediction to trust; solvers and fits
/// report a profile that leaves the range.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Validity {
    /// The largest solid fraction φ = (π/6) n* the theory describes.
    pub max_solid_fraction: f64,
    /// The smallest restitution ε the theory describes.
    pub min_restitution: f64,
    /// Where the range comes from (paper and reasoning), for messages.
    pub basis: &'static str,
}

impl Validity {
    /// No range declared: every state the formulas accept.
    pub const fn undeclared() -> Self {
        Validity {
            max_solid_fraction: 1.0,
            min_restitution: 0.0,
            basis: "no range declared",
        }
    }

    /// What lies outside the range for a closure at restitution ε whose profile reaches solid
    /// fraction φ_max: one short sentence per violation (empty when inside).
    pub fn violations(&self, closure: &str, restitution: f64, max_phi: f64) -> Vec<String> {
        let mut out = Vec::new();
        if max_phi > self.max_solid_fraction {
            out.push(format!(
                "{closure} is used at φ = {max_phi:.3}, above its range φ ≤ {} ({})",
                self.max_solid_fraction, self.basis
            ));
        }
        if restitution < self.min_restitution {
            out.push(format!(
                "{closure} is used at ε = {restitution:.4}, below its range ε ≥ {} ({})",
                self.min_restitution, self.basis
            ));
        }
        out
    }
}

/// The dilute (n* → 0) limit of a closure: κ = k √T*, n*μ = m T*^{3/2}, P_c = Z n*² T*^{3/2},
/// f = 1 (docs/physics/model.md §4.4; for Garzó–Dufty these are the Brey–Dufty–Kim–Santos 1998 coefficients).
/// Units: k in g^{1/2} d^{-3/2}, m and Z in m g^{3/2} d^{-5/2}-based reduced units (all
/// dimensionless with m = d = g = 1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DiluteLimit {
    /// κ/√T* at n* → 0.
    pub k: f64,
    /// n*μ/T*^{3/2} at n* → 0.
    pub m: f64,
    /// P_c/(n*² T*^{3/2}) at n* → 0.
    pub z: f64,
}

impl DiluteLimit {
    /// The exponent ν = -m/(4(k - m)) of the exact dilute solution √T = C s^ν I_ν(b s)
    /// (docs/physics/model.md §4.4).
    pub fn nu(&self) -> f64 {
        -self.m / (4.0 * (self.k - self.m))
    }

    /// b = (Z/(2(k - m)))^{1/2} of the exact dilute solution (docs/physics/model.md §4.4).
    pub fn b(&self) -> f64 {
        (self.z / (2.0 * (self.k - self.m))).sqrt()
    }
}

/// Validates a state against a closure's range: n* ≥ 0 finite and below the pole, T* > 0 finite.
pub fn check_state(
    state: State,
    max_density: f64,
    model: Option<PairCorrelation>,
) -> Result<(), ClosureError> {
    if !(state.density.is_finite() && state.density >= 0.0) {
        return Err(ClosureError::InvalidDensity(state.density));
    }
    if !(state.temperature.is_finite() && state.temperature > 0.0) {
        return Err(ClosureError::InvalidTemperature(state.temperature));
    }
    if state.density >= max_density {
        let model = model.unwrap_or_default();
        return Err(ClosureError::BeyondPacking {
            density: state.density,
            pole: max_density,
            pole_phi: model.pole(),
            model: model.name(),
        });
    }
    Ok(())
}

/// Central-difference ∂/∂n*, ∂/∂T* of any closure's coefficients (the trait's default).
///
/// Near n* = 0 a one-sided difference is used so that n* stays ≥ 0; near the pole the step is
/// reduced to stay inside the range.
pub fn central_difference_derivatives<C: Closure + ?Sized>(
    closure: &C,
    state: State,
) -> CoefficientDerivatives {
    let h_rel = f64::EPSILON.cbrt();
    let n = state.density;
    let t = state.temperature;
    let mut hn = h_rel * n.abs().max(1e-3);
    let room = closure.max_density() - n;
    if room.is_finite() {
        hn = hn.min(0.25 * room);
    }
    let d_density = if n - hn < 0.0 {
        // forward second-order difference: (-3 f0 + 4 f1 - f2) / (2h)
        let f0 = closure.evaluate(State::new(n, t));
        let f1 = closure.evaluate(State::new(n + hn, t));
        let f2 = closure.evaluate(State::new(n + 2.0 * hn, t));
        let a = Coefficients::map2(&f1, &f0, |x, y| 4.0 * x - 3.0 * y);
        Coefficients::map2(&a, &f2, |x, y| (x - y) / (2.0 * hn))
    } else {
        let fp = closure.evaluate(State::new(n + hn, t));
        let fm = closure.evaluate(State::new(n - hn, t));
        Coefficients::map2(&fp, &fm, |x, y| (x - y) / (2.0 * hn))
    };
    let ht = h_rel * t;
    let fp = closure.evaluate(State::new(n, t + ht));
    let fm = closure.evaluate(State::new(n, t - ht));
    let d_temperature = Coefficients::map2(&fp, &fm, |x, y| (x - y) / (2.0 * ht));
    CoefficientDerivatives {
        d_density,
        d_temperature,
    }
}

/// ∂/∂T* of hard-sphere coefficients, exact from their temperature scaling: f and df/dn* do not
/// depend on T*; P_c ∝ T*^{3/2}, κ ∝ T*^{1/2}, μ and n μ ∝ T*^{3/2} (hard spheres have no energy
/// scale but the temperature itself).
pub fn hard_sphere_temperature_derivatives(c: &Coefficients, temperature: f64) -> Coefficients {
    let inv_t = 1.0 / temperature;
    Coefficients {
        f: 0.0,
        dfdn: 0.0,
        pc: 1.5 * c.pc * inv_t,
        kappa: 0.5 * c.kappa * inv_t,
        mu: 1.5 * c.mu * inv_t,
        n_mu: 1.5 * c.n_mu * inv_t,
    }
}

/// Derivatives of a hard-sphere closure: ∂/∂T* exact from the scaling, ∂/∂n* by central
/// differences (see [`central_difference_derivatives`]).
pub fn hard_sphere_derivatives<C: Closure + ?Sized>(
    closure: &C,
    state: State,
) -> CoefficientDerivatives {
    let c = closure.evaluate(state);
    let fd = central_difference_derivatives(closure, state);
    CoefficientDerivatives {
        d_density: Coefficients {
            dfdn: fd.d_density.dfdn,
            f: c.dfdn,
            ..fd.d_density
        },
        d_temperature: hard_sphere_temperature_derivatives(&c, state.temperature),
    }
}

/// κ0(T*) = (75/64) √(T*/π): the dilute elastic thermal conductivity at first Sonine order
/// (Chapman & Cowling, *The Mathematical Theory of Non-uniform Gases*, 3rd ed., §10.21),
/// dimensionless with m = d = k_B = 1.
#[inline]
pub fn kappa0(temperature: f64) -> f64 {
    75.0 / 64.0 * (temperature / PI).sqrt()
}

/// Haff / Jenkins–Savage loss for a Maxwellian: P_c = 2√π (1-ε²) χ n*² T*^{3/2}
/// (Haff, J. Fluid Mech. 134, 401 (1983); Jenkins & Savage, J. Fluid Mech. 130, 187 (1983),
/// eq. (30) in engineering units (12/√π)(1-ε²) ρ_p φ² χ θ^{3/2}/σ).
#[inline]
pub fn haff_loss(restitution: f64, chi: f64, density: f64, temperature: f64) -> f64 {
    2.0 * PI.sqrt()
        * (1.0 - restitution * restitution)
        * chi
        * density
        * density
        * temperature
        * temperature.sqrt()
}

/// A validated restitution coefficient ε ∈ (0, 1]; (de)serializes as a plain number and rejects
/// anything else with a message that states the valid range.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Serialize, Deserialize)]
#[serde(try_from = "f64", into = "f64")]
pub struct Restitution(f64);

impl Restitution {
    /// Checks ε ∈ (0, 1].
    pub fn new(value: f64) -> Result<Self, ClosureError> {
        if value > 0.0 && value <= 1.0 {
            Ok(Restitution(value))
        } else {
            Err(ClosureError::InvalidRestitution(value))
        }
    }
    /// The value.
    #[inline]
    pub fn get(self) -> f64 {
        self.0
    }
}

impl Default for Restitution {
    fn default() -> Self {
        Restitution(1.0)
    }
}

impl TryFrom<f64> for Restitution {
    type Error = ClosureError;
    fn try_from(value: f64) -> Result<Self, Self::Error> {
        Restitution::new(value)
    }
}

impl From<Restitution> for f64 {
    fn from(r: Restitution) -> f64 {
        r.0
    }
}
