//! Numeric CSV tables with named columns, as the measured profiles and the NMR data come: a
//! header row, then rows of numbers; errors name the file, the line and the column.

use std::fmt;
use std::path::Path;

/// A data-file error naming the file, the line and (where it applies) the column.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct DataError {
    /// The file.
    pub file: String,
    /// 1-based line, 0 when the problem is the file as a whole.
    pub line: usize,
    /// The column concerned, if any.
    pub column: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for DataError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if self.line > 0 {
            write!(f, ", line {}", self.line)?;
        }
        if let Some(c) = &self.column {
            write!(f, ", column `{c}`")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for DataError {}

/// The largest input file read whole (scene, study, sweep, data and checkpoint files):
/// 256 MiB, far above any real one.
pub const MAX_INPUT_BYTES: u64 = 256 << 20;

fn invalid(message: String) -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::InvalidInput, message)
}

/// Opens an input file: the one place the rule for inputs is checked. It must be a regular
/// file, not a device such as `/dev/zero`, a FIFO, a pipe, a terminal or a directory, which
/// could be endless or block forever. (A file read line by line, such as a sweep's results,
/// may be of any size; [`read_input`] caps a file read whole.)
pub fn open_input(path: &Path) -> std::io::Result<std::fs::File> {
    let check = |m: std::fs::Metadata| {
        if m.is_file() {
            Ok(())
        } else {
            Err(invalid(
                "not a regular file (devices, FIFOs, pipes and directories are not read): give \
                 a file"
                    .into(),
            ))
        }
    };
    check(std::fs::metadata(path)?)?; // before opening: opening a FIFO would block
    let file = std::fs::File::open(path)?;
    check(file.metadata()?)?; // the file opened is the one checked
    Ok(file)
}

/// The largest settings file (a scene, study, sweep, simulation, report or closure file):
/// parsing TOML takes many times its size in memory, and no settings file comes near this.
pub const MAX_SETTINGS_BYTES: u64 = 4 << 20;

/// Reads an input file whole as UTF-8 text: opened by [`open_input`], at most
/// [`MAX_INPUT_BYTES`] (also if it grows while it is read).
pub fn read_input(path: &Path) -> std::io::Result<String> {
    read_bounded(path, MAX_INPUT_BYTES, "an input file")
}

/// [`read_input`] for a settings file: at most [`MAX_SETTINGS_BYTES`], checked before it is
/// read or parsed.
pub fn read_settings(path: &Path) -> std::io::Result<String> {
    read_bounded(
        path,
        MAX_SETTINGS_BYTES,
        "a settings file (scene, study, sweep, simulation or report)",
    )
}

fn read_bounded(path: &Path, limit: u64, what: &str) -> std::io::Result<String> {
    use std::io::Read as _;
    let too_large = || {
        invalid(format!(
            "larger than the {} MiB {what} may have",
            limit >> 20
        ))
    };
    let file = open_input(path)?;
    if file.metadata()?.len() > limit {
        return Err(too_large());
    }
    let mut text = String::new();
    file.take(limit + 1).read_to_string(&mut text)?;
    if text.len() as u64 > limit {
        return Err(too_large());
    }
    Ok(text)
}

/// A file's text and its display name, or an error naming it (read by [`read_input`]).
pub fn read_text(path: &Path) -> Result<(String, String), DataError> {
    let file = path.display().to_string();
    match read_input(path) {
        Ok(text) => Ok((text, file)),
        Err(e) => Err(DataError {
            file,
            line: 0,
            column: None,
            message: format!("cannot read: {e}"),
        }),
    }
}

/// The format of a specification file (scene, closure): JSON for a name ending in `.json`, TOML
/// otherwise; the one place the rule lives (the CLI and the Python module read by it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpecFormat {
    /// TOML (any name not ending in `.json`).
    Toml,
    /// JSON (a name ending in `.json`, any case).
    Json,
}

impl SpecFormat {
    /// The format of the file at `path`, by its extension.
    pub fn of(path: &Path) -> SpecFormat {
        match path.extension() {
            Some(ext) if ext.eq_ignore_ascii_case("json") => SpecFormat::Json,
            _ => SpecFormat::Toml,
        }
    }

    /// "TOML" or "JSON".
    pub fn name(self) -> &'static str {
        match self {
            SpecFormat::Toml => "TOML",
            SpecFormat::Json => "JSON",
        }
    }
}

/// A numeric CSV table with named columns: a header row (names up to an optional `[unit]`,
/// each name once), then rows of numbers, each with as many cells as the header (a decimal
/// comma would shift the columns); `#` lines and blank lines skipped, a leading UTF-8 byte-order
/// mark ignored. Only the requested columns are read, and every cell read must be a finite
/// number; errors name file, line and column.
/// A table of columns held in memory ([`Table::from_columns`], e.g. arrays from Python) obeys
/// the same rules; its errors name the source, the column and the element's index.
#[derive(Clone, Debug)]
pub struct Table {
    file: String,
    header_line: usize,
    names: Vec<String>,
    columns: Vec<(String, Vec<f64>)>,
    lines: Vec<usize>,
    /// Whether the rows are lines of a file (else elements of arrays, counted from 0).
    from_file: bool,
}

