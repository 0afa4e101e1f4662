//! The theory comparison against the event-driven simulation: granhydro's hydrodynamic
//! closures judged on simulated beds whose every parameter is known.
//!
//! From the cached outputs of `granhydro simulate` (one directory per bed) it picks the
//! heights a hydrodynamic fit may take ([`SimBed::fitted_bins`], the rule in [`bed`]), builds
//! a study per group of beds, fits every closure jointly with ε free and fixed at the truth,
//! ranks the closures bed by bed by their share of χ², predicts each bed's profile from the
//! simulated heat input with nothing fitted ([`fit`]), tries other height rules, and renders
//! `REPORT.md` with its figures and `report.json` ([`markdown`]).
//!
//! ```no_run
//! use granhydro_compare::{ReportSpec, compare};
//! let spec = ReportSpec::load("examples/report/report.toml".as_ref())?;
//! let report = compare(&spec, &mut |line| eprintln!("{line}"))?;
//! for (path, bytes) in report.outputs()? {
//!     // REPORT.md, report.json, figures/*.svg and fits/GROUP/*: write them under a directory
//!     println!("{} ({} bytes)", path.display(), bytes.len());
//! }
//! # Ok::<(), granhydro_compare::CompareError>(())
//! ```
//!
//! Report file (TOML; paths relative to it):
//!
//! ```toml
//! simulations = "sim"        # sim/NAME.toml: the simulation file of bed NAME
//! data = "data"              # data/NAME/: its `granhydro simulate --output`
//! knudsen_max = 0.5          # the fit's upper bound on the local Knudsen number
//! start_restitution = 0.9    # start value of the fitted ε
//! closures = ["garzo-dufty"] # default: every registered closure
//! [[group]]                  # beds fitted jointly (one shared ε): the same true ε
//! name = "study"
//! title = "The study's four beds"
//! beds = ["n45g15", "n60g15", "n80g15", "n60g18"]
//! [nmr]                      # the virtual NMR at several Δt on one bed (optional)
//! beds = ["n60g15-dt0.69", "n60g15"]
//! [seeds]                    # two runs of one bed with different seeds (optional)
//! beds = ["n60g15", "n60g15-seed2"]   # the second needs no simulation file
//! ```
//!
//! A top-level `notes = "FILE.md"` (before the tables) is appended to REPORT.md as written: a
//! discussion by hand of the committed numbers. Group and bed names become file names of the
//! outputs (`fits/GROUP/BED.csv`), so each must be a plain file name.
//!
//! # Features
//!
//! `plot` (default) draws the report's figures with `granhydro-plot`; without it
//! [`Report::outputs`] fails with the plot crate's `Unavailable` error.

pub mod bed;
pub mod fit;
mod floor;
pub mod markdown;
mod spec;
mod thermal;

pub use bed::{
    Bin, FloorState, Observable, PACKING_FRACTION, SimBed, Thermal, VelocitySlice, read_summary,
};
pub use fit::{ClosureFit, FittedGroup, Predicted, PredictionError, VariantFit, VariantResult};
pub use spec::{GroupSpec, ReportSpec};

use granhydro_fit::data::ProfileData;
use granhydro_fit::study::Study;
use std::fmt;
use std::path::{Path, PathBuf};

/// Why a comparison failed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CompareError {
    /// A report file, a simulation file or a simulation output is wrong; the message names
    /// the file and says what is valid.
    Input(String),
    /// The comparison cannot be made from these outputs (too few heights pass the fit's rule,
    /// a figure could not be drawn); the message names the cause.
    Numerical(String),
}

