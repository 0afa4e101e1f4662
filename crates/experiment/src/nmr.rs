//! NMR q-space data reduction (Huan et al. 2004 §II.C–D, eqs. (1)–(3); docs/physics/model.md §3.6).
//!
//! The PFG/MRI signal is h(q_u, v) = ∫ p(Δu, v) e^{i q_u Δu} dΔu (eq. (1)), with p the
//! propagator: the joint probability of a grain at position v moving Δu during Δt. Then
//! n(v) = h(0, v) and Δu_rms(v) = (-(1/n) ∂²h/∂q²|₀)^{1/2} (eq. (3)). As in the study, the
//! central (small |q|) part of Re h is fitted with a constant, a quadratic and higher even terms,
//! h ≈ c0 + c1 q² + c2 q⁴ (+ …), so n = c0 and Δu_rms = (-2 c1/c0)^{1/2}, with uncertainties
//! from the fit's covariance. The propagator is the inverse transform
//! p(Δu) = (1/2π) ∫ h(q) e^{-i q Δu} dq (trapezoidal rule on the q grid). In the ballistic
//! regime the temperature along u is T_u = m ⟨(Δu/Δt)²⟩, i.e. T_u* = (Δu_rms/Δt)²/(g d).
//!
//! Units: q in rad/mm, v and Δu in mm, Δt in ms, d in mm.

use crate::table::{DataError, Table, read_text};
use crate::{InvalidInput, STANDARD_GRAVITY, positive};
use granhydro_lsq::nalgebra::DMatrix;
use granhydro_lsq::{FitError, FitOptions, Model, ModelError, Parameter, fit};
use granhydro_text::short_number;
use serde::Serialize;
use std::path::Path;

/// One position slice of q-space data.
#[derive(Clone, Debug, PartialEq)]
pub struct Slice {
    /// Position v, mm.
    pub v: f64,
    /// q values, rad/mm.
    pub q: Vec<f64>,
    /// Re h.
    pub re: Vec<f64>,
    /// Im h (zeros when not given).
    pub im: Vec<f64>,
    /// One-sigma error of Re h, if given.
    pub err: Option<Vec<f64>>,
    /// The 1-based line of the file each point was read from (empty for a slice built in
    /// memory): the errors of [`reduce_slice`] name it.
    pub lines: Vec<usize>,
}

/// q-space data: CSV with header `v,q,h_re` and optional `h_im`, `h_err`, one row per (v, q).
pub fn read_qspace(path: &Path) -> Result<Vec<Slice>, DataError> {
    let (text, file) = read_text(path)?;
    parse_qspace(&text, &file)
}

/// Parses q-space CSV text (see [`read_qspace`]).
pub fn parse_qspace(text: &str, file: &str) -> Result<Vec<Slice>, DataError> {
    let table = Table::parse(text, file, &["v", "q", "h_re"], &["h_im", "h_err"])?;
    let mut slices: Vec<Slice> = Vec::new();
    for r in 0..table.rows() {
        let v = table.get(r, "v");
        let pos = match slices.iter().position(|s| s.v == v) {
            Some(p) => p,
            None => {
                slices.push(Slice {
                    v,
                    q: vec![],
                    re: vec![],
                    im: vec![],
                    err: table.has("h_err").then(Vec::new),
                    lines: vec![],
                });
                slices.len() - 1
            }
        };
        let s = &mut slices[pos];
        s.lines.push(table.line(r));
        s.q.push(table.get(r, "q"));
        s.re.push(table.get(r, "h_re"));
        s.im.push(if table.has("h_im") {
            table.get(r, "h_im")
        } else {
            0.0
        });
        if let Some(e) = s.err.as_mut() {
            let x = table.get(r, "h_err");
            if x <= 0.0 {
                return Err(table.error(
                    r,
                    "h_err",
                    format!("{}: an error bar must be > 0", short_number(x)),
                ));
            }
            e.push(x);
        }
    }
    Ok(slices)
}

