//! `granhydro simulate SIM.toml`: the event-driven simulation of the vibrated bed
//! (`granhydro_sim`), with a progress line on a terminal, checkpoints, and its outputs in the
//! formats the rest of granhydro reads: the profile CSV of `fit`, the q-space CSV of `nmr
//! reduce`, velocity distributions and a JSON summary.

use crate::CliError;
use crate::closure_cmd::Format;
use crate::output::{check_outputs, write_atomic};
use crate::spec_file;
use clap::Args;
use granhydro_sim::{Checkpoint, Results, SimSpec, Simulation};
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `granhydro simulate`.
#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// Simulation file (TOML, or JSON for a name ending in .json): grains, container, floor,
    /// run (see `crates/sim/README.md` and `examples/sim/`). Several files, or `--seeds`, run an
    /// ensemble (one run per file and seed, on `--threads` cores; see `--seeds`).
    #[arg(value_name = "SIM.toml", required = true, num_args = 1..)]
    pub spec: Vec<PathBuf>,
    /// Directory for the output files (created if missing): profile.csv (the fit's data
    /// format), velocities.csv, nmr_z.csv and nmr_x.csv (the q-space format of `nmr reduce`,
    /// when the file has an `[nmr]` table) and summary.json.
    #[arg(long, value_name = "DIR")]
    pub output: Option<PathBuf>,
    /// Seed of the initial conditions (overrides the file's run.seed).
    #[arg(long, conflicts_with = "seeds")]
    pub seed: Option<u64>,
    /// An ensemble: every file run once per seed (`1..8`, inclusive, or `1,4,9`), each run
    /// independent and the same, bit for bit, as `--seed K` alone; its outputs in
    /// `--output`/STEM-seedK/, and per file the runs combined in `--output`/STEM/ (profile.csv
    /// with errors from the spread between runs and the blocks, summary.json with every run's).
    #[arg(long, value_name = "SEEDS", conflicts_with_all = ["checkpoint", "trajectory"])]
    pub seeds: Option<String>,
    /// Worker threads of an ensemble (default: the available cores; at most 4 per core); with
    /// one file and no `--seeds`, an ensemble of that one run (DIR/STEM-seedK/ and DIR/STEM/).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Save the state here every tenth of the run and at its end; when the file exists the run
    /// resumes from it (it must have been made from the same simulation file and seed).
    #[arg(long, value_name = "FILE")]
    pub checkpoint: Option<PathBuf>,
    /// Write snapshots of every grain (position, velocity, radius; the floor's height) to this
    /// file in the extended XYZ format that OVITO and VMD read, every `--every` from t = 0 to
    /// the end; at most 2·10⁶ grain-snapshots (frames × grains) per run.
    #[arg(
        long,
        value_name = "FILE.xyz",
        requires = "every",
        conflicts_with = "checkpoint"
    )]
    pub trajectory: Option<PathBuf>,
    /// Interval between snapshots: seconds for the vibrated bed, the simulation's time unit for
    /// the periodic cube.
    #[arg(
        long,
        value_name = "DT",
        requires = "trajectory",
        allow_negative_numbers = true
    )]
    pub every: Option<f64>,
    /// Output format of the summary on stdout.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// The most grain-snapshots (frames × grains) a trajectory may hold: about 270 MB of text.
pub const MAX_TRAJECTORY_GRAIN_FRAMES: f64 = 2e6;

/// Where the run stops to do something.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Stop {
    /// A tenth of the run: checkpoint, progress balance.
    Chunk,
    /// A trajectory snapshot.
    Frame,
}

/// A simulation file (TOML, or JSON by its name).
pub(crate) fn read_spec(path: &Path) -> Result<SimSpec, CliError> {
    spec_file::read(
        path,
        "simulation file",
        |t| SimSpec::from_toml_str(t).map_err(|e| e.to_string()),
        |t| serde_json::from_str::<SimSpec>(t).map_err(|e| e.to_string()),
    )
}

