//! Two-point boundary-value problems y' = f(x, y), a ≤ x ≤ b, with separated conditions
//! g_a(y(a)) = 0 (k of them) and g_b(y(b)) = 0 (n − k), solved by collocation on a mesh.
//!
//! The discretization is the three-stage Lobatto IIIA collocation (Hermite–Simpson, order 4;
//! Kierzenka & Shampine, ACM TOMS 27, 299 (2001), eqs. (2.1)–(2.3)): on each interval
//! [x_i, x_{i+1}] of width h the cubic through y_i, y_{i+1} with slopes f_i, f_{i+1} satisfies
//! the equation at its midpoint,
//!
//! ```text
//! y_m = (y_i + y_{i+1})/2 − h (f_{i+1} − f_i)/8,
//! y_{i+1} − y_i − h (f_i + 4 f(x_m, y_m) + f_{i+1})/6 = 0.
//! ```
//!
//! The unknowns of all nodes solve these with the boundary conditions by damped Newton
//! iteration; the Jacobian is banded (the conditions at a first, the intervals in order, the
//! conditions at b last) and is factored in O(M n³) for M nodes. The node Jacobians ∂f/∂y come
//! from forward differences. After each solve the residual of the cubic, S'(x) − f(x, S(x)),
//! is measured at the two interior 5-point Lobatto points of every interval (where it does not
//! vanish by construction), scaled by h and by 1 + |f|, and intervals where it exceeds the
//! tolerance are split, until none does.

use crate::linalg::BandLu;
use serde::{Deserialize, Serialize};
use std::fmt;

/// A boundary-value problem: the equations and the separated conditions.
pub trait BvpSystem {
    /// The number n of unknowns.
    fn dimension(&self) -> usize;

    /// y' = f(x, y) into `dy`; false where the equations are undefined at (x, y).
    fn rhs(&self, x: f64, y: &[f64], dy: &mut [f64]) -> bool;

    /// The number k ≤ n of conditions at a (the other n − k hold at b).
    fn left_count(&self) -> usize;

    /// The k residuals of the conditions at a, into `r`.
    fn left(&self, ya: &[f64], r: &mut [f64]);

    /// The n − k residuals of the conditions at b, into `r`.
    fn right(&self, yb: &[f64], r: &mut [f64]);
}

/// How closely to solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BvpOptions {
    /// The largest scaled residual of the collocation cubic allowed in any interval. Newton's
    /// iteration on a mesh stops at a step of min(tolerance/100, 1e-10) relative to 1 + |y|.
    pub tolerance: f64,
    /// The most mesh nodes allowed.
    pub max_nodes: usize,
    /// The most Newton iterations on one mesh.
    pub max_iterations: usize,
}

impl Default for BvpOptions {
    fn default() -> Self {
        BvpOptions {
            tolerance: 1e-8,
            max_nodes: 20_000,
            max_iterations: 40,
        }
    }
}

/// Work done by a solve.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct BvpStats {
    /// Evaluations of f.
    pub rhs_evaluations: usize,
    /// Newton iterations, over all meshes.
    pub newton_iterations: usize,
    /// LU factorizations of the banded Jacobian.
    pub factorizations: usize,
    /// Meshes solved (1 + the refinements).
    pub meshes: usize,
}

/// Why a boundary-value problem was not solved.
#[derive(Clone, Debug, PartialEq)]
pub enum BvpError {
    /// The problem or the initial mesh is malformed.
    InvalidInput(String),
    /// The equations are undefined at the initial guess, at x.
    Undefined { x: f64 },
    /// The Newton matrix is singular.
    Singular,
    /// Newton's iteration did not converge on a mesh.
    NotConverged { iterations: usize, nodes: usize },
    /// The mesh needed more nodes than allowed for the tolerance.
    TooManyNodes { nodes: usize, residual: f64 },
}

