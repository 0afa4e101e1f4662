//! `granhydro sweep`: a parameter study of a sweep file, on all cores, streamed to CSV or JSON
//! Lines, resumable, in shards for a cluster (`sweep merge` joins them), with a phase map
//! (`--plot`, or `sweep plot` from finished results).

use crate::CliError;
use crate::output::{check_outputs, write_atomic, write_atomic_with};
use crate::sweep_map::{MapChoice, phase_map};
use crate::sweep_run::{Plan, Tally, partial_of, run};
use clap::{Args, Subcommand, ValueEnum};
use granhydro_plot::PlotSize;
use granhydro_sweep::{Format, Region, Shard, Sweep, merge};
use std::path::{Path, PathBuf};

/// Arguments of `granhydro sweep`.
#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub action: Option<SweepAction>,
    #[command(flatten)]
    pub run: RunArgs,
}

/// What else `granhydro sweep` does.
#[derive(Subcommand, Debug)]
pub enum SweepAction {
    /// Join the outputs of the N shards of a sweep (`--shard I/N`, in any order) into exactly
    /// the unsharded result.
    Merge(MergeArgs),
    /// Draw the phase map of a finished sweep's results.
    Plot(PlotArgs),
}

/// The rows' format.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum RowFormat {
    /// CSV: a header of names with units, one line per bed.
    #[default]
    Csv,
    /// JSON Lines: a header object with the columns and their units, one object per bed.
    Jsonl,
}

impl From<RowFormat> for Format {
    fn from(f: RowFormat) -> Format {
        match f {
            RowFormat::Csv => Format::Csv,
            RowFormat::Jsonl => Format::Jsonl,
        }
    }
}

/// The phase map's choices.
#[derive(Args, Debug, Clone)]
pub struct MapArgs {
    /// The two axes of the map, X,Y (default: the first two axes with several values).
    #[arg(long, value_delimiter = ',', value_name = "X,Y")]
    pub map: Option<Vec<String>>,
    /// The value of another axis on the map's slice, AXIS=VALUE (the nearest grid value;
    /// default: each other axis at its first value). Repeat for several axes.
    #[arg(long, value_name = "AXIS=VALUE")]
    pub at: Vec<String>,
    /// The quantity drawn as contour lines: peak_density, bottom_to_peak, knudsen_floor,
    /// fluidization_number, any other number column, or none.
    #[arg(long, default_value = "bottom_to_peak")]
    pub contour: String,
    /// Size of the figure in pixels (default: 430 per panel, at most three panels a row).
    #[arg(long, value_name = "WxH")]
    pub plot_size: Option<PlotSize>,
}

/// Arguments of a sweep run.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// The sweep file (TOML: base scene, closures, \[axes\], optional sample).
    #[arg(value_name = "SWEEP.toml", required = true)]
    pub sweep: Option<PathBuf>,
    /// The results file (default: SWEEP.csv, or SWEEP.shard-I-of-N.csv, in this directory).
    #[arg(long, value_name = "results.csv")]
    pub output: Option<PathBuf>,
    /// Draw the phase map (SVG) when the sweep is done.
    #[arg(long, value_name = "map.svg")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub map: MapArgs,
    /// Run only the I-th of N disjoint parts (beds k with k mod N = I - 1).
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Worker threads (default: every core).
    #[arg(long, value_name = "K")]
    pub threads: Option<usize>,
    /// The rows' format.
    #[arg(long, value_enum, default_value_t)]
    pub format: RowFormat,
    /// Continue an interrupted run from its .partial file (checked against the sweep).
    #[arg(long)]
    pub resume: bool,
}

/// Arguments of `granhydro sweep merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The sweep file the shards ran.
    #[arg(value_name = "SWEEP.toml")]
    pub sweep: PathBuf,
    /// The shards' outputs, in any order.
    #[arg(value_name = "PARTS", required = true)]
    pub parts: Vec<PathBuf>,
    /// The merged results file.
    #[arg(long, value_name = "results.csv")]
    pub output: PathBuf,
}

/// Arguments of `granhydro sweep plot`.
#[derive(Args, Debug)]
pub struct PlotArgs {
    /// The sweep file.
    #[arg(value_name = "SWEEP.toml")]
    pub sweep: PathBuf,
    /// Its finished results (CSV or JSONL).
    #[arg(value_name = "RESULTS")]
    pub results: PathBuf,
    /// The figure (SVG).
    #[arg(long, value_name = "map.svg")]
    pub plot: PathBuf,
    #[command(flatten)]
    pub map: MapArgs,
}

