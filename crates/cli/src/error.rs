//! The CLI's error: a message and the exit code it maps to.

use std::fmt;

/// A failure of a command: bad input (exit code 2) or a numerical failure (exit code 1).
#[derive(Debug)]
pub enum CliError {
    /// The user's input is wrong; the message says what is valid.
    Input(String),
    /// The computation failed; the message names the cause.
    Numerical(String),
    /// The run was interrupted (SIGINT or SIGTERM, exit code 130); what it finished is kept.
    Interrupted(String),
}

impl CliError {
    /// Process exit code.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Numerical(_) => 1,
            CliError::Interrupted(_) => 130,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(m) | CliError::Numerical(m) | CliError::Interrupted(m) => {
                f.write_str(m)
            }
        }
    }
}

impl From<granhydro_closures::ClosureError> for CliError {
    fn from(e: granhydro_closures::ClosureError) -> Self {
        CliError::Input(e.to_string())
    }
}

impl From<granhydro_sweep::SweepError> for CliError {
    fn from(e: granhydro_sweep::SweepError) -> Self {
        CliError::Input(e.to_string())
    }
}
