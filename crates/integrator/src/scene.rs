//! The description of a bed, one schema for the library, the command line, the study's data
//! sets and the files: a [`Bed`] (area density and [`Drive`]) and a [`Scene`] (a bed, a
//! closure, solver options).
//!
//! Scene file (TOML, or the same keys in JSON):
//!
//! ```toml
//! name = "N60 G15"                       # optional label
//! closure = { type = "garzo-dufty", restitution = 0.87 }
//! area_density = 3.42                    # n_A* = N d² / (π D²/4)
//! heat_input = 3.4                       # q0*; or `temperature = T*` for an elastic bed, or
//!                                        # floor = { type = "sine-floor", velocity_amplitude
//!                                        # = 3.49, restitution = 0.9 } to predict q0*
//! [[sinks]]                              # optional energy sinks (docs/physics/sinks.md)
//! type = "side-wall"
//! diameter = 4.891                       # the tube's inner diameter D, d
//! restitution = 0.9                      # ε_sw
//! [solver]                               # optional: any field of ProfileOptions
//! tolerance = 1e-8
//! method = "radau5"                      # or "bdf", "dopri5"
//! ```

use crate::{ModelProfile, TemperatureModel, one_temperature};
use crate::{Profile, ProfileError, ProfileOptions, Sinks, solve::check_positive};
use granhydro_closures::Closure;
use serde::{Deserialize, Serialize};

/// What keeps the bed fluid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Drive {
    /// The heat input q0* at the floor (dimensionless, units of m (g/d)^(3/2)); needs ε < 1.
    HeatInput(f64),
    /// The temperature T* of an isothermal atmosphere (units of m g d); needs ε = 1.
    Temperature(f64),
    /// A floor condition: the heat input predicted from the drive, self-consistent with the
    /// profile's own floor state ([`crate::solve_floor`]); needs ε < 1.
    Floor(Floor),
}

/// A floor condition held by a [`Drive`]: shared, compared and (de)serialized as its table.
#[derive(Clone, Debug)]
pub struct Floor(std::sync::Arc<dyn crate::FloorCondition>);

impl Floor {
    /// The condition.
    pub fn new(condition: Box<dyn crate::FloorCondition>) -> Floor {
        Floor(std::sync::Arc::from(condition))
    }

    /// The condition.
    pub fn condition(&self) -> &dyn crate::FloorCondition {
        self.0.as_ref()
    }
}

impl PartialEq for Floor {
    /// The same condition with the same keys.
    fn eq(&self, other: &Floor) -> bool {
        serde_json::to_value(self.condition()).ok() == serde_json::to_value(other.condition()).ok()
    }
}

impl Serialize for Floor {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.condition().serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Floor {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Floor, D::Error> {
        Box::<dyn crate::FloorCondition>::deserialize(deserializer).map(Floor::new)
    }
}

impl Drive {
    /// The drive from the optional keys of a file or of flags: exactly one must be given.
    pub fn from_keys(
        heat_input: Option<f64>,
        temperature: Option<f64>,
    ) -> Result<Drive, ProfileError> {
        Drive::from_all_keys(heat_input, temperature, None)
    }

    /// [`Drive::from_keys`] with a floor condition among the keys.
    pub fn from_all_keys(
        heat_input: Option<f64>,
        temperature: Option<f64>,
        floor: Option<Floor>,
    ) -> Result<Drive, ProfileError> {
        match (heat_input, temperature, floor) {
            (Some(q0), None, None) => Ok(Drive::HeatInput(q0)),
            (None, Some(t), None) => Ok(Drive::Temperature(t)),
            (None, None, Some(f)) => Ok(Drive::Floor(f)),
            (None, None, None) => Err(ProfileError::Drive { found: "neither" }),
            _ => Err(ProfileError::Drive {
                found: "more than one",
            }),
        }
    }