/// Runs `granhydro sweep`.
pub fn run_cmd(args: SweepArgs) -> Result<(), CliError> {
    match args.action {
        Some(SweepAction::Merge(m)) => merge_cmd(m),
        Some(SweepAction::Plot(p)) => {
            let sweep = Sweep::from_file(&p.sweep)?;
            let inputs = inputs(&sweep, std::slice::from_ref(&p.results));
            check_outputs(&[("--plot", Some(&p.plot))], &refs(&inputs))?;
            draw(&sweep, &p.results, &p.plot, &p.map)
        }
        None => sweep_cmd(args.run),
    }
}

fn sweep_cmd(args: RunArgs) -> Result<(), CliError> {
    let path = args
        .sweep
        .ok_or_else(|| CliError::Input("give the sweep file SWEEP.toml".into()))?;
    let sweep = Sweep::from_file(&path)?;
    let shard = match &args.shard {
        Some(s) => s.parse::<Shard>()?,
        None => Shard::WHOLE,
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = crate::limits::check_threads(args.threads, cores)?;
    let format = Format::from(args.format);
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| default_output(&path, shard, format));
    // a map needs a valid choice before any bed is run
    if args.plot.is_some() {
        MapChoice::new(&sweep, &args.map)?;
    }
    let inputs = inputs(&sweep, &[]);
    let partial = partial_of(&output, args.resume)?;
    check_outputs(
        &[
            ("--output", Some(&output)),
            ("the partial results of --output", Some(&partial.path)),
            ("--plot", args.plot.as_deref()),
        ],
        &refs(&inputs),
    )?;
    let plan = Plan {
        sweep: &sweep,
        shard,
        format,
        threads,
    };
    let tally = run(&plan, &output, &partial, args.resume)?;
    report(&tally, &output, threads);
    if let Some(plot) = &args.plot {
        if shard != Shard::WHOLE {
            warn!(
                "sweep: note: the map of shard {}/{} shows its beds only",
                shard.index(),
                shard.count()
            );
        }
        draw(&sweep, &output, plot, &args.map)?;
    }
    Ok(())
}

/// `SWEEP.csv` or `SWEEP.shard-I-of-N.csv` in the current directory.
fn default_output(sweep: &Path, shard: Shard, format: Format) -> PathBuf {
    let stem = sweep
        .file_stem()
        .map_or("sweep".into(), |s| s.to_string_lossy().into_owned());
    let part = if shard == Shard::WHOLE {
        String::new()
    } else {
        format!(".shard-{}-of-{}", shard.index(), shard.count())
    };
    PathBuf::from(format!("{stem}{part}.{}", format.extension()))
}

/// The files a sweep reads: the sweep file, its base scene, and `more`.
fn inputs(sweep: &Sweep, more: &[PathBuf]) -> Vec<PathBuf> {
    let mut all = vec![sweep.path.clone(), sweep.base_path.clone()];
    all.extend_from_slice(more);
    all
}

fn refs(paths: &[PathBuf]) -> Vec<&Path> {
    paths.iter().map(PathBuf::as_path).collect()
}

fn report(tally: &Tally, output: &Path, threads: usize) {
    let regions: Vec<String> = Region::ALL
        .iter()
        .filter_map(|r| tally.regions.get(r).map(|n| format!("{} {n}", r.name())))
        .collect();
    let resumed = if tally.resumed > 0 {
        format!(" ({} more from the partial run)", tally.resumed)
    } else {
        String::new()
    };
    warn!(
        "sweep: {} beds in {:.2} s ({:.0} beds/s on {threads} threads){resumed} -> {}: {}",
        tally.run,
        tally.seconds,
        tally.run as f64 / tally.seconds.max(1e-9),
        output.display(),
        regions.join(", ")
    );
}

fn merge_cmd(args: MergeArgs) -> Result<(), CliError> {
    let sweep = Sweep::from_file(&args.sweep)?;
    check_outputs(
        &[("--output", Some(&args.output))],
        &refs(&inputs(&sweep, &args.parts)),
    )?;
    let mut merged = Ok(0);
    write_atomic_with(&args.output, |w| {
        merged = merge(&sweep, &args.parts, w);
        match &merged {
            Ok(_) => Ok(()),
            Err(e) => Err(std::io::Error::other(e.to_string())),
        }
    })
    .map_err(|e| match &merged {
        Err(m @ granhydro_sweep::SweepError::Write { .. }) => CliError::Io(m.to_string()),
        Err(m) => CliError::Input(m.to_string()),
        Ok(_) => e,
    })?;
    let rows = merged?;
    warn!(
        "sweep merge: {rows} beds from {} parts -> {}",
        args.parts.len(),
        args.output.display()
    );
    Ok(())
}

fn draw(sweep: &Sweep, results: &Path, plot: &Path, map: &MapArgs) -> Result<(), CliError> {
    let choice = MapChoice::new(sweep, map)?;
    let figure = phase_map(sweep, &choice, results)?;
    let svg = granhydro_plot::phase_map_svg(&figure, map.plot_size)?;
    write_atomic(plot, svg.as_bytes())
}
