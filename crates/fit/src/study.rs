//! The study's joint profile fit (Huan et al. 2004, §V.B): per data set a floor height z0 and a
//! heat input q0*, one restitution ε shared by all, any closure.
//!
//! Study file (TOML); relative paths are relative to the study file:
//!
//! ```toml
//! closure = { type = "garzo-dufty", restitution = 0.9 }   # start value of the shared ε
//! fit = ["restitution"]                                    # shared parameters to fit
//! tolerance = 1e-10                                        # profile tolerance (optional)
//! [[dataset]]
//! name = "N60 G15"
//! file = "n60g15.csv"
//! area_density = 3.42
//! normalize = true          # rescale n so that ∫ n dz = n_A
//! heat_input = 3.0          # start value
//! floor = 0.0               # start value of z0
//! ```
//!
//! Residuals: (model − data)/σ for n* and T* at every measured height, the model evaluated at
//! z − z0 (clamped to the floor below it). σ are the data's one-sigma columns; without them the
//! fit is unweighted (σ = 1) and says so.
//!
//! Jacobian: central finite differences with step 1e-4 |x| (`FD_STEP`). The profile is computed
//! to relative accuracy `tolerance` (1e-10 by default), so the difference quotient carries an
//! error of about tolerance/step = 1e-6 relative from the profile plus step² = 1e-8 from
//! truncation — far below the statistical errors. Sensitivity equations would need the
//! variational equations through the shooting on the top amplitude for every closure; with a
//! profile costing about half a millisecond, differences are the simpler and closure-agnostic
//! choice. Profiles are cached per data set, so a step in z0 alone costs no solve.

use crate::data::{DataError, ProfileData};
use crate::fit::{FitError, FitOptions, FitResult, fit};
use crate::model::{Difference, Model, ModelError};
use crate::params::Parameter;
use crate::synth::model_at;
use granhydro_closures::{Closure, PairCorrelation, closure_like};
use granhydro_integrator::profile::{Profile, ProfileOptions, solve};
use serde::Deserialize;
use std::cell::{Cell, RefCell};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Relative finite-difference step of the profile fit.
pub const FD_STEP: f64 = 1e-4;

/// Why a study could not be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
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
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    closure: Box<dyn Closure>,
    #[serde(default)]
    fit: Vec<String>,
    #[serde(default)]
    tolerance: Option<f64>,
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
    heat_input: f64,
    #[serde(default)]
    floor: f64,
}

/// One data set of a study.
#[derive(Clone, Debug)]
pub struct Dataset {
    /// Name (parameter prefix).
    pub name: String,
    /// n_A*.
    pub area_density: f64,
    /// Start value of q0*.
    pub heat_input: f64,
    /// Start value of z0.
    pub floor: f64,
    /// The measurements.
    pub data: ProfileData,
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
    /// The data sets.
    pub datasets: Vec<Dataset>,
}

impl Study {
    /// Reads a study file and its data files.
    pub fn load(path: &Path) -> Result<Study, StudyError> {
        let file = path.display().to_string();
        let bad = |message: String| StudyError::File {
            file: file.clone(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read: {e}")))?;
        let spec: StudyFile =
            toml::from_str(&text).map_err(|e| bad(e.to_string().trim_end().to_owned()))?;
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
        if spec.dataset.is_empty() {
            return Err(bad("no [[dataset]] given".into()));
        }
        let dir = path.parent().unwrap_or(Path::new("."));
        let mut datasets = Vec::new();
        for d in spec.dataset {
            if !(d.area_density.is_finite() && d.area_density > 0.0) {
                return Err(bad(format!(
                    "dataset `{}`: area_density must be finite and > 0, got {}",
                    d.name, d.area_density
                )));
            }
            if !(d.heat_input.is_finite() && d.heat_input > 0.0) {
                return Err(bad(format!(
                    "dataset `{}`: heat_input must be finite and > 0, got {}",
                    d.name, d.heat_input
                )));
            }
            if !d.floor.is_finite() {
                return Err(bad(format!("dataset `{}`: floor must be finite", d.name)));
            }
            let data_path = if d.file.is_absolute() {
                d.file.clone()
            } else {
                dir.join(&d.file)
            };
            let mut data = ProfileData::read(&data_path)?;
            if d.normalize {
                data.normalize(d.area_density);
            }
            datasets.push(Dataset {
                name: d.name,
                area_density: d.area_density,
                heat_input: d.heat_input,
                floor: d.floor,
                data,
            });
        }
        Ok(Study {
            closure: spec.closure,
            fit_restitution,
            tolerance: spec.tolerance.unwrap_or(1e-10),
            datasets,
        })
    }

    /// Whether every data set carries both error columns (a weighted fit).
    pub fn weighted(&self) -> bool {
        self.datasets
            .iter()
            .all(|d| d.data.n_err.is_some() && d.data.t_err.is_some())
    }

    /// The fit parameters: `restitution`, then `NAME/heat_input`, `NAME/floor` per data set.
    pub fn parameters(&self) -> Vec<Parameter> {
        let e = self.closure.restitution();
        let mut p = vec![Parameter::new("restitution", e).bounded(Some(0.05), Some(0.9999))];
        if !self.fit_restitution {
            p[0] = Parameter::new("restitution", e).fixed();
        }
        for d in &self.datasets {
            p.push(
                Parameter::new(format!("{}/heat_input", d.name), d.heat_input)
                    .bounded(Some(1e-9), None),
            );
            p.push(Parameter::new(format!("{}/floor", d.name), d.floor));
        }
        p
    }
}

/// The study as a least-squares [`Model`] for one closure.
pub struct StudyModel<'a> {
    study: &'a Study,
    closure_name: String,
    pair_correlation: Option<PairCorrelation>,
    options: ProfileOptions,
    cache: RefCell<Vec<Option<(u64, u64, Profile)>>>,
    evaluations: Cell<usize>,
    profiles_solved: Cell<usize>,
    started: Instant,
    progress: bool,
}

impl<'a> StudyModel<'a> {
    /// The model with the study's own closure, or another one by name (same ε start and pair
    /// correlation).
    pub fn new(study: &'a Study, closure_name: Option<&str>) -> Self {
        StudyModel {
            study,
            closure_name: closure_name.unwrap_or(study.closure.name()).to_owned(),
            pair_correlation: study.closure.pair_correlation(),
            options: ProfileOptions::with_tolerance(study.tolerance),
            cache: RefCell::new(vec![None; study.datasets.len()]),
            evaluations: Cell::new(0),
            profiles_solved: Cell::new(0),
            started: Instant::now(),
            progress: std::io::stderr().is_terminal(),
        }
    }

