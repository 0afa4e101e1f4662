//! Measured profiles: one CSV per data set.
//!
//! Header row naming the columns (any order, extra columns ignored): `z` (height in grain
//! diameters from any origin), `n` (density, any normalization), either `T` or both `T_z` and
//! `T_x` (dimensionless temperatures; the isotropic model is compared with
//! T = T_z/3 + 2 T_x/3, docs/physics/model.md §3.6), and optional one-sigma errors `n_err`, `T_err`
//! (or `T_z_err`, `T_x_err`). Lines starting with `#` and blank lines are skipped.
//!
//! The rules, checked once in [`ProfileData::parse`]: at least [`MIN_ROWS`] rows, heights
//! strictly increasing down the file (no height twice), densities and temperatures (`T`, or
//! `T_z` and `T_x`) and error bars positive.

use granhydro_experiment::table::{DataError, Table, read_text};
use granhydro_text::short_number;
use std::path::Path;

/// The columns a measured profile must have.
const REQUIRED: [&str; 2] = ["z", "n"];
/// The columns it may have.
const OPTIONAL: [&str; 7] = ["T", "T_z", "T_x", "n_err", "T_err", "T_z_err", "T_x_err"];
/// The fewest rows a measured profile may have: two heights give the profile a slope and
/// ∫ n dz a value.
pub const MIN_ROWS: usize = 2;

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
        ProfileData::from_table(&Table::parse(text, file, &REQUIRED, &OPTIONAL)?)
    }

    /// A measured profile from named columns held in memory (the names of a data file's
    /// header: `z`, `n`, `T` or `T_z` and `T_x`, optional errors), checked by the same rules
    /// as a file; `source` names it in errors.
    pub fn from_columns(
        source: &str,
        columns: Vec<(String, Vec<f64>)>,
    ) -> Result<ProfileData, DataError> {
        ProfileData::from_table(&Table::from_columns(source, columns, &REQUIRED, &OPTIONAL)?)
    }

    /// The profile of a table read by the rules of [`ProfileData::parse`].
    fn from_table(t: &Table) -> Result<ProfileData, DataError> {
        let split = t.has("T_z") && t.has("T_x");
        if !t.has("T") && !split {
            return Err(t.header_error(
                "T",
                "missing column: give `T`, or both `T_z` and `T_x`".into(),
            ));
        }
        if t.rows() == 0 {
            return Err(t.header_error("z", "no data rows".into()));
        }
        if t.rows() < MIN_ROWS {
            return Err(t.error(
                t.rows() - 1,
                "z",
                format!(
                    "{} data row: a profile needs at least {MIN_ROWS} heights",
                    t.rows()
                ),
            ));
        }
        let rows = 0..t.rows();
        let col = |name: &str| rows.clone().map(|r| t.get(r, name)).collect::<Vec<f64>>();
        let positive = |name: &str, what: &str| -> Result<Vec<f64>, DataError> {
            rows.clone()
                .map(|r| {
                    let v = t.get(r, name);
                    if v > 0.0 {
                        Ok(v)
                    } else {
                        Err(t.error(r, name, format!("{}: {what} must be > 0", short_number(v))))
                    }
                })
                .collect()
        };
        let z = col("z");
        if let Some(r) = (1..z.len()).find(|&r| z[r] <= z[r - 1]) {
            return Err(t.error(
                r,
                "z",
                format!(
                    "{} after {}: heights must increase strictly down the file, each height once",
                    short_number(z[r]),
                    short_number(z[r - 1])
                ),
            ));
        }
        let n = positive("n", "a density")?;
        let temp = if t.has("T") {
            positive("T", "a temperature")?
        } else {
            positive("T_z", "a temperature")?
                .iter()
                .zip(positive("T_x", "a temperature")?)
                .map(|(a, b)| a / 3.0 + 2.0 * b / 3.0)
                .collect()
        };
        let t_err = if t.has("T_err") {
            Some(positive("T_err", "an error bar")?)
        } else if t.has("T_z_err") && t.has("T_x_err") {
            // σ of T_z/3 + 2 T_x/3 for independent errors.
            let (a, b) = (
                positive("T_z_err", "an error bar")?,
                positive("T_x_err", "an error bar")?,
            );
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
            z,
            n,
            t: temp,
            n_err: if t.has("n_err") {
                Some(positive("n_err", "an error bar")?)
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
}
