//! The bed a command runs on: a scene file, a built-in example, or flags.

use crate::CliError;
use crate::closure_cmd::ClosureSpec;
use crate::spec_file;
use clap::Args;
use granhydro_closures::Closure;
use granhydro_integrator::{Profile, ProfileError, Scene, SceneSpec};
use granhydro_ode::UnknownName;
use std::path::PathBuf;

/// A bed and closure from a scene file, a built-in example or flags (each flag given
/// overrides its field of the scene or example).
#[derive(Args, Debug)]
pub struct SceneArgs {
    /// Scene file: TOML (closure, area_density, heat_input, optional `[solver]` table), or
    /// the same keys in JSON for a name ending in `.json`. Flags override its fields.
    #[arg(value_name = "SCENE.toml")]
    pub scene: Option<PathBuf>,
    /// A built-in example scene: n45g15, n60g15, n80g15, n60g18 (the study's beds). Flags
    /// override its fields, e.g. `--example n60g15 --restitution 0.9`.
    #[arg(long, conflicts_with = "scene")]
    pub example: Option<String>,
    #[command(flatten)]
    pub closure: ClosureSpec,
    /// Area density n_A* = N d²/(π D²/4) (grains per d² of base).
    #[arg(long, allow_negative_numbers = true)]
    pub area_density: Option<f64>,
    /// Heat input at the floor q0* (dimensionless, in units of m (g/d)^(3/2)).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "temperature")]
    pub heat_input: Option<f64>,
    /// Predictive mode: take n_A* (N over the density area) and the heat input q0* from the
    /// summary.json of `granhydro simulate` (the heat the floor delivered to the grains), so
    /// no q0* is fitted. Give the simulation's ε with --restitution; the model's floor z = 0
    /// corresponds to the simulation's z = 1/2 (a grain centre on the floor's mean surface).
    #[arg(
        long,
        value_name = "SUMMARY.json",
        conflicts_with_all = ["heat_input", "temperature", "area_density"]
    )]
    pub from_simulation: Option<PathBuf>,
    /// Temperature T* of the isothermal atmosphere (elastic closures, ε = 1, instead of a
    /// heat input).
    #[arg(long, allow_negative_numbers = true)]
    pub temperature: Option<f64>,
    /// Relative accuracy of the profile (default 1e-8, or the scene's).
    #[arg(long, allow_negative_numbers = true)]
    pub tolerance: Option<f64>,
    /// Integrator: radau5 (default), bdf or dopri5.
    #[arg(long)]
    pub method: Option<String>,
}

/// The CLI's exit code for a profile error: 2 for bad input, 1 for a numerical outcome.
pub fn profile_error(e: ProfileError) -> CliError {
    if e.is_input() {
        CliError::Input(e.to_string())
    } else {
        CliError::Numerical(e.to_string())
    }
}

/// Solves a scene (or the same bed with another closure), mapping the error to its exit code.
pub fn solve(scene: &Scene, closure: Option<&dyn Closure>) -> Result<Profile, CliError> {
    match closure {
        Some(c) => scene.solve_with(c),
        None => scene.solve(),
    }
    .map_err(profile_error)
}

impl SceneArgs {
    /// The scene of the file or example, before the flags; None without either.
    fn base(&self) -> Result<Option<SceneSpec>, CliError> {
        if let Some(name) = &self.example {
            return granhydro_integrator::examples::scene(name)
                .map(Some)
                .map_err(|e| CliError::Input(e.to_string()));
        }
        if let Some(path) = &self.scene {
            let mut spec = spec_file::read(
                path,
                "scene file",
                SceneSpec::from_toml,
                SceneSpec::from_json,
            )?;
            spec.name.get_or_insert_with(|| path.display().to_string());
            return Ok(Some(spec));
        }
        Ok(None)
    }

    /// The files the scene is read from (the scene file and the closure file, if given).
    pub fn inputs(&self) -> Vec<&std::path::Path> {
        self.scene
            .as_deref()
            .into_iter()
            .chain(self.closure.closure_file.as_deref())
            .chain(self.from_simulation.as_deref())
            .collect()
    }

    /// Builds the scene: the file or example gives the defaults and every flag given
    /// overrides its field (the closure, its restitution or pair correlation, the bed, the
    /// solver), or from flags alone; every rule of a scene is checked once, by
    /// `Scene::try_from`.
    pub fn resolve(&self) -> Result<Scene, CliError> {
        let mut spec = match self.base()? {
            Some(mut spec) => {
                if self.closure.is_given() {
                    spec.closure = self.closure.build_over(Some(spec.closure.as_ref()))?;
                }
                spec
            }
            None => {
                if !self.closure.names_a_closure() {
                    return Err(CliError::Input(
                        "give a scene file, --example NAME, or --closure NAME with \
                         --restitution, --area-density and --heat-input (or \
                         --from-simulation SUMMARY.json)"
                            .into(),
                    ));
                }
                let closure = self.closure.build()?;
                // with --from-simulation the override below sets n_A*
                let area_density = self
                    .area_density
                    .or(self.from_simulation.as_ref().map(|_| 1.0))
                    .ok_or_else(|| CliError::Input("missing --area-density (n_A* > 0)".into()))?;
                SceneSpec::new(closure, area_density)
            }
        };
        self.override_bed_and_solver(&mut spec)?;
        Scene::try_from(spec).map_err(profile_error)
    }

    /// [`SceneArgs::resolve`] for a `command` that solves the one-temperature model only: a
    /// scene of another temperature model is an input error that says so.
    pub fn resolve_one_temperature(&self, command: &str) -> Result<Scene, CliError> {
        let scene = self.resolve()?;
        if !scene.temperature_model.is_isotropic() {
            return Err(CliError::Input(format!(
                "`granhydro {command}` solves the one-temperature model only, and this scene's \
                 temperature model is `{}`: solve it with `granhydro solve`, or remove its \
                 temperature_model",
                scene.temperature_model.name()
            )));
        }
        Ok(scene)
    }

    /// The bed and solver flags, each replacing its field of the scene.
    fn override_bed_and_solver(&self, spec: &mut SceneSpec) -> Result<(), CliError> {
        if let Some(a) = self.area_density {
            spec.area_density = a;
        }
        if let Some(path) = &self.from_simulation {
            let (area_density, floor) = granhydro_compare::read_summary(path)?;
            spec.area_density = area_density;
            spec.heat_input = Some(floor.heat_input);
            spec.temperature = None;
            spec.floor = None;
        }
        // a drive flag replaces the scene's drive, whichever it was (a floor condition too)
        if self.heat_input.is_some() {
            spec.heat_input = self.heat_input;
            spec.temperature = None;
            spec.floor = None;
        }
        if self.temperature.is_some() {
            spec.temperature = self.temperature;
            spec.heat_input = None;
            spec.floor = None;
        }
        if let Some(t) = self.tolerance {
            spec.solver.tolerance = t;
        }
        if let Some(m) = &self.method {
            spec.solver.method = m
                .parse()
                .map_err(|e: UnknownName| CliError::Input(e.to_string()))?;
        }
        Ok(())
    }
}
