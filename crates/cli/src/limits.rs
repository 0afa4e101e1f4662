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

/// Worker threads a command may start per available core (`sweep --threads`): more only
/// contend for the same cores and, in the thousands, exhaust a shared machine.
pub const THREADS_PER_CORE: usize = 4;

/// The worker threads of `--threads K`: every core without it, else K from 1 to
/// [`THREADS_PER_CORE`] times the available parallelism (`cores`).
pub fn check_threads(threads: Option<usize>, cores: usize) -> Result<usize, CliError> {
    let most = THREADS_PER_CORE * cores.max(1);
    match threads {
        None => Ok(cores.max(1)),
        Some(k) if (1..=most).contains(&k) => Ok(k),
        Some(k) => Err(CliError::Input(format!(
            "--threads {k}: give a whole number of worker threads from 1 to {most} \
             ({THREADS_PER_CORE} per available core; this machine has {cores})"
        ))),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threads_are_bounded_by_the_cores() {
        assert_eq!(check_threads(None, 2).unwrap(), 2);
        assert_eq!(check_threads(Some(8), 2).unwrap(), 8);
        for bad in [0, 9, 10_000] {
            let e = check_threads(Some(bad), 2).unwrap_err().to_string();
            assert!(e.contains("from 1 to 8") && e.contains("has 2"), "{e}");
        }
    }
}
