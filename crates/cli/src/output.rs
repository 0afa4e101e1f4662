//! Files the CLI writes, and the one place their rules are checked (README, "Reliability"):
//!
//! - a regular file is written whole to a temporary file next to it (`.NAME.tmp-PID`; those a
//!   killed run left behind are removed by the next write of NAME) and renamed over it, so no
//!   half-written file is ever left behind; the file's permission bits are kept;
//! - a symbolic link is followed and its target written that way (the link stays a link);
//! - a file with several hard links is replaced the same way: the path written gets the new
//!   content whole, the other links keep the old file (writing in place could leave every link
//!   truncated by a failure, or mixed by two concurrent writers);
//! - a character device (`/dev/null`) or a FIFO is written through, never replaced by a file; a
//!   FIFO waits at most [`FIFO_WAIT`] for a reader to open it, then is refused (exit 2), so a
//!   FIFO nobody reads cannot hang a command;
//! - a read-only file, a directory, a block device or a socket is refused (exit 2) untouched;
//! - [`check_outputs`] checks every target of a command before any is written: its directory
//!   exists and is writable, it is none of the command's inputs, no two targets are one file.

use crate::CliError;
use granhydro_integrator::Point;
use std::fmt::Write as _;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write as _};
use std::path::{Path, PathBuf};

/// How many symbolic links are followed before a path is refused as a loop.
const MAX_LINKS: usize = 40;

/// How long a write to a FIFO waits for a reader to open its other end.
pub const FIFO_WAIT: std::time::Duration = std::time::Duration::from_secs(10);

/// Where a command's bytes for one path go.
#[derive(Debug)]
enum Target {
    /// A regular file (or none yet): a temporary file next to it renamed over it, with the
    /// permission bits `mode` of the file it replaces.
    Replace { path: PathBuf, mode: Option<u32> },
    /// Written through in place, never truncated or replaced: a character device or a FIFO.
    Through { path: PathBuf },
}

impl Target {
    fn path(&self) -> &Path {
        match self {
            Target::Replace { path, .. } | Target::Through { path, .. } => path,
        }
    }
}

fn cannot(path: &Path, why: impl std::fmt::Display) -> CliError {
    CliError::Input(format!("cannot write {}: {why}", path.display()))
}

/// A target that was opened but whose writing failed (a full disk, an I/O error): not the
/// user's input, exit 1.
fn failed_writing(path: &Path, why: impl std::fmt::Display) -> CliError {
    CliError::Io(format!("cannot write {}: {why}", path.display()))
}

/// The directory a path is in ("." for a bare name).
fn dir_of(path: &Path) -> &Path {
    path.parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// `path` with every symbolic link of its last component followed (the target need not exist).
fn follow_links(path: &Path) -> Result<PathBuf, CliError> {
    let mut path = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match std::fs::symlink_metadata(&path) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&path).map_err(|e| cannot(&path, e))?;
                path = dir_of(&path).join(link);
            }
            _ => return Ok(path),
        }
    }
    Err(cannot(
        &path,
        format!("more than {MAX_LINKS} symbolic links"),
    ))
}

#[cfg(unix)]
fn dir_writable(dir: &Path) -> bool {
    use std::os::unix::ffi::OsStrExt;
    let Ok(c) = std::ffi::CString::new(dir.as_os_str().as_bytes()) else {
        return false;
    };
    // SAFETY: `c` is a valid NUL-terminated path for the duration of the call.
    unsafe { libc::access(c.as_ptr(), libc::W_OK) == 0 }
}

#[cfg(not(unix))]
fn dir_writable(_dir: &Path) -> bool {
    true
}

/// The permission bits of a file, to give its replacement.
#[cfg(unix)]
fn mode_of(m: &std::fs::Metadata) -> Option<u32> {
    use std::os::unix::fs::PermissionsExt;
    Some(m.permissions().mode() & 0o7777)
}

#[cfg(not(unix))]
fn mode_of(_m: &std::fs::Metadata) -> Option<u32> {
    None
}

/// Whether a file that is not regular is one written through (character device or FIFO).
#[cfg(unix)]
fn writes_through(ft: std::fs::FileType) -> bool {
    use std::os::unix::fs::FileTypeExt;
    ft.is_char_device() || ft.is_fifo()
}

#[cfg(not(unix))]
fn writes_through(_ft: std::fs::FileType) -> bool {
    false
}

