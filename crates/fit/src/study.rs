//! The study's joint profile fit (Huan et al. 2004, §IV.B): per data set a floor height z0 and a
//! heat input q0*, one restitution ε shared by all, any closure.
//!
//! Study file (TOML); relative paths are relative to the study file:
//!
//! ```toml
//! closure = { type = "garzo-dufty", restitution = 0.9 }   # start value of the shared ε
//! fit = ["restitution"]                                    # shared parameters to fit
//! tolerance = 1e-10                                        # profile tolerance (optional)
//! profile_intervals = 1                                    # s-σ likelihood intervals (optional)
//! temperature_model = { type = "two-temperature" }      # optional; default: one-temperature
//! [[sinks]]                 # energy sinks of every data set's bed (optional;
//! type = "side-wall"        # docs/physics/sinks.md): the study's tube, D in d
//! diameter = 4.891
//! restitution = 0.9
//! [[dataset]]
//! name = "N60 G15"
//! file = "n60g15.csv"
//! area_density = 3.42
//! normalize = true          # densities in arbitrary units: fit a density scale too
//! heat_input = 3.0          # start value
//! floor = 0.0               # start value of z0
//! # instead of heat_input, q0* from the drive (docs/physics/floor.md), not fitted:
//! # floor_condition = { type = "sine-floor", velocity_amplitude = 3.4862, restitution = 0.9 }
//! ```
//!
//! A data set with a `floor_condition` has no `NAME/heat_input` parameter: its q0* is the
//! floor condition's, made self-consistent with the model's state at its floor at every trial ε
//! ([`granhydro_integrator::solve_floor`] and its two-temperature twin), so the fit tests the
//! model with nothing but z0 (and ε) free.
//!
//! Residuals: (model − data)/σ for n* and T* at every measured height, the model evaluated at
//! z − z0 ([`crate::synth::model_at`]); with two temperatures T* is their mean
//! (T_z* + 2 T_x*)/3, the temperature the data hold. Heights below a fitted floor see the column
//! continued smoothly below it ([`granhydro_integrator::Profile::below_floor`],
//! [`granhydro_integrator::TwoTemperatureProfile::below_floor`], at most
//! [`granhydro_integrator::CONTINUATION_DEPTH`] deep): measured heights start near the floor and
//! the floor is fitted, so trial floors pass data heights all the time, and a model clamped to
//! its floor value there has a kink in z0 on which Levenberg–Marquardt stops in spurious minima,
//! the floor parked at a data height (in twin experiments on the lower two thirds of each bed,
//! fits from 20 % off and from the truth reached different χ² in half of the draws; with the
//! continuation they agree in every draw tried). σ are the data's one-sigma columns; without
//! them the fit is unweighted (σ = 1) and says so.
//!
//! # Normalization
//!
//! With `normalize = true` the data set's densities are taken to be in arbitrary units: the
//! model density is multiplied by a scale factor a per data set, `NAME/density_scale`, fitted
//! with the other parameters, so the residual is (a n*_model − n_data)/σ_n. Rescaling the data
//! instead so that their trapezoid integral over the measured heights equals n_A (what this
//! option did before) assigns the mass below the first and above the last point to the
//! measured range and treats the rescaled densities as exact: in twin experiments of the
//! study's four beds that shifted ε by about one standard error (`tests/normalize.rs`). A
//! fitted scale follows the model over exactly the measured range, and its own uncertainty
//! enters the covariance of every other parameter. What it assumes: one unit for all heights
//! of a data set (a constant detector gain), temperatures in the model's units, and that the
//! model's shape is right. The start value of a is the trapezoid integral of the data over
//! n_A. Where the measured range holds less than a tenth of the start model's mass, the data
//! cannot fix a scale and the fit stops with [`StudyError::TooLittleMass`].
//!
//! # Uncertainties
//!
//! Every fit reports standard errors from the curvature of χ² at its minimum (covariance
//! (JᵀJ)⁻¹). They are exact only where χ² is a quadratic over the whole uncertainty. In twin
//! experiments of the study's four beds (`tests/normalize.rs`, `examples/twin_normalize.rs`)
//! they cover the truth as they should, also on data covering only the lower two thirds of each
//! bed's mass with fitted density scales: 2σ coverage 94–99 % per parameter and a mean pull of
//! ε of +0.11 (Garzó–Dufty), 90–95 % and +0.12 (elastic Enskog), 94–98 % and +0.12 (Lun).
//! Where χ² is not quadratic, `profile_intervals = s` (or `granhydro fit --profile-intervals
//! s`) adds to every fitted parameter its s-σ profile-likelihood interval: the range where χ²,
//! minimized over all other parameters, stays within s² of its minimum (Wilks' theorem; the
//! MINOS errors of MINUIT), found by [`granhydro_lsq::profile`]. The search also restarts the fit
//! when it meets a lower χ² (a fit stopped in a local minimum) and warns when an interval stays
//! open or differs from ±s σ by more than [`NON_QUADRATIC_RATIO`]. Cost: about ten constrained
//! fits per parameter, so it is asked for, not done by default.
//!
//! Jacobian: central finite differences with step 1e-4 |x| (`FD_STEP`). The profile is computed
//! to relative accuracy `tolerance` (1e-10 by default), so the difference quotient carries an
//! error of about tolerance/step = 1e-6 relative from the profile plus step² = 1e-8 from
//! truncation — far below the statistical errors. Sensitivity equations would need the
//! variational equations through the shooting on the top amplitude for every closure; with a
//! profile costing about half a millisecond, differences are the simpler and closure-agnostic
//! choice. Profiles are cached per data set, so a step in z0 alone costs no solve.
//!
//! The closure of each evaluation is the study's closure (or the one compared with it) rebuilt
//! at the trial ε with every other field kept (`with_restitution` on `dyn Closure`), so a closure
//! with parameters of its own is fitted with them as given.
//!
//! Fitting a study in code:
//!
//! ```
//! use granhydro_closures::closure_by_name;
//! use granhydro_experiment::rng::SplitMix64;
//! use granhydro_fit::study::{Dataset, Study, fit_study};
//! use granhydro_fit::synth::synthesize;
//! use granhydro_integrator::{Bed, Drive, ProfileOptions, Sinks, one_temperature};
//!
//! // twin data: the N60 G15 bed from Garzó–Dufty at ε = 0.87, 3 % noise, floor at 0.6 d
//! let truth = closure_by_name("garzo-dufty", Some(0.87), None).unwrap();
//! let bed = Bed::new(3.42, Drive::HeatInput(3.4)).unwrap();
//! let profile = bed.solve(truth.as_ref(), &ProfileOptions::default()).unwrap();
//! let heights: Vec<f64> = (0..34).map(|k| 0.7 + 0.27 * k as f64).collect();
//! let data = synthesize(&profile, &heights, 0.6, 0.03, &mut SplitMix64::new(1)).unwrap();
//! // fit ε and (q0, z0) from a start 10 % off
//! let study = Study {
//!     closure: closure_by_name("garzo-dufty", Some(0.8), None).unwrap(),
//!     fit_restitution: true,
//!     tolerance: 1e-10,
//!     profile_intervals: None,
//!     sinks: Sinks::none(),
//!     temperature_model: one_temperature(),
//!     datasets: vec![Dataset {
//!         name: "N60 G15".into(),
//!         bed: Bed::new(3.42, Drive::HeatInput(3.0)).unwrap(),
//!         floor: 0.5,
//!         normalize: false,
//!         data,
//!     }],
//! };
//! let fit = fit_study(&study, None, None).unwrap();
//! let e = &fit.result.parameters[0];
//! assert!((e.value - 0.87).abs() < 3.0 * e.stderr.unwrap());
//! ```