    /// Turns the progress line on stderr (shown after the fit has run for a second) on or off.
    pub fn with_progress(mut self, on: bool) -> Self {
        self.progress = on;
        self
    }

    /// The closure at restitution ε.
    pub fn closure(&self, e: f64) -> Result<Box<dyn Closure>, ModelError> {
        closure_like(&self.closure_name, e, self.pair_correlation)
            .map_err(|e| ModelError(e.to_string()))
    }

    /// Profiles solved so far (cache misses).
    pub fn profiles_solved(&self) -> usize {
        self.profiles_solved.get()
    }

    /// The profile of data set `i` at (ε, q0), cached.
    pub fn profile(&self, i: usize, e: f64, q0: f64) -> Result<Profile, ModelError> {
        let key = (e.to_bits(), q0.to_bits());
        if let Some((a, b, p)) = &self.cache.borrow()[i]
            && (*a, *b) == key
        {
            return Ok(p.clone());
        }
        let d = &self.study.datasets[i];
        let closure = self.closure(e)?;
        let p = solve(closure.as_ref(), d.area_density, q0, &self.options).map_err(|err| {
            ModelError(format!(
                "data set `{}` (ε = {e}, q0* = {q0}): {err}",
                d.name
            ))
        })?;
        self.profiles_solved.set(self.profiles_solved.get() + 1);
        self.cache.borrow_mut()[i] = Some((key.0, key.1, p.clone()));
        Ok(p)
    }

    fn report(&self) {
        let n = self.evaluations.get();
        let t = self.started.elapsed().as_secs_f64();
        if self.progress && t > 1.0 {
            eprint!(
                "\r  fitting {}: {n} model evaluations, {} profiles, {t:.1} s",
                self.closure_name,
                self.profiles_solved.get()
            );
        }
    }

    /// Ends the progress line (if one was shown).
    pub fn finish_progress(&self) {
        if self.progress && self.started.elapsed().as_secs_f64() > 1.0 {
            eprintln!();
        }
    }
}

impl Model for StudyModel<'_> {
    fn residual_count(&self) -> usize {
        self.study.datasets.iter().map(|d| 2 * d.data.z.len()).sum()
    }

    fn residuals(&self, x: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
        self.evaluations.set(self.evaluations.get() + 1);
        let e = x[0];
        let mut k = 0;
        for (i, d) in self.study.datasets.iter().enumerate() {
            let (q0, z0) = (x[1 + 2 * i], x[2 + 2 * i]);
            let profile = self.profile(i, e, q0)?;
            for j in 0..d.data.z.len() {
                let (n, t) = model_at(&profile, d.data.z[j], z0).ok_or_else(|| {
                    ModelError(format!(
                        "data set `{}`: height {} outside the model",
                        d.name, d.data.z[j]
                    ))
                })?;
                let sn = d.data.n_err.as_ref().map_or(1.0, |s| s[j]);
                let st = d.data.t_err.as_ref().map_or(1.0, |s| s[j]);
                out[k] = (n - d.data.n[j]) / sn;
                out[k + 1] = (t - d.data.t[j]) / st;
                k += 2;
            }
        }
        self.report();
        Ok(())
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
pub struct StudyFit {
    /// Closure name.
    pub closure: String,
    /// Whether the fit was weighted by the data's error bars.
    pub weighted: bool,
    /// The fit.
    pub result: FitResult,
    /// Profiles solved.
    pub profiles_solved: usize,
    /// The fitted model profile of each data set (for plots and residuals).
    pub profiles: Vec<Profile>,
}

/// Fits a study with its own closure or another by name.
pub fn fit_study(
    study: &Study,
    closure_name: Option<&str>,
    progress: bool,
) -> Result<StudyFit, FitError> {
    let model = StudyModel::new(study, closure_name).with_progress(progress);
    let options = FitOptions {
        ftol: 1e-10,
        xtol: 1e-8,
        gtol: 0.0,
        max_iterations: 200,
        max_evaluations: 2000,
        absolute_sigma: study.weighted(),
    };
    let result = fit(&model, &study.parameters(), &options);
    model.finish_progress();
    let result = result?;
    let e = result.parameters[0].value;
    let profiles = (0..study.datasets.len())
        .map(|i| model.profile(i, e, result.parameters[1 + 2 * i].value))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|ModelError(m)| FitError::Model {
            at: "the best fit".into(),
            message: m,
        })?;
    Ok(StudyFit {
        closure: model.closure_name.clone(),
        weighted: study.weighted(),
        result,
        profiles_solved: model.profiles_solved(),
        profiles,
    })
}