/// Whether `path` is written through (a character device or a FIFO, never replaced by a file),
/// or why it is refused as an output.
pub fn is_written_through(path: &Path) -> Result<bool, CliError> {
    Ok(matches!(target(path)?, Target::Through { .. }))
}

/// How `path` is written, or why it is refused: the one place the output rules are decided.
fn target(path: &Path) -> Result<Target, CliError> {
    let path = follow_links(path)?;
    let m = match std::fs::metadata(&path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            let dir = dir_of(&path);
            if !dir.is_dir() {
                return Err(cannot(
                    &path,
                    format!("directory {} does not exist", dir.display()),
                ));
            }
            if !dir_writable(dir) {
                return Err(cannot(
                    &path,
                    format!("directory {} is not writable", dir.display()),
                ));
            }
            if path.file_name().is_none() {
                return Err(cannot(&path, "not a file path"));
            }
            return Ok(Target::Replace { path, mode: None });
        }
        Err(e) => return Err(cannot(&path, e)),
    };
    let ft = m.file_type();
    if ft.is_dir() {
        Err(cannot(&path, "it is a directory"))
    } else if writes_through(ft) {
        Ok(Target::Through { path })
    } else if !ft.is_file() {
        Err(cannot(
            &path,
            "not a regular file, character device or FIFO",
        ))
    } else if m.permissions().readonly() {
        Err(cannot(
            &path,
            "the file is read-only (make it writable or choose another path)",
        ))
    } else if !dir_writable(dir_of(&path)) {
        Err(cannot(
            &path,
            format!("directory {} is not writable", dir_of(&path).display()),
        ))
    } else {
        let mode = mode_of(&m);
        Ok(Target::Replace { path, mode })
    }
}

/// What identifies a file: device and inode if it exists, else its resolved path.
#[derive(PartialEq, Eq, Debug)]
enum FileKey {
    Inode(u64, u64),
    Path(PathBuf),
}

fn file_key(path: &Path) -> Option<FileKey> {
    #[cfg(unix)]
    if let Ok(m) = std::fs::metadata(path) {
        use std::os::unix::fs::MetadataExt;
        return Some(FileKey::Inode(m.dev(), m.ino()));
    }
    let dir = dir_of(path).canonicalize().ok()?;
    Some(FileKey::Path(dir.join(path.file_name()?)))
}

/// Checks every output of a command before any is written (see the module documentation):
/// each is writable by [`write_atomic`]'s rules, none is one of `inputs`, no two regular files
/// among them are the same file. `outputs` pairs each path with the option that named it.
pub fn check_outputs(outputs: &[(&str, Option<&Path>)], inputs: &[&Path]) -> Result<(), CliError> {
    let mut seen: Vec<(&str, &Path, FileKey)> = Vec::new();
    for &(flag, path) in outputs {
        let Some(path) = path else { continue };
        let target = target(path)?;
        let Some(key) = file_key(target.path()) else {
            continue;
        };
        if let Some(input) = inputs.iter().find(|i| file_key(i).as_ref() == Some(&key)) {
            return Err(CliError::Input(format!(
                "{flag} {} is an input of this command ({}): write the output to another file",
                path.display(),
                input.display()
            )));
        }
        if matches!(target, Target::Through { .. }) {
            continue; // /dev/null twice is fine
        }
        if let Some((other, p, _)) = seen.iter().find(|(_, _, k)| *k == key) {
            return Err(CliError::Input(format!(
                "{flag} {} and {other} {} are the same file: give each output its own path",
                path.display(),
                p.display()
            )));
        }
        seen.push((flag, path, key));
    }
    Ok(())
}

/// Writes `contents` to `path` by the rules of the module documentation.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), CliError> {
    write_atomic_with(path, |w| w.write_all(contents))
}

/// Writes to `path` what `fill` streams, by the rules of the module documentation: a regular
/// file through a temporary file in its directory renamed over it (on any failure the
/// temporary file is removed and `path` is left as it was), a device or FIFO written through.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), CliError> {
    match target(path)? {
        Target::Through { path } => {
            let file = open_through(&path)?;
            let mut w = BufWriter::new(file);
            fill(&mut w)
                .and_then(|()| w.flush())
                .map_err(|e| failed_writing(&path, e))
        }
        Target::Replace { path, mode } => replace(&path, mode, fill),
    }
}