/// Reduction of one slice.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Reduced {
    /// Position v, mm.
    pub v: f64,
    /// n(v) = h(0, v) (the signal's normalization).
    pub density: f64,
    /// Its standard error.
    pub density_err: f64,
    /// Δu_rms, mm.
    pub du_rms_mm: f64,
    /// Its standard error.
    pub du_rms_err_mm: f64,
    /// T_u* = (Δu_rms/Δt)²/(g d), when Δt and d are given.
    pub temperature: Option<f64>,
    /// Its standard error.
    pub temperature_err: Option<f64>,
    /// q points in the fitted central region.
    pub points: usize,
}

/// Even polynomial in q: Σ_k c_k q^{2k}.
struct EvenPolynomial<'a> {
    q: &'a [f64],
    y: &'a [f64],
    sigma: Option<&'a [f64]>,
}

impl Model for EvenPolynomial<'_> {
    fn residual_count(&self) -> usize {
        self.q.len()
    }
    fn residuals(&self, c: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
        for (i, (&q, &y)) in self.q.iter().zip(self.y).enumerate() {
            let q2 = q * q;
            let f = c.iter().rev().fold(0.0, |acc, ck| acc * q2 + ck);
            out[i] = (f - y) / self.sigma.map_or(1.0, |s| s[i]);
        }
        Ok(())
    }
    fn jacobian(&self, c: &[f64], out: &mut DMatrix<f64>) -> Option<Result<(), ModelError>> {
        for (i, &q) in self.q.iter().enumerate() {
            let s = self.sigma.map_or(1.0, |s| s[i]);
            let mut p = 1.0;
            for k in 0..c.len() {
                out[(i, k)] = p / s;
                p *= q * q;
            }
        }
        Some(Ok(()))
    }
}

/// The default fit range: the largest |q| up to which Re h stays at or above 0.7 of its value
/// h0 at the smallest |q|, walking outwards.
fn central_region(slice: &Slice, h0: f64) -> f64 {
    let mut qs: Vec<(f64, f64)> = slice
        .q
        .iter()
        .zip(&slice.re)
        .map(|(q, r)| (q.abs(), *r))
        .collect();
    qs.sort_by(|a, b| a.0.total_cmp(&b.0));
    qs.iter()
        .take_while(|(_, r)| *r >= 0.7 * h0)
        .last()
        .map_or(0.0, |p| p.0)
}

/// Why a slice could not be reduced. The slice's errors name the line of the file they are
/// about (the point concerned, or the slice's first row) and, where one is, the column; a
/// caller that knows the file prefixes its name (`file, line 5, column `h_re`: …`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ReduceError {
    /// An option outside its range.
    #[error(transparent)]
    Input(#[from] InvalidInput),
    /// The slice's data do not allow the reduction (bad input).
    #[error("{}slice v = {} mm: {problem}", place(*line, *column), short_number(*v))]
    Slice {
        /// The slice's position, mm.
        v: f64,
        /// The line concerned, 0 where the slice was not read from a file.
        line: usize,
        /// The column concerned, if one is.
        column: Option<&'static str>,
        /// What is wrong.
        problem: String,
    },
    /// The polynomial fit failed (a numerical failure).
    #[error("{}slice v = {} mm: the fit failed: {source}", place(*line, None), short_number(*v))]
    Fit {
        /// The slice's position, mm.
        v: f64,
        /// The slice's first line, 0 where it was not read from a file.
        line: usize,
        /// The fit's error.
        #[source]
        source: FitError,
    },
}

impl ReduceError {
    /// The line of the file the error is about (0 where none is known or it is an option).
    pub fn line(&self) -> usize {
        match self {
            ReduceError::Input(_) => 0,
            ReduceError::Slice { line, .. } | ReduceError::Fit { line, .. } => *line,
        }
    }
}

/// "line 5, column `h_re`: " where the line is known.
fn place(line: usize, column: Option<&str>) -> String {
    match (line, column) {
        (0, _) => String::new(),
        (l, Some(c)) => format!("line {l}, column `{c}`: "),
        (l, None) => format!("line {l}: "),
    }
}