impl Table {
    /// Parses `text` with `required` and `optional` columns.
    pub fn parse(
        text: &str,
        file: &str,
        required: &[&str],
        optional: &[&str],
    ) -> Result<Table, DataError> {
        let err = |line: usize, column: Option<&str>, message: String| DataError {
            file: file.to_owned(),
            line,
            column: column.map(str::to_owned),
            message,
        };
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut rows = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (header_line, header) = rows
            .next()
            .ok_or_else(|| err(0, None, "empty file: expected a header row".into()))?;
        let names: Vec<String> = header
            .split(',')
            .map(|h| h.split('[').next().unwrap_or("").trim().to_owned())
            .collect();
        for (i, name) in names.iter().enumerate() {
            if !name.is_empty() && names[..i].contains(name) {
                return Err(err(
                    header_line,
                    Some(name),
                    "repeated column name: give each column once".into(),
                ));
            }
        }
        let mut wanted: Vec<(usize, String)> = Vec::new();
        for &r in required {
            let i = names.iter().position(|n| n == r).ok_or_else(|| {
                err(
                    header_line,
                    Some(r),
                    format!("missing column; the header has: {}", names.join(", ")),
                )
            })?;
            wanted.push((i, r.to_owned()));
        }
        for &o in optional {
            if let Some(i) = names.iter().position(|n| n == o) {
                wanted.push((i, o.to_owned()));
            }
        }
        let mut columns: Vec<(String, Vec<f64>)> = wanted
            .iter()
            .map(|(_, n)| (n.clone(), Vec::new()))
            .collect();
        let mut lines = Vec::new();
        for (line, row) in rows {
            let cells: Vec<&str> = row.split(',').map(str::trim).collect();
            if cells.len() != names.len() {
                return Err(err(
                    line,
                    names.get(cells.len()).map(String::as_str),
                    format!(
                        "row has {} cells, the header {} (numbers take a decimal point, not a \
                         comma)",
                        cells.len(),
                        names.len()
                    ),
                ));
            }
            for (k, (i, name)) in wanted.iter().enumerate() {
                let cell = cells[*i];
                let v: f64 = cell
                    .parse()
                    .map_err(|_| err(line, Some(name), format!("`{cell}` is not a number")))?;
                if !v.is_finite() {
                    return Err(err(line, Some(name), format!("{v} is not finite")));
                }
                columns[k].1.push(v);
            }
            lines.push(line);
        }
        if lines.is_empty() {
            return Err(err(0, None, "no data rows".into()));
        }
        Ok(Table {
            file: file.to_owned(),
            header_line,
            names,
            columns,
            lines,
            from_file: true,
        })
    }

    /// A table of named columns held in memory, checked by the rules of a file: every
    /// `required` column present, every cell a finite number, at least one row; moreover all
    /// columns of one length and none but the `required` and `optional` ones (a misspelt
    /// name is an error, not a column ignored). `source` names the table in errors.
    pub fn from_columns(
        source: &str,
        columns: Vec<(String, Vec<f64>)>,
        required: &[&str],
        optional: &[&str],
    ) -> Result<Table, DataError> {
        let err = |column: Option<&str>, message: String| DataError {
            file: source.to_owned(),
            line: 0,
            column: column.map(str::to_owned),
            message,
        };
        let names: Vec<String> = columns.iter().map(|(n, _)| n.clone()).collect();
        let valid = || [required, optional].concat().join(", ");
        for (name, _) in &columns {
            if !required.contains(&name.as_str()) && !optional.contains(&name.as_str()) {
                return Err(err(
                    Some(name),
                    format!("unknown column; valid are: {}", valid()),
                ));
            }
        }
        for r in required {
            if !names.iter().any(|n| n == r) {
                return Err(err(
                    Some(r),
                    format!("missing column; given are: {}", names.join(", ")),
                ));
            }
        }
        let rows = columns.first().map_or(0, |(_, v)| v.len());
        if rows == 0 {
            return Err(err(None, "no data rows".into()));
        }
        for (name, values) in &columns {
            if values.len() != rows {
                return Err(err(
                    Some(name),
                    format!(
                        "has {} elements, column `{}` {rows}: give every column the same length",
                        values.len(),
                        names[0]
                    ),
                ));
            }
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                return Err(err(
                    Some(name),
                    format!("element {i}: {} is not finite", values[i]),
                ));
            }
        }
        Ok(Table {
            file: source.to_owned(),
            header_line: 0,
            names,
            columns,
            lines: (0..rows).collect(),
            from_file: false,
        })
    }

    /// Number of data rows.
    pub fn rows(&self) -> usize {
        self.lines.len()
    }

    /// Whether a column was read.
    pub fn has(&self, name: &str) -> bool {
        self.columns.iter().any(|(n, _)| n == name)
    }

    /// The value in row `r` of a column that was read (panics on a column not requested).
    pub fn get(&self, r: usize, name: &str) -> f64 {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v[r])
            .unwrap_or_else(|| panic!("column `{name}` was not requested"))
    }

    /// The 1-based line of row `r` in its file (0 for a table held in memory).
    pub fn line(&self, r: usize) -> usize {
        if self.from_file { self.lines[r] } else { 0 }
    }

    /// An error at row `r`, column `name`.
    pub fn error(&self, r: usize, name: &str, message: String) -> DataError {
        let (line, message) = if self.from_file {
            (self.lines[r], message)
        } else {
            (0, format!("element {r}: {message}"))
        };
        DataError {
            file: self.file.clone(),
            line,
            column: Some(name.to_owned()),
            message,
        }
    }

    /// An error about the header.
    pub fn header_error(&self, name: &str, message: String) -> DataError {
        DataError {
            file: self.file.clone(),
            line: self.header_line,
            column: Some(name.to_owned()),
            message: format!("{message}; the header has: {}", self.names.join(", ")),
        }
    }
}