impl fmt::Display for BvpError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BvpError::InvalidInput(why) => write!(f, "invalid boundary-value problem: {why}"),
            BvpError::Undefined { x } => {
                write!(
                    f,
                    "the equations are undefined at the initial guess at x = {x}"
                )
            }
            BvpError::Singular => write!(f, "the collocation equations have a singular Jacobian"),
            BvpError::NotConverged { iterations, nodes } => write!(
                f,
                "Newton's iteration did not converge in {iterations} iterations on {nodes} nodes"
            ),
            BvpError::TooManyNodes { nodes, residual } => write!(
                f,
                "the mesh reached {nodes} nodes with a residual of {residual:e} left"
            ),
        }
    }
}

impl std::error::Error for BvpError {}

/// The solution on its final mesh: nodes, values and slopes, with the cubic between nodes.
/// Serialized as it is; a deserialized one is checked ([`BvpSolution::is_consistent`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawSolution")]
pub struct BvpSolution {
    /// The mesh, increasing.
    pub x: Vec<f64>,
    n: usize,
    y: Vec<f64>,
    dy: Vec<f64>,
    /// The largest scaled residual of the cubic over the intervals.
    pub residual: f64,
    /// Work done.
    pub stats: BvpStats,
}

/// A [`BvpSolution`] as read, before its check.
#[derive(Deserialize)]
struct RawSolution {
    x: Vec<f64>,
    n: usize,
    y: Vec<f64>,
    dy: Vec<f64>,
    residual: f64,
    stats: BvpStats,
}

impl TryFrom<RawSolution> for BvpSolution {
    type Error = String;
    fn try_from(r: RawSolution) -> Result<Self, String> {
        let s = BvpSolution {
            x: r.x,
            n: r.n,
            y: r.y,
            dy: r.dy,
            residual: r.residual,
            stats: r.stats,
        };
        if s.is_consistent() {
            Ok(s)
        } else {
            Err(
                "a boundary-value solution needs at least two increasing finite nodes and n \
                 finite values and slopes at each"
                    .into(),
            )
        }
    }
}

impl BvpSolution {
    /// Whether the solution is whole: at least two nodes, increasing and finite, n ≥ 1 finite
    /// values and slopes at each.
    pub fn is_consistent(&self) -> bool {
        let m = self.x.len();
        m >= 2
            && self.n >= 1
            && self.y.len() == m * self.n
            && self.dy.len() == m * self.n
            && self.x.windows(2).all(|w| w[0] < w[1])
            && self
                .x
                .iter()
                .chain(&self.y)
                .chain(&self.dy)
                .all(|v| v.is_finite())
    }

    /// The number of unknowns.
    pub fn dimension(&self) -> usize {
        self.n
    }

    /// y at node i.
    pub fn node(&self, i: usize) -> &[f64] {
        &self.y[i * self.n..(i + 1) * self.n]
    }

    /// y' at node i.
    pub fn slope(&self, i: usize) -> &[f64] {
        &self.dy[i * self.n..(i + 1) * self.n]
    }

    /// y(x) from the collocation cubic (clamped to [a, b]).
    pub fn eval(&self, x: f64) -> Vec<f64> {
        let m = self.x.len();
        let x = x.clamp(self.x[0], self.x[m - 1]);
        let i = self.x.partition_point(|&xi| xi <= x).clamp(1, m - 1) - 1;
        let h = self.x[i + 1] - self.x[i];
        let t = (x - self.x[i]) / h;
        let (y0, y1, f0, f1) = (
            self.node(i),
            self.node(i + 1),
            self.slope(i),
            self.slope(i + 1),
        );
        (0..self.n)
            .map(|j| hermite(t, h, y0[j], y1[j], f0[j], f1[j]).0)
            .collect()
    }
}

/// The cubic Hermite interpolant at t ∈ [0, 1] of an interval of width h: (value, slope).
#[inline]
fn hermite(t: f64, h: f64, y0: f64, y1: f64, f0: f64, f1: f64) -> (f64, f64) {
    let (t2, t3) = (t * t, t * t * t);
    let v = (2.0 * t3 - 3.0 * t2 + 1.0) * y0
        + (t3 - 2.0 * t2 + t) * h * f0
        + (-2.0 * t3 + 3.0 * t2) * y1
        + (t3 - t2) * h * f1;
    let d = (6.0 * t2 - 6.0 * t) * (y0 - y1) / h
        + (3.0 * t2 - 4.0 * t + 1.0) * f0
        + (3.0 * t2 - 2.0 * t) * f1;
    (v, d)
}