use crate::data::ProfileData;
use crate::synth::model_at;
use granhydro_closures::{Closure, ClosureError, closure_like};
use granhydro_experiment::table::DataError;
use granhydro_integrator::{
    Bed, Drive, HeightProfile, ModelProfile, Near, ProfileError, ProfileOptions, RootHint, Sinks,
    TemperatureModel,
};
use granhydro_lsq::profile::{IntervalOptions, Limit, profile_fit};
use granhydro_lsq::{
    Difference, FitError, FitOptions, FitResult, Model, ModelError, Parameter, fit,
};
use serde::Deserialize;
use std::cell::{Cell, RefCell};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Relative finite-difference step of the profile fit.
const FD_STEP: f64 = 1e-4;

/// Why a study could not be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// The study file itself.
    #[error("{file}: {message}")]
    File {
        /// The study file.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// A data file.
    #[error(transparent)]
    Data(#[from] DataError),
    /// A data set's bed.
    #[error("{file}: dataset `{dataset}`: {source}")]
    Bed {
        /// The study file.
        file: String,
        /// The data set.
        dataset: String,
        /// What is wrong with its bed.
        #[source]
        source: Box<ProfileError>,
    },
    /// The closure compared with the study's.
    #[error(transparent)]
    Closure(#[from] ClosureError),
    /// A normalized data set whose measured heights hold too little of the bed's mass for its
    /// density scale to be determined.
    #[error(
        "dataset `{dataset}`: the measured heights hold {:.1} % of the bed's mass in the start \
         model, below the {:.0} % that normalizing needs: measure a larger part of the bed, or give \
         the densities in the model's units and set `normalize = false`",
        100.0 * fraction, 100.0 * MIN_NORMALIZABLE_MASS
    )]
    TooLittleMass {
        /// The data set.
        dataset: String,
        /// The fraction of the mass between its lowest and highest heights.
        fraction: f64,
    },
    /// A data set is driven by neither a heat input (fitted) nor a floor condition.
    #[error(
        "dataset `{dataset}`: a study fits the heat input or takes it from a floor condition, so \
         give `heat_input` (its start value) or `floor_condition`"
    )]
    NotHeatDriven {
        /// The data set.
        dataset: String,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    #[serde(deserialize_with = "granhydro_closures::closure_field")]
    closure: Box<dyn Closure>,
    #[serde(default)]
    fit: Vec<String>,
    #[serde(default)]
    tolerance: Option<f64>,
    #[serde(default)]
    profile_intervals: Option<f64>,
    #[serde(default)]
    sinks: Sinks,
    #[serde(default = "granhydro_integrator::one_temperature")]
    temperature_model: Box<dyn TemperatureModel>,
    dataset: Vec<DatasetSpec>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DatasetSpec {
    name: String,
    file: PathBuf,
    area_density: f64,
    #[serde(default)]
    normalize: bool,
    #[serde(default)]
    heat_input: Option<f64>,
    #[serde(default)]
    floor_condition: Option<granhydro_integrator::Floor>,
    #[serde(default)]
    floor: f64,
}

/// One data set of a study.
#[derive(Clone, Debug)]
pub struct Dataset {
    /// Name (parameter prefix).
    pub name: String,
    /// The bed: n_A* and the start value of q0* (a heat-input drive, fitted), or the floor
    /// condition that gives q0* (a floor drive, not fitted).
    pub bed: Bed,
    /// Start value of z0.
    pub floor: f64,
    /// Densities in arbitrary units: a density scale is fitted (see the module docs).
    pub normalize: bool,
    /// The measurements.
    pub data: ProfileData,
}

impl Dataset {
    /// A data set, checked by the rules of a study file: its bed (n_A* and the start value of
    /// q0*) by `Bed::new`, the floor's start value against the heights (`check_floor`);
    /// `source` names the study in errors.
    pub fn new(
        source: &str,
        name: String,
        area_density: f64,
        heat_input: f64,
        floor: f64,
        normalize: bool,
        data: ProfileData,
    ) -> Result<Dataset, StudyError> {
        Dataset::driven(
            source,
            name,
            area_density,
            Drive::HeatInput(heat_input),
            floor,
            normalize,
            data,
        )
    }

    /// [`Dataset::new`] with any drive: a heat input (its start value, fitted) or a floor
    /// condition (q0* from the drive, not fitted); a held temperature is refused.
    pub fn driven(
        source: &str,
        name: String,
        area_density: f64,
        drive: Drive,
        floor: f64,
        normalize: bool,
        data: ProfileData,
    ) -> Result<Dataset, StudyError> {
        if !matches!(drive, Drive::HeatInput(_) | Drive::Floor(_)) {
            return Err(StudyError::NotHeatDriven { dataset: name });
        }
        let bed = Bed::new(area_density, drive).map_err(|e| StudyError::Bed {
            file: source.to_owned(),
            dataset: name.clone(),
            source: Box::new(e),
        })?;
        check_floor(floor, &data.z).map_err(|why| StudyError::File {
            file: source.to_owned(),
            message: format!("dataset `{name}`: floor = {floor:e}: {why}"),
        })?;
        Ok(Dataset {
            name,
            bed,
            floor,
            normalize,
            data,
        })
    }
}

impl Dataset {
    /// Whether the study fits this data set's q0* (a heat-input drive) or takes it from its
    /// floor condition.
    pub fn fits_heat_input(&self) -> bool {
        matches!(self.bed.drive(), Drive::HeatInput(_))
    }
}

/// The smallest fraction of a bed's mass (in the start model) that the measured heights of a
/// normalized data set must hold for its density scale to be determined.
pub const MIN_NORMALIZABLE_MASS: f64 = 0.1;

/// Where a data set's parameters sit in the fit's parameter vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DatasetParameters {
    /// Index of q0*; None for a data set whose q0* comes from its floor condition.
    pub heat_input: Option<usize>,
    /// Index of z0.
    pub floor: usize,
    /// Index of the density scale, for a normalized data set.
    pub density_scale: Option<usize>,
}

