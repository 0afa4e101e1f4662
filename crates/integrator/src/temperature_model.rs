//! The temperature model: how many temperatures the steady equations carry. Registered by name
//! like a closure or a sink (`#[typetag::serde(name = "...")]`), so a scene names it:
//!
//! ```toml
//! temperature_model = { type = "two-temperature" }    # T_z and T_x apart
//! ```
//!
//! The built-in models are `one-temperature` (the study's isotropic T; Huan et al. 2004 eqs.
//! (5)–(9), docs/physics/model.md) and `two-temperature` (T_z and T_x with their collisional
//! exchange; docs/physics/two-temperature.md). A model solves a bed — a heat input or a floor
//! condition — into a [`ModelProfile`].

use crate::{Bed, Drive, FloorCondition, Profile, ProfileError, ProfileOptions, RootHint, Sinks};
use crate::{TwoTemperatureOptions, TwoTemperatureProfile};
use granhydro_closures::Closure;
use serde::{Deserialize, Serialize};
use std::fmt::Debug;

/// A temperature model: the steady equations' temperature fields and their solver.
#[typetag::serde(tag = "type")]
pub trait TemperatureModel: Debug + Send + Sync {
    /// The bed's profile with `closure` and `sinks`, warm-started from `near` where given: a
    /// solution of a nearby bed (a fit's previous step), which a model may ignore.
    fn solve_near(
        &self,
        closure: &dyn Closure,
        sinks: &Sinks,
        bed: &Bed,
        options: &ProfileOptions,
        near: Option<Near<'_>>,
    ) -> Result<ModelProfile, ProfileError>;

    /// The bed's profile with `closure` and `sinks`, from scratch.
    fn solve(
        &self,
        closure: &dyn Closure,
        sinks: &Sinks,
        bed: &Bed,
        options: &ProfileOptions,
    ) -> Result<ModelProfile, ProfileError> {
        self.solve_near(closure, sinks, bed, options, None)
    }

    /// Checks the model's own parameters.
    fn validate(&self) -> Result<(), ProfileError> {
        Ok(())
    }

    /// One line for titles, e.g. "two temperatures (T_z, T_x)".
    fn describe(&self) -> String;

    /// Whether the model is the study's isotropic one (the products that solve one temperature
    /// only accept it).
    fn is_isotropic(&self) -> bool {
        false
    }

    /// A copy.
    fn clone_box(&self) -> Box<dyn TemperatureModel>;

    /// The registered name (the `type` key of its table).
    fn name(&self) -> &'static str {
        self.typetag_name()
    }
}

impl Clone for Box<dyn TemperatureModel> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// A warm start for [`TemperatureModel::solve_near`].
#[derive(Clone, Copy, Debug)]
pub enum Near<'a> {
    /// Where a one-temperature shooting found its root (possibly moved for a new ε).
    Root(RootHint),
    /// A nearby bed's solution.
    Profile(&'a ModelProfile),
}

/// A solved bed in either model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ModelProfile {
    /// One temperature.
    One(Profile),
    /// Two temperatures.
    Two(TwoTemperatureProfile),
}

impl ModelProfile {
    /// q0*.
    pub fn heat_input(&self) -> f64 {
        match self {
            ModelProfile::One(p) => p.heat_input,
            ModelProfile::Two(p) => p.heat_input,
        }
    }

    /// The column mass s (grains per d² above z*) at 0 ≤ z* ≤ the resolved top.
    pub fn column_mass_at(&self, z: f64) -> Option<f64> {
        match self {
            ModelProfile::One(p) => p.at_height(z).map(|p| p.column_mass),
            ModelProfile::Two(p) => p.at_height(z).map(|p| p.column_mass),
        }
    }

    /// Where the profile leaves the closure's range of validity, one sentence each.
    pub fn warnings(&self) -> &[String] {
        match self {
            ModelProfile::One(p) => &p.warnings,
            ModelProfile::Two(p) => &p.warnings,
        }
    }

    /// The derived quantities (for two temperatures with T their mean).
    pub fn summary(&self) -> &crate::Summary {
        match self {
            ModelProfile::One(p) => &p.summary,
            ModelProfile::Two(p) => &p.summary,
        }
    }
}

/// The state of a model at one height, as data compare with it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColumnState {
    /// n* \[d^-3\].
    pub density: f64,
    /// T* \[m g d\] (the isotropic temperature; (T_z* + 2 T_x*)/3 for two temperatures).
    pub temperature: f64,
    /// (T_z*, T_x*) of a two-temperature model.
    pub components: Option<(f64, f64)>,
}

/// A solved column seen by height, the common ground of the temperature models for fits and
/// comparisons.
pub trait HeightProfile {
    /// z* of the resolved top.
    fn resolved_top_height(&self) -> f64;
    /// The state at 0 ≤ z* ≤ the resolved top.
    fn state_at(&self, z: f64) -> Option<ColumnState>;
    /// The smooth continuation below the floor, −[`crate::CONTINUATION_DEPTH`] ≤ z* < 0.
    fn state_below_floor(&self, z: f64) -> Option<ColumnState>;
}

