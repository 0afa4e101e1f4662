//! The bed a command runs on: a scene file, a built-in example, or flags.

use crate::CliError;
use crate::closure_cmd::ClosureSpec;
use clap::Args;
use granhydro_closures::Closure;
use granhydro_integrator::profile::{Profile, ProfileError, ProfileOptions, Scene};
use granhydro_integrator::run::Method;
use std::path::PathBuf;

/// The study's four beds (examples/*.toml), built in.
pub const EXAMPLES: [(&str, &str); 4] = [
    ("n45g15", include_str!("../../../examples/n45g15.toml")),
    ("n60g15", include_str!("../../../examples/n60g15.toml")),
    ("n80g15", include_str!("../../../examples/n80g15.toml")),
    ("n60g18", include_str!("../../../examples/n60g18.toml")),
];

/// A bed and closure from a scene file, a built-in example or flags (flags override the
/// scene's bed and solver settings).
#[derive(Args, Debug)]
pub struct SceneArgs {
    /// Scene file (TOML: closure, area_density, heat_input, optional `[solver]` table).
    #[arg(value_name = "SCENE.toml")]
    pub scene: Option<PathBuf>,
    /// A built-in example scene: n45g15, n60g15, n80g15, n60g18 (the study's beds).
    #[arg(long, conflicts_with = "scene")]
    pub example: Option<String>,
    #[command(flatten)]
    pub closure: ClosureSpec,
    /// Area density n_A* = N d²/(π D²/4) (grains per d² of base).
    #[arg(long, allow_negative_numbers = true)]
    pub area_density: Option<f64>,
    /// Heat input at the floor q0* (dimensionless, m (g/d)^{3/2} units).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "temperature")]
    pub heat_input: Option<f64>,
    /// Temperature T* of the isothermal atmosphere (elastic closures, ε = 1, instead of a
    /// heat input).
    #[arg(long, allow_negative_numbers = true)]
    pub temperature: Option<f64>,
    /// Relative accuracy of the profile (default 1e-8, or the scene's).
    #[arg(long, allow_negative_numbers = true)]
    pub tolerance: Option<f64>,
    /// Integrator: radau5 (default) or dopri5.
    #[arg(long)]
    pub method: Option<String>,
}

/// What the profile is solved for.
#[derive(Clone, Copy, Debug)]
pub enum Drive {
    /// q0*.
    HeatInput(f64),
    /// T* of the isothermal atmosphere.
    Temperature(f64),
}

/// A resolved bed.
pub struct Bed {
    /// Label.
    pub name: String,
    /// The closure.
    pub closure: Box<dyn Closure>,
    /// n_A*.
    pub area_density: f64,
    /// Heat input or temperature.
    pub drive: Drive,
    /// Solver options.
    pub options: ProfileOptions,
}

fn profile_error(e: ProfileError) -> CliError {
    match e {
        ProfileError::InvalidInput { .. }
        | ProfileError::Closure(_)
        | ProfileError::NoDissipation { .. } => CliError::Input(e.to_string()),
        _ => CliError::Numerical(e.to_string()),
    }
}

impl Bed {
    /// Solves the bed with its own closure.
    pub fn solve(&self) -> Result<Profile, CliError> {
        self.solve_with(self.closure.as_ref())
    }

    /// Solves the bed with another closure.
    pub fn solve_with(&self, closure: &dyn Closure) -> Result<Profile, CliError> {
        use granhydro_integrator::profile::{isothermal_atmosphere, solve};
        match self.drive {
            Drive::HeatInput(q0) => solve(closure, self.area_density, q0, &self.options),
            Drive::Temperature(t) => {
                isothermal_atmosphere(closure, self.area_density, t, &self.options)
            }
        }
        .map_err(profile_error)
    }