    /// "q0* = 3.4", "T* = 2 (isothermal atmosphere)" or "q0* from the sine floor (V = 3.49,
    /// ε_w = 0.9)".
    pub fn describe(&self) -> String {
        match self {
            Drive::HeatInput(q) => format!("q0* = {}", short_number(*q)),
            Drive::Temperature(t) => {
                format!("T* = {} (isothermal atmosphere)", short_number(*t))
            }
            Drive::Floor(f) => format!("q0* from the {}", f.condition().describe()),
        }
    }
}

pub use granhydro_text::short_number;

/// The area densities n_A* a [`Bed`] may have: from far below a monolayer to a million layers;
/// beyond, the column masses of the equations leave the range of double precision (n_A* =
/// 1e-300 put the free surface at s = 1e-309).
pub const AREA_DENSITY_RANGE: (f64, f64) = (1e-30, 1e6);

/// The heat inputs q0* and temperatures T* a [`Bed`] may have; beyond, the shooting's scales
/// overflow (q0* = 1e100 gave a non-finite state).
pub const DRIVE_RANGE: (f64, f64) = (1e-30, 1e30);

/// A bed: grains per unit base area and what drives it, checked once here.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "BedKeys")]
pub struct Bed {
    area_density: f64,
    drive: Drive,
}

/// A bed as written in a file.
#[derive(Deserialize)]
struct BedKeys {
    area_density: f64,
    drive: Drive,
}

impl TryFrom<BedKeys> for Bed {
    type Error = ProfileError;
    fn try_from(k: BedKeys) -> Result<Bed, ProfileError> {
        Bed::new(k.area_density, k.drive)
    }
}

impl Bed {
    /// A bed of n_A* > 0 grains per d² of base, driven by a heat input q0* > 0 or held at a
    /// temperature T* > 0.
    pub fn new(area_density: f64, drive: Drive) -> Result<Bed, ProfileError> {
        check_positive("area density n_A*", area_density)?;
        let (name, value) = match &drive {
            Drive::HeatInput(q0) => ("heat input q0*", *q0),
            Drive::Temperature(t) => ("temperature T*", *t),
            // the condition's keys are checked where it is built; its q0* is the solver's
            Drive::Floor(_) => ("area density n_A*", area_density),
        };
        check_positive(name, value)?;
        for (name, value, (lo, hi), expected) in [
            (
                "area density n_A*",
                area_density,
                AREA_DENSITY_RANGE,
                "between 1e-30 and 1e6 (the range the profile solver resolves in double precision)",
            ),
            (
                name,
                value,
                DRIVE_RANGE,
                "between 1e-30 and 1e30 (the range the profile solver resolves in double precision)",
            ),
        ] {
            if !(lo..=hi).contains(&value) {
                return Err(ProfileError::InvalidInput {
                    name,
                    value,
                    expected,
                });
            }
        }
        Ok(Bed {
            area_density,
            drive,
        })
    }

    /// n_A*.
    pub fn area_density(&self) -> f64 {
        self.area_density
    }

    /// The drive.
    pub fn drive(&self) -> Drive {
        self.drive.clone()
    }

    /// The same bed with another drive (checked).
    pub fn with_drive(&self, drive: Drive) -> Result<Bed, ProfileError> {
        Bed::new(self.area_density, drive)
    }

    /// The steady profile of the bed for a closure: [`crate::solve`] for a heat input,
    /// [`crate::isothermal_atmosphere`] for a temperature.
    pub fn solve(
        &self,
        closure: &dyn Closure,
        options: &ProfileOptions,
    ) -> Result<Profile, ProfileError> {
        self.solve_from(closure, options, None)
    }

    /// [`Bed::solve`] from a warm start ([`crate::solve_from`]; a temperature-driven bed has
    /// no shooting and ignores the hint).
    pub fn solve_from(
        &self,
        closure: &dyn Closure,
        options: &ProfileOptions,
        hint: Option<crate::RootHint>,
    ) -> Result<Profile, ProfileError> {
        self.solve_with_sinks(closure, &Sinks::none(), options, hint)
    }