/// A study: a closure (with the start value of ε), which shared parameters to fit, data sets.
#[derive(Debug)]
pub struct Study {
    /// The closure (its ε is the start value).
    pub closure: Box<dyn Closure>,
    /// Whether ε is fitted (else held at the closure's value).
    pub fit_restitution: bool,
    /// Profile tolerance.
    pub tolerance: f64,
    /// Profile-likelihood intervals of this many standard deviations for every fitted
    /// parameter (see [Uncertainties](self#uncertainties)); None: standard errors only.
    pub profile_intervals: Option<f64>,
    /// The energy sinks of every data set's bed besides the collisional cooling
    /// (docs/physics/sinks.md; none in the study's model).
    pub sinks: Sinks,
    /// The temperature model of every data set's bed (the study's one temperature, or two:
    /// docs/physics/two-temperature.md).
    pub temperature_model: Box<dyn TemperatureModel>,
    /// The data sets.
    pub datasets: Vec<Dataset>,
}

/// A data set's file, as named in the study file: relative to the study file's directory.
fn data_path(dir: &Path, file: &Path) -> PathBuf {
    if file.is_absolute() {
        file.to_path_buf()
    } else {
        dir.join(file)
    }
}

/// The data files a study file names, resolved as [`Study::load`] reads them (for a caller
/// that must know its inputs before it writes anything); `None` where the study file cannot be
/// read or parsed ([`Study::load`] says why).
pub fn data_files(path: &Path) -> Option<Vec<PathBuf>> {
    let text = granhydro_experiment::table::read_settings(path).ok()?;
    let spec: StudyFile = toml::from_str(&text).ok()?;
    let dir = path.parent().unwrap_or(Path::new("."));
    Some(
        spec.dataset
            .iter()
            .map(|d| data_path(dir, &d.file))
            .collect(),
    )
}

impl Study {
    /// Reads a study file and its data files.
    pub fn load(path: &Path) -> Result<Study, StudyError> {
        let file = path.display().to_string();
        let text =
            granhydro_experiment::table::read_settings(path).map_err(|e| StudyError::File {
                file: file.clone(),
                message: format!("cannot read: {e}"),
            })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Study::from_toml(&text, &file, |name| {
            Ok(ProfileData::read(&data_path(dir, name))?)
        })
    }

    /// A study from the text of a study file, checked by its rules; `data` returns the data set
    /// of each `file` the study names (as written: [`Study::load`] reads it relative to the
    /// study file), so a caller that holds its data in memory needs no file; `source` names the
    /// study in errors.
    pub fn from_toml(
        text: &str,
        source: &str,
        mut data: impl FnMut(&Path) -> Result<ProfileData, StudyError>,
    ) -> Result<Study, StudyError> {
        let file = source.to_owned();
        let bad = |message: String| StudyError::File {
            file: file.clone(),
            message,
        };
        let spec: StudyFile =
            toml::from_str(text).map_err(|e| bad(e.to_string().trim_end().to_owned()))?;
        let mut fit_restitution = false;
        for name in &spec.fit {
            match name.as_str() {
                "restitution" => fit_restitution = true,
                other => {
                    return Err(bad(format!(
                        "unknown shared parameter `{other}` in `fit`; valid: restitution"
                    )));
                }
            }
        }
        let mut datasets = Vec::new();
        for d in spec.dataset {
            if d.file.as_os_str().is_empty() {
                return Err(bad(format!(
                    "dataset `{}`: `file` is empty: give the data file's path",
                    d.name
                )));
            }
            let drive = match (d.heat_input, d.floor_condition) {
                (Some(q0), None) => Drive::HeatInput(q0),
                (None, Some(f)) => Drive::Floor(f),
                (given, _) => {
                    return Err(bad(format!(
                        "dataset `{}`: give `heat_input` (the start value of the fitted q0*) or \
                         `floor_condition` (q0* from the drive), {}",
                        d.name,
                        if given.is_some() {
                            "not both"
                        } else {
                            "one of them"
                        }
                    )));
                }
            };
            let data = data(&d.file)?;
            datasets.push(Dataset::driven(
                &file,
                d.name,
                d.area_density,
                drive,
                d.floor,
                d.normalize,
                data,
            )?);
        }
        let mut study = Study::new(
            &file,
            spec.closure,
            fit_restitution,
            spec.tolerance,
            spec.profile_intervals,
            datasets,
        )?;
        spec.temperature_model
            .validate()
            .map_err(|e| bad(format!("temperature_model: {e}")))?;
        study.sinks = spec.sinks;
        study.temperature_model = spec.temperature_model;
        Ok(study)
    }

