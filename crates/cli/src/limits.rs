//! Upper bounds of the CLI's size options: the one place they are set and checked, so that no
//! flag can ask for more memory than a workstation has (README, "Reliability").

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
