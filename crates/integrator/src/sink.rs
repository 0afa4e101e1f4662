//! Energy sinks beside the collisional cooling: the model layer's terms that take energy out of
//! the bed somewhere other than in grain–grain collisions (docs/physics/sinks.md).
//!
//! A sink adds its loss rate per volume P_s(n, T) to the energy balance,
//!
//! ```text
//! dq/dz = -P_c - Σ_sinks P_s            (docs/physics/sinks.md eq. (S1))
//! ```
//!
//! in the hydrodynamic units of P_c (m g^{3/2} d^{-1/2} per d³). A sink is registered by name
//! like a closure (`#[typetag::serde(name = "...")]`), so a scene or study file names it:
//!
//! ```toml
//! [[sinks]]
//! type = "side-wall"
//! diameter = 4.891          # the tube's inner diameter D, in grain diameters
//! restitution = 0.9         # ε_sw of grain–wall collisions
//! ```
//!
//! The solver needs one more thing of a sink: its form at the free surface, where the bed is
//! dilute. Every sink here is linear in the density there, P_s → c n T^{3/2} as n → 0
//! ([`Sink::dilute_coefficient`]), which the top of a shot integrates in closed form
//! (docs/physics/sinks.md §3).

use crate::ProfileError;
use granhydro_closures::{Closure, State};
use serde::{Deserialize, Serialize};
use std::fmt::Debug;
use std::sync::Arc;

/// An energy sink: a loss rate per volume from the local state (docs/physics/sinks.md).
#[typetag::serde(tag = "type")]
pub trait Sink: Debug + Send + Sync {
    /// The loss rate per volume P_s* at `state` of a bed described by `closure` (its equation
    /// of state and pair correlation give the dense-gas factors), in m g^{3/2} d^{-1/2} per d³.
    fn loss(&self, closure: &dyn Closure, state: State) -> f64;

    /// c ≥ 0 in P_s → c n* T*^{3/2} as n* → 0: the sink's dilute form, integrated in closed
    /// form at the top of a shot (docs/physics/sinks.md §3).
    fn dilute_coefficient(&self) -> f64;

    /// Whether the sink takes energy at some state (an elastic wall takes none): a bed held at
    /// a temperature admits only sinks that do not.
    fn takes_energy(&self) -> bool;

    /// One line for titles and tables, e.g. "side wall (D = 4.89 d, ε_sw = 0.9)".
    fn describe(&self) -> String;

    /// Which motion the sink takes its energy from, for a model that carries the vertical and
    /// horizontal temperatures apart (docs/physics/two-temperature.md §4): its loss is
    /// evaluated at that motion's temperature and taken from that motion's energy. Default:
    /// all of it, evaluated at the mean temperature and shared as the degrees of freedom.
    fn motion(&self) -> Motion {
        Motion::All
    }

    /// The registered name (the `type` key of its table).
    fn name(&self) -> &'static str {
        self.typetag_name()
    }
}

/// The motion a sink takes its energy from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    /// The vertical motion (temperature T_z).
    Vertical,
    /// The horizontal motion (temperature T_x = T_y).
    Horizontal,
    /// All of it (the mean temperature T = (T_z + 2 T_x)/3).
    All,
}

/// The sinks of a model, in the order given; (de)serializes as the list of their tables.
#[derive(Clone, Debug, Default)]
pub struct Sinks(Vec<Arc<dyn Sink>>);

impl Sinks {
    /// No sink: the collisional cooling alone (the study's model).
    pub fn none() -> Sinks {
        Sinks(Vec::new())
    }

    /// The given sinks.
    pub fn new(sinks: Vec<Box<dyn Sink>>) -> Sinks {
        Sinks(sinks.into_iter().map(Arc::from).collect())
    }

    /// Whether there is no sink.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The sinks.
    pub fn iter(&self) -> impl Iterator<Item = &dyn Sink> {
        self.0.iter().map(|s| s.as_ref())
    }

    /// Σ P_s* at `state`.
    #[inline]
    pub fn loss(&self, closure: &dyn Closure, state: State) -> f64 {
        self.0.iter().map(|s| s.loss(closure, state)).sum()
    }

    /// Σ c of the dilute forms.
    pub fn dilute_coefficient(&self) -> f64 {
        self.0.iter().map(|s| s.dilute_coefficient()).sum()
    }

    /// Whether any sink takes energy.
    pub fn take_energy(&self) -> bool {
        self.iter().any(Sink::takes_energy)
    }

