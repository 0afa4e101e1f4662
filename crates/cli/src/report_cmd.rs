//! `granhydro report REPORT.toml`: the theory comparison against the event-driven simulation
//! (`granhydro_compare`, whose docs give the report file's keys), written under `--output`:
//! `REPORT.md`, `report.json`, `figures/*.svg` and `fits/GROUP/*` (the study files `granhydro
//! fit` reproduces every fit from). Every target is checked before any is written.

use crate::CliError;
use crate::output::{check_outputs, write_atomic};
use clap::Args;
use granhydro_compare::{CompareError, ReportSpec, compare};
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

impl From<CompareError> for CliError {
    fn from(e: CompareError) -> Self {
        match e {
            CompareError::Input(m) => CliError::Input(m),
            CompareError::Numerical(m) => CliError::Numerical(m),
        }
    }
}

/// Creates `dir` and its parents.
fn create_dir(dir: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::Io(format!("cannot create {}: {e}", dir.display())))
}

/// Runs `granhydro report`.
pub fn run(args: ReportArgs) -> Result<(), CliError> {
    let spec = ReportSpec::load(&args.spec)?;
    let out = args
        .output
        .clone()
        .unwrap_or_else(|| args.spec.parent().unwrap_or(Path::new(".")).to_path_buf());
    if out.exists() && !out.is_dir() {
        // checked before the comparison runs: --output names a directory
        return Err(CliError::Input(format!(
            "--output {}: not a directory (give the directory the report is written into)",
            out.display()
        )));
    }
    let report = compare(&spec, &mut |line| warn!("{line}"))?;
    let files = report.outputs()?;
    let targets: Vec<PathBuf> = files.iter().map(|(p, _)| out.join(p)).collect();
    for dir in targets.iter().filter_map(|t| t.parent()) {
        create_dir(dir)?;
    }
    let inputs = spec.inputs();
    let named: Vec<(&str, Option<&Path>)> = targets
        .iter()
        .map(|t| ("--output", Some(t.as_path())))
        .collect();
    check_outputs(
        &named,
        &inputs.iter().map(PathBuf::as_path).collect::<Vec<_>>(),
    )?;
    for (target, (_, bytes)) in targets.iter().zip(&files) {
        write_atomic(target, bytes)?;
    }
    Ok(())
}