    /// [`Bed::solve_from`] for a closure and energy sinks ([`crate::solve_with_sinks`]); a
    /// temperature-driven bed admits only sinks without loss.
    pub fn solve_with_sinks(
        &self,
        closure: &dyn Closure,
        sinks: &Sinks,
        options: &ProfileOptions,
        hint: Option<crate::RootHint>,
    ) -> Result<Profile, ProfileError> {
        match &self.drive {
            Drive::HeatInput(q0) => {
                crate::solve_with_sinks(closure, sinks, self.area_density, *q0, options, hint)
            }
            Drive::Floor(f) => {
                crate::solve_floor(closure, sinks, self.area_density, f.condition(), options)
            }
            Drive::Temperature(_) if sinks.take_energy() => {
                Err(ProfileError::SinkWithoutHeatInput {
                    sink: sinks.describe(),
                })
            }
            Drive::Temperature(t) => {
                crate::isothermal_atmosphere(closure, self.area_density, *t, options)
            }
        }
    }
}

/// A scene as written in a file or assembled from flags, before its checks: every key of the
/// scene file. Build a [`Scene`] from it with `Scene::try_from`.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct SceneSpec {
    /// Label for tables and plots.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The closure (any registered one, by `type`).
    #[serde(deserialize_with = "granhydro_closures::closure_field")]
    pub closure: Box<dyn Closure>,
    /// n_A*.
    pub area_density: f64,
    /// q0*.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heat_input: Option<f64>,
    /// T* of the isothermal atmosphere (ε = 1 only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub temperature: Option<f64>,
    /// A floor condition that predicts q0* from the drive (`crate::floor`), instead of
    /// `heat_input`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor: Option<Floor>,
    /// Energy sinks besides the collisional cooling (none where absent).
    #[serde(default, skip_serializing_if = "Sinks::is_empty")]
    pub sinks: Sinks,
    /// The temperature model (`crate::temperature_model`; the study's one temperature where
    /// absent).
    #[serde(
        default = "crate::one_temperature",
        skip_serializing_if = "is_one_temperature"
    )]
    pub temperature_model: Box<dyn TemperatureModel>,
    /// Solver options (defaults where absent).
    #[serde(default)]
    pub solver: ProfileOptions,
}

// serde's `skip_serializing_if` hands the field itself by reference
#[allow(clippy::borrowed_box)]
fn is_one_temperature(m: &Box<dyn TemperatureModel>) -> bool {
    m.is_isotropic()
}

impl SceneSpec {
    /// A scene of a closure and an area density, with no drive yet and default solver options.
    pub fn new(closure: Box<dyn Closure>, area_density: f64) -> SceneSpec {
        SceneSpec {
            name: None,
            closure,
            area_density,
            heat_input: None,
            temperature: None,
            floor: None,
            sinks: Sinks::none(),
            temperature_model: one_temperature(),
            solver: ProfileOptions::default(),
        }
    }

    /// Parses a scene from TOML text; errors name the offending key and line.
    pub fn from_toml(text: &str) -> Result<SceneSpec, ProfileError> {
        toml::from_str(text).map_err(scene_error)
    }

    /// Parses a scene from JSON text (the same keys, e.g. `{"closure": {"type":
    /// "garzo-dufty", "restitution": 0.87}, "area_density": 3.42, "heat_input": 3.4}`); errors
    /// name the offending key and line.
    pub fn from_json(text: &str) -> Result<SceneSpec, ProfileError> {
        // a UTF-8 byte-order mark is accepted, as in TOML scenes and CSV data
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        serde_json::from_str(text).map_err(scene_error)
    }

    /// A scene from its keys as a JSON value (e.g. built from a Python dict): the errors of
    /// [`SceneSpec::from_json`] without a line and column of a text nobody wrote.
    pub fn from_value(value: serde_json::Value) -> Result<SceneSpec, ProfileError> {
        serde_json::from_value(value).map_err(scene_error)
    }
}

fn scene_error(e: impl std::fmt::Display) -> ProfileError {
    ProfileError::Scene(e.to_string().trim_end().to_owned())
}

/// Everything a profile needs: a closure, a bed, solver options, and a label. (De)serializes
/// as a scene file.
#[derive(Debug, Deserialize)]
#[serde(try_from = "SceneSpec")]
pub struct Scene {
    /// Label for tables and plots.
    pub name: Option<String>,
    /// The closure.
    pub closure: Box<dyn Closure>,
    /// The bed.
    pub bed: Bed,
    /// The energy sinks besides the collisional cooling.
    pub sinks: Sinks,
    /// The temperature model.
    pub temperature_model: Box<dyn TemperatureModel>,
    /// Solver options.
    pub options: ProfileOptions,
}