/// Solves `system` from an initial mesh (increasing, at least two nodes) and guess (n values
/// per node, node after node).
pub fn solve_bvp(
    system: &dyn BvpSystem,
    mesh: Vec<f64>,
    guess: Vec<f64>,
    options: BvpOptions,
) -> Result<BvpSolution, BvpError> {
    let n = system.dimension();
    check_input(system, &mesh, &guess, &options)?;
    let mut work = Work {
        system,
        n,
        stats: BvpStats::default(),
    };
    let (mut x, mut y) = (mesh, guess);
    loop {
        work.stats.meshes += 1;
        work.newton(&x, &mut y, &options)?;
        let dy = work.slopes(&x, &y)?;
        let errors = work.interval_errors(&x, &y, &dy);
        let residual = errors.iter().copied().fold(0.0, f64::max);
        if residual <= options.tolerance {
            return Ok(BvpSolution {
                x,
                n,
                y,
                dy,
                residual,
                stats: work.stats,
            });
        }
        let (nx, ny) = refine(&x, &y, &dy, n, &errors, options.tolerance);
        if nx.len() > options.max_nodes {
            return Err(BvpError::TooManyNodes {
                nodes: nx.len(),
                residual,
            });
        }
        (x, y) = (nx, ny);
    }
}

fn check_input(
    system: &dyn BvpSystem,
    mesh: &[f64],
    guess: &[f64],
    options: &BvpOptions,
) -> Result<(), BvpError> {
    let n = system.dimension();
    let bad = |why: String| Err(BvpError::InvalidInput(why));
    if n == 0 || system.left_count() > n {
        return bad(format!(
            "{} conditions at a for {n} unknowns (need 0 ≤ k ≤ n, n ≥ 1)",
            system.left_count()
        ));
    }
    if mesh.len() < 2
        || !mesh.iter().all(|v| v.is_finite())
        || mesh.windows(2).any(|w| w[1] <= w[0])
    {
        return bad("the mesh needs at least two finite, strictly increasing nodes".into());
    }
    if guess.len() != n * mesh.len() || !guess.iter().all(|v| v.is_finite()) {
        return bad(format!(
            "the guess needs {} finite values ({n} per node), got {}",
            n * mesh.len(),
            guess.len()
        ));
    }
    if options.tolerance.is_nan()
        || options.tolerance <= 0.0
        || options.max_nodes < mesh.len()
        || options.max_iterations == 0
    {
        return bad("tolerance must be positive, max_nodes at least the mesh's nodes, max_iterations at least 1".into());
    }
    Ok(())
}

/// Splits every interval whose error exceeds the tolerance: in two, or in three where it
/// exceeds 100 times the tolerance; new nodes take the cubic's values.
fn refine(
    x: &[f64],
    y: &[f64],
    dy: &[f64],
    n: usize,
    errors: &[f64],
    tol: f64,
) -> (Vec<f64>, Vec<f64>) {
    let mut nx = Vec::with_capacity(2 * x.len());
    let mut ny = Vec::with_capacity(2 * y.len());
    for i in 0..x.len() - 1 {
        nx.push(x[i]);
        ny.extend_from_slice(&y[i * n..(i + 1) * n]);
        let parts = if errors[i] > 100.0 * tol {
            3
        } else if errors[i] > tol {
            2
        } else {
            1
        };
        let h = x[i + 1] - x[i];
        for p in 1..parts {
            let t = p as f64 / parts as f64;
            nx.push(x[i] + t * h);
            for j in 0..n {
                let (y0, y1) = (y[i * n + j], y[(i + 1) * n + j]);
                let (f0, f1) = (dy[i * n + j], dy[(i + 1) * n + j]);
                ny.push(hermite(t, h, y0, y1, f0, f1).0);
            }
        }
    }
    nx.push(x[x.len() - 1]);
    ny.extend_from_slice(&y[y.len() - n..]);
    (nx, ny)
}

/// The solver's state: the system, its size and the work counters.
struct Work<'s> {
    system: &'s dyn BvpSystem,
    n: usize,
    stats: BvpStats,
}