/// Runs `granhydro simulate`: one run, or an ensemble (several files or `--seeds`).
pub fn run(args: SimulateArgs) -> Result<(), CliError> {
    // several files, --seeds or --threads make an ensemble
    let [path] = args.spec.as_slice() else {
        return crate::simulate_ensemble::run(&args);
    };
    if args.seeds.is_some() || args.threads.is_some() {
        return crate::simulate_ensemble::run(&args);
    }
    let mut spec = read_spec(path)?;
    if let Some(seed) = args.seed {
        spec.run.seed = Some(seed);
    }
    let mut inputs = vec![path.as_path()];
    inputs.extend(args.checkpoint.as_deref());
    if let Some(dir) = &args.output {
        check_output_dir(dir, &inputs)?;
    }
    check_outputs(&[("--trajectory", args.trajectory.as_deref())], &inputs)?;
    let mut sim = start(&spec, args.checkpoint.as_deref())?;
    let started = Instant::now();
    let stops = schedule(&sim, args.every)?;
    let trajectory = run_schedule(&mut sim, &stops, args.checkpoint.as_deref(), started, true)?;
    if let (Some(path), Some(frames)) = (&args.trajectory, &trajectory) {
        write_atomic(path, frames.as_bytes())?;
    }
    let results = sim
        .results()
        .map_err(|e| CliError::Numerical(format!("no results: {e}")))?;
    let summary = summary_json(&results, started.elapsed().as_secs_f64())?;
    if let Some(dir) = &args.output {
        write_outputs(dir, &results, &summary)?;
    }
    if let Some(p) = results.profiles.as_ref().filter(|p| p.fraction_above > 0.0) {
        warn!(
            "warning: {} of the grain-samples lay above the highest of the {} height bins \
             ({} d up) and are left out of the profiles",
            granhydro_text::short_number(p.fraction_above),
            granhydro_sim::observe::MAX_HEIGHT_BINS,
            granhydro_text::short_number(
                p.bin_width * granhydro_sim::observe::MAX_HEIGHT_BINS as f64
            )
        );
    }
    match args.format {
        Format::Json => out!("{summary}"),
        Format::Text => print_text(&results)?,
    }
    Ok(())
}

/// The run's stops in time order, each by index so that none rounds below the time's
/// resolution (a boundary computed from the current time can, which `run_for` cannot advance:
/// an endless loop at 3.0 s of examples/sim/n60g15.toml with warmup + duration = 3 s): the
/// ten tenths of the run and, with `every` (s for a bed), a snapshot at every multiple of it
/// from 0 to the end, within [`MAX_TRAJECTORY_GRAIN_FRAMES`].
pub(crate) fn schedule(sim: &Simulation, every: Option<f64>) -> Result<Vec<(f64, Stop)>, CliError> {
    let end = sim.config().run.warmup + sim.config().run.duration;
    let mut stops: Vec<(f64, Stop)> = (1..=10)
        .map(|k| (end * k as f64 / 10.0, Stop::Chunk))
        .collect();
    if let Some(every) = every {
        let dt = every / sim.config().units.map_or(1.0, |u| u.time_s);
        if !(dt.is_finite() && dt > 0.0) {
            return Err(CliError::Input(format!(
                "--every {every}: give a positive, finite interval between snapshots"
            )));
        }
        let frames = (end / dt).floor() + 1.0;
        if frames * sim.config().particles as f64 > MAX_TRAJECTORY_GRAIN_FRAMES {
            return Err(CliError::Input(format!(
                "--every {every}: {frames} snapshots of {} grains exceed the limit of {} \
                 grain-snapshots per trajectory: give a longer interval",
                sim.config().particles,
                MAX_TRAJECTORY_GRAIN_FRAMES
            )));
        }
        stops.extend((0..frames as usize).map(|k| (k as f64 * dt, Stop::Frame)));
    }
    stops.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(stops)
}