impl TryFrom<SceneSpec> for Scene {
    type Error = ProfileError;
    fn try_from(s: SceneSpec) -> Result<Scene, ProfileError> {
        let drive = Drive::from_all_keys(s.heat_input, s.temperature, s.floor)?;
        s.solver.validate()?;
        s.temperature_model.validate()?;
        if let Some(name) = s
            .name
            .as_deref()
            .filter(|n| n.chars().any(char::is_control))
        {
            // The name is printed in titles and tables: no input may drive the terminal.
            return Err(ProfileError::Scene(format!(
                "name {name:?}: give a name without control characters (it labels tables and plots)"
            )));
        }
        Ok(Scene {
            name: s.name,
            closure: s.closure,
            bed: Bed::new(s.area_density, drive)?,
            sinks: s.sinks,
            temperature_model: s.temperature_model,
            options: s.solver,
        })
    }
}

/// A scene in the keys of its file, for serialization.
#[derive(Serialize)]
struct SceneKeys<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    name: &'a Option<String>,
    closure: &'a dyn Closure,
    area_density: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    heat_input: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    temperature: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    floor: Option<&'a Floor>,
    #[serde(skip_serializing_if = "Sinks::is_empty")]
    sinks: &'a Sinks,
    #[serde(skip_serializing_if = "Option::is_none")]
    temperature_model: Option<&'a dyn TemperatureModel>,
    solver: &'a ProfileOptions,
}

impl Serialize for Scene {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let (heat_input, temperature, floor) = match &self.bed.drive {
            Drive::HeatInput(q) => (Some(*q), None, None),
            Drive::Temperature(t) => (None, Some(*t), None),
            Drive::Floor(f) => (None, None, Some(f)),
        };
        SceneKeys {
            name: &self.name,
            closure: self.closure.as_ref(),
            area_density: self.bed.area_density,
            heat_input,
            temperature,
            floor,
            sinks: &self.sinks,
            temperature_model: Some(self.temperature_model.as_ref()).filter(|m| !m.is_isotropic()),
            solver: &self.options,
        }
        .serialize(serializer)
    }
}

impl Scene {
    /// The scene's label: its name, or for a bed given by flags alone its closure's name.
    pub fn label(&self) -> &str {
        self.name.as_deref().unwrap_or(self.closure.name())
    }

    /// The title line of a scene: "N60 G15: garzo-dufty (ε = 0.87, pair correlation
    /// carnahan-starling), n_A* = 3.42, q0* = 3.4", without the label for a bed without a name
    /// (it would only repeat the closure's name).
    pub fn title(&self) -> String {
        let mut bed = format!(
            "{}, n_A* = {}, {}",
            granhydro_closures::describe(self.closure.as_ref()),
            short_number(self.bed.area_density()),
            self.bed.drive().describe()
        );
        if !self.sinks.is_empty() {
            bed.push_str(", sinks: ");
            bed.push_str(&self.sinks.describe());
        }
        if !self.temperature_model.is_isotropic() {
            bed.push_str(", ");
            bed.push_str(&self.temperature_model.describe());
        }
        match &self.name {
            Some(name) => format!("{name}: {bed}"),
            None => bed,
        }
    }

    /// Parses and checks a scene file's text.
    pub fn from_toml(text: &str) -> Result<Scene, ProfileError> {
        Scene::try_from(SceneSpec::from_toml(text)?)
    }

    /// Solves the scene with its own closure.
    pub fn solve(&self) -> Result<Profile, ProfileError> {
        self.solve_with(self.closure.as_ref())
    }

    /// Solves the same bed (with its sinks) with another closure, in the one-temperature model
    /// (a scene of another temperature model is an error here: [`Scene::solve_model`] solves
    /// it).
    pub fn solve_with(&self, closure: &dyn Closure) -> Result<Profile, ProfileError> {
        if !self.temperature_model.is_isotropic() {
            return Err(ProfileError::Scene(format!(
                "this scene's temperature model is `{}`, and this product solves the \
                 one-temperature model only (`granhydro solve`, `fit`, `sweep` and Python's \
                 solve_model, fit and Sweep solve every model)",
                self.temperature_model.name()
            )));
        }
        self.bed
            .solve_with_sinks(closure, &self.sinks, &self.options, None)
    }

    /// Solves the scene in its temperature model.
    pub fn solve_model(&self) -> Result<ModelProfile, ProfileError> {
        self.temperature_model
            .solve(self.closure.as_ref(), &self.sinks, &self.bed, &self.options)
    }
}