impl Work<'_> {
    fn rhs(&mut self, x: f64, y: &[f64], dy: &mut [f64]) -> bool {
        self.stats.rhs_evaluations += 1;
        self.system.rhs(x, y, dy) && dy.iter().all(|v| v.is_finite())
    }

    /// f at every node; `Undefined` names the first node where it is not.
    fn slopes(&mut self, x: &[f64], y: &[f64]) -> Result<Vec<f64>, BvpError> {
        let n = self.n;
        let mut dy = vec![0.0; y.len()];
        for (i, &xi) in x.iter().enumerate() {
            if !self.rhs(xi, &y[i * n..(i + 1) * n], &mut dy[i * n..(i + 1) * n]) {
                return Err(BvpError::Undefined { x: xi });
            }
        }
        Ok(dy)
    }

    /// The midpoint of interval i: (x_m, y_m) from the nodes' values and slopes.
    fn midpoint(&self, x: &[f64], y: &[f64], dy: &[f64], i: usize) -> (f64, Vec<f64>) {
        let n = self.n;
        let h = x[i + 1] - x[i];
        let ym = (0..n)
            .map(|j| {
                0.5 * (y[i * n + j] + y[(i + 1) * n + j])
                    - h / 8.0 * (dy[(i + 1) * n + j] - dy[i * n + j])
            })
            .collect();
        (x[i] + 0.5 * h, ym)
    }

    /// The full residual vector F(Y) (left conditions, intervals, right conditions), or None
    /// where f is undefined; with the node slopes and the midpoint slopes.
    fn residual(&mut self, x: &[f64], y: &[f64]) -> Option<(Vec<f64>, Vec<f64>, Vec<f64>)> {
        let (n, k, m) = (self.n, self.system.left_count(), x.len());
        let dy = self.slopes(x, y).ok()?;
        let mut r = vec![0.0; n * m];
        let mut fm_all = vec![0.0; n * (m - 1)];
        self.system.left(&y[..n], &mut r[..k]);
        for i in 0..m - 1 {
            let h = x[i + 1] - x[i];
            let (xm, ym) = self.midpoint(x, y, &dy, i);
            let fm = &mut fm_all[i * n..(i + 1) * n];
            if !self.rhs(xm, &ym, fm) {
                return None;
            }
            for j in 0..n {
                r[k + i * n + j] = y[(i + 1) * n + j]
                    - y[i * n + j]
                    - h / 6.0 * (dy[i * n + j] + 4.0 * fm[j] + dy[(i + 1) * n + j]);
            }
        }
        self.system
            .right(&y[(m - 1) * n..], &mut r[k + (m - 1) * n..]);
        r.iter().all(|v| v.is_finite()).then_some((r, dy, fm_all))
    }

    /// ∂f/∂y at (x, y) with f(x, y) = f0, by forward differences (row-major n×n).
    fn jacobian(&mut self, x: f64, y: &[f64], f0: &[f64]) -> Option<Vec<f64>> {
        let n = self.n;
        let mut jac = vec![0.0; n * n];
        let mut yp = y.to_vec();
        let mut fp = vec![0.0; n];
        for c in 0..n {
            let h = f64::EPSILON.sqrt() * y[c].abs().max(1.0);
            yp[c] = y[c] + h;
            if !self.rhs(x, &yp, &mut fp) {
                return None;
            }
            for r in 0..n {
                jac[r * n + c] = (fp[r] - f0[r]) / h;
            }
            yp[c] = y[c];
        }
        Some(jac)
    }
}

/// The Newton matrix of the collocation equations in blocks: the conditions at a (k×n), per
/// interval ∂R_i/∂y_i and ∂R_i/∂y_{i+1} (n×n each), the conditions at b ((n−k)×n).
struct Blocks {
    n: usize,
    k: usize,
    left: Vec<f64>,
    intervals: Vec<[Vec<f64>; 2]>,
    right: Vec<f64>,
}