impl fmt::Display for CompareError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CompareError::Input(m) | CompareError::Numerical(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for CompareError {}

impl From<granhydro_plot::PlotError> for CompareError {
    fn from(e: granhydro_plot::PlotError) -> Self {
        match e {
            granhydro_plot::PlotError::Failed(_) => CompareError::Numerical(e.to_string()),
            _ => CompareError::Input(e.to_string()),
        }
    }
}

/// A group of beds and everything fitted to it.
pub struct Group {
    /// Its name (a file stem).
    pub name: String,
    /// Its title.
    pub title: String,
    /// The beds.
    pub beds: Vec<SimBed>,
    /// The fitted bins of each bed (indices into its profile).
    pub fitted: Vec<Vec<usize>>,
    /// The study with ε free and with ε fixed at the truth.
    pub free: Study,
    pub fixed: Study,
    /// The fits of every closure, ε free and fixed.
    pub fits_free: Vec<ClosureFit>,
    pub fits_fixed: Vec<ClosureFit>,
    /// The fits of every closure with ε free in the model with the beds' side wall
    /// (docs/physics/sinks.md eq. (S5); `study-wall.toml`), or why there are none (beds in
    /// different tubes, or without one).
    pub fits_wall: Result<Vec<ClosureFit>, String>,
    /// On the thermal temperature only (`None` on the all-phase one, which holds the
    /// compression wave no steady model describes): the fits of every closure with ε free in
    /// the model with the side wall and two temperatures (docs/physics/two-temperature.md;
    /// `study-two.toml`), or why there are none.
    pub fits_two: Option<Result<Vec<ClosureFit>, String>>,
    /// Per closure, per bed: the prediction from the simulated heat input.
    pub predictions: Vec<Vec<Result<Predicted, String>>>,
    /// Per model variant ([`fit::VARIANTS`]), per closure, per bed: the prediction's RMS
    /// relative deviations of n and T over the bed's fitted heights.
    pub prediction_errors: Vec<Vec<Vec<Result<PredictionError, String>>>>,
    /// The joint fits under other height rules.
    pub variants: Vec<VariantFit>,
    /// Which temperature of the simulation the fits take.
    pub observable: Observable,
    /// Where the study files go, relative to the report's directory: `fits/NAME` (all-phase
    /// temperature) or `fits/NAME/thermal`.
    pub fits_dir: PathBuf,
    /// The files `granhydro fit` reproduces the fits from, under `fits_dir`: (file name,
    /// text): each bed's fitted heights, `study.toml` (ε free), `study-fixed.toml`.
    pub fit_files: Vec<(String, String)>,
    /// The same comparison on the thermal temperature (`None` for the thermal group itself,
    /// and for outputs without phase-resolved profiles). Rule variants are tried on the
    /// all-phase temperature only.
    pub thermal: Option<Box<Group>>,
}

impl Group {
    /// The group and its thermal twin, if any.
    pub fn with_thermal(&self) -> impl Iterator<Item = &Group> {
        std::iter::once(self).chain(self.thermal.as_deref())
    }
}

/// Everything the report says.
pub struct Report {
    /// The bound on the local Knudsen number.
    pub knudsen_max: f64,
    /// The closures compared.
    pub closures: Vec<String>,
    /// The groups.
    pub groups: Vec<Group>,
    /// The NMR series (beds with their Δt), and their velocity slices read when needed.
    pub nmr: Vec<(SimBed, PathBuf)>,
    /// Two seeds of one bed.
    pub seeds: Option<(SimBed, SimBed)>,
    /// Where each bed's cached outputs are.
    pub data: PathBuf,
    /// Text appended to REPORT.md as written (the `notes` file: a discussion by hand).
    pub notes: Option<String>,
}

impl Report {
    /// `report.json`: the bound on the Knudsen number and per group its beds, fits and
    /// predictions.
    pub fn to_json(&self) -> serde_json::Value {
        markdown::json(self)
    }

    /// Every file of the report, relative to its output directory, in the order they are
    /// best written: `fits/GROUP/*` (the studies `granhydro fit` reproduces), `figures/*.svg`,
    /// `REPORT.md`, `report.json` (the pretty-printed [`Report::to_json`]).
    pub fn outputs(&self) -> Result<Vec<(PathBuf, Vec<u8>)>, CompareError> {
        let mut out = Vec::new();
        for g in self.groups.iter().flat_map(Group::with_thermal) {
            for (name, text) in &g.fit_files {
                out.push((g.fits_dir.join(name), text.clone().into_bytes()));
            }
        }
        let (md, figures) = markdown::markdown(self)?;
        for (name, svg) in figures {
            out.push((Path::new("figures").join(name), svg.into_bytes()));
        }
        out.push(("REPORT.md".into(), md.into_bytes()));
        let json = serde_json::to_string_pretty(&self.to_json())
            .map_err(|e| CompareError::Numerical(e.to_string()))?;
        out.push(("report.json".into(), json.into_bytes()));
        Ok(out)
    }
}

impl serde::Serialize for Report {
    /// As [`Report::to_json`].
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.to_json().serialize(serializer)
    }
}