/// Runs the simulation through its stops (a progress line on a terminal when `progress`, off
/// for the runs of an ensemble, which run side by side; a checkpoint at each tenth); returns
/// the trajectory's text when the stops have snapshots.
pub(crate) fn run_schedule(
    sim: &mut Simulation,
    stops: &[(f64, Stop)],
    checkpoint: Option<&Path>,
    started: Instant,
    progress: bool,
) -> Result<Option<String>, CliError> {
    let terminal = progress && std::io::stderr().is_terminal();
    // seconds per internal time unit, for a bed (the cube has no SI time)
    let seconds_per_unit = sim.config().units.map(|u| u.time_s);
    let mut balance: Option<f64> = None;
    let mut frames: Option<String> = stops.iter().any(|s| s.1 == Stop::Frame).then(String::new);
    for &(target, stop) in stops {
        if stop == Stop::Chunk && sim.time() >= target {
            continue; // a tenth a resumed run has passed
        }
        if sim.time() < target {
            let mut line = |p: &granhydro_sim::Progress| {
                if terminal {
                    progress_line(seconds_per_unit, balance, p, started);
                }
            };
            sim.run_for(target - sim.time(), Some(&mut line))
                .map_err(|e| CliError::Numerical(format!("simulation stopped: {e}")))?;
        }
        match stop {
            Stop::Frame => {
                if let Some(f) = frames.as_mut() {
                    f.push_str(&granhydro_sim::trajectory::xyz_frame(sim));
                }
            }
            Stop::Chunk => {
                if let Some(file) = checkpoint {
                    save_checkpoint(sim, file)?;
                }
                if terminal && sim.time() > sim.config().run.warmup {
                    balance = sim
                        .results()
                        .ok()
                        .and_then(|r| r.summary.bed.and_then(|b| b.energy_balance_error));
                }
            }
        }
    }
    if terminal {
        warn!();
    }
    Ok(frames)
}

/// The simulation from the spec, or resumed from an existing checkpoint made from it.
fn start(spec: &SimSpec, checkpoint: Option<&Path>) -> Result<Simulation, CliError> {
    let fresh = Simulation::new(spec).map_err(|e| CliError::Input(e.to_string()))?;
    let Some(file) = checkpoint.filter(|f| f.exists()) else {
        return Ok(fresh);
    };
    let text = granhydro_experiment::table::read_input(file)
        .map_err(|e| CliError::Input(format!("cannot read checkpoint {}: {e}", file.display())))?;
    let bad =
        |e: &dyn std::fmt::Display| CliError::Input(format!("checkpoint {}: {e}", file.display()));
    let saved = Checkpoint::from_json(&text).map_err(|e| bad(&e))?;
    Simulation::resume(spec, saved).map_err(|e| bad(&e))
}

/// The files `simulate` writes into its output directory.
const OUTPUT_FILES: [&str; 7] = [
    "profile.csv",
    "phases.csv",
    "wall.csv",
    "velocities.csv",
    "nmr_z.csv",
    "nmr_x.csv",
    "summary.json",
];

