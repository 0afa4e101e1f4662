//! `granhydro simulate A.toml B.toml … --seeds 1..8 --threads N --output DIR`: an ensemble of
//! independent runs on every core. Each run is the run `simulate FILE --seed K` would make, bit
//! for bit (its own simulation, the same stops), and writes the same files into
//! DIR/STEM-seedK/; the runs of each file are combined into DIR/STEM/ (profile.csv pooled by
//! `granhydro_sim::ensemble`, with errors from the spread between runs and the blocks, and a
//! summary.json with every run's summary and the heat input's mean and spread).

use crate::CliError;
use crate::closure_cmd::Format;
use crate::output::write_atomic;
use crate::simulate_cmd::{
    SimulateArgs, check_output_dir, profile_csv, read_spec, run_schedule, schedule, summary_json,
    write_outputs,
};
use granhydro_sim::ensemble::{Run, combine};
use granhydro_sim::{Results, SimSpec, Simulation};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The most runs one ensemble may ask for (files × seeds): each keeps its results in memory
/// until all are written.
pub const MAX_RUNS: usize = 1024;

/// One run of the ensemble: which file, its spec at the run's seed, the directory it writes.
struct Member {
    file: usize,
    seed: u64,
    spec: SimSpec,
    dir: PathBuf,
}

/// Seeds from `A..B` (inclusive) or a comma-separated list, each once, at most [`MAX_RUNS`].
pub fn parse_seeds(text: &str) -> Result<Vec<u64>, CliError> {
    let bad = || {
        CliError::Input(format!(
            "--seeds {text}: give a range such as 1..8 (inclusive) or a list such as 1,4,9 of \
             whole numbers, at most {MAX_RUNS} seeds"
        ))
    };
    let number = |s: &str| s.trim().parse::<u64>().map_err(|_| bad());
    let seeds: Vec<u64> = match text.split_once("..") {
        Some((a, b)) => {
            let (a, b) = (number(a)?, number(b)?);
            if b < a || b - a >= MAX_RUNS as u64 {
                return Err(bad());
            }
            (a..=b).collect()
        }
        None => text.split(',').map(number).collect::<Result<_, _>>()?,
    };
    let mut seen = std::collections::HashSet::new();
    if seeds.is_empty() || seeds.len() > MAX_RUNS || !seeds.iter().all(|s| seen.insert(*s)) {
        return Err(bad());
    }
    Ok(seeds)
}

/// The file stems, which name the output directories: each once.
fn stems(files: &[PathBuf]) -> Result<Vec<String>, CliError> {
    let mut out: Vec<String> = Vec::new();
    for f in files {
        let stem = f
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .filter(|s| !s.is_empty())
            .ok_or_else(|| CliError::Input(format!("{}: not a file name", f.display())))?;
        if out.contains(&stem) {
            return Err(CliError::Input(format!(
                "two simulation files are named `{stem}`: their outputs would share \
                 {stem}-seedK/; rename one"
            )));
        }
        out.push(stem);
    }
    Ok(out)
}

/// The runs: every file at every seed (or at its own seed without `--seeds`), each checked as
/// a simulation before any runs.
fn members(args: &SimulateArgs, dir: &Path) -> Result<(Vec<Member>, Vec<String>), CliError> {
    let names = stems(&args.spec)?;
    let seeds = args.seeds.as_deref().map(parse_seeds).transpose()?;
    let mut out = Vec::new();
    for (file, path) in args.spec.iter().enumerate() {
        let spec = read_spec(path)?;
        let own = Simulation::new(&spec)
            .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?
            .config()
            .run
            .seed;
        for &seed in seeds.as_deref().unwrap_or(&[own]) {
            let mut spec = spec.clone();
            spec.run.seed = Some(seed);
            let dir = dir.join(format!("{}-seed{seed}", names[file]));
            out.push(Member {
                file,
                seed,
                spec,
                dir,
            });
        }
    }
    if out.len() > MAX_RUNS {
        return Err(CliError::Input(format!(
            "{} runs (files × seeds) exceed the limit of {MAX_RUNS} per ensemble",
            out.len()
        )));
    }
    Ok((out, names))
}

/// One run from its start to the end of its schedule (the stops of a single run), with its
/// wall time.
fn run_one(m: &Member) -> Result<(Results, f64), CliError> {
    let started = Instant::now();
    let mut sim = Simulation::new(&m.spec).map_err(|e| CliError::Input(e.to_string()))?;
    let stops = schedule(&sim, None)?;
    run_schedule(&mut sim, &stops, None, started, false)?;
    let results = sim
        .results()
        .map_err(|e| CliError::Numerical(format!("no results: {e}")))?;
    Ok((results, started.elapsed().as_secs_f64()))
}