/// Runs the comparison of a report file: reads every bed, fits every group, reads the NMR
/// series, the seed pair and the notes. `progress` hears one line per group as its fits
/// start (they take seconds).
pub fn compare(spec: &ReportSpec, progress: &mut dyn FnMut(&str)) -> Result<Report, CompareError> {
    let read = |name: &str, spec_name: &str| {
        SimBed::read(
            name,
            &spec.simulations.join(format!("{spec_name}.toml")),
            &spec.data.join(name),
        )
    };
    let mut groups = Vec::new();
    for g in &spec.groups {
        let beds = g
            .beds
            .iter()
            .map(|b| read(b, b))
            .collect::<Result<Vec<_>, _>>()?;
        progress(&format!(
            "report: fitting group `{}` ({} closures, ε free and fixed)",
            g.name,
            spec.closures.len()
        ));
        let thermal: Option<Vec<SimBed>> = beds
            .iter()
            .map(|b| b.observed(Observable::Thermal))
            .collect();
        let (mut group, predicted) = fit_group(g, beds, spec, Observable::AllPhase, None)?;
        if let Some(beds) = thermal {
            progress(&format!(
                "report: fitting group `{}` on the thermal temperature",
                g.name
            ));
            let (twin, _) = fit_group(g, beds, spec, Observable::Thermal, Some(&predicted))?;
            group.thermal = Some(Box::new(twin));
        }
        groups.push(group);
    }
    let nmr = spec
        .nmr
        .iter()
        .map(|b| Ok((read(b, b)?, spec.data.join(b))))
        .collect::<Result<Vec<_>, CompareError>>()?;
    let seeds = match &spec.seeds {
        Some((a, b)) => Some((read(a, a)?, read(b, a)?)),
        None => None,
    };
    let notes = match &spec.notes {
        Some(path) => Some(granhydro_experiment::table::read_input(path).map_err(|e| {
            CompareError::Input(format!(
                "{}: notes {}: {e}",
                spec.source.display(),
                path.display()
            ))
        })?),
        None => None,
    };
    Ok(Report {
        notes,
        knudsen_max: spec.knudsen_max,
        closures: spec.closures.clone(),
        groups,
        nmr,
        seeds,
        data: spec.data.clone(),
    })
}

/// The `[[sinks]]` table of a study of `beds` in the model with their side wall: the tube all
/// of them share, or why there is none.
fn side_wall_toml(beds: &[SimBed]) -> Result<String, String> {
    let tube = beds[0].tube;
    if beds.iter().any(|b| b.tube != tube) {
        return Err("the group's beds are in different tubes; a study has one set of sinks".into());
    }
    let wall = tube.ok_or_else(|| format!("bed `{}` has no side wall", beds[0].name))?;
    Ok(format!(
        "\n[[sinks]]\ntype = \"side-wall\"\ndiameter = {}\nrestitution = {}\n",
        wall.diameter(),
        wall.restitution()
    ))
}

/// A study file in the two-temperature model: `text` with the `temperature_model` key among
/// its top-level keys (before the first table).
fn two_temperature_study(text: &str) -> String {
    let key = "temperature_model = { type = \"two-temperature\" }\n";
    match text.find("\n[[") {
        Some(at) => format!("{}\n{key}{}", &text[..at], &text[at..]),
        None => format!("{text}{key}"),
    }
}

/// The study file of a group, ε fitted from `restitution` or fixed at it: the Garzó–Dufty
/// closure (every closure is fitted by name in turn), each bed's fitted heights as
/// `BED.csv`, its n_A* and simulated heat input, and the model's floor z0 =
/// [`fit::PREDICTED_FLOOR`].
fn study_text(
    group: &str,
    beds: &[SimBed],
    restitution: f64,
    fitted: bool,
    observable: Observable,
) -> String {
    let mut s = format!(
        "# Written by granhydro report: group `{group}`{}, ε {}. `granhydro fit` reproduces the \
         fit.\nclosure = {{ type = \"garzo-dufty\", restitution = {restitution} }}\nfit = [{}]\n",
        match observable {
            Observable::AllPhase => "",
            Observable::Thermal => " on the thermal temperature",
        },
        if fitted {
            "fitted"
        } else {
            "fixed at the simulation's"
        },
        if fitted { "\"restitution\"" } else { "" }
    );
    for b in beds {
        s.push_str(&format!(
            "\n[[dataset]]\nname = \"{0}\"\nfile = \"{0}.csv\"\narea_density = {1}\n\
             heat_input = {2}\nfloor = {3}\n",
            b.name,
            b.area_density(),
            b.floor.heat_input,
            fit::PREDICTED_FLOOR
        ));
    }
    s
}

