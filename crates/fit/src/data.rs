//! Measured profiles: one CSV per data set.
//!
//! Header row naming the columns (any order, extra columns ignored): `z` (height in grain
//! diameters from any origin), `n` (density, any normalization), either `T` or both `T_z` and
//! `T_x` (dimensionless temperatures; the isotropic model is compared with
//! T = T_z/3 + 2 T_x/3, model.md §3), and optional one-sigma errors `n_err`, `T_err`
//! (or `T_z_err`, `T_x_err`). Lines starting with `#` and blank lines are skipped.

use std::fmt;
use std::path::Path;

/// A data-file error naming the file, the line and (where it applies) the column.
#[derive(Debug, Clone, PartialEq)]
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

/// A file's text and its display name, or an error naming it.
pub fn read_text(path: &Path) -> Result<(String, String), DataError> {
    let file = path.display().to_string();
    match std::fs::read_to_string(path) {
        Ok(text) => Ok((text, file)),
        Err(e) => Err(DataError {
            file,
            line: 0,
            column: None,
            message: format!("cannot read: {e}"),
        }),
    }
}

/// A measured profile.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileData {
    /// Heights (data origin), d.
    pub z: Vec<f64>,
    /// Densities.
    pub n: Vec<f64>,
    /// Temperatures T = T_z/3 + 2 T_x/3 (or T).
    pub t: Vec<f64>,
    /// One-sigma density errors, if given.
    pub n_err: Option<Vec<f64>>,
    /// One-sigma temperature errors, if given.
    pub t_err: Option<Vec<f64>>,
}

impl ProfileData {
    /// Reads a CSV file.
    pub fn read(path: &Path) -> Result<ProfileData, DataError> {
        let (text, file) = read_text(path)?;
        ProfileData::parse(&text, &file)
    }

    /// Parses CSV text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<ProfileData, DataError> {
        let t = Table::parse(
            text,
            file,
            &["z", "n"],
            &["T", "T_z", "T_x", "n_err", "T_err", "T_z_err", "T_x_err"],
        )?;
        let split = t.has("T_z") && t.has("T_x");
        if !t.has("T") && !split {
            return Err(t.header_error(
                "T",
                "missing column: give `T`, or both `T_z` and `T_x`".into(),
            ));
        }
        let rows = 0..t.rows();
        let col = |name: &str| rows.clone().map(|r| t.get(r, name)).collect::<Vec<f64>>();
        let positive = |name: &str| -> Result<Vec<f64>, DataError> {
            rows.clone()
                .map(|r| {
                    let v = t.get(r, name);
                    if v > 0.0 {
                        Ok(v)
                    } else {
                        Err(t.error(r, name, format!("{v}: an error bar must be > 0")))
                    }
                })
                .collect()
        };
        let temp = if t.has("T") {
            col("T")
        } else {
            col("T_z")
                .iter()
                .zip(col("T_x"))
                .map(|(a, b)| a / 3.0 + 2.0 * b / 3.0)
                .collect()
        };
        let t_err = if t.has("T_err") {
            Some(positive("T_err")?)
        } else if t.has("T_z_err") && t.has("T_x_err") {
            // σ of T_z/3 + 2 T_x/3 for independent errors.
            let (a, b) = (positive("T_z_err")?, positive("T_x_err")?);
            Some(
                a.iter()
                    .zip(b)
                    .map(|(a, b)| (a * a / 9.0 + 4.0 * b * b / 9.0).sqrt())
                    .collect(),
            )
        } else {
            None
        };
        Ok(ProfileData {
            z: col("z"),
            n: col("n"),
            t: temp,
            n_err: if t.has("n_err") {
                Some(positive("n_err")?)
            } else {
                None
            },
            t_err,
        })
    }

    /// ∫ n dz by the trapezoidal rule over the data heights (sorted by z).
    pub fn integral_n(&self) -> f64 {
        let mut idx: Vec<usize> = (0..self.z.len()).collect();
        idx.sort_by(|&a, &b| self.z[a].total_cmp(&self.z[b]));
        idx.windows(2)
            .map(|w| 0.5 * (self.n[w[0]] + self.n[w[1]]) * (self.z[w[1]] - self.z[w[0]]))
            .sum()
    }

    /// Scales n (and its errors) so that ∫ n dz = `area_density`.
    pub fn normalize(&mut self, area_density: f64) {
        let s = area_density / self.integral_n();
        self.n.iter_mut().for_each(|v| *v *= s);
        if let Some(e) = self.n_err.as_mut() {
            e.iter_mut().for_each(|v| *v *= s);
        }
    }
}

/// A numeric CSV table with named columns: a header row (names up to an optional `[unit]`),
/// then rows of numbers; `#` lines and blank lines skipped. Only the requested columns are
/// read, and every cell read must be a finite number; errors name file, line and column.
#[derive(Clone, Debug)]
pub struct Table {
    file: String,
    header_line: usize,
    names: Vec<String>,
    columns: Vec<(String, Vec<f64>)>,
    lines: Vec<usize>,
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
            for (k, (i, name)) in wanted.iter().enumerate() {
                let cell = cells.get(*i).ok_or_else(|| {
                    err(
                        line,
                        Some(name),
                        format!("row has {} cells, the header {}", cells.len(), names.len()),
                    )
                })?;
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

    /// An error at row `r`, column `name`.
    pub fn error(&self, r: usize, name: &str, message: String) -> DataError {
        DataError {
            file: self.file.clone(),
            line: self.lines[r],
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
