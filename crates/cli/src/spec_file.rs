//! Specification files (scenes, closures): JSON for a name ending in `.json`, TOML otherwise.
//! The one place the format is chosen; a read or parse error names the file and its format.

use crate::CliError;
use std::fmt::Display;
use std::path::Path;

use granhydro_experiment::table::SpecFormat;

/// Reads the `what` (e.g. "scene file") at `path` and parses it with the parser of its format.
pub fn read<T, E: Display>(
    path: &Path,
    what: &str,
    from_toml: impl FnOnce(&str) -> Result<T, E>,
    from_json: impl FnOnce(&str) -> Result<T, E>,
) -> Result<T, CliError> {
    let text = granhydro_experiment::table::read_settings(path)
        .map_err(|e| CliError::Input(format!("cannot read {what} {}: {e}", path.display())))?;
    let format = SpecFormat::of(path);
    match format {
        SpecFormat::Toml => from_toml(&text),
        SpecFormat::Json => from_json(&text),
    }
    .map_err(|e| {
        CliError::Input(format!(
            "{}: invalid {} {what} (a name ending in .json is read as JSON, any other as \
             TOML): {e}",
            path.display(),
            format.name()
        ))
    })
}