/// Per model variant ([`fit::VARIANTS`]), per closure, per bed: the prediction with nothing
/// fitted at the true ε of the `fixed` study. Solved once for a group and scored against both
/// observables (the beds' n_A*, drive and tube do not depend on the observable); the solves
/// run in parallel.
type Predictions = Vec<Vec<Vec<Result<fit::PredictedProfile, String>>>>;

fn solve_predictions(spec: &ReportSpec, fixed: &Study, beds: &[SimBed]) -> Predictions {
    use rayon::prelude::*;
    let base = fixed.closure.as_ref();
    let jobs: Vec<(usize, usize, usize)> = (0..fit::VARIANTS.len())
        .flat_map(|v| {
            (0..spec.closures.len()).flat_map(move |c| (0..beds.len()).map(move |b| (v, c, b)))
        })
        .collect();
    let mut solved: Vec<Result<fit::PredictedProfile, String>> = jobs
        .par_iter()
        .map(|&(v, c, b)| {
            fit::predicted_profile(&spec.closures[c], base, &beds[b], fit::VARIANTS[v])
        })
        .collect::<Vec<_>>();
    let mut out: Predictions = Vec::new();
    for _ in fit::VARIANTS {
        let mut per_closure = Vec::new();
        for _ in &spec.closures {
            per_closure.push(solved.drain(..beds.len()).collect());
        }
        out.push(per_closure);
    }
    out
}

/// The prediction errors of `predicted` against `beds` (as their observable sees them) over
/// their `fitted` heights, indexed like `predicted`.
fn prediction_errors(
    predicted: &Predictions,
    beds: &[SimBed],
    fitted: &[Vec<usize>],
) -> Vec<Vec<Vec<Result<fit::PredictionError, String>>>> {
    predicted
        .iter()
        .map(|per_closure| {
            per_closure
                .iter()
                .map(|per_bed| {
                    per_bed
                        .iter()
                        .zip(beds.iter().zip(fitted))
                        .map(|(p, (b, f))| {
                            p.as_ref()
                                .map_err(Clone::clone)
                                .and_then(|p| fit::prediction_error(p, b, f))
                        })
                        .collect()
                })
                .collect()
        })
        .collect()
}

/// Each bed's fitted heights as the data file `BED.csv` of its study; an error for a bed with
/// fewer than three.
fn data_files(
    beds: &[SimBed],
    fitted: &[Vec<usize>],
    knudsen_max: f64,
) -> Result<Vec<(String, String)>, CompareError> {
    beds.iter()
        .zip(fitted)
        .map(|(b, f)| {
            if f.len() < 3 {
                return Err(CompareError::Numerical(format!(
                    "bed `{}`: only {} heights pass the fit's rule (above the floor's reach \
                     {:.2} d, Kn ≤ {knudsen_max}): simulate longer or relax knudsen_max",
                    b.name,
                    f.len(),
                    b.floor_reach(),
                )));
            }
            Ok((format!("{}.csv", b.name), b.fit_csv(f)))
        })
        .collect()
}

/// A group's study files (under `dir`: each bed's fitted heights and the studies) and the
/// studies read from them: ε free, ε fixed at the truth, with the side wall, and on the thermal
/// temperature with the wall and two temperatures.
struct GroupStudies {
    dir: PathBuf,
    fit_files: Vec<(String, String)>,
    free: Study,
    fixed: Study,
    wall: Result<Study, String>,
    two: Option<Result<Study, String>>,
}

