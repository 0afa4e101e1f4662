//! Scene files: one bed and one closure in TOML.
//!
//! ```toml
//! name = "N60 G15"                       # optional label
//! closure = { type = "garzo-dufty", restitution = 0.87 }
//! area_density = 3.42                    # n_A* = N d² / (π D²/4)
//! heat_input = 3.4                       # q0*
//! [solver]                               # optional
//! tolerance = 1e-8
//! method = "radau5"                      # or "dopri5"
//! ```
//!
//! For an elastic bed (ε = 1) give `temperature` instead of `heat_input`: the isothermal
//! atmosphere at that T*.

use super::{ProfileError, ProfileOptions};
use crate::run::Method;
use granhydro_closures::Closure;
use serde::{Deserialize, Serialize};

/// The `[solver]` table of a scene.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSection {
    /// [`ProfileOptions::tolerance`].
    pub tolerance: Option<f64>,
    /// `radau5` or `dopri5`.
    pub method: Option<String>,
    /// [`ProfileOptions::top_mass_fraction`].
    pub top_mass_fraction: Option<f64>,
}

/// A bed and a closure.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Label for tables and plots.
    #[serde(default)]
    pub name: Option<String>,
    /// The closure (any registered one, by `type`).
    pub closure: Box<dyn Closure>,
    /// n_A*.
    pub area_density: f64,
    /// q0* (absent for the isothermal atmosphere).
    #[serde(default)]
    pub heat_input: Option<f64>,
    /// T* of the isothermal atmosphere (ε = 1 only).
    #[serde(default)]
    pub temperature: Option<f64>,
    /// Solver options.
    #[serde(default)]
    pub solver: SolverSection,
}

impl Scene {
    /// Parses a scene from TOML text; errors name the offending key and line.
    pub fn from_toml(text: &str) -> Result<Scene, String> {
        toml::from_str(text).map_err(|e| e.to_string().trim_end().to_owned())
    }

    /// The solver options of the scene (defaults where absent).
    pub fn options(&self) -> Result<ProfileOptions, ProfileError> {
        let mut o = ProfileOptions::default();
        if let Some(t) = self.solver.tolerance {
            o.tolerance = t;
        }
        if let Some(f) = self.solver.top_mass_fraction {
            o.top_mass_fraction = f;
        }
        if let Some(m) = &self.solver.method {
            o.method = Method::from_name(m).map_err(|_| ProfileError::InvalidSetting {
                name: "solver.method",
                found: format!("{m:?}"),
                expected: "\"radau5\" or \"dopri5\"",
            })?;
        }
        o.validate()?;
        Ok(o)
    }

    /// Solves the scene: the profile for `heat_input`, or the isothermal atmosphere for
    /// `temperature`.
    pub fn solve(&self, options: &ProfileOptions) -> Result<super::Profile, ProfileError> {
        match (self.heat_input, self.temperature) {
            (Some(q0), None) => super::solve(self.closure.as_ref(), self.area_density, q0, options),
            (None, Some(t)) => {
                super::isothermal_atmosphere(self.closure.as_ref(), self.area_density, t, options)
            }
            (q0, t) => Err(ProfileError::InvalidSetting {
                name: "scene heat_input/temperature",
                found: if q0.is_some() && t.is_some() {
                    "both".to_owned()
                } else {
                    "neither".to_owned()
                },
                expected: "exactly one of `heat_input` (q0* > 0) or `temperature` (ε = 1)",
            }),
        }
    }
}