impl HeightProfile for Profile {
    fn resolved_top_height(&self) -> f64 {
        self.summary.resolved_top_height
    }
    fn state_at(&self, z: f64) -> Option<ColumnState> {
        self.at_height(z).map(one_state)
    }
    fn state_below_floor(&self, z: f64) -> Option<ColumnState> {
        self.below_floor(z).map(one_state)
    }
}

fn one_state(p: crate::Point) -> ColumnState {
    ColumnState {
        density: p.density,
        temperature: p.temperature,
        components: None,
    }
}

impl HeightProfile for TwoTemperatureProfile {
    fn resolved_top_height(&self) -> f64 {
        TwoTemperatureProfile::resolved_top_height(self)
    }
    fn state_at(&self, z: f64) -> Option<ColumnState> {
        self.at_height(z).map(two_state)
    }
    fn state_below_floor(&self, z: f64) -> Option<ColumnState> {
        self.below_floor(z).map(two_state)
    }
}

fn two_state(p: crate::TwoTemperaturePoint) -> ColumnState {
    ColumnState {
        density: p.density,
        temperature: p.temperature,
        components: Some((p.vertical_temperature, p.horizontal_temperature)),
    }
}

impl ModelProfile {
    /// The solved profile seen by height, whichever model solved it.
    fn by_height(&self) -> &dyn HeightProfile {
        match self {
            ModelProfile::One(p) => p,
            ModelProfile::Two(p) => p,
        }
    }
}

impl HeightProfile for ModelProfile {
    fn resolved_top_height(&self) -> f64 {
        self.by_height().resolved_top_height()
    }
    fn state_at(&self, z: f64) -> Option<ColumnState> {
        self.by_height().state_at(z)
    }
    fn state_below_floor(&self, z: f64) -> Option<ColumnState> {
        self.by_height().state_below_floor(z)
    }
}

/// The study's model, boxed: the default of scene and study files.
pub fn one_temperature() -> Box<dyn TemperatureModel> {
    Box::new(OneTemperature {})
}

/// The study's model: one isotropic temperature.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OneTemperature {}

#[typetag::serde(name = "one-temperature")]
impl TemperatureModel for OneTemperature {
    /// Warm-started from a root hint or a one-temperature profile's root.
    fn solve_near(
        &self,
        closure: &dyn Closure,
        sinks: &Sinks,
        bed: &Bed,
        options: &ProfileOptions,
        near: Option<Near<'_>>,
    ) -> Result<ModelProfile, ProfileError> {
        let hint = match near {
            Some(Near::Root(hint)) => Some(hint),
            Some(Near::Profile(ModelProfile::One(p))) => p.root_hint(),
            _ => None,
        };
        bed.solve_with_sinks(closure, sinks, options, hint)
            .map(ModelProfile::One)
    }

    fn describe(&self) -> String {
        "one temperature".into()
    }

    fn is_isotropic(&self) -> bool {
        true
    }

    fn clone_box(&self) -> Box<dyn TemperatureModel> {
        Box::new(*self)
    }
}

#[typetag::serde(name = "two-temperature")]
impl TemperatureModel for TwoTemperatureOptions {
    /// A heat-input bed warm-started from a two-temperature profile (its mesh stretched onto
    /// this column; from the one-temperature guess where that fails); a floor condition is
    /// solved from scratch.
    fn solve_near(
        &self,
        closure: &dyn Closure,
        sinks: &Sinks,
        bed: &Bed,
        options: &ProfileOptions,
        near: Option<Near<'_>>,
    ) -> Result<ModelProfile, ProfileError> {
        let n_a = bed.area_density();
        let guess = match near {
            Some(Near::Profile(ModelProfile::Two(p))) => Some(p),
            _ => None,
        };
        match bed.drive() {
            // a warm start that fails (a long step of a fit) is retried from the
            // one-temperature guess
            Drive::HeatInput(q0) => crate::solve_two_temperature(
                closure, sinks, n_a, q0, options, self, guess,
            )
            .or_else(|e| match guess {
                Some(_) => {
                    crate::solve_two_temperature(closure, sinks, n_a, q0, options, self, None)
                }
                None => Err(e),
            }),
            Drive::Floor(f) => {
                let floor: &dyn FloorCondition = f.condition();
                crate::solve_floor_two_temperature(closure, sinks, n_a, floor, options, self)
            }
            Drive::Temperature(_) => Err(ProfileError::Scene(
                "the two-temperature model needs a heat input or a floor condition: a bed held \
                 at a temperature (ε = 1, no heat flux) is isotropic, so give it the \
                 one-temperature model"
                    .into(),
            )),
        }
        .map(ModelProfile::Two)
    }

    fn validate(&self) -> Result<(), ProfileError> {
        TwoTemperatureOptions::validate(self)
    }

    fn describe(&self) -> String {
        if self.exchange_scale == 1.0 {
            "two temperatures (T_z, T_x)".into()
        } else {
            format!(
                "two temperatures (T_z, T_x; exchange × {})",
                crate::short_number(self.exchange_scale)
            )
        }
    }

    fn clone_box(&self) -> Box<dyn TemperatureModel> {
        Box::new(*self)
    }
}