    /// A study from its parts, checked by the rules of a study file: at least one data set,
    /// each named once (not empty, without `/` or control characters), ε in
    /// [`RESTITUTION_BOUNDS`], a valid interval width and tolerance; `source` names the study
    /// in errors. The profile tolerance
    /// defaults to 1e-10.
    pub fn new(
        source: &str,
        closure: Box<dyn Closure>,
        fit_restitution: bool,
        tolerance: Option<f64>,
        profile_intervals: Option<f64>,
        datasets: Vec<Dataset>,
    ) -> Result<Study, StudyError> {
        let bad = |message: String| StudyError::File {
            file: source.to_owned(),
            message,
        };
        if datasets.is_empty() {
            return Err(bad("no [[dataset]] given".into()));
        }
        check_dataset_names(datasets.iter().map(|d| d.name.as_str())).map_err(bad)?;
        let e = closure.restitution();
        if !(RESTITUTION_BOUNDS.0..=RESTITUTION_BOUNDS.1).contains(&e) {
            return Err(bad(format!(
                "restitution = {e}: a study's ε must lie in [{}, {}] (a heat-driven bed \
                 dissipates)",
                RESTITUTION_BOUNDS.0, RESTITUTION_BOUNDS.1
            )));
        }
        if let Some(s) = profile_intervals {
            check_interval_width(s)
                .map_err(|why| bad(format!("profile_intervals = {s}: {why}")))?;
        }
        let tolerance = tolerance.unwrap_or(1e-10);
        ProfileOptions::with_tolerance(tolerance)
            .validate()
            .map_err(|e| bad(format!("tolerance: {e}")))?;
        Ok(Study {
            closure,
            fit_restitution,
            tolerance,
            profile_intervals,
            sinks: Sinks::none(),
            temperature_model: granhydro_integrator::one_temperature(),
            datasets,
        })
    }

    /// Whether every data set carries both error columns (a weighted fit).
    pub fn weighted(&self) -> bool {
        self.datasets
            .iter()
            .all(|d| d.data.n_err.is_some() && d.data.t_err.is_some())
    }

    /// The optimizer's options of the study fit: χ² to 1e-10 relative, weighted when the data
    /// carry both error columns.
    pub fn fit_options(&self) -> FitOptions {
        FitOptions {
            ftol: 1e-10,
            xtol: 1e-8,
            gtol: 0.0,
            max_iterations: 200,
            max_evaluations: 2000,
            absolute_sigma: self.weighted(),
        }
    }

    /// Where each data set's parameters sit in [`Study::parameters`].
    pub fn layout(&self) -> Vec<DatasetParameters> {
        let mut next = 1;
        self.datasets
            .iter()
            .map(|d| {
                let fitted = usize::from(d.fits_heat_input());
                let at = DatasetParameters {
                    heat_input: (fitted == 1).then_some(next),
                    floor: next + fitted,
                    density_scale: d.normalize.then_some(next + fitted + 1),
                };
                next += fitted + 1 + usize::from(d.normalize);
                at
            })
            .collect()
    }

    /// The fit parameters: `restitution`, then `NAME/heat_input` (not for a data set with a
    /// floor condition), `NAME/floor` and, for a normalized data set, `NAME/density_scale` per
    /// data set ([`Study::layout`]).
    pub fn parameters(&self) -> Result<Vec<Parameter>, StudyError> {
        let e = self.closure.restitution();
        let (lo, hi) = RESTITUTION_BOUNDS;
        let mut p = vec![Parameter::new("restitution", e).bounded(Some(lo), Some(hi))];
        if !self.fit_restitution {
            p[0] = Parameter::new("restitution", e).fixed();
        }
        for d in &self.datasets {
            match d.bed.drive() {
                Drive::HeatInput(q0) => p.push(
                    Parameter::new(format!("{}/heat_input", d.name), q0).bounded(Some(1e-9), None),
                ),
                Drive::Floor(_) => {}
                _ => {
                    return Err(StudyError::NotHeatDriven {
                        dataset: d.name.clone(),
                    });
                }
            }
            p.push(Parameter::new(format!("{}/floor", d.name), d.floor));
            if d.normalize {
                let start = d.data.integral_n() / d.bed.area_density();
                if !(start.is_finite() && start > 0.0) {
                    return Err(StudyError::TooLittleMass {
                        dataset: d.name.clone(),
                        fraction: 0.0,
                    });
                }
                p.push(
                    Parameter::new(format!("{}/density_scale", d.name), start)
                        .bounded(Some(1e-300), None),
                );
            }
        }
        Ok(p)
    }
}

/// The range of the coefficient of restitution in a study (its start value and the fit's
/// bounds): below 0.05 no kinetic theory of the study applies, and at ε = 1 a heat-driven bed
/// has no steady state.
pub const RESTITUTION_BOUNDS: (f64, f64) = (0.05, 0.9999);

/// The deepest a floor's start value may lie below the lowest measured height, in grain
/// diameters: far below any bed of the study (a few to tens of diameters tall).
pub const MAX_FLOOR_DEPTH: f64 = 1e4;

/// Checks a data set's floor start value z0 against its heights `z` (increasing): below the
/// highest height (data lie above the floor) and at most [`MAX_FLOOR_DEPTH`] below the lowest.
fn check_floor(floor: f64, z: &[f64]) -> Result<(), String> {
    let (lowest, highest) = (z[0], z[z.len() - 1]);
    if floor.is_finite() && floor < highest && floor >= lowest - MAX_FLOOR_DEPTH {
        Ok(())
    } else {
        Err(format!(
            "the floor must lie below the highest measured height ({highest:e}) and at most \
             {MAX_FLOOR_DEPTH:e} d below the lowest ({lowest:e})"
        ))
    }
}

/// Checks the data sets' names, which prefix their parameters (`NAME/floor`): each given once,
/// not empty, without `/` or control characters.
fn check_dataset_names<'a>(names: impl Iterator<Item = &'a str>) -> Result<(), String> {
    let mut seen: Vec<&str> = Vec::new();
    for name in names {
        if name.trim().is_empty() || name.contains('/') || name.chars().any(char::is_control) {
            return Err(format!(
                "dataset name {name:?}: give a name that is not empty, without `/` or control \
                 characters (it prefixes the data set's parameters, as in `NAME/floor`)"
            ));
        }
        if seen.contains(&name) {
            return Err(format!(
                "dataset name {name:?} is given twice: give each data set its own name"
            ));
        }
        seen.push(name);
    }
    Ok(())
}

