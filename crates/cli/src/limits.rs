//! Bounds of the CLI's numbers, each set and checked in one place (README, "Reliability"): the
//! upper bound of the size options, so that no flag can ask for more memory than a workstation
//! has, and finite results, so that no command prints NaN or infinity.

use crate::CliError;

/// The most rows or heights a size option (`solve --points`, `nmr propagator --points`,
/// `synth --heights`) may ask for: 10⁶ rows of a profile are about 50 MB in memory.
pub const MAX_POINTS: usize = 1_000_000;

/// An input error unless `min ≤ n ≤ MAX_POINTS`; the message names `flag` and the valid range.
pub fn check_points(flag: &str, n: usize, min: usize) -> Result<(), CliError> {
    if (min..=MAX_POINTS).contains(&n) {
        Ok(())
    } else {
        Err(CliError::Input(format!(
            "{flag} {n}: give between {min} and {MAX_POINTS} points"
        )))
    }
}

/// An input error naming the first of `results` (name, value) that is not finite: the
/// arguments of `command` lie outside the range its formulas can be evaluated in.
pub fn check_finite(command: &str, results: &[(&str, f64)]) -> Result<(), CliError> {
    match results.iter().find(|(_, v)| !v.is_finite()) {
        None => Ok(()),
        Some((name, v)) => Err(CliError::Input(format!(
            "{command}: these arguments give {name} = {v}, not a finite number: give values of \
             realistic magnitude"
        ))),
    }
}