    /// "q0* = 3.4" or "T* = 2 (isothermal)".
    pub fn drive_text(&self) -> String {
        match self.drive {
            Drive::HeatInput(q) => format!("q0* = {q}"),
            Drive::Temperature(t) => format!("T* = {t} (isothermal atmosphere)"),
        }
    }
}

impl SceneArgs {
    fn scene_text(&self) -> Result<Option<(String, String)>, CliError> {
        if let Some(name) = &self.example {
            let text = EXAMPLES
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, t)| t.to_string())
                .ok_or_else(|| {
                    let names: Vec<_> = EXAMPLES.iter().map(|e| e.0).collect();
                    CliError::Input(format!(
                        "unknown example `{name}`, expected one of: {}",
                        names.join(", ")
                    ))
                })?;
            return Ok(Some((format!("example {name}"), text)));
        }
        if let Some(path) = &self.scene {
            let text = std::fs::read_to_string(path).map_err(|e| {
                CliError::Input(format!("cannot read scene file {}: {e}", path.display()))
            })?;
            return Ok(Some((path.display().to_string(), text)));
        }
        Ok(None)
    }

    /// Builds the bed.
    pub fn resolve(&self) -> Result<Bed, CliError> {
        let flags_name_closure = self.closure.closure.is_some()
            || self.closure.closure_file.is_some()
            || self.closure.restitution.is_some()
            || self.closure.pair_correlation.is_some();
        let (name, closure, mut area, mut q0, mut temp, mut options) = match self.scene_text()? {
            Some((origin, text)) => {
                if flags_name_closure {
                    return Err(CliError::Input(format!(
                        "{origin} sets the closure; drop --closure, --restitution, \
                             --pair-correlation and --closure-file (or use flags only)"
                    )));
                }
                let scene = Scene::from_toml(&text)
                    .map_err(|e| CliError::Input(format!("{origin}: {e}")))?;
                let options = scene
                    .options()
                    .map_err(|e| CliError::Input(format!("{origin}: {e}")))?;
                let name = scene.name.clone().unwrap_or(origin);
                (
                    name,
                    scene.closure,
                    Some(scene.area_density),
                    scene.heat_input,
                    scene.temperature,
                    options,
                )
            }
            None => {
                if !flags_name_closure {
                    return Err(CliError::Input(
                        "give a scene file, --example NAME, or --closure NAME with \
                             --restitution, --area-density and --heat-input"
                            .into(),
                    ));
                }
                let closure = self.closure.build()?;
                (
                    closure.name().to_owned(),
                    closure,
                    None,
                    None,
                    None,
                    ProfileOptions::default(),
                )
            }
        };
        if self.area_density.is_some() {
            area = self.area_density;
        }
        if self.heat_input.is_some() {
            q0 = self.heat_input;
            temp = None;
        }
        if self.temperature.is_some() {
            temp = self.temperature;
            q0 = None;
        }
        if let Some(t) = self.tolerance {
            options.tolerance = t;
        }
        if let Some(m) = &self.method {
            options.method = Method::from_name(m).map_err(CliError::Input)?;
        }
        options.validate().map_err(profile_error)?;
        let area_density =
            area.ok_or_else(|| CliError::Input("missing --area-density (n_A* > 0)".into()))?;
        let drive = match (q0, temp) {
            (Some(q), None) => Drive::HeatInput(q),
            (None, Some(t)) => Drive::Temperature(t),
            (Some(_), Some(_)) => {
                return Err(CliError::Input(
                    "the scene gives both `heat_input` and `temperature`: give exactly one \
                     (heat_input q0* > 0, or temperature T* for an elastic isothermal atmosphere)"
                        .into(),
                ));
            }
            (None, None) => {
                return Err(CliError::Input(
                    "missing --heat-input (q0* > 0), or --temperature T* for an elastic \
                     isothermal atmosphere"
                        .into(),
                ));
            }
        };
        Ok(Bed {
            name,
            closure,
            area_density,
            drive,
            options,
        })
    }
}
