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
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| DataError {
            file: file.clone(),
            line: 0,
            column: None,
            message: format!("cannot read: {e}"),
        })?;
        ProfileData::parse(&text, &file)
    }

    /// Parses CSV text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<ProfileData, DataError> {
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
        // Column names up to an optional unit in brackets: "z [d]" is `z`.
        let names: Vec<String> = header
            .split(',')
            .map(|h| h.split('[').next().unwrap_or("").trim().to_owned())
            .collect();
        let col = |name: &str| names.iter().position(|n| n == name);
        let need = |name: &str| {
            col(name).ok_or_else(|| {
                err(
                    header_line,
                    Some(name),
                    format!("missing column; the header has: {}", names.join(", ")),
                )
            })
        };
        let iz = need("z")?;
        let in_ = need("n")?;
        let temp = match (col("T"), col("T_z"), col("T_x")) {
            (Some(i), _, _) => Temp::Single(i),
            (None, Some(a), Some(b)) => Temp::Split(a, b),
            _ => {
                return Err(err(
                    header_line,
                    Some("T"),
                    "missing column: give `T`, or both `T_z` and `T_x`".into(),
                ));
            }
        };
        let n_err_col = col("n_err");
        let t_err_col = match (col("T_err"), col("T_z_err"), col("T_x_err")) {
            (Some(i), _, _) => Some(Temp::Single(i)),
            (None, Some(a), Some(b)) => Some(Temp::Split(a, b)),
            _ => None,
        };
        let mut d = ProfileData {
            z: vec![],
            n: vec![],
            t: vec![],
            n_err: n_err_col.map(|_| vec![]),
            t_err: t_err_col.map(|_| vec![]),
        };
        for (line, row) in rows {
            let cells: Vec<&str> = row.split(',').map(str::trim).collect();
            let get = |i: usize| -> Result<f64, DataError> {
                let name = &names[i];
                let cell = cells.get(i).ok_or_else(|| {
                    err(
                        line,
                        Some(name),
                        format!("row has {} cells, header {}", cells.len(), names.len()),
                    )
                })?;
                let v: f64 = cell
                    .parse()
                    .map_err(|_| err(line, Some(name), format!("`{cell}` is not a number")))?;
                if !v.is_finite() {
                    return Err(err(line, Some(name), format!("{v} is not finite")));
                }
                Ok(v)
            };
            let positive = |i: usize| -> Result<f64, DataError> {
                let v = get(i)?;
                if v > 0.0 {
                    Ok(v)
                } else {
                    Err(err(
                        line,
                        Some(&names[i]),
                        format!("{v}: an error bar must be > 0"),
                    ))
                }
            };
            d.z.push(get(iz)?);
            d.n.push(get(in_)?);
            d.t.push(match temp {
                Temp::Single(i) => get(i)?,
                Temp::Split(a, b) => get(a)? / 3.0 + 2.0 * get(b)? / 3.0,
            });
            if let (Some(v), Some(i)) = (d.n_err.as_mut(), n_err_col) {
                v.push(positive(i)?);
            }
            if let (Some(v), Some(c)) = (d.t_err.as_mut(), t_err_col) {
                v.push(match c {
                    Temp::Single(i) => positive(i)?,
                    // σ of T_z/3 + 2 T_x/3 for independent errors.
                    Temp::Split(a, b) => {
                        (positive(a)?.powi(2) / 9.0 + 4.0 * positive(b)?.powi(2) / 9.0).sqrt()
                    }
                });
            }
        }
        if d.z.is_empty() {
            return Err(err(0, None, "no data rows".into()));
        }
        Ok(d)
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

#[derive(Clone, Copy)]
enum Temp {
    Single(usize),
    Split(usize, usize),
}