fn group_studies(
    g: &GroupSpec,
    beds: &[SimBed],
    fitted: &[Vec<usize>],
    spec: &ReportSpec,
    observable: Observable,
) -> Result<GroupStudies, CompareError> {
    let truth = beds[0].restitution;
    let mut fit_files = data_files(beds, fitted, spec.knudsen_max)?;
    // the studies are read from the texts `fits/NAME/` will hold, so that `granhydro fit` on
    // those files fits exactly these data
    let dir = match observable {
        Observable::AllPhase => Path::new("fits").join(&g.name),
        Observable::Thermal => Path::new("fits").join(&g.name).join("thermal"),
    };
    let load = |text: &str, file: &str| -> Result<Study, CompareError> {
        let source = dir.join(file).display().to_string();
        Study::from_toml(text, &source, |data| {
            let name = data.to_string_lossy();
            let csv = fit_files.iter().find(|f| f.0 == name).ok_or_else(|| {
                granhydro_fit::study::StudyError::File {
                    file: source.clone(),
                    message: format!("no data file `{name}` among the group's beds"),
                }
            })?;
            let path = dir.join(name.as_ref()).display().to_string();
            Ok(ProfileData::parse(&csv.1, &path)?)
        })
        .map_err(|e| CompareError::Input(e.to_string()))
    };
    let free_text = study_text(&g.name, beds, spec.start_restitution, true, observable);
    let fixed_text = study_text(&g.name, beds, truth, false, observable);
    let free = load(&free_text, "study.toml")?;
    let fixed = load(&fixed_text, "study-fixed.toml")?;
    let wall_text = side_wall_toml(beds).map(|sinks| free_text.clone() + &sinks);
    let wall = wall_text
        .as_ref()
        .map_err(Clone::clone)
        .and_then(|text| load(text, "study-wall.toml").map_err(|e| e.to_string()));
    let two_text = match observable {
        Observable::AllPhase => None,
        Observable::Thermal => Some(wall_text.clone().map(|text| two_temperature_study(&text))),
    };
    let two = two_text.as_ref().map(|t| {
        t.as_ref()
            .map_err(Clone::clone)
            .and_then(|text| load(text, "study-two.toml").map_err(|e| e.to_string()))
    });
    fit_files.push(("study.toml".into(), free_text));
    fit_files.push(("study-fixed.toml".into(), fixed_text));
    fit_files.extend(wall_text.map(|text| ("study-wall.toml".into(), text)));
    fit_files.extend(
        two_text
            .and_then(Result::ok)
            .map(|text| ("study-two.toml".into(), text)),
    );
    Ok(GroupStudies {
        dir,
        fit_files,
        free,
        fixed,
        wall,
        two,
    })
}

/// A group's data files and study files (as `fits/NAME/` will hold them), its studies built
/// from them, and every fit.
fn fit_group(
    g: &GroupSpec,
    beds: Vec<SimBed>,
    spec: &ReportSpec,
    observable: Observable,
    predicted: Option<&Predictions>,
) -> Result<(Group, Predictions), CompareError> {
    let truth = beds[0].restitution;
    if beds.iter().any(|b| b.restitution != truth) {
        return Err(CompareError::Input(format!(
            "group `{}`: its beds share one fitted ε, so they must have the same true ε",
            g.name
        )));
    }
    let fitted: Vec<Vec<usize>> = beds
        .iter()
        .map(|b| b.fitted_bins(spec.knudsen_max))
        .collect();
    let GroupStudies {
        dir,
        fit_files,
        free,
        fixed,
        wall,
        two,
    } = group_studies(g, &beds, &fitted, spec, observable)?;
    let fits_free = fit::fit_closures(&free, &spec.closures);
    let fits_fixed = fit::fit_closures(&fixed, &spec.closures);
    let fits_wall = wall.map(|study| fit::fit_closures(&study, &spec.closures));
    let fits_two = two.map(|r| r.map(|study| fit::fit_closures(&study, &spec.closures)));
    let predictions = spec
        .closures
        .iter()
        .map(|c| fit::predict(&fixed, c, &beds))
        .collect();
    let predicted = match predicted {
        Some(p) => p.clone(),
        None => solve_predictions(spec, &fixed, &beds),
    };
    let prediction_errors = prediction_errors(&predicted, &beds, &fitted);
    let variants = match observable {
        Observable::AllPhase => fit::rule_variants(&beds, &spec.closures, spec.start_restitution),
        Observable::Thermal => Vec::new(),
    };
    let group = Group {
        name: g.name.clone(),
        title: g.title.clone(),
        beds,
        fitted,
        free,
        fixed,
        fits_free,
        fits_fixed,
        fits_wall,
        fits_two,
        predictions,
        prediction_errors,
        variants,
        observable,
        fits_dir: dir,
        fit_files,
        thermal: None,
    };
    Ok((group, predicted))
}