/// Checks the width of profile-likelihood intervals in standard deviations (`profile_intervals`
/// of a study file, `--profile-intervals` of the CLI): what is valid, when it is not.
pub fn check_interval_width(sigmas: f64) -> Result<(), &'static str> {
    if sigmas.is_finite() && sigmas > 0.0 {
        Ok(())
    } else {
        Err(
            "give the interval's width in standard deviations, a positive number (1 for 68 %, 2 \
             for 95 %)",
        )
    }
}

/// Where a fit stands, for a progress display.
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub struct FitProgress<'a> {
    /// The closure being fitted.
    pub closure: &'a str,
    /// Residual evaluations so far.
    pub evaluations: usize,
    /// Profiles solved so far.
    pub profiles: usize,
    /// Time since the fit started.
    pub elapsed: Duration,
}

/// A progress callback, called after every residual evaluation.
pub type ProgressFn<'a> = dyn Fn(&FitProgress<'_>) + 'a;

/// The study as a least-squares [`Model`] for one closure.
pub struct StudyModel<'a> {
    study: &'a Study,
    /// The closure fitted: the study's own or the one compared with it, at its start ε.
    template: Box<dyn Closure>,
    options: ProfileOptions,
    layout: Vec<DatasetParameters>,
    /// The template rebuilt at the last ε asked for.
    at_restitution: RefCell<Option<(u64, Box<dyn Closure>)>>,
    cache: RefCell<Vec<Option<Cached>>>,
    /// Per data set, ∂ln a/∂ε of the shooting root near the cached profile, learned from solves
    /// at another ε: it moves the warm starts of solves at a new ε.
    restitution_slope: RefCell<Vec<Option<f64>>>,
    evaluations: Cell<usize>,
    profiles_solved: Cell<usize>,
    started: Instant,
    progress: Option<&'a ProgressFn<'a>>,
}

impl<'a> StudyModel<'a> {
    /// The model with the study's own closure, or another one by name (the study's ε start and,
    /// for dense theories, its pair correlation).
    pub fn new(study: &'a Study, closure_name: Option<&str>) -> Result<Self, StudyError> {
        let template = match closure_name {
            Some(name) => closure_like(name, study.closure.as_ref())?,
            None => study.closure.try_clone()?,
        };
        Ok(StudyModel {
            study,
            template,
            options: ProfileOptions::with_tolerance(study.tolerance),
            layout: study.layout(),
            at_restitution: RefCell::new(None),
            cache: RefCell::new(vec![None; study.datasets.len()]),
            restitution_slope: RefCell::new(vec![None; study.datasets.len()]),
            evaluations: Cell::new(0),
            profiles_solved: Cell::new(0),
            started: Instant::now(),
            progress: None,
        })
    }

    /// Reports progress to `report` after every residual evaluation.
    pub fn with_progress(mut self, report: Option<&'a ProgressFn<'a>>) -> Self {
        self.progress = report;
        self
    }

    /// The closure fitted, at its start values.
    pub fn closure(&self) -> &dyn Closure {
        self.template.as_ref()
    }

    /// Profiles solved so far (cache misses).
    pub fn profiles_solved(&self) -> usize {
        self.profiles_solved.get()
    }

    /// The profile of data set `i` at (ε, q0*), cached; q0* None for a data set whose heat
    /// input comes from its floor condition.
    pub fn profile(&self, i: usize, e: f64, q0: Option<f64>) -> Result<ModelProfile, ModelError> {
        let key = (e.to_bits(), q0.map(f64::to_bits));
        if let Some((a, b, p)) = &self.cache.borrow()[i]
            && (*a, *b) == key
        {
            return Ok(p.clone());
        }
        let mut at = self.at_restitution.borrow_mut();
        if at.as_ref().is_none_or(|(bits, _)| *bits != key.0) {
            *at = Some((key.0, self.closure_at(i, e, q0)?));
        }
        let closure = at.as_ref().map(|(_, c)| c.as_ref()).ok_or_else(|| {
            ModelError::new(format!(
                "{}: no closure at this restitution",
                self.context(i, e, q0)
            ))
        })?;
        let near = self.warm_start(i, e);
        let p = solve_dataset(self.study, &self.options, closure, (i, e, q0), &near)?;
        self.profiles_solved.set(self.profiles_solved.get() + 1);
        self.cache.borrow_mut()[i] = Some((key.0, key.1, p.clone()));
        Ok(p)
    }

    fn context(&self, i: usize, e: f64, q0: Option<f64>) -> String {
        context(self.study, i, e, q0)
    }

    /// The fitted closure at restitution ε (data set i and q0 name the context of an error).
    fn closure_at(
        &self,
        i: usize,
        e: f64,
        q0: Option<f64>,
    ) -> Result<Box<dyn Closure>, ModelError> {
        self.template
            .with_restitution(e)
            .map_err(|err| ModelError::with_source(self.context(i, e, q0), err))
    }

    /// The warm start of data set i at restitution ε (a fit's evaluations move little): a
    /// one-temperature profile's root, moved by ∂ln a/∂ε where that has been learned (the solve
    /// moves it for the new q0* itself); any other model's cached profile as it is.
    fn warm_start(&self, i: usize, e: f64) -> Option<WarmStart> {
        let cache = self.cache.borrow();
        let (e_base, _, p) = cache[i].as_ref()?;
        let ModelProfile::One(one) = p else {
            return Some(WarmStart::Profile(Box::new(p.clone())));
        };
        let hint = one.root_hint()?;
        let shift = self.restitution_slope.borrow()[i]
            .map_or(0.0, |slope| slope * (e - f64::from_bits(*e_base)));
        Some(WarmStart::Root(RootHint {
            ln_amplitude: hint.ln_amplitude + shift,
            ..hint
        }))
    }