/// Reduces one slice: fits c0 + c1 q² + … + c_order q^{2 order} to Re h for |q| ≤ q_max
/// (default: the central region where Re h ≥ 0.7 of its value at the smallest |q|; there the
/// neglected terms of a Gaussian are below 1e-3 of the fitted ones for order 3).
pub fn reduce_slice(
    slice: &Slice,
    q_max: Option<f64>,
    order: usize,
    dt_ms: Option<f64>,
    grain_diameter_mm: Option<f64>,
) -> Result<Reduced, ReduceError> {
    check_reduce_options(order, dt_ms, grain_diameter_mm)?;
    let line_of = |i: usize| slice.lines.get(i).copied().unwrap_or(0);
    let bad = |i: usize, column: &'static str, problem: String| ReduceError::Slice {
        v: slice.v,
        line: line_of(i),
        column: Some(column),
        problem,
    };
    let i0 = (0..slice.q.len())
        .min_by(|&a, &b| slice.q[a].abs().total_cmp(&slice.q[b].abs()))
        .ok_or_else(|| bad(0, "q", "no data points".into()))?;
    let h0 = slice.re[i0];
    if h0.is_nan() || h0 <= 0.0 {
        return Err(bad(
            i0,
            "h_re",
            format!(
                "Re h at the smallest |q| is {}, not > 0 (the signal's normalization n = h(0))",
                short_number(h0)
            ),
        ));
    }
    let qmax = match q_max {
        Some(q) => positive("q-max", q)?,
        None => central_region(slice, h0),
    };
    let idx: Vec<usize> = (0..slice.q.len())
        .filter(|&i| slice.q[i].abs() <= qmax * (1.0 + 1e-12))
        .collect();
    if idx.len() < order + 2 {
        return Err(bad(
            0,
            "q",
            format!(
                "only {} of its {} points (the first on this line) have |q| ≤ {}, need at least \
                 {} for {} terms: give more q points, a larger --q-max or a lower --order",
                idx.len(),
                slice.q.len(),
                short_number(qmax),
                order + 2,
                order + 1
            ),
        ));
    }
    let q: Vec<f64> = idx.iter().map(|&i| slice.q[i]).collect();
    let y: Vec<f64> = idx.iter().map(|&i| slice.re[i]).collect();
    let sigma: Option<Vec<f64>> = slice
        .err
        .as_ref()
        .map(|e| idx.iter().map(|&i| e[i]).collect());
    let model = EvenPolynomial {
        q: &q,
        y: &y,
        sigma: sigma.as_deref(),
    };
    let mut params = vec![Parameter::new("c0", h0)];
    for k in 1..=order {
        params.push(Parameter::new(format!("c{k}"), 0.0));
    }
    let options = FitOptions {
        absolute_sigma: sigma.is_some(),
        ..FitOptions::default()
    };
    let r = fit(&model, &params, &options).map_err(|source| ReduceError::Fit {
        v: slice.v,
        line: line_of(0),
        source,
    })?;
    let (c0, c1) = (r.parameters[0].value, r.parameters[1].value);
    if !(c0 > 0.0 && c1 < 0.0) {
        return Err(bad(
            0,
            "h_re",
            format!(
                "fitted h ≈ {} + ({}) q² (its first point on this line) does not fall with |q|, so it has \
                 no width Δu_rms = (-2 c1/c0)^(1/2): the central region needs Re h to decrease \
                 from |q| = 0",
                short_number(c0),
                short_number(c1)
            ),
        ));
    }
    Ok(widths(
        slice.v,
        &r.covariance,
        (c0, c1),
        idx.len(),
        dt_ms,
        grain_diameter_mm,
    ))
}