/// Opens a device or FIFO to write through it. A FIFO is opened without blocking (which fails
/// with ENXIO while no reader has it open), retried every 50 ms for [`FIFO_WAIT`], then made
/// blocking for the writes.
#[cfg(unix)]
fn open_through(path: &Path) -> Result<File, CliError> {
    use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
    use std::os::unix::io::AsRawFd;
    let fifo = std::fs::metadata(path).is_ok_and(|m| m.file_type().is_fifo());
    if !fifo {
        return OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| cannot(path, e));
    }
    let start = std::time::Instant::now();
    loop {
        match OpenOptions::new()
            .write(true)
            .custom_flags(libc::O_NONBLOCK)
            .open(path)
        {
            Ok(file) => {
                let fd = file.as_raw_fd();
                // SAFETY: fcntl on a descriptor this function owns; no memory is passed.
                let flags = unsafe { libc::fcntl(fd, libc::F_GETFL) };
                if flags < 0
                    || unsafe { libc::fcntl(fd, libc::F_SETFL, flags & !libc::O_NONBLOCK) } < 0
                {
                    return Err(cannot(path, std::io::Error::last_os_error()));
                }
                return Ok(file);
            }
            Err(e) if e.raw_os_error() == Some(libc::ENXIO) => {
                if start.elapsed() >= FIFO_WAIT {
                    return Err(cannot(
                        path,
                        format!(
                            "it is a FIFO that no reader opened within {} s (start the reader \
                             first, e.g. `cat FIFO &`)",
                            FIFO_WAIT.as_secs()
                        ),
                    ));
                }
                std::thread::sleep(std::time::Duration::from_millis(50));
            }
            Err(e) => return Err(cannot(path, e)),
        }
    }
}

#[cfg(not(unix))]
fn open_through(path: &Path) -> Result<File, CliError> {
    OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(|e| cannot(path, e))
}

/// Puts the finished file `done` (a sweep's partial results) at `path` by the same rules: a
/// regular target is replaced by renaming `done` over it (keeping the target's permission
/// bits), a device or FIFO gets `done`'s content written through; `done` is
/// gone afterwards.
pub fn install(done: &Path, path: &Path) -> Result<(), CliError> {
    if let Target::Replace {
        path: resolved,
        mode,
    } = target(path)?
    {
        let renamed = File::open(done)
            .and_then(|f| set_mode(&f, mode))
            .and_then(|()| std::fs::rename(done, &resolved));
        if renamed.is_ok() {
            return Ok(());
        }
    }
    // through, or rename failed (e.g. a link to another file system): copy, then remove
    let mut from = File::open(done).map_err(|e| cannot(path, e))?;
    write_atomic_with(path, |w| std::io::copy(&mut from, w).map(|_| ()))?;
    std::fs::remove_file(done).map_err(|e| cannot(done, e))
}

fn replace(
    path: &Path,
    mode: Option<u32>,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), CliError> {
    let name = path
        .file_name()
        .ok_or_else(|| cannot(path, "not a file path"))?;
    let prefix = format!(".{}.tmp-", name.to_string_lossy());
    remove_stale_temporaries(dir_of(path), &prefix);
    let tmp = dir_of(path).join(format!("{prefix}{}", std::process::id()));
    let file = File::create(&tmp).map_err(|e| cannot(path, e))?;
    let result = set_mode(&file, mode)
        .and_then(|()| {
            let mut w = BufWriter::new(file);
            fill(&mut w)?;
            w.into_inner().map_err(|e| e.into_error())?.sync_all()
        })
        .and_then(|()| std::fs::rename(&tmp, path));
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(failed_writing(path, e));
    }
    Ok(())
}

/// Removes the temporary files `PREFIXPID` in `dir` that a killed run left behind: those whose
/// process no longer runs (Linux: no `/proc/PID`). Another live run's temporary file stays;
/// elsewhere nothing is removed.
fn remove_stale_temporaries(dir: &Path, prefix: &str) {
    if !cfg!(target_os = "linux") {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name
            .to_str()
            .and_then(|n| n.strip_prefix(prefix))
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        let regular = entry.file_type().is_ok_and(|t| t.is_file());
        if regular && !Path::new("/proc").join(pid.to_string()).exists() {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

#[cfg(unix)]
fn set_mode(file: &File, mode: Option<u32>) -> std::io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    match mode {
        Some(m) => file.set_permissions(std::fs::Permissions::from_mode(m)),
        None => Ok(()),
    }
}

#[cfg(not(unix))]
fn set_mode(_file: &File, _mode: Option<u32>) -> std::io::Result<()> {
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
