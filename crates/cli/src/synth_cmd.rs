//! `granhydro synth`: synthetic profile data from the model, for twin experiments.

use crate::CliError;
use crate::output::{check_outputs, write_atomic};
use crate::scene_args::SceneArgs;
use crate::scene_args::solve;
use clap::Args;
use granhydro_experiment::rng::SplitMix64;
use granhydro_fit::synth::{check_floor, check_noise, synthesize, to_csv};
use std::path::PathBuf;

/// Arguments of `granhydro synth`.
#[derive(Args, Debug)]
pub struct SynthArgs {
    #[command(flatten)]
    pub bed: SceneArgs,
    /// Heights in the data's origin: `START:STEP:END` (inclusive, at most 1 000 000 heights) or
    /// a comma-separated list.
    #[arg(long, allow_hyphen_values = true)]
    pub heights: String,
    /// Relative one-sigma noise on n and T (e.g. 0.03), also written as n_err, T_err.
    #[arg(long, allow_negative_numbers = true)]
    pub noise: f64,
    /// Seed of the noise (SplitMix64).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Floor height z0 in the data's origin (model height = z - z0).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub floor: f64,
    /// Output CSV (`z,n,T,n_err,T_err`).
    #[arg(long, value_name = "data.csv")]
    pub output: PathBuf,
}

fn parse_heights(spec: &str) -> Result<Vec<f64>, CliError> {
    let bad = |m: String| CliError::Input(format!("--heights `{spec}`: {m}"));
    let num = |s: &str| -> Result<f64, CliError> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| bad(format!("`{s}` is not a number")))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(bad(format!("{v} is not finite")))
        }
    };
    let parts: Vec<&str> = spec.split(':').collect();
    let z = if parts.len() == 3 {
        let (a, h, b) = (num(parts[0])?, num(parts[1])?, num(parts[2])?);
        if !(h > 0.0 && b >= a) {
            return Err(bad("need STEP > 0 and END ≥ START".into()));
        }
        let count = ((b - a) / h + 1e-9).floor() as usize + 1;
        if count > crate::limits::MAX_POINTS {
            return Err(bad(format!(
                "{count} heights is too many (at most {})",
                crate::limits::MAX_POINTS
            )));
        }
        (0..count).map(|k| a + h * k as f64).collect()
    } else if parts.len() == 1 {
        spec.split(',').map(num).collect::<Result<Vec<_>, _>>()?
    } else {
        return Err(bad("use START:STEP:END or a comma-separated list".into()));
    };
    if z.is_empty() {
        return Err(bad("no heights".into()));
    }
    Ok(z)
}

/// Runs `granhydro synth`.
pub fn run(args: SynthArgs) -> Result<(), CliError> {
    check_outputs(&[("--output", Some(&args.output))], &args.bed.inputs())?;
    let heights = parse_heights(&args.heights)?;
    // the noise before the solve, so that a bad one costs nothing
    check_noise(args.noise).map_err(|e| CliError::Input(format!("synth: {e}")))?;
    check_floor(args.floor)
        .map_err(|why| CliError::Input(format!("--floor {why}, got {}", args.floor)))?;
    let scene = args.bed.resolve_one_temperature("synth")?;
    let profile = solve(&scene, None)?;
    let mut rng = SplitMix64::new(args.seed);
    let data = synthesize(&profile, &heights, args.floor, args.noise, &mut rng)
        .map_err(|e| CliError::Input(format!("synth: {e}")))?;
    write_atomic(&args.output, to_csv(&data).as_bytes())?;
    warn!(
        "wrote {} points of {} (n_A* = {}, {}) with {} % noise, seed {} to {}",
        data.z.len(),
        profile.closure,
        profile.area_density,
        scene.bed.drive().describe(),
        args.noise * 100.0,
        args.seed,
        args.output.display()
    );
    Ok(())
}