/// The combined outputs of one file's runs (`granhydro_sim::ensemble::combine`): profile.csv
/// pooled over the runs and summary.json; returns the summary.
fn write_combined(
    dir: &Path,
    runs: &[(&Member, &Results, serde_json::Value)],
) -> Result<serde_json::Value, CliError> {
    let parts: Vec<Run<'_>> = runs
        .iter()
        .map(|(m, r, summary)| Run {
            seed: m.seed,
            summary,
            profiles: r.profiles.as_ref(),
            thermal: r.phases.as_ref().map(|p| p.thermal.as_slice()),
        })
        .collect();
    let combined = combine(&parts).map_err(|e| CliError::Numerical(e.to_string()))?;
    if let Some(p) = &combined.profiles {
        let thermal = combined.thermal.as_deref().map(|t| (p.z.as_slice(), t));
        write_atomic(&dir.join("profile.csv"), profile_csv(p, thermal).as_bytes())?;
    }
    let text = serde_json::to_string_pretty(&combined.summary)
        .map_err(|e| CliError::Numerical(e.to_string()))?;
    write_atomic(&dir.join("summary.json"), text.as_bytes())?;
    Ok(combined.summary)
}

/// Runs the ensemble of `granhydro simulate` (several files or `--seeds`).
pub fn run(args: &SimulateArgs) -> Result<(), CliError> {
    let dir = args.output.as_deref().ok_or_else(|| {
        CliError::Input("an ensemble writes its runs into --output DIR: give one".into())
    })?;
    let single = [
        ("--seed", args.seed.is_some()),
        ("--checkpoint", args.checkpoint.is_some()),
        ("--trajectory", args.trajectory.is_some()),
    ];
    if let Some((flag, _)) = single.iter().find(|(_, given)| *given) {
        return Err(CliError::Input(format!(
            "{flag} belongs to a single run: an ensemble (several files, --seeds or --threads) \
             runs each file at its own seed or at --seeds, without checkpoints or trajectories"
        )));
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = crate::limits::check_threads(args.threads, cores)?;
    let (members, names) = members(args, dir)?;
    let mut dirs: Vec<PathBuf> = members.iter().map(|m| m.dir.clone()).collect();
    dirs.extend(names.iter().map(|n| dir.join(n)));
    if let Some(d) = dirs
        .iter()
        .enumerate()
        .find_map(|(i, d)| dirs[..i].contains(d).then_some(d))
    {
        return Err(CliError::Input(format!(
            "two runs of the ensemble would write into {}: rename a file (a file's runs go to \
             STEM-seedK/, their combination to STEM/)",
            d.display()
        )));
    }
    let inputs: Vec<&Path> = args.spec.iter().map(PathBuf::as_path).collect();
    for d in &dirs {
        check_output_dir(d, &inputs)?;
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CliError::Numerical(format!("cannot start {threads} threads: {e}")))?;
    let done = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<(Results, serde_json::Value)> = pool.install(|| {
        members
            .par_iter()
            .map(|m| {
                let name = m.dir.file_name().unwrap_or_default().to_string_lossy();
                // each run's files are written as soon as it ends, so one failing run loses
                // only itself
                let (r, seconds) = run_one(m).map_err(|e| e.prefixed(&format!("run {name}")))?;
                let summary = summary_json(&r, seconds)?;
                write_outputs(&m.dir, &r, &summary)?;
                let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                warn!("simulate: {name} done ({k} of {})", members.len());
                Ok((r, summary))
            })
            .collect::<Result<Vec<_>, CliError>>()
    })?;
    let written: Vec<(&Member, &Results, serde_json::Value)> = members
        .iter()
        .zip(&results)
        .map(|(m, (r, summary))| (m, r, summary.clone()))
        .collect();
    let mut combined = serde_json::Map::new();
    for (file, name) in names.iter().enumerate() {
        let runs: Vec<_> = written
            .iter()
            .filter(|w| w.0.file == file)
            .map(|w| (w.0, w.1, w.2.clone()))
            .collect();
        combined.insert(name.clone(), write_combined(&dir.join(name), &runs)?);
    }
    print_ensemble(args.format, &names, &combined)
}

/// The ensemble's summary on stdout: per file the heat input's mean and spread, or the JSON.
fn print_ensemble(
    format: Format,
    names: &[String],
    combined: &serde_json::Map<String, serde_json::Value>,
) -> Result<(), CliError> {
    if matches!(format, Format::Json) {
        out!("{}", serde_json::Value::Object(combined.clone()));
        return Ok(());
    }
    for name in names {
        let s = &combined[name];
        let runs = s["seeds"].as_array().map_or(0, Vec::len);
        match (s["heat_input"].as_f64(), s["heat_input_err"].as_f64()) {
            (Some(q), Some(e)) => out!("{name}: {runs} runs, heat input q0* = {q:.5} ± {e:.5}"),
            (Some(q), None) => out!("{name}: {runs} run, heat input q0* = {q:.5}"),
            _ => out!("{name}: {runs} runs"),
        }
    }
    Ok(())
}