    /// Learns ∂ln a/∂ε of data set i from its profile `p` solved at (ε, q0*) against the
    /// cached one: the root moves by (∂ln a/∂ε) Δε + Δln q0*/slope (a shot from the top does
    /// not depend on q0*, so ∂ln a/∂ln q0* = 1/slope exactly).
    fn learn(&self, i: usize, e: f64, p: &ModelProfile) {
        let cache = self.cache.borrow();
        let (ModelProfile::One(p), Some((e_base, _, ModelProfile::One(base)))) =
            (p, cache[i].as_ref())
        else {
            return;
        };
        let (Some(now), Some(then)) = (p.root_hint(), base.root_hint()) else {
            return;
        };
        let de = e - f64::from_bits(*e_base);
        if de == 0.0 {
            return;
        }
        if !self.study.datasets[i].fits_heat_input() {
            return;
        }
        let dq = (now.ln_heat_input - then.ln_heat_input) / then.slope;
        let slope = (now.ln_amplitude - then.ln_amplitude - dq) / de;
        if slope.is_finite() {
            self.restitution_slope.borrow_mut()[i] = Some(slope);
        }
    }

    /// The profiles the points `xs` need that are not cached, each solved once and all in
    /// parallel (rayon), each warm-started from its data set's cached profile, so that they do
    /// not depend on the number of threads; keyed by (data set, ε bits, q0* bits). One point
    /// needs at most one solve per data set, the points of a Jacobian 2 per free ε and q0*.
    fn solve_missing(&self, xs: &[Vec<f64>]) -> Vec<(SolveKey, Result<ModelProfile, ModelError>)> {
        use rayon::prelude::*;
        let cache = self.cache.borrow();
        let mut needed: Vec<SolveKey> = Vec::new();
        for x in xs {
            for (i, at) in self.layout.iter().enumerate() {
                let key = (i, x[0].to_bits(), at.heat_input.map(|j| x[j].to_bits()));
                let cached = cache[i]
                    .as_ref()
                    .is_some_and(|(e, q0, _)| (*e, *q0) == (key.1, key.2));
                if !cached && !needed.contains(&key) {
                    needed.push(key);
                }
            }
        }
        drop(cache);
        let hints: Vec<Option<WarmStart>> = needed
            .iter()
            .map(|&(i, e, _)| self.warm_start(i, f64::from_bits(e)))
            .collect();
        let mut closures: Vec<(u64, ClosureResult)> = Vec::new();
        for &(i, e, q0) in &needed {
            if !closures.iter().any(|(bits, _)| *bits == e) {
                closures.push((
                    e,
                    self.closure_at(i, f64::from_bits(e), q0.map(f64::from_bits)),
                ));
            }
        }
        let (study, options) = (self.study, &self.options);
        let solved: Vec<_> = needed
            .par_iter()
            .zip(&hints)
            .map(|(&(i, e, q0), hint)| {
                let point = (i, f64::from_bits(e), q0.map(f64::from_bits));
                let profile = match closures.iter().find(|(bits, _)| *bits == e) {
                    Some((_, Ok(c))) => solve_dataset(study, options, c.as_ref(), point, hint),
                    Some((_, Err(err))) => Err(err.clone()),
                    None => Err(ModelError::new("no closure at this restitution")),
                };
                ((i, e, q0), profile)
            })
            .collect();
        self.profiles_solved
            .set(self.profiles_solved.get() + solved.len());
        for ((i, e, _), profile) in &solved {
            if let Ok(p) = profile {
                self.learn(*i, f64::from_bits(*e), p);
            }
        }
        solved
    }

    /// The residuals at x, with each data set's profile from `solved` or the cache; counted
    /// and reported as one evaluation.
    fn residuals_from(
        &self,
        x: &[f64],
        out: &mut [f64],
        solved: &[(SolveKey, Result<ModelProfile, ModelError>)],
    ) -> Result<(), ModelError> {
        self.evaluations.set(self.evaluations.get() + 1);
        let profile = |i: usize, e: f64, q0: Option<f64>| {
            let key = (i, e.to_bits(), q0.map(f64::to_bits));
            match solved.iter().find(|(k, _)| *k == key) {
                Some((_, profile)) => profile.clone(),
                None => self.profile(i, e, q0),
            }
        };
        let result = self.residuals_with(x, out, profile);
        self.report();
        result
    }

    /// The residuals at x, with data set i's profile at (ε, q0) from `profile(i, ε, q0)`.
    fn residuals_with(
        &self,
        x: &[f64],
        out: &mut [f64],
        profile: impl Fn(usize, f64, Option<f64>) -> Result<ModelProfile, ModelError>,
    ) -> Result<(), ModelError> {
        let e = x[0];
        let mut k = 0;
        for (i, d) in self.study.datasets.iter().enumerate() {
            let at = self.layout[i];
            let (q0, z0) = (at.heat_input.map(|j| x[j]), x[at.floor]);
            let scale = at.density_scale.map_or(1.0, |j| x[j]);
            let profile = profile(i, e, q0)?;
            for j in 0..d.data.z.len() {
                let (n, t) = model_at(&profile, d.data.z[j], z0).ok_or_else(|| {
                    ModelError::new(format!(
                        "data set `{}`: height {} outside the model",
                        d.name, d.data.z[j]
                    ))
                })?;
                let sn = d.data.n_err.as_ref().map_or(1.0, |s| s[j]);
                let st = d.data.t_err.as_ref().map_or(1.0, |s| s[j]);
                out[k] = (scale * n - d.data.n[j]) / sn;
                out[k + 1] = (t - d.data.t[j]) / st;
                k += 2;
            }
        }
        Ok(())
    }

    fn report(&self) {
        if let Some(report) = self.progress {
            report(&FitProgress {
                closure: self.template.name(),
                evaluations: self.evaluations.get(),
                profiles: self.profiles_solved.get(),
                elapsed: self.started.elapsed(),
            });
        }
    }
}

/// A data set's cached profile: (ε bits, q0* bits or None from the floor, the profile).
type Cached = (u64, Option<u64>, ModelProfile);

/// A profile solve of the study model: (data set, ε bits, q0* bits; None from the floor).
type SolveKey = (usize, u64, Option<u64>);

/// The fitted closure rebuilt at some restitution, or why it cannot be.
type ClosureResult = Result<Box<dyn Closure>, ModelError>;