impl Blocks {
    /// Entry (row, col) of the global matrix (zero outside the blocks).
    fn entry(&self, row: usize, col: usize) -> f64 {
        let (n, k) = (self.n, self.k);
        if row < k {
            return if col < n {
                self.left[row * n + col]
            } else {
                0.0
            };
        }
        let i = (row - k) / n;
        if i < self.intervals.len() {
            let r = (row - k) % n;
            let first = i * n;
            return match col.checked_sub(first) {
                Some(c) if c < n => self.intervals[i][0][r * n + c],
                Some(c) if c < 2 * n => self.intervals[i][1][r * n + c - n],
                _ => 0.0,
            };
        }
        let last = self.intervals.len() * n;
        let r = row - k - last;
        match col.checked_sub(last) {
            Some(c) if c < n => self.right[r * n + c],
            _ => 0.0,
        }
    }
}

/// ∂g/∂y of a condition function g (m residuals of n values) by forward differences.
fn condition_jacobian(g: impl Fn(&[f64], &mut [f64]), y: &[f64], m: usize) -> Vec<f64> {
    let n = y.len();
    let mut r0 = vec![0.0; m];
    g(y, &mut r0);
    let mut jac = vec![0.0; m * n];
    let mut yp = y.to_vec();
    let mut rp = vec![0.0; m];
    for c in 0..n {
        let h = f64::EPSILON.sqrt() * y[c].abs().max(1.0);
        yp[c] = y[c] + h;
        g(&yp, &mut rp);
        for r in 0..m {
            jac[r * n + c] = (rp[r] - r0[r]) / h;
        }
        yp[c] = y[c];
    }
    jac
}

/// The largest |δ_j|/(1 + |y_j|).
fn scaled_norm(delta: &[f64], y: &[f64]) -> f64 {
    delta
        .iter()
        .zip(y)
        .map(|(d, v)| d.abs() / (1.0 + v.abs()))
        .fold(0.0, f64::max)
}

