//! `granhydro`: steady hydrodynamics of vibrofluidized granular beds from the command line.
//!
//! Every failure prints one message on stderr and exits non-zero: 2 for bad input (unknown
//! names, out-of-range numbers, malformed files), 1 for a numerical failure.

/// `println!` that returns a write failure on stdout (a full disk, a closed descriptor) as a
/// [`CliError::Io`] from the enclosing function (exit 1) instead of panicking. A closed pipe
/// still ends the program quietly through SIGPIPE (see `default_sigpipe`).
macro_rules! out {
    () => {
        out!("")
    };
    ($($arg:tt)*) => {
        $crate::error::stdout_line(format_args!($($arg)*))?
    };
}

/// `eprintln!` that ignores a failing stderr instead of panicking: there is nowhere left to
/// report it.
macro_rules! warn {
    () => {
        warn!("")
    };
    ($($arg:tt)*) => {
        $crate::error::stderr_line(format_args!($($arg)*))
    };
}

/// `eprint!` (no newline: a progress line) that ignores a failing stderr.
macro_rules! warn_part {
    ($($arg:tt)*) => {
        $crate::error::stderr_part(format_args!($($arg)*))
    };
}

mod analysis_cmd;
mod closure_cmd;
mod compare_cmd;
mod error;
mod fit_cmd;
mod ivp_cmd;
mod limits;
mod output;
#[cfg(feature = "peer")]
mod peer;
mod report_cmd;
mod scene_args;
mod simulate_cmd;
mod simulate_ensemble;
mod solve_cmd;
mod solve_two;
mod spec_file;
mod sweep;
mod sweep_cmd;
mod sweep_map;
mod sweep_run;
mod synth_cmd;
mod work_cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

pub use error::CliError;

/// Steady hydrodynamics of vibrofluidized granular beds with pluggable kinetic-theory closures.
#[derive(Parser, Debug)]
#[command(name = "granhydro", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// List or evaluate kinetic-theory closures.
    #[command(subcommand)]
    Closure(closure_cmd::ClosureCommand),
    /// Solve a reference stiff initial-value problem and score it against its reference
    /// solution (Bari's mescd), with the work counts.
    Ivp(ivp_cmd::IvpArgs),
    /// Solve the steady density and temperature profile of one bed (scene file, built-in
    /// example or flags): summary, CSV, SVG plot.
    Solve(solve_cmd::SolveArgs),
    /// Solve one bed with several closures side by side: a table and one plot.
    Compare(compare_cmd::CompareArgs),
    /// Error against run time of the profile solver for one bed: every integration method at
    /// tolerances 1e-4 … 1e-12 against a reference solve, a table and a log-log plot.
    WorkPrecision(work_cmd::WorkArgs),
    /// Fit measured profiles (study file): per data set a floor z0 and a heat input q0*, one
    /// restitution for all; several closures side by side.
    Fit(fit_cmd::FitArgs),
    /// Parameter studies: sweep a scene's parameters and closures on all cores (grid or Latin
    /// hypercube), one row per bed, resumable, in shards for a cluster; phase maps.
    Sweep(sweep_cmd::SweepArgs),
    /// Synthetic profile data from the model, with noise, for twin experiments.
    Synth(synth_cmd::SynthArgs),
    /// Event-driven simulation of the vibrated bed (or a periodic gas): time-averaged
    /// profiles, the floor's power input, velocity distributions and virtual NMR data.
    Simulate(simulate_cmd::SimulateArgs),
    /// The theory comparison against simulated beds (report file): the fit's heights, joint
    /// fits of every closure (ε free and fixed), predictions from the simulated heat input, the
    /// impact velocity, anisotropy, α and the virtual NMR chain, as REPORT.md with figures.
    Report(report_cmd::ReportArgs),
    /// Derived quantities of an experiment: n_A*, layers, fluidization number, ω*, v0, and
    /// with a heat input the power and mean impact velocity.
    Derive(analysis_cmd::DeriveArgs),
    /// Mean free path λ*(n*) (Huan et al. 2004, eq. (B1)) and the ballistic/diffusive crossover time.
    MeanFreePath(analysis_cmd::MfpArgs),
    /// NMR data reduction: q-space to density and RMS displacement, propagator, velocity
    /// distribution and horizontal-profile fits.
    #[command(subcommand)]
    Nmr(analysis_cmd::NmrCommand),
}

/// A closed output pipe (`granhydro ivp rober --sweep | head`) ends the program quietly, as it
/// does other Unix tools, instead of an error from `out!`: SIGPIPE gets its default action back
/// (the Rust runtime ignores it).
#[cfg(unix)]
fn default_sigpipe() {
    // SAFETY: called first in main, before any thread exists; SIG_DFL is a valid disposition.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

#[cfg(not(unix))]
fn default_sigpipe() {}

fn main() -> ExitCode {
    default_sigpipe();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let printed = e.print();
            if e.use_stderr() {
                return ExitCode::from(2);
            }
            // --help and --version go to stdout: a full or closed one is a failure (exit 1)
            let failed = printed
                .and_then(|()| std::io::Write::flush(&mut std::io::stdout()))
                .is_err()
                || error::stdout_closed();
            return ExitCode::from(if failed {
                warn!("error: cannot write to standard output");
                1
            } else {
                0
            });
        }
    };
    let result = match cli.command {
        Command::Closure(cmd) => closure_cmd::run(cmd),
        Command::Ivp(args) => ivp_cmd::run(args),
        Command::Solve(args) => solve_cmd::run(args),
        Command::Compare(args) => compare_cmd::run(args),
        Command::WorkPrecision(args) => work_cmd::run(args),
        Command::Fit(args) => fit_cmd::run(args),
        Command::Synth(args) => synth_cmd::run(args),
        Command::Simulate(args) => simulate_cmd::run(args),
        Command::Report(args) => report_cmd::run(args),
        Command::Sweep(args) => sweep_cmd::run_cmd(args),
        Command::Derive(args) => analysis_cmd::derive(args),
        Command::MeanFreePath(args) => analysis_cmd::mfp(args),
        Command::Nmr(cmd) => analysis_cmd::nmr(cmd),
    };
    match result.and_then(|()| error::flush_stdout()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            warn!(
                "error: {}",
                error::printable(&granhydro_text::did_you_mean(&e.to_string()))
            );
            ExitCode::from(e.exit_code())
        }
    }
}