/// The options of [`reduce_slice`]: the order 1 to 4, a positive Δt and grain diameter.
fn check_reduce_options(
    order: usize,
    dt_ms: Option<f64>,
    grain_diameter_mm: Option<f64>,
) -> Result<(), ReduceError> {
    if !(1..=4).contains(&order) {
        return Err(ReduceError::Input(InvalidInput {
            name: "order",
            value: order as f64,
            expected: "1 to 4 (terms up to q^(2 order))".into(),
        }));
    }
    if let Some(dt) = dt_ms {
        positive("dt-ms", dt)?;
    }
    if let Some(d) = grain_diameter_mm {
        positive("grain-diameter-mm", d)?;
    }
    Ok(())
}

/// A slice's reduction from its fitted c0 > 0 and c1 < 0 (with their covariance `cov`, c0
/// first): the density n = c0, the RMS displacement Δu_rms = (-2 c1/c0)^{1/2} in mm and, with
/// Δt and d, the temperature T* = (Δu_rms/Δt)²/(g d).
fn widths(
    v: f64,
    cov: &DMatrix<f64>,
    (c0, c1): (f64, f64),
    points: usize,
    dt_ms: Option<f64>,
    grain_diameter_mm: Option<f64>,
) -> Reduced {
    let du = (-2.0 * c1 / c0).sqrt();
    // Error propagation with the (c0, c1) covariance: ∂du/∂c0 = c1/(c0² du), ∂du/∂c1 = -1/(c0 du).
    let g = [c1 / (c0 * c0 * du), -1.0 / (c0 * du)];
    let var =
        g[0] * g[0] * cov[(0, 0)] + 2.0 * g[0] * g[1] * cov[(0, 1)] + g[1] * g[1] * cov[(1, 1)];
    let du_err = var.max(0.0).sqrt();
    let (temperature, temperature_err) = match (dt_ms, grain_diameter_mm) {
        (Some(dt), Some(d)) => {
            let v = du / dt; // mm/ms = m/s
            let t = v * v / (STANDARD_GRAVITY * d * 1e-3);
            (Some(t), Some(2.0 * t * du_err / du))
        }
        _ => (None, None),
    };
    Reduced {
        v,
        density: c0,
        density_err: cov[(0, 0)].max(0.0).sqrt(),
        du_rms_mm: du,
        du_rms_err_mm: du_err,
        temperature,
        temperature_err,
        points,
    }
}

/// The propagator p(Δu) = (1/2π) ∫ h(q) e^{-i q Δu} dq of a slice on `du` (trapezoidal rule on
/// the slice's q grid, sorted by q).
pub fn propagator(slice: &Slice, du: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..slice.q.len()).collect();
    idx.sort_by(|&a, &b| slice.q[a].total_cmp(&slice.q[b]));
    du.iter()
        .map(|&u| {
            let mut s = 0.0;
            for w in idx.windows(2) {
                let (a, b) = (w[0], w[1]);
                let fa =
                    slice.re[a] * (slice.q[a] * u).cos() + slice.im[a] * (slice.q[a] * u).sin();
                let fb =
                    slice.re[b] * (slice.q[b] * u).cos() + slice.im[b] * (slice.q[b] * u).sin();
                s += 0.5 * (fa + fb) * (slice.q[b] - slice.q[a]);
            }
            s / (2.0 * std::f64::consts::PI)
        })
        .collect()
}

/// The Δu grid the q grid resolves: `points` values over ±π/Δq (Δq the mean q spacing), or
/// why there is none: a slice with fewer than two distinct q values resolves no displacement
/// (Δq = 0 would make the grid infinite).
pub fn displacement_grid(slice: &Slice, points: usize) -> Result<Vec<f64>, String> {
    let (lo, hi) = slice
        .q
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &q| (a.min(q), b.max(q)));
    let dq = (hi - lo) / (slice.q.len().max(2) - 1) as f64;
    let umax = std::f64::consts::PI / dq;
    if !(umax.is_finite() && umax > 0.0) {
        return Err(format!(
            "the slice at v = {} mm has a single distinct q value: the propagator needs at least \
             two (its Δu range is ±π/Δq)",
            granhydro_text::short_number(slice.v)
        ));
    }
    Ok((0..points)
        .map(|i| -umax + 2.0 * umax * i as f64 / (points.max(2) - 1) as f64)
        .collect())
}