/// "data set `NAME` (ε = …, q0* = …)", the context of a model error.
fn context(study: &Study, i: usize, e: f64, q0: Option<f64>) -> String {
    let name = &study.datasets[i].name;
    match q0 {
        Some(q0) => format!("data set `{name}` (ε = {e}, q0* = {q0})"),
        None => format!("data set `{name}` (ε = {e}, q0* from its floor condition)"),
    }
}

/// A warm start the fit keeps for a solve: owned, so that solves on other threads can use it.
#[derive(Clone, Debug)]
enum WarmStart {
    Root(RootHint),
    Profile(Box<ModelProfile>),
}

/// Data set i's bed solved at q0 with `closure` (at ε) in the study's temperature model, from
/// the warm start `near`: needs only the study's immutable parts, so that solves run on
/// several threads.
fn solve_dataset(
    study: &Study,
    options: &ProfileOptions,
    closure: &dyn Closure,
    (i, e, q0): (usize, f64, Option<f64>),
    near: &Option<WarmStart>,
) -> Result<ModelProfile, ModelError> {
    let near = near.as_ref().map(|w| match w {
        WarmStart::Root(hint) => Near::Root(*hint),
        WarmStart::Profile(p) => Near::Profile(p),
    });
    let bed = &study.datasets[i].bed;
    match q0 {
        Some(q0) => bed.with_drive(Drive::HeatInput(q0)),
        None => Ok(bed.clone()),
    }
    .and_then(|bed| {
        study
            .temperature_model
            .solve_near(closure, &study.sinks, &bed, options, near)
    })
    .map_err(|err| ModelError::with_source(context(study, i, e, q0), err))
}

impl Model for StudyModel<'_> {
    fn residual_count(&self) -> usize {
        self.study.datasets.iter().map(|d| 2 * d.data.z.len()).sum()
    }

    /// One point: the data sets' profiles that are not cached are solved in parallel and
    /// become the cache (the warm starts of what follows).
    fn residuals(&self, x: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
        let solved = self.solve_missing(std::slice::from_ref(&x.to_vec()));
        let mut cache = self.cache.borrow_mut();
        for ((i, e, q0), profile) in &solved {
            if let Ok(p) = profile {
                cache[*i] = Some((*e, *q0, p.clone()));
            }
        }
        drop(cache);
        self.residuals_from(x, out, &solved)
    }

    /// The points of a finite-difference Jacobian: every profile they need that is not cached
    /// is solved once, all of them in parallel; the cache keeps the base point's profiles.
    fn residuals_batch(
        &self,
        xs: &[Vec<f64>],
        outs: &mut [Vec<f64>],
    ) -> Vec<Result<(), ModelError>> {
        let solved = self.solve_missing(xs);
        xs.iter()
            .zip(outs.iter_mut())
            .map(|(x, out)| self.residuals_from(x, out, &solved))
            .collect()
    }

    fn difference(&self) -> Difference {
        Difference::Central {
            rel: FD_STEP,
            floor: 1e-2,
        }
    }
}

/// A fitted study for one closure.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct StudyFit {
    /// Closure name.
    pub closure: String,
    /// The closure fitted, at the fitted ε (every other field as given).
    pub fitted_closure: std::sync::Arc<dyn Closure>,
    /// Whether the fit was weighted by the data's error bars.
    pub weighted: bool,
    /// The fit.
    pub result: FitResult,
    /// Profiles solved.
    pub profiles_solved: usize,
    /// The fitted model profile of each data set (for plots and residuals).
    pub profiles: Vec<ModelProfile>,
    /// Where each data set's parameters sit in `result.parameters`.
    pub layout: Vec<DatasetParameters>,
    /// What makes the fit's numbers doubtful, one short sentence each (empty when nothing
    /// does): no convergence, parameters at a bound, parameters the data do not determine, a χ²
    /// that rejects the model (p < [`REJECTING_P_VALUE`]), profiles outside the closure's range
    /// of validity.
    pub warnings: Vec<String>,
}

/// How often a study fit restarts from a lower χ² found by the profile-likelihood search.
pub const PROFILE_RESTARTS: usize = 3;

/// A profile-likelihood half-width differing from s σ by more than this factor (either way)
/// means χ² is not quadratic over the parameter's uncertainty.
pub const NON_QUADRATIC_RATIO: f64 = 1.5;

/// A weighted fit whose χ² p-value lies below this rejects the model.
pub const REJECTING_P_VALUE: f64 = 1e-3;

/// The warnings of a fit result and its profiles (see [`StudyFit::warnings`]).
fn fit_warnings(study: &Study, result: &FitResult, profiles: &[ModelProfile]) -> Vec<String> {
    let mut w = Vec::new();
    if !result.converged {
        w.push(format!(
            "the optimizer did not converge ({:?})",
            result.termination
        ));
    }
    if result.stats.failed_trials > 0 {
        w.push(format!(
            "the model could not be evaluated at {} trial steps (the fit stayed where it is defined)",
            result.stats.failed_trials
        ));
    }
    for p in result.parameters.iter().filter(|p| p.at_bound) {
        w.push(format!("{} = {} is at its bound", p.name, p.value));
    }
    if !result.undetermined.is_empty() {
        w.push(format!(
            "the covariance is singular: the data do not determine {}",
            result.undetermined.join(", ")
        ));
    }
    if let Some(p) = result.p_value.filter(|p| *p < REJECTING_P_VALUE) {
        let p = if p > 0.0 {
            format!("p = {p:.1e}")
        } else {
            "p < 1e-300".to_owned()
        };
        w.push(format!(
            "χ² = {:.4} for {} degrees of freedom rejects the model ({p})",
            result.chi2, result.dof
        ));
    }
    w.extend(interval_warnings(result));
    // each validity warning once, with the data sets it concerns
    let mut validity: Vec<(&str, Vec<&str>)> = Vec::new();
    for (d, profile) in study.datasets.iter().zip(profiles) {
        for v in profile.warnings() {
            match validity.iter_mut().find(|(text, _)| text == v) {
                Some((_, names)) => names.push(&d.name),
                None => validity.push((v, vec![&d.name])),
            }
        }
    }
    for (text, names) in validity {
        w.push(format!("{}: {text}", names.join(", ")));
    }
    w
}