/// The output directory: created if missing, refused if it is a file or if one of the output
/// files would replace an input (the simulation file or the checkpoint).
pub(crate) fn check_output_dir(dir: &Path, inputs: &[&Path]) -> Result<(), CliError> {
    if dir.exists() && !dir.is_dir() {
        return Err(CliError::Input(format!(
            "--output {}: not a directory (give a directory for the output files)",
            dir.display()
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| {
        CliError::Input(format!(
            "cannot create output directory {}: {e}",
            dir.display()
        ))
    })?;
    let paths: Vec<PathBuf> = OUTPUT_FILES.iter().map(|name| dir.join(name)).collect();
    let outputs: Vec<(&str, Option<&Path>)> = OUTPUT_FILES
        .iter()
        .zip(&paths)
        .map(|(name, path)| (*name, Some(path.as_path())))
        .collect();
    check_outputs(&outputs, inputs)
}

fn save_checkpoint(sim: &Simulation, file: &Path) -> Result<(), CliError> {
    let json = sim
        .checkpoint()
        .to_json()
        .map_err(|e| CliError::Numerical(format!("cannot save the checkpoint: {e}")))?;
    write_atomic(file, json.as_bytes())
}

/// One progress line on stderr: simulated time, collision rate, events and the running error
/// of the power balance (input against dissipation) once measuring has begun.
fn progress_line(
    seconds_per_unit: Option<f64>,
    balance: Option<f64>,
    p: &granhydro_sim::Progress,
    since: Instant,
) {
    let rate = p.collisions as f64 / since.elapsed().as_secs_f64().max(1e-9);
    let time = match seconds_per_unit {
        Some(s) => format!("{:.2} of {:.2} s simulated", p.time * s, p.target * s),
        None => format!("t = {:.2}", p.time),
    };
    let balance = balance.map_or(String::new(), |b| {
        format!(", power balance {:+.2} %", 100.0 * b)
    });
    warn_part!(
        "\r  {time}, {} collisions ({rate:.2e}/s), {} events{balance}   ",
        p.collisions,
        p.events
    );
}

/// The summary object of `--format json` and summary.json (`Results::summary_json`).
pub(crate) fn summary_json(r: &Results, seconds: f64) -> Result<serde_json::Value, CliError> {
    r.summary_json(seconds)
        .map_err(|e| CliError::Numerical(format!("cannot write the summary: {e}")))
}

/// The text report.
fn print_text(r: &Results) -> Result<(), CliError> {
    let s = &r.summary;
    out!(
        "simulated {:.4} time units ({:.4} measured), {} collisions ({} grain, {} floor, {} side \
         wall, {} lid), {} events; collapse rule acted on {} grain and {} wall collisions",
        s.simulated_time,
        s.measured_time,
        s.collisions.total,
        s.collisions.grain,
        s.collisions.floor,
        s.collisions.side_wall,
        s.collisions.lid,
        s.events.total,
        s.tc.grain,
        s.tc.wall
    );
    if let Some(b) = &s.bed {
        out!(
            "power input P = {:.5} m g^(3/2) d^(1/2), dissipated {:.5} (grain {:.5}, side wall \
             {:.5}, lid {:.5}, floor {:.5}); heat input q0* = {:.5} over {:.4} d²",
            b.power_input,
            s.dissipation.total,
            s.dissipation.grain,
            s.dissipation.side_wall,
            s.dissipation.lid,
            s.dissipation.floor,
            b.heat_input,
            b.area
        );
        out!(
            "impulse rate {:.5} against N m g = {:.5} ({:+.3} %); energy balance {}",
            b.impulse_rate,
            b.weight,
            100.0 * b.impulse_balance_error,
            b.energy_balance_error
                .map_or("undetermined".into(), |e| format!("{:+.3} %", 100.0 * e))
        );
        if let Some(v) = b.impact_velocity {
            out!("impulse-weighted floor velocity at impact ⟨v_i⟩ = {v:.5} (g d)^(1/2)");
        }
    }
    if let Some(g) = &s.gas {
        out!(
            "gas: φ = {:.4}, T = {:.5}, Z = p/(nT) = {:.5}, collision frequency {:.5} per grain",
            g.packing_fraction,
            g.temperature,
            g.compressibility_factor,
            g.collision_frequency
        );
    }
    Ok(())
}

/// Writes the output files into `dir`.
pub(crate) fn write_outputs(
    dir: &Path,
    r: &Results,
    summary: &serde_json::Value,
) -> Result<(), CliError> {
    if let Some(p) = &r.profiles {
        let thermal = r
            .phases
            .as_ref()
            .map(|ph| (ph.z.as_slice(), ph.thermal.as_slice()));
        let text = profile_csv(p, thermal);
        write_atomic(&dir.join("profile.csv"), text.as_bytes())?;
    }
    if let Some(ph) = &r.phases {
        write_atomic(&dir.join("phases.csv"), phases_csv(ph).as_bytes())?;
    }
    if let Some(w) = &r.wall {
        write_atomic(&dir.join("wall.csv"), wall_csv(w).as_bytes())?;
    }
    if let Some(h) = &r.histograms {
        write_atomic(&dir.join("velocities.csv"), velocities_csv(h).as_bytes())?;
    }
    if let (Some(nmr), Some(units)) = (&r.nmr, &r.units) {
        let n_total = r.config.particles as f64;
        let area = r.profiles.as_ref().map_or(1.0, |p| p.area);
        for (name, axis) in [("nmr_z.csv", Axis::Z), ("nmr_x.csv", Axis::X)] {
            let text = qspace_csv(nmr, axis, units.length_mm, n_total, area);
            write_atomic(&dir.join(name), text.as_bytes())?;
        }
    }
    let text =
        serde_json::to_string_pretty(summary).map_err(|e| CliError::Numerical(e.to_string()))?;
    write_atomic(&dir.join("summary.json"), text.as_bytes())
}

/// The profile in the fit's data format: z, n, T_z, T_x and their errors (`T_err` of T, which
/// the fit uses; `T_z_err` and `T_x_err` of the components), and on a vibrating floor the
/// thermal temperatures T_z_th, T_th and their errors (`granhydro_sim::PhaseProfiles`); bins
/// without a temperature (no grain sampled) or without an error are left out.
pub(crate) fn profile_csv(p: &granhydro_sim::Profiles, phases: Option<Thermal<'_>>) -> String {
    let mut out = String::from("z,n,T_z,T_x,n_err,T_err,T_z_err,T_x_err");
    if phases.is_some() {
        out.push_str(",T_z_th,T_th,T_z_th_err,T_th_err");
    }
    out.push('\n');
    for i in 0..p.z.len() {
        let (Some(tz), Some(tx), Some(ne), Some(te), Some(tze), Some(txe)) = (
            p.t_z[i],
            p.t_x[i],
            p.n_err[i],
            p.t_err[i],
            p.t_z_err[i],
            p.t_x_err[i],
        ) else {
            continue;
        };
        if !(ne > 0.0 && te > 0.0) {
            continue;
        }
        let thermal = match phases {
            None => String::new(),
            Some(th) => match thermal_at(th, i, p.z[i]) {
                Some(t) => t,
                None => continue,
            },
        };
        let _ = writeln!(
            out,
            "{:.6},{:.8e},{:.8e},{:.8e},{:.3e},{:.3e},{:.3e},{:.3e}{thermal}",
            p.z[i], p.n[i], tz, tx, ne, te, tze, txe
        );
    }
    out
}

/// The thermal columns of height bin `i` (at `z`: the phase sums share the profile's bins), or
/// `None` where a temperature or an error is missing.
/// The thermal temperatures by height bin: the bins' centres and their values.
pub(crate) type Thermal<'a> = (&'a [f64], &'a [Option<granhydro_sim::ThermalBin>]);

fn thermal_at((z_bins, thermal): Thermal<'_>, i: usize, z: f64) -> Option<String> {
    if z_bins.get(i).is_none_or(|zi| (zi - z).abs() > 1e-9) {
        return None;
    }
    let t = (*thermal.get(i)?)?;
    Some(format!(
        ",{:.8e},{:.8e},{:.3e},{:.3e}",
        t.t_z_th, t.t_th, t.t_z_th_err?, t.t_th_err?
    ))
}

/// The side wall's collisions and losses by height (`granhydro_sim::WallProfile`: z in d,
/// collisions and energy lost per time and volume in the hydrodynamic units), bins without an
/// error left out.
fn wall_csv(w: &granhydro_sim::WallProfile) -> String {
    let mut out = String::from("z,collision_rate,loss,loss_err\n");
    for i in 0..w.z.len() {
        if let Some(err) = w.loss_err[i] {
            let _ = writeln!(
                out,
                "{:.6},{:.8e},{:.8e},{:.3e}",
                w.z[i], w.collision_rate[i], w.loss[i], err
            );
        }
    }
    out
}

/// The phase-resolved profile, one row per (height bin, phase bin) with grains: phase in
/// cycles of the floor's period (0: the floor at its mean height moving up), n and u_z with
/// their block errors, T_z = ⟨v_z²⟩ − u_z² and T_x in the cell, the grain-samples (the centre
/// of mass per phase bin is in summary.json, `phases`).
fn phases_csv(ph: &granhydro_sim::PhaseProfiles) -> String {
    let mut out = String::from(
        "z [d],phase [cycles],n [d^-3],n_err,u_z [(g d)^(1/2)],u_z_err,T_z [m g d],T_x [m g d],samples\n",
    );
    let cell =
        |x: Option<f64>, digits: usize| x.map_or(String::new(), |v| format!("{v:.digits$e}"));
    for c in ph.cells.iter().filter(|c| c.samples > 0.0) {
        let _ = writeln!(
            out,
            "{:.6},{:.6},{:.8e},{},{},{},{},{},{}",
            c.z,
            c.phase,
            c.n,
            cell(c.n_err, 3),
            cell(c.u_z, 8),
            cell(c.u_z_err, 3),
            cell(c.t_z, 8),
            cell(c.t_x, 8),
            c.samples
        );
    }
    out
}

/// Velocity distributions per height slice, one row per (slice, velocity bin).
fn velocities_csv(h: &granhydro_sim::VelocityHistograms) -> String {
    let mut out = String::from(
        "z_low [d],z_high [d],v [(g d)^(1/2)],pdf_v_z [(g d)^(-1/2)],pdf_v_x [(g d)^(-1/2)],samples\n",
    );
    for s in &h.slices {
        for (k, v) in h.velocity.iter().enumerate() {
            let _ = writeln!(
                out,
                "{:.4},{:.4},{:.6},{:.6e},{:.6e},{}",
                s.z_low, s.z_high, v, s.v_z_pdf[k], s.v_x_pdf[k], s.samples
            );
        }
    }
    out
}

#[derive(Clone, Copy)]
enum Axis {
    Z,
    X,
}

/// The virtual NMR signal in the q-space format of `nmr reduce` (`v [mm], q [rad/mm], h_re,
/// h_im, h_err`): the signal per grain times the slice's number density (so h(0) = n*, the
/// study's un-normalized signal), heights at the slice centres in mm, q in rad/mm, both signs of
/// q (h(−q) = h(q)*). h_err is the block standard error times n* (at q = 0, where the signal
/// per grain is exactly 1, that of the next q); slices without an error estimate at every q > 0
/// are left out.
fn qspace_csv(
    nmr: &granhydro_sim::NmrSignal,
    axis: Axis,
    d_mm: f64,
    particles: f64,
    area: f64,
) -> String {
    let windows: u64 = nmr.slices.iter().map(|s| s.windows).sum();
    let mut out = String::from("v [mm],q [rad/mm],h_re,h_im,h_err\n");
    // slices without an error estimate for every q (too few windows) are left out
    let usable = |s: &&granhydro_sim::observe::NmrSlice| {
        let err = match axis {
            Axis::Z => &s.h_z_err,
            Axis::X => &s.h_x_err,
        };
        s.windows > 0 && err.len() > 1 && err[1..].iter().all(|e| e.is_some_and(|e| e > 0.0))
    };
    for s in nmr.slices.iter().filter(usable) {
        // grains in the slice on average, over its volume: n* per d³
        let n = particles * s.windows as f64 / windows as f64 / (area * (s.z_high - s.z_low));
        let (re, im, err) = match axis {
            Axis::Z => (&s.h_z_re, &s.h_z_im, &s.h_z_err),
            Axis::X => (&s.h_x_re, &s.h_x_im, &s.h_x_err),
        };
        let v = 0.5 * (s.z_low + s.z_high) * d_mm;
        let mut rows: Vec<(f64, f64, f64, f64)> = Vec::new();
        for k in 0..nmr.q.len() {
            // at q = 0 the signal per grain is exactly 1: the error of the nearest q stands in
            let e = err[k.max(1)].unwrap_or_default() * n;
            rows.push((nmr.q[k] / d_mm, n * re[k], n * im[k], e));
            if nmr.q[k] > 0.0 {
                rows.push((-nmr.q[k] / d_mm, n * re[k], -n * im[k], e));
            }
        }
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (q, a, b, e) in rows {
            let _ = writeln!(out, "{v:.4},{q:.6},{a:.8e},{b:.8e},{e:.3e}");
        }
    }
    out
}