    /// "side wall (D = 4.89 d, ε_sw = 0.9)", joined with " + "; "none" without sinks.
    pub fn describe(&self) -> String {
        if self.0.is_empty() {
            return "none".to_owned();
        }
        let parts: Vec<String> = self.iter().map(Sink::describe).collect();
        parts.join(" + ")
    }
}

impl Serialize for Sinks {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let all: Vec<&dyn Sink> = self.iter().collect();
        all.serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Sinks {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Sinks, D::Error> {
        Vec::<Box<dyn Sink>>::deserialize(deserializer).map(Sinks::new)
    }
}

/// The side wall of a tube: grains lose ½(1 − ε_sw²) m v_n² in each collision with it
/// (docs/physics/sinks.md §2).
///
/// A Maxwellian at the wall's contact density n_w hits unit wall area n_w (T/2πm)^{1/2} times
/// per unit time, and the flux-weighted mean of ½ m v_n² is T, so the wall takes
/// n_w (1 − ε_sw²) T (T/2πm)^{1/2} per unit area and time (sinks.md eq. (S3)). The contact
/// density is n_w = n f(n), the contact theorem of a hard wall, p = n_w T, applied to the
/// closure's p = n T f(n) (sinks.md eq. (S4)). The centres of grains touching the wall lie on a
/// cylinder of diameter D − d, whose area per volume is 4/(D − d); so, with m = d = g = 1 and D
/// in d,
///
/// ```text
/// P_wall = 4 (1 − ε_sw²) f(n) n T^{3/2} / ((D − 1) (2π)^{1/2})      (sinks.md eq. (S5))
/// ```
///
/// (the bed's n is per volume of whatever cross-section it is quoted in — the study's effective
/// diameter, say — and the wall's share of that volume is the same, so the cross-section
/// cancels).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "SideWallKeys", deny_unknown_fields)]
pub struct SideWall {
    /// The tube's inner diameter D, d (> 1: a grain fits).
    diameter: f64,
    /// ε_sw, the normal restitution of grain–wall collisions (0 ≤ ε_sw ≤ 1).
    restitution: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SideWallKeys {
    diameter: f64,
    restitution: f64,
}

impl TryFrom<SideWallKeys> for SideWall {
    type Error = ProfileError;
    fn try_from(k: SideWallKeys) -> Result<SideWall, ProfileError> {
        SideWall::new(k.diameter, k.restitution)
    }
}

impl SideWall {
    /// A tube of inner diameter D (in d, finite and > 1) with wall restitution ε_sw in [0, 1].
    pub fn new(diameter: f64, restitution: f64) -> Result<SideWall, ProfileError> {
        if !(diameter.is_finite() && diameter > 1.0) {
            return Err(ProfileError::InvalidInput {
                name: "side-wall diameter D",
                value: diameter,
                expected: "finite and > 1 (the tube's inner diameter in grain diameters)",
            });
        }
        crate::solve::check_restitution("side-wall restitution ε_sw", restitution)?;
        Ok(SideWall {
            diameter,
            restitution,
        })
    }

    /// D, d.
    pub fn diameter(&self) -> f64 {
        self.diameter
    }

    /// ε_sw.
    pub fn restitution(&self) -> f64 {
        self.restitution
    }

    /// 4 (1 − ε_sw²) / ((D − 1) (2π)^{1/2}), the prefactor of eq. (S5).
    fn rate(&self) -> f64 {
        4.0 * (1.0 - self.restitution * self.restitution)
            / ((self.diameter - 1.0) * (2.0 * std::f64::consts::PI).sqrt())
    }
}

#[typetag::serde(name = "side-wall")]
impl Sink for SideWall {
    #[inline]
    fn loss(&self, closure: &dyn Closure, state: State) -> f64 {
        let f = closure.equation_of_state(state.density).0;
        self.rate() * f * state.density * state.temperature * state.temperature.sqrt()
    }

    fn dilute_coefficient(&self) -> f64 {
        self.rate()
    }

    fn takes_energy(&self) -> bool {
        self.restitution < 1.0
    }

    /// A wall collision reverses the velocity normal to the wall, which is horizontal.
    fn motion(&self) -> Motion {
        Motion::Horizontal
    }

    fn describe(&self) -> String {
        format!(
            "side wall (D = {} d, ε_sw = {})",
            crate::short_number(self.diameter),
            crate::short_number(self.restitution)
        )
    }
}