/// The warnings of the profile-likelihood intervals: restarts from a lower χ², intervals left
/// open, half-widths far from s σ.
fn interval_warnings(result: &FitResult) -> Vec<String> {
    let mut w = Vec::new();
    if result.stats.restarts > 0 {
        w.push(format!(
            "the profile-likelihood search found a lower χ² and the fit was restarted there \
             ({} time{}): the χ² surface has more than one minimum",
            result.stats.restarts,
            if result.stats.restarts == 1 { "" } else { "s" }
        ));
    }
    for p in &result.parameters {
        let Some(iv) = &p.interval else { continue };
        for (end, limit) in [("lower", iv.lower), ("upper", iv.upper)] {
            let why = match limit {
                Limit::Found(_) => continue,
                Limit::Bound(b) => format!("reaches the bound {b}"),
                Limit::ModelFails(v) => format!("reaches {v}, beyond which the model fails"),
                Limit::Unreached(v) => format!("is still open at {v}"),
            };
            w.push(format!(
                "{}: the {end} end of the {} σ profile-likelihood interval {why}",
                p.name, iv.sigmas
            ));
        }
        let Some(sigma) = p.stderr else { continue };
        let wald = iv.sigmas * sigma;
        let (below, above) = (p.value - iv.lower.value(), iv.upper.value() - p.value);
        let far = |h: f64| h > NON_QUADRATIC_RATIO * wald || h * NON_QUADRATIC_RATIO < wald;
        if far(below) || far(above) {
            w.push(format!(
                "{}: χ² is not quadratic over its uncertainty (profile interval −{below:.3e} \
                 +{above:.3e} against ±{wald:.3e} from the standard error): quote the interval",
                p.name
            ));
        }
    }
    w
}

impl StudyFit {
    /// The fitted q0* of data set `i`, or for a data set with a floor condition the q0* its
    /// fitted profile takes from the floor.
    pub fn heat_input(&self, i: usize) -> f64 {
        self.layout[i].heat_input.map_or_else(
            || self.profiles[i].heat_input(),
            |j| self.result.parameters[j].value,
        )
    }

    /// [`StudyFit::heat_input`] with its standard error (None where the covariance gives none,
    /// and for a q0* from the floor condition, which is not fitted).
    pub fn heat_input_estimate(&self, i: usize) -> (f64, Option<f64>) {
        match self.layout[i].heat_input {
            Some(j) => (
                self.result.parameters[j].value,
                self.result.parameters[j].stderr,
            ),
            None => (self.heat_input(i), None),
        }
    }

    /// The fitted floor z0 of data set `i`, in the data's height origin.
    pub fn floor(&self, i: usize) -> f64 {
        self.result.parameters[self.layout[i].floor].value
    }

    /// The fitted density scale of data set `i` (data units per n*; 1 when not normalized).
    pub fn density_scale(&self, i: usize) -> f64 {
        self.layout[i]
            .density_scale
            .map_or(1.0, |j| self.result.parameters[j].value)
    }
}

/// The fraction of the start model's mass that the measured heights of data set `i` hold.
fn measured_mass_fraction(
    model: &StudyModel<'_>,
    study: &Study,
    i: usize,
    start: &[Parameter],
) -> Result<f64, ModelError> {
    let (d, at) = (&study.datasets[i], study.layout()[i]);
    let (e, q0, z0) = (
        start[0].value,
        at.heat_input.map(|j| start[j].value),
        start[at.floor].value,
    );
    let profile = model.profile(i, e, q0)?;
    let mass_at = |z: f64| {
        let zz = (z - z0).clamp(0.0, profile.resolved_top_height());
        profile.column_mass_at(zz).unwrap_or(0.0)
    };
    let lo = d.data.z.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = d.data.z.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    Ok((mass_at(lo) - mass_at(hi)) / d.bed.area_density())
}

/// Why a study fit failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StudyFitError {
    /// The study cannot be fitted as set up.
    #[error(transparent)]
    Setup(#[from] StudyError),
    /// The fit failed.
    #[error(transparent)]
    Fit(#[from] FitError),
}

/// Fits a study with its own closure or another by name; `progress` is called after every
/// residual evaluation.
pub fn fit_study(
    study: &Study,
    closure_name: Option<&str>,
    progress: Option<&ProgressFn<'_>>,
) -> Result<StudyFit, StudyFitError> {
    let model = StudyModel::new(study, closure_name)?.with_progress(progress);
    let options = study.fit_options();
    let start = study.parameters()?;
    let model_error = |at: &str, source| FitError::Model {
        at: at.into(),
        source,
    };
    for (i, d) in study.datasets.iter().enumerate() {
        if d.normalize {
            let fraction = measured_mass_fraction(&model, study, i, &start)
                .map_err(|e| model_error("the start values", e))?;
            if fraction < MIN_NORMALIZABLE_MASS {
                return Err(StudyError::TooLittleMass {
                    dataset: d.name.clone(),
                    fraction,
                }
                .into());
            }
        }
    }
    let result = match study.profile_intervals {
        Some(sigmas) => {
            let intervals = IntervalOptions {
                sigmas,
                ..IntervalOptions::default()
            };
            profile_fit(&model, &start, &options, &intervals, PROFILE_RESTARTS)?
        }
        None => fit(&model, &start, &options)?,
    };
    let e = result.parameters[0].value;
    let layout = study.layout();
    let profiles = layout
        .iter()
        .enumerate()
        .map(|(i, at)| model.profile(i, e, at.heat_input.map(|j| result.parameters[j].value)))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| model_error("the best fit", e))?;
    let fitted = model
        .closure()
        .with_restitution(e)
        .map_err(|err| model_error("the best fit", ModelError::with_source("the best fit", err)))?;
    let warnings = fit_warnings(study, &result, &profiles);
    Ok(StudyFit {
        warnings,
        closure: model.closure().name().to_owned(),
        fitted_closure: fitted.into(),
        weighted: study.weighted(),
        result,
        profiles_solved: model.profiles_solved(),
        profiles,
        layout,
    })
}
