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

use crate::{Bed, Drive, FloorCondition, Profile, ProfileError, ProfileOptions, Sinks};
use crate::{TwoTemperatureOptions, TwoTemperatureProfile};
use granhydro_closures::Closure;
use serde::{Deserialize, Serialize};
use std::fmt::Debug;

/// A temperature model: the steady equations' temperature fields and their solver.
#[typetag::serde(tag = "type")]
pub trait TemperatureModel: Debug + Send + Sync {
    /// The bed's profile with `closure` and `sinks`.
    fn solve(
        &self,
        closure: &dyn Closure,
        sinks: &Sinks,
        bed: &Bed,
        options: &ProfileOptions,
    ) -> Result<ModelProfile, ProfileError>;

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

/// A solved bed in either model.
#[derive(Clone, Debug, PartialEq)]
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
}

/// The study's model: one isotropic temperature.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OneTemperature {}

#[typetag::serde(name = "one-temperature")]
impl TemperatureModel for OneTemperature {
    fn solve(
        &self,
        closure: &dyn Closure,
        sinks: &Sinks,
        bed: &Bed,
        options: &ProfileOptions,
    ) -> Result<ModelProfile, ProfileError> {
        bed.solve_with_sinks(closure, sinks, options, None)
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
    fn solve(
        &self,
        closure: &dyn Closure,
        sinks: &Sinks,
        bed: &Bed,
        options: &ProfileOptions,
    ) -> Result<ModelProfile, ProfileError> {
        let n_a = bed.area_density();
        match bed.drive() {
            Drive::HeatInput(q0) => {
                crate::solve_two_temperature(closure, sinks, n_a, q0, options, self, None)
            }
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
