//! Files the CLI writes: written whole to a temporary file next to the target and renamed, so
//! no half-written file is ever left behind; profile CSV with units in the header.

use crate::CliError;
use granhydro_integrator::Point;
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::path::Path;

/// Writes `contents` to `path` atomically (temporary file in the same directory, then rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), CliError> {
    write_atomic_with(path, |w| w.write_all(contents))
}

/// Writes to `path` atomically what `fill` streams into a temporary file in the same directory,
/// then renames it over `path`; on any failure the temporary file is removed and `path` is
/// left as it was.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), CliError> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(CliError::Input(format!(
            "cannot write {}: directory {} does not exist",
            path.display(),
            dir.display()
        )));
    }
    let name = path
        .file_name()
        .ok_or_else(|| CliError::Input(format!("{} is not a file path", path.display())))?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = File::create(&tmp)
        .and_then(|file| {
            let mut w = BufWriter::new(file);
            fill(&mut w)?;
            w.into_inner().map_err(|e| e.into_error())?.sync_all()
        })
        .and_then(|()| std::fs::rename(&tmp, path));
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(CliError::Input(format!(
            "cannot write {}: {e}",
            path.display()
        )));
    }
    Ok(())
}

/// The CSV header of a profile: each column with its unit (docs/physics/model.md §2).
pub const PROFILE_HEADER: &str =
    "z [d],n [d^-3],T [m g d],p [m g d^-2],q [m (g/d)^(3/2)],column_mass [d^-2]";

/// A profile as CSV, one row per point, floor first.
pub fn profile_csv(points: &[Point]) -> String {
    let mut out = String::with_capacity(64 * (points.len() + 1));
    out.push_str(PROFILE_HEADER);
    out.push('\n');
    for p in points {
        let _ = writeln!(
            out,
            "{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e}",
            p.height, p.density, p.temperature, p.pressure, p.heat_flux, p.column_mass
        );
    }
    out
}