impl Work<'_> {
    /// The blocks of the Newton matrix at Y (node slopes `dy`, midpoint slopes `fm`).
    fn blocks(&mut self, x: &[f64], y: &[f64], dy: &[f64], fm: &[f64]) -> Option<Blocks> {
        let (n, k, m) = (self.n, self.system.left_count(), x.len());
        let system = self.system;
        let left = condition_jacobian(|v, r| system.left(v, r), &y[..n], k);
        let right = condition_jacobian(|v, r| system.right(v, r), &y[(m - 1) * n..], n - k);
        let mut node_jac = Vec::with_capacity(m);
        for i in 0..m {
            node_jac.push(self.jacobian(x[i], &y[i * n..(i + 1) * n], &dy[i * n..(i + 1) * n])?);
        }
        let mut intervals = Vec::with_capacity(m - 1);
        for i in 0..m - 1 {
            let h = x[i + 1] - x[i];
            let (xm, ym) = self.midpoint(x, y, dy, i);
            let jm = self.jacobian(xm, &ym, &fm[i * n..(i + 1) * n])?;
            intervals.push(interval_blocks(n, h, &node_jac[i], &jm, &node_jac[i + 1]));
        }
        Some(Blocks {
            n,
            k,
            left,
            intervals,
            right,
        })
    }

    /// Damped Newton iteration on one mesh (Deuflhard's natural monotonicity test: a step
    /// λ is taken when the simplified correction at the trial point, with the same matrix,
    /// is at most (1 − λ/2) times the full one).
    fn newton(
        &mut self,
        x: &[f64],
        y: &mut Vec<f64>,
        options: &BvpOptions,
    ) -> Result<(), BvpError> {
        let (n, k) = (self.n, self.system.left_count());
        let size = y.len();
        let mut lu = BandLu::<f64>::new(size, n + k - 1, 2 * n - 1 - k);
        let (mut r, mut dy, mut fm) = self.residual(x, y).ok_or(BvpError::Undefined { x: x[0] })?;
        for _ in 0..options.max_iterations {
            self.stats.newton_iterations += 1;
            let blocks = self.blocks(x, y, &dy, &fm).ok_or(BvpError::Singular)?;
            self.stats.factorizations += 1;
            if !lu.factor_band(2 * n - 1 - k, |i, j| blocks.entry(i, j)) {
                return Err(BvpError::Singular);
            }
            let mut delta: Vec<f64> = r.iter().map(|v| -v).collect();
            lu.solve_slice(&mut delta);
            let full = scaled_norm(&delta, y);
            let target = (1e-2 * options.tolerance).min(1e-10);
            let mut lambda = 1.0;
            loop {
                let trial: Vec<f64> = y.iter().zip(&delta).map(|(v, d)| v + lambda * d).collect();
                if let Some((rt, dyt, fmt)) = self.residual(x, &trial) {
                    let mut simplified: Vec<f64> = rt.iter().map(|v| -v).collect();
                    lu.solve_slice(&mut simplified);
                    let next = scaled_norm(&simplified, &trial);
                    if next <= (1.0 - 0.5 * lambda) * full || full <= target {
                        (*y, r, dy, fm) = (trial, rt, dyt, fmt);
                        if lambda == 1.0 && (full <= target || next <= target) {
                            return Ok(());
                        }
                        break;
                    }
                }
                lambda *= 0.5;
                if lambda < 1.0 / 256.0 {
                    return Err(BvpError::NotConverged {
                        iterations: self.stats.newton_iterations,
                        nodes: x.len(),
                    });
                }
            }
        }
        Err(BvpError::NotConverged {
            iterations: self.stats.newton_iterations,
            nodes: x.len(),
        })
    }

    /// The scaled residual of the collocation cubic on each interval: h times the root mean
    /// square over the two interior 5-point Lobatto points of |S' − f|/(1 + |f|), the largest
    /// component.
    fn interval_errors(&mut self, x: &[f64], y: &[f64], dy: &[f64]) -> Vec<f64> {
        let n = self.n;
        let offsets = [0.5 - 21f64.sqrt() / 14.0, 0.5 + 21f64.sqrt() / 14.0];
        let mut errors = Vec::with_capacity(x.len() - 1);
        let (mut s, mut ds, mut f) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 0..x.len() - 1 {
            let h = x[i + 1] - x[i];
            let mut worst: f64 = 0.0;
            let mut sums = vec![0.0; n];
            for &t in &offsets {
                for j in 0..n {
                    (s[j], ds[j]) = hermite(
                        t,
                        h,
                        y[i * n + j],
                        y[(i + 1) * n + j],
                        dy[i * n + j],
                        dy[(i + 1) * n + j],
                    );
                }
                if !self.rhs(x[i] + t * h, &s, &mut f) {
                    worst = f64::INFINITY;
                    break;
                }
                for j in 0..n {
                    let e = (ds[j] - f[j]) / (1.0 + f[j].abs());
                    sums[j] += 0.5 * e * e;
                }
            }
            for v in sums {
                worst = worst.max(h * v.sqrt());
            }
            errors.push(worst);
        }
        errors
    }
}

/// ∂R/∂y_i and ∂R/∂y_{i+1} of one interval's collocation residual from the Jacobians of f at
/// its left node, midpoint and right node (chain rule through y_m).
fn interval_blocks(n: usize, h: f64, ji: &[f64], jm: &[f64], jj: &[f64]) -> [Vec<f64>; 2] {
    let mut a = vec![0.0; n * n];
    let mut b = vec![0.0; n * n];
    for r in 0..n {
        for c in 0..n {
            let eye = if r == c { 1.0 } else { 0.0 };
            // Σ_l J_m[r,l] ∂y_m[l]/∂y_i[c], ∂y_m/∂y_i = I/2 + h J_i/8, ∂y_m/∂y_{i+1} = I/2 − h J_{i+1}/8
            let (mut ma, mut mb) = (0.0, 0.0);
            for l in 0..n {
                let el = if l == c { 0.5 } else { 0.0 };
                ma += jm[r * n + l] * (el + h / 8.0 * ji[l * n + c]);
                mb += jm[r * n + l] * (el - h / 8.0 * jj[l * n + c]);
            }
            a[r * n + c] = -eye - h / 6.0 * (ji[r * n + c] + 4.0 * ma);
            b[r * n + c] = eye - h / 6.0 * (jj[r * n + c] + 4.0 * mb);
        }
    }
    [a, b]
}
