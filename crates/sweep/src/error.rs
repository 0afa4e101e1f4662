//! The typed error of a sweep file and of the sweep's command-line choices.

use std::path::PathBuf;
use thiserror::Error;

/// Why a sweep cannot run: every variant names the field (or file) and says what is valid. A
/// bed's numerical failure is never one of these: it is a row.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SweepError {
    /// A file could not be read.
    #[error("cannot read {what} {}: {message}", path.display())]
    Read {
        /// "sweep file", "base scene", "results file".
        what: &'static str,
        /// The path.
        path: PathBuf,
        /// The operating system's message.
        message: String,
    },
    /// Writing the merged results failed (a full disk, an I/O error): not the input's fault.
    #[error("cannot write the merged results: {message}")]
    Write {
        /// The operating system's message.
        message: String,
    },
    /// A file is not valid TOML or has keys a sweep file does not have.
    #[error("{}: {}", path.display(), message.trim_end())]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parser's message (names the key and the line).
        message: String,
    },
    /// The base scene is not a valid scene.
    #[error("base scene {}: {message}", path.display())]
    Base {
        /// The scene file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// An axis name that is not a scene parameter.
    #[error("unknown axis `{name}` in [axes]: valid axes are {valid}")]
    UnknownAxis {
        /// The name given.
        name: String,
        /// The valid names, comma-separated.
        valid: String,
    },
    /// A field with a value that is not valid; `expected` says what is.
    #[error("`{field}` {problem}: {expected}")]
    Field {
        /// The field, e.g. `axes.heat_input.points`.
        field: String,
        /// What is wrong, e.g. "is 0".
        problem: String,
        /// What is valid.
        expected: String,
    },
    /// Two axes set the same scene parameter.
    #[error("axes `{first}` and `{second}` both set {what}: sweep only one of them")]
    Conflict {
        /// The first axis.
        first: &'static str,
        /// The second axis.
        second: &'static str,
        /// The parameter both set.
        what: &'static str,
    },
    /// A `--shard I/N` that is not a part of the sweep.
    #[error("shard `{given}` is not valid: give I/N with whole numbers 1 ≤ I ≤ N (e.g. 2/4)")]
    Shard {
        /// What was given.
        given: String,
    },
    /// A results file (partial run, shard output) that does not belong to this sweep.
    #[error("{}: {message}", path.display())]
    Results {
        /// The file.
        path: PathBuf,
        /// What does not match, and where.
        message: String,
    },
}

impl SweepError {
    /// A [`SweepError::Field`].
    pub fn field(
        field: impl Into<String>,
        problem: impl Into<String>,
        expected: impl Into<String>,
    ) -> SweepError {
        SweepError::Field {
            field: field.into(),
            problem: problem.into(),
            expected: expected.into(),
        }
    }
}
