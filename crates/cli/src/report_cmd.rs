//! `granhydro report REPORT.toml`: the theory comparison against the event-driven simulation.
//! From the cached outputs of `granhydro simulate` (one directory per bed) it picks the heights
//! a hydrodynamic fit may take (`report_bed`), writes them with a study file per group of beds
//! (so `granhydro fit` reproduces every fit), fits every closure jointly with ε free and fixed
//! at the truth, predicts each bed's profile from the simulated heat input (`report_fit`), and
//! writes `REPORT.md` with its figures and `report.json` (`report_md`).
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
//! discussion by hand of the committed numbers.

use crate::CliError;
use crate::output::write_atomic;
use crate::report_bed::SimBed;
use crate::report_fit::{ClosureFit, Predicted, VariantFit, fit_closures, predict, rule_variants};
use crate::report_md;
use clap::Args;
use granhydro_fit::study::Study;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Arguments of `granhydro report`.
#[derive(Args, Debug)]
pub struct ReportArgs {
    /// Report file (TOML): where the simulations and their outputs are, the groups of beds.
    #[arg(value_name = "REPORT.toml")]
    pub spec: PathBuf,
    /// Directory for REPORT.md, report.json, figures/ and fits/ (default: the report file's).
    #[arg(long, value_name = "DIR")]
    pub output: Option<PathBuf>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct ReportFile {
    #[serde(default = "default_simulations")]
    simulations: PathBuf,
    #[serde(default = "default_data")]
    data: PathBuf,
    #[serde(default = "default_knudsen_max")]
    knudsen_max: f64,
    #[serde(default = "default_start_restitution")]
    start_restitution: f64,
    #[serde(default)]
    closures: Option<Vec<String>>,
    group: Vec<GroupFile>,
    #[serde(default)]
    nmr: Option<BedList>,
    #[serde(default)]
    seeds: Option<BedList>,
    #[serde(default)]
    notes: Option<PathBuf>,
}

fn default_simulations() -> PathBuf {
    "sim".into()
}
fn default_data() -> PathBuf {
    "data".into()
}
/// The default bound on the local Knudsen number of a fitted height.
fn default_knudsen_max() -> f64 {
    0.5
}
fn default_start_restitution() -> f64 {
    0.9
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct GroupFile {
    name: String,
    #[serde(default)]
    title: Option<String>,
    beds: Vec<String>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct BedList {
    beds: Vec<String>,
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
    /// Per closure, per bed: the prediction from the simulated heat input.
    pub predictions: Vec<Vec<Result<Predicted, String>>>,
    /// The joint fits under other height rules.
    pub variants: Vec<VariantFit>,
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

fn bad(spec: &Path, message: impl std::fmt::Display) -> CliError {
    CliError::Input(format!("{}: {message}", spec.display()))
}

/// Runs `granhydro report`.
pub fn run(args: ReportArgs) -> Result<(), CliError> {
    let text = granhydro_experiment::table::read_input(&args.spec)
        .map_err(|e| bad(&args.spec, format!("cannot read: {e}")))?;
    let file: ReportFile = toml::from_str(&text).map_err(|e| bad(&args.spec, e))?;
    let base = args.spec.parent().unwrap_or(Path::new(".")).to_path_buf();
    let out = args.output.clone().unwrap_or_else(|| base.clone());
    if !(file.knudsen_max > 0.0 && file.knudsen_max.is_finite()) {
        return Err(bad(&args.spec, "knudsen_max must be a positive number"));
    }
    if !(file.start_restitution > 0.0 && file.start_restitution <= 1.0) {
        return Err(bad(&args.spec, "start_restitution must lie in (0, 1]"));
    }
    if file.group.is_empty() || file.group.iter().any(|g| g.beds.is_empty()) {
        return Err(bad(
            &args.spec,
            "give at least one [[group]], each with beds",
        ));
    }
    let closures = match &file.closures {
        Some(c) => c.clone(),
        None => granhydro_closures::registered()
            .iter()
            .map(|c| c.name.to_owned())
            .collect(),
    };
    let sims = base.join(&file.simulations);
    let data = base.join(&file.data);
    let read = |name: &str, spec_name: &str| {
        SimBed::read(
            name,
            &sims.join(format!("{spec_name}.toml")),
            &data.join(name),
        )
    };
    let mut groups = Vec::new();
    for g in &file.group {
        let beds = g
            .beds
            .iter()
            .map(|b| read(b, b))
            .collect::<Result<Vec<_>, _>>()?;
        groups.push(fit_group(g, beds, &file, &closures, &out)?);
    }
    let nmr = match &file.nmr {
        Some(l) => l
            .beds
            .iter()
            .map(|b| Ok((read(b, b)?, data.join(b))))
            .collect::<Result<Vec<_>, CliError>>()?,
        None => Vec::new(),
    };
    let seeds = match &file.seeds {
        Some(l) if l.beds.len() == 2 => {
            Some((read(&l.beds[0], &l.beds[0])?, read(&l.beds[1], &l.beds[0])?))
        }
        Some(_) => return Err(bad(&args.spec, "[seeds] beds: give two runs of one bed")),
        None => None,
    };
    let notes = match &file.notes {
        Some(path) => {
            let path = base.join(path);
            Some(
                granhydro_experiment::table::read_input(&path)
                    .map_err(|e| bad(&args.spec, format!("notes {}: {e}", path.display())))?,
            )
        }
        None => None,
    };
    let report = Report {
        notes,
        knudsen_max: file.knudsen_max,
        closures,
        groups,
        nmr,
        seeds,
        data,
    };
    report_md::write(&report, &out)
}

/// Writes a group's data files and study files under `out/fits/NAME/`, loads them and fits.
fn fit_group(
    g: &GroupFile,
    beds: Vec<SimBed>,
    file: &ReportFile,
    closures: &[String],
    out: &Path,
) -> Result<Group, CliError> {
    let dir = out.join("fits").join(&g.name);
    std::fs::create_dir_all(&dir)
        .map_err(|e| CliError::Io(format!("cannot create {}: {e}", dir.display())))?;
    let truth = beds[0].restitution;
    if beds.iter().any(|b| b.restitution != truth) {
        return Err(CliError::Input(format!(
            "group `{}`: its beds share one fitted ε, so they must have the same true ε",
            g.name
        )));
    }
    let fitted: Vec<Vec<usize>> = beds
        .iter()
        .map(|b| b.fitted_bins(file.knudsen_max))
        .collect();
    for (b, f) in beds.iter().zip(&fitted) {
        if f.len() < 3 {
            return Err(CliError::Numerical(format!(
                "bed `{}`: only {} heights pass the fit's rule (above the floor's reach {:.2} d, \
                 Kn ≤ {}): simulate longer or relax knudsen_max",
                b.name,
                f.len(),
                b.floor_reach(),
                file.knudsen_max
            )));
        }
        write_atomic(
            &dir.join(format!("{}.csv", b.name)),
            b.fit_csv(f).as_bytes(),
        )?;
    }
    let study_file = |restitution: f64, fit: bool| {
        let mut s = format!(
            "# Written by granhydro report: group `{}`, ε {}. `granhydro fit` reproduces the fit.\n\
             closure = {{ type = \"garzo-dufty\", restitution = {restitution} }}\n\
             fit = [{}]\n",
            g.name,
            if fit {
                "fitted"
            } else {
                "fixed at the simulation's"
            },
            if fit { "\"restitution\"" } else { "" }
        );
        for b in &beds {
            s.push_str(&format!(
                "\n[[dataset]]\nname = \"{0}\"\nfile = \"{0}.csv\"\narea_density = {1}\n\
                 heat_input = {2}\nfloor = {3}\n",
                b.name,
                b.area_density(),
                b.floor.heat_input,
                crate::report_fit::PREDICTED_FLOOR
            ));
        }
        s
    };
    let load = |path: PathBuf, text: String| -> Result<Study, CliError> {
        write_atomic(&path, text.as_bytes())?;
        Study::load(&path).map_err(|e| CliError::Input(e.to_string()))
    };
    let free = load(
        dir.join("study.toml"),
        study_file(file.start_restitution, true),
    )?;
    let fixed = load(dir.join("study-fixed.toml"), study_file(truth, false))?;
    warn!(
        "report: fitting group `{}` ({} closures, ε free and fixed)",
        g.name,
        closures.len()
    );
    let fits_free = fit_closures(&free, closures);
    let fits_fixed = fit_closures(&fixed, closures);
    let predictions = closures.iter().map(|c| predict(&fixed, c, &beds)).collect();
    let variants = rule_variants(&beds, closures, file.start_restitution);
    Ok(Group {
        name: g.name.clone(),
        title: g.title.clone().unwrap_or_else(|| g.name.clone()),
        beds,
        fitted,
        free,
        fixed,
        fits_free,
        fits_fixed,
        predictions,
        variants,
    })
}
