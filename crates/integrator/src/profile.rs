//! A computed steady profile: mesh, dense evaluation at any height or column mass, derived
//! quantities and the residuals of the exact identities.

use crate::chebyshev::Antiderivative;
use granhydro_closures::Validity;
use granhydro_ode::{Sample, Stats, brent_with_ftol, hermite5};
use serde::{Deserialize, Serialize};
use serde_json::json;

/// 5-point Gauss–Legendre nodes and weights on [-1, 1] (Abramowitz & Stegun table 25.4).
const GAUSS_X: [f64; 5] = [
    -0.906_179_845_938_664,
    -0.538_469_310_105_683_1,
    0.0,
    0.538_469_310_105_683_1,
    0.906_179_845_938_664,
];
const GAUSS_W: [f64; 5] = [
    0.236_926_885_056_189_1,
    0.478_628_670_499_366_5,
    0.568_888_888_888_888_9,
    0.478_628_670_499_366_5,
    0.236_926_885_056_189_1,
];

/// How far below the floor [`Profile::below_floor`] continues a profile, in grain diameters.
pub const CONTINUATION_DEPTH: f64 = 2.0;

/// One mesh point in σ = ln s: values, first and second σ-derivatives of (ln n*, ln q*, ln T*).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Node {
    pub sigma: f64,
    pub y: [f64; 3],
    pub d: [f64; 3],
    pub dd: [f64; 3],
}

/// The state of the bed at one height. Units: z* = z/d, n* = n d³, T* = T/(m g d),
/// p* = p d²/(m g) (= the column mass s above the point, grains per d²), q* = q (d/g)^{3/2}/m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Height above the floor, z*.
    pub height: f64,
    /// Column mass above the point, s = p* (grains per d²).
    pub column_mass: f64,
    /// n*.
    pub density: f64,
    /// T*.
    pub temperature: f64,
    /// p* (equal to the column mass).
    pub pressure: f64,
    /// q* (upward heat flux).
    pub heat_flux: f64,
}

/// Derived quantities of a profile (dimensionless; heights in grain diameters).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// n*(0).
    pub bottom_density: f64,
    /// T*(0).
    pub bottom_temperature: f64,
    /// The largest density.
    pub peak_density: f64,
    /// The largest solid fraction, φ = (π/6) × the peak density.
    pub max_solid_fraction: f64,
    /// Its height (0 when the density is largest at the floor).
    pub peak_height: f64,
    /// The interior temperature minimum (the temperature inversion above it), if any.
    pub temperature_min: Option<f64>,
    /// Its height.
    pub temperature_min_height: Option<f64>,
    /// ⟨z*⟩ = (1/n_A) ∫ p dz (docs/physics/model.md §4.1), including the asymptotic top beyond the mesh;
    /// None when it diverges (dilute top with ν ≤ -1/4: n falls as slowly as z^{-2} or slower).
    pub center_of_mass: Option<f64>,
    /// The height of the top mesh point: the profile is resolved up to here.
    pub resolved_top_height: f64,
    /// The column mass above that height (grains per d²).
    pub mass_above_top: f64,
    /// |∫₀^{z_top} n dz + s_top − n_A| / n_A, the integral by Gauss–Legendre quadrature in z of
    /// the profile's own dense output n*(z*).
    pub mass_residual: f64,
    /// |∫₀^{z_top} P_c dz + q_top − q0| / q0, with P_c from the closure at the dense output
    /// (0 for the isothermal atmosphere, which has q ≡ 0).
    pub energy_residual: f64,
}

/// Work done for one profile.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ProfileStats {
    /// Initial-value integrations (shooting evaluations plus the final pass).
    pub ivp_solves: usize,
    /// Shooting iterations (evaluations of the miss function).
    pub shooting_iterations: usize,
    /// Closure-backed right-hand-side evaluations outside the integrator (mesh derivatives,
    /// quadratures).
    pub extra_rhs_evals: usize,
    /// The integrator's counters summed over all integrations.
    pub integrator: Stats,
}

/// A steady profile of a vibrofluidized bed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    /// Closure name.
    pub closure: String,
    /// ε.
    pub restitution: f64,
    /// n_A*.
    pub area_density: f64,
    /// q0* (0 for the isothermal atmosphere).
    pub heat_input: f64,
    /// Derived quantities and residuals.
    pub summary: Summary,
    /// Where the profile leaves its closure's range of validity (empty when it stays inside):
    /// one sentence each, from `Closure::validity`.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// Work counters.
    pub stats: ProfileStats,
    /// Where the shooting found its root (not stored: a warm start for a nearby solve).
    #[serde(skip)]
    pub(crate) root: Option<crate::RootHint>,
    /// The solver's mesh and its dense output.
    #[serde(flatten)]
    pub(crate) mesh: Mesh,
}

/// How far above the temperature minimum [`Profile::view_height`] reaches, as a multiple of the
/// minimum's height: far enough that the inversion shows.
pub const INVERSION_REACH: f64 = 1.5;

impl Profile {
    /// The mesh of the solver, from the floor up (z* ascending).
    pub fn mesh(&self) -> Vec<Point> {
        self.mesh.points()
    }

    /// Where this solve's shooting found its root, as a warm start for the solve of a nearby
    /// bed ([`crate::solve_from`]); `None` for a profile without shooting (the isothermal
    /// atmosphere) or read back from a file.
    pub fn root_hint(&self) -> Option<crate::RootHint> {
        self.root
    }

    /// The profile at height z* (0 ≤ z* ≤ resolved top), by the dense output.
    pub fn at_height(&self, z: f64) -> Option<Point> {
        self.mesh.at_height(z)
    }

    /// The profile continued below the floor, at height z* < 0 down to
    /// [`CONTINUATION_DEPTH`] below it: the second-order Taylor expansion of the state
    /// (ln n*, ln q*, ln T*) in σ = ln s at the floor, with z*(σ) from dz*/dσ = −s/n*
    /// (dp/dz = −n, Huan et al. 2004 eq. (7), with p* = s). It joins the profile with
    /// continuous first and second derivatives, so a fit whose floor rises above a data point
    /// sees a smooth model instead of a kink; it is the column's smooth extension, not a
    /// solution of the bed (no grains lie below the floor). `None` for z* ≥ 0 (use
    /// [`Profile::at_height`]), below the depth, or where the expansion cannot reach z*.
    pub fn below_floor(&self, z: f64) -> Option<Point> {
        self.mesh.below_floor(z)
    }

    /// The profile at column mass s (mass above the point, s_top ≤ s ≤ n_A*).
    pub fn at_column_mass(&self, s: f64) -> Option<Point> {
        self.mesh.at_column_mass(s)
    }

    /// `count` points evenly spaced in height from the floor to `z_max` (clipped to the
    /// resolved top).
    pub fn sample(&self, count: usize, z_max: f64) -> Vec<Point> {
        self.mesh.sample(count, z_max)
    }

    /// The height below which `fraction` of the grains lie (for plot ranges).
    pub fn height_of_mass_fraction(&self, fraction: f64) -> Option<f64> {
        self.at_column_mass((1.0 - fraction) * self.area_density)
            .map(|p| p.height)
    }

    /// The height a figure or a resampled table of the profile goes up to, in d: the height
    /// below which 99.9 % of the grains lie, raised to show the temperature inversion (up to
    /// [`INVERSION_REACH`] times the height of the minimum), within the resolved profile.
    pub fn view_height(&self) -> f64 {
        let s = &self.summary;
        let mass = self
            .height_of_mass_fraction(0.999)
            .unwrap_or(s.resolved_top_height);
        let inversion = s
            .temperature_min_height
            .map_or(0.0, |z| INVERSION_REACH * z);
        mass.max(inversion.min(s.resolved_top_height))
    }

    /// Number of mesh points.
    pub fn len(&self) -> usize {
        self.mesh.nodes.len()
    }

    /// The summary as one JSON object, with the closure's range of validity and whether the
    /// profile stays in it, the work counts and the wall time `seconds` of the solve (null where
    /// it was not timed, e.g. a fit's best profile): the keys
    /// of `granhydro solve --format json` (and of `compare`, and of `Profile.summary` in
    /// Python), written here once. Units as in [`Summary`] and [`Point`].
    pub fn summary_json(&self, validity: &Validity, seconds: Option<f64>) -> serde_json::Value {
        let s = &self.summary;
        let st = &self.stats;
        json!({
            "validity": {
                "max_solid_fraction": validity.max_solid_fraction,
                "min_restitution": validity.min_restitution,
                "basis": validity.basis,
                "within": self.warnings.is_empty(),
            },
            "closure": self.closure,
            "restitution": self.restitution,
            "area_density": self.area_density,
            "heat_input": self.heat_input,
            "bottom_density": s.bottom_density,
            "bottom_temperature": s.bottom_temperature,
            "peak_density": s.peak_density,
            "max_solid_fraction": s.max_solid_fraction,
            "warnings": self.warnings,
            "peak_height": s.peak_height,
            "temperature_min": s.temperature_min,
            "temperature_min_height": s.temperature_min_height,
            "center_of_mass": s.center_of_mass,
            "resolved_top_height": s.resolved_top_height,
            "mass_above_top": s.mass_above_top,
            "mass_residual": s.mass_residual,
            "energy_residual": s.energy_residual,
            "stats": {
                "ivp_solves": st.ivp_solves,
                "shooting_iterations": st.shooting_iterations,
                "rhs_evals": st.integrator.rhs_evals,
                "rhs_evals_jacobian": st.integrator.rhs_evals_jacobian,
                "jacobian_evals": st.integrator.jacobian_evals,
                "lu_decompositions": st.integrator.lu_decompositions,
                "steps_accepted": st.integrator.steps_accepted,
                "steps_rejected": st.integrator.steps_rejected,
                "extra_rhs_evals": st.extra_rhs_evals,
                "mesh_points": self.len(),
                "seconds": seconds,
            },
        })
    }

    /// Whether the mesh is empty (never for a returned or deserialized profile).
    pub fn is_empty(&self) -> bool {
        self.mesh.nodes.is_empty()
    }
}

/// A mesh as stored, before its checks.
#[derive(Deserialize)]
struct StoredMesh {
    nodes: Vec<Node>,
    z: Vec<f64>,
    isothermal: bool,
}

/// Why a stored mesh is not a profile's mesh.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid profile mesh: {0}")]
pub struct InvalidMesh(&'static str);

impl TryFrom<StoredMesh> for Mesh {
    type Error = InvalidMesh;
    /// Accepts only what the solver produces: at least two nodes, one height per node, every
    /// number finite, σ strictly increasing and heights falling to the floor at z = 0.
    fn try_from(m: StoredMesh) -> Result<Mesh, InvalidMesh> {
        if m.nodes.len() < 2 || m.z.len() != m.nodes.len() {
            return Err(InvalidMesh(
                "need at least two nodes and one height per node",
            ));
        }
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        let nodes_finite = m
            .nodes
            .iter()
            .all(|n| n.sigma.is_finite() && finite(&n.y) && finite(&n.d) && finite(&n.dd));
        if !nodes_finite || !finite(&m.z) {
            return Err(InvalidMesh("non-finite number"));
        }
        if m.nodes.windows(2).any(|w| w[1].sigma <= w[0].sigma) {
            return Err(InvalidMesh(
                "column masses must increase strictly from the top down",
            ));
        }
        if m.z.windows(2).any(|w| w[1] > w[0]) || m.z.last() != Some(&0.0) {
            return Err(InvalidMesh("heights must fall to the floor at z = 0"));
        }
        Ok(Mesh {
            nodes: m.nodes,
            z: m.z,
            isothermal: m.isothermal,
        })
    }
}

/// The solver's mesh in σ = ln s with the dense output between its nodes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "StoredMesh")]
pub(crate) struct Mesh {
    /// Nodes in increasing σ (from the top down).
    pub(crate) nodes: Vec<Node>,
    /// Heights of the nodes.
    pub(crate) z: Vec<f64>,
    pub(crate) isothermal: bool,
}

impl Mesh {
    pub(crate) fn interp(&self, j: usize, sigma: f64) -> [f64; 3] {
        let (a, b) = (&self.nodes[j], &self.nodes[j + 1]);
        let h = b.sigma - a.sigma;
        let w = hermite5((sigma - a.sigma) / h);
        let mut out = [0.0; 3];
        for (k, o) in out.iter_mut().enumerate() {
            *o = w[0] * a.y[k]
                + w[1] * h * a.d[k]
                + w[2] * h * h * a.dd[k]
                + w[3] * h * h * b.dd[k]
                + w[4] * h * b.d[k]
                + w[5] * b.y[k];
        }
        out
    }

    /// ln n* alone at σ in step j (the height integrals need nothing else).
    #[inline]
    fn interp_l(&self, j: usize, sigma: f64) -> f64 {
        let (a, b) = (&self.nodes[j], &self.nodes[j + 1]);
        let h = b.sigma - a.sigma;
        let w = hermite5((sigma - a.sigma) / h);
        w[0] * a.y[0]
            + h * (w[1] * a.d[0] + w[4] * b.d[0])
            + h * h * (w[2] * a.dd[0] + w[3] * b.dd[0])
            + w[5] * b.y[0]
    }

    /// ∫_a^b e^{σ-ℓ(σ)} dσ inside step j: the height gained from column mass e^b to e^a.
    fn height_integral(&self, j: usize, a: f64, b: f64) -> f64 {
        self.composite_gauss(j, a, b, |s| (s - self.interp_l(j, s)).exp())
    }

    /// ∫_a^b g(σ) dσ inside step j by 5-point Gauss–Legendre on [`Profile::pieces`] pieces.
    fn composite_gauss(&self, j: usize, a: f64, b: f64, mut g: impl FnMut(f64) -> f64) -> f64 {
        let m = self.pieces(j, a, b);
        let h = (b - a) / m as f64;
        let mut sum = 0.0;
        for p in 0..m {
            let mid = a + (p as f64 + 0.5) * h;
            for (x, w) in GAUSS_X.iter().zip(GAUSS_W) {
                sum += w * g(mid + 0.5 * h * x);
            }
        }
        0.5 * h * sum
    }

    /// Subdivisions for quadrature over [a, b] within step j: e^{σ-ℓ} (dz/dσ), n and T change
    /// by at most a factor e^{1/2} over each piece.
    fn pieces(&self, j: usize, a: f64, b: f64) -> usize {
        let rate = |nd: &Node| (1.0 - nd.d[0]).abs().max(nd.d[0].abs()).max(nd.d[2].abs());
        let r = rate(&self.nodes[j]).max(rate(&self.nodes[j + 1]));
        ((r * (b - a).abs() / 0.5).ceil() as usize).clamp(1, 1024)
    }

    /// ∫_a^b g(σ, y(σ)) dσ inside step j by composite 5-point Gauss–Legendre.
    pub(crate) fn integrate_sigma(
        &self,
        j: usize,
        a: f64,
        b: f64,
        mut g: impl FnMut(f64, [f64; 3]) -> f64,
    ) -> f64 {
        self.composite_gauss(j, a, b, |s| g(s, self.interp(j, s)))
    }

    /// z(σ) inside step j: z_j − ∫_{σ_j}^{σ} e^{σ'−ℓ} dσ'.
    pub(crate) fn z_in_step(&self, j: usize, sigma: f64) -> f64 {
        let a = self.nodes[j].sigma;
        self.z[j] - self.height_integral(j, a, sigma)
    }

    /// σ in step j at height z (z_{j+1} ≤ z ≤ z_j), by safeguarded Newton.
    pub(crate) fn invert_in_step(&self, j: usize, z: f64) -> f64 {
        let (mut lo, mut hi) = (self.nodes[j].sigma, self.nodes[j + 1].sigma);
        let (za, zb) = (self.z[j], self.z[j + 1]);
        if za == zb {
            return lo;
        }
        let guess = self.sigma_guess(j, z);
        let mut sigma = if guess.is_finite() {
            guess.clamp(lo, hi)
        } else {
            // a slope that overflows: the linear guess
            lo + (hi - lo) * (za - z) / (za - zb)
        };
        for _ in 0..60 {
            let f = self.z_in_step(j, sigma) - z;
            if f.abs() <= 4.0 * f64::EPSILON * z.abs().max(f64::MIN_POSITIVE) {
                break;
            }
            if f > 0.0 {
                lo = sigma;
            } else {
                hi = sigma;
            }
            let dz = -(sigma - self.interp_l(j, sigma)).exp();
            let mut next = sigma - f / dz;
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            let done = (next - sigma).abs() <= 4.0 * f64::EPSILON * (1.0 + sigma.abs());
            sigma = next;
            if done {
                break;
            }
        }
        sigma
    }

    /// A first σ at height z in step j for [`Mesh::invert_in_step`]: the cubic Hermite
    /// interpolant of σ(z) through the step's ends with their slopes dσ/dz = −n*/s (dp/dz = −n,
    /// Huan et al. 2004 eq. (7), with p* = s = e^σ), close enough that Newton needs about one
    /// correction where the linear guess took three or four.
    fn sigma_guess(&self, j: usize, z: f64) -> f64 {
        let (a, b) = (&self.nodes[j], &self.nodes[j + 1]);
        let (za, zb) = (self.z[j], self.z[j + 1]);
        let dz = zb - za;
        let u = (z - za) / dz;
        let slope = |nd: &Node| -(nd.y[0] - nd.sigma).exp();
        let (u2, u3) = (u * u, u * u * u);
        (2.0 * u3 - 3.0 * u2 + 1.0) * a.sigma
            + (u3 - 2.0 * u2 + u) * dz * slope(a)
            + (-2.0 * u3 + 3.0 * u2) * b.sigma
            + (u3 - u2) * dz * slope(b)
    }

    fn point(&self, sigma: f64, y: [f64; 3], z: f64) -> Point {
        let s = sigma.exp();
        Point {
            height: z,
            column_mass: s,
            density: y[0].exp(),
            temperature: y[2].exp(),
            pressure: s,
            heat_flux: if self.isothermal { 0.0 } else { y[1].exp() },
        }
    }

    /// The mesh points, from the floor up (z* ascending).
    pub(crate) fn points(&self) -> Vec<Point> {
        self.nodes
            .iter()
            .zip(&self.z)
            .rev()
            .map(|(nd, &z)| self.point(nd.sigma, nd.y, z))
            .collect()
    }

    /// The state at height z* (0 ≤ z* ≤ the top node), by the dense output.
    pub(crate) fn at_height(&self, z: f64) -> Option<Point> {
        let top = *self.z.first()?;
        if !(z >= 0.0 && z <= top) {
            return None;
        }
        // z is descending along the nodes.
        let k = self.z.partition_point(|&zn| zn > z);
        let j = k.saturating_sub(1).min(self.nodes.len() - 2);
        let sigma = self.invert_in_step(j, z);
        Some(self.point(sigma, self.interp(j, sigma), z))
    }

    /// See [`Profile::below_floor`]. Δ = σ − σ_floor solves Z(Δ) = −z with
    /// Z(Δ) = ∫_0^Δ e^{σ_f + u − ℓ(u)} du (ℓ = ln n*, quadratic in u) by safeguarded Newton on
    /// [0, 1] (up to e times the floor's column mass); Z by a fixed 4 × 5-point Gauss–Legendre
    /// rule, so the continued state is a smooth function of z.
    pub(crate) fn below_floor(&self, z: f64) -> Option<Point> {
        if !(-CONTINUATION_DEPTH..0.0).contains(&z) {
            return None;
        }
        let f = self.nodes.last()?;
        let taylor = |u: f64| [0, 1, 2].map(|k| f.y[k] + u * (f.d[k] + 0.5 * u * f.dd[k]));
        let rate = |u: f64| (f.sigma + u - taylor(u)[0]).exp();
        let depth = |u: f64| {
            let h = u / 4.0;
            let mut sum = 0.0;
            for p in 0..4 {
                let mid = (p as f64 + 0.5) * h;
                for (x, w) in GAUSS_X.iter().zip(GAUSS_W) {
                    sum += w * rate(mid + 0.5 * h * x);
                }
            }
            0.5 * h * sum
        };
        let target = -z;
        let (mut lo, mut hi) = (0.0, 1.0);
        if depth(hi).is_nan() || depth(hi) < target {
            return None;
        }
        let mut u = target * (-f.y[0] + f.sigma).exp().recip().min(1.0);
        for _ in 0..100 {
            let g = depth(u) - target;
            if g > 0.0 {
                hi = u;
            } else {
                lo = u;
            }
            let mut next = u - g / rate(u);
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            let done = (next - u).abs() <= 4.0 * f64::EPSILON * (1.0 + u);
            u = next;
            if done || hi - lo <= 4.0 * f64::EPSILON {
                break;
            }
        }
        let point = self.point(f.sigma + u, taylor(u), z);
        let finite = [
            point.column_mass,
            point.density,
            point.temperature,
            point.heat_flux,
        ];
        finite.iter().all(|v| v.is_finite()).then_some(point)
    }

    /// The state at column mass s (s_top ≤ s ≤ n_A*).
    pub(crate) fn at_column_mass(&self, s: f64) -> Option<Point> {
        let sigma = s.ln();
        let (first, last) = (self.nodes.first()?.sigma, self.nodes.last()?.sigma);
        if !(sigma >= first && sigma <= last) {
            return None;
        }
        let k = self.nodes.partition_point(|nd| nd.sigma < sigma);
        let j = k.saturating_sub(1).min(self.nodes.len() - 2);
        let z = self.z_in_step(j, sigma);
        Some(self.point(sigma, self.interp(j, sigma), z))
    }

    /// `count` points evenly spaced in height from the floor to `z_max` (clipped to the top).
    pub(crate) fn sample(&self, count: usize, z_max: f64) -> Vec<Point> {
        let top = self.z[0].min(z_max);
        (0..count)
            .filter_map(|i| self.at_height(top * i as f64 / (count.max(2) - 1) as f64))
            .collect()
    }

    /// Heights at the nodes and Δz per step from the bottom; fills `self.z`.
    pub(crate) fn compute_heights(&mut self) {
        let n = self.nodes.len();
        self.z = vec![0.0; n];
        for j in (0..n - 1).rev() {
            let (a, b) = (self.nodes[j].sigma, self.nodes[j + 1].sigma);
            let dz = self.height_integral(j, a, b);
            self.z[j] = self.z[j + 1] + dz;
        }
    }

    /// ∫ g(point) dz over the resolved profile by Gauss–Legendre in z on each mesh interval,
    /// with the dense output at the nodes. Each step is cut into pieces equal in σ on which
    /// n, T and dz/dσ change by at most e^{1/2}; on each piece z(σ) is the antiderivative of
    /// the Chebyshev interpolant of e^{σ−ℓ} ([`crate::chebyshev`], exact to round-off there),
    /// and σ at each Gauss point in z is its inverse.
    pub(crate) fn integrate_height(&self, mut g: impl FnMut(&Point) -> [f64; 2]) -> [f64; 2] {
        let mut total = [0.0; 2];
        for j in 0..self.nodes.len() - 1 {
            let (a, b) = (self.nodes[j].sigma, self.nodes[j + 1].sigma);
            let m = self.pieces(j, a, b);
            let hs = (b - a) / m as f64;
            let mut z_top = self.z[j];
            for p in 0..m {
                let (sigma_top, sigma_bottom) = (a + p as f64 * hs, a + (p + 1) as f64 * hs);
                let height = Antiderivative::new(sigma_top, sigma_bottom, |s| {
                    (s - self.interp_l(j, s)).exp()
                });
                let z_bottom = if p + 1 == m {
                    self.z[j + 1]
                } else {
                    z_top - height.total()
                };
                let (h, mid) = (z_top - z_bottom, 0.5 * (z_top + z_bottom));
                let mut sigma = sigma_top;
                let mut sum = [0.0; 2];
                for (x, w) in GAUSS_X.iter().zip(GAUSS_W).rev() {
                    let z = mid + 0.5 * h * x;
                    sigma = height.solve(z_top - z, sigma);
                    let v = g(&self.point(sigma, self.interp(j, sigma), z));
                    sum[0] += w * v[0];
                    sum[1] += w * v[1];
                }
                total[0] += 0.5 * h * sum[0];
                total[1] += 0.5 * h * sum[1];
                z_top = z_bottom;
            }
        }
        total
    }

    /// The root inside step j of `deriv` (a σ-derivative from the equations, None where the
    /// equations are undefined), which changes sign from `da` at the upper node to `db` at
    /// the lower one; the step's midpoint if the search fails.
    pub(crate) fn refine_root(
        &self,
        j: usize,
        mut deriv: impl FnMut(f64, [f64; 3]) -> Option<f64>,
        da: f64,
        db: f64,
    ) -> f64 {
        let (a, b) = (self.nodes[j].sigma, self.nodes[j + 1].sigma);
        let f = |s: f64| deriv(s, self.interp(j, s)).map(Sample::Value).ok_or(());
        match brent_with_ftol(f, (a, b), (da, db), 1e-13 * (1.0 + a.abs()), 0.0, 100) {
            Ok(Some(root)) => root.x,
            _ => 0.5 * (a + b),
        }
    }

    /// Peak density, its height; the interior temperature minimum and its height.
    pub(crate) fn extrema(
        &self,
        mut dl: impl FnMut(f64, [f64; 3]) -> Option<f64>,
        mut dtheta: impl FnMut(f64, [f64; 3]) -> Option<f64>,
        tol: f64,
    ) -> (f64, f64, Option<(f64, f64)>) {
        let n = self.nodes.len();
        let last = &self.nodes[n - 1];
        // Density: increases with σ (downwards) until the peak.
        let mut best = (last.y[0], self.nodes.len() - 1, None::<usize>);
        for j in 0..n - 1 {
            let (a, b) = (&self.nodes[j], &self.nodes[j + 1]);
            if a.d[0] > 0.0 && b.d[0] <= 0.0 {
                let peak = a.y[0].max(b.y[0]);
                if peak > best.0 {
                    best = (peak, j, Some(j));
                }
            }
        }
        let (peak_n, peak_z) = match best.2 {
            Some(j) => {
                let (a, b) = (&self.nodes[j], &self.nodes[j + 1]);
                let s = self.refine_root(j, &mut dl, a.d[0], b.d[0]);
                (self.interp(j, s)[0].exp(), self.z_in_step(j, s))
            }
            None => (last.y[0].exp(), 0.0),
        };
        // Temperature: a minimum is where d ln T/dσ goes from − (above) to + (below), and is
        // genuine only if T rises above it by more than the tolerance.
        let mut tmin = None;
        for j in 0..n - 1 {
            let (a, b) = (&self.nodes[j], &self.nodes[j + 1]);
            if a.d[2] < 0.0 && b.d[2] >= 0.0 {
                let s = self.refine_root(j, &mut dtheta, a.d[2], b.d[2]);
                let theta = self.interp(j, s)[2];
                let rise = self.nodes[..=j]
                    .iter()
                    .map(|nd| nd.y[2])
                    .fold(f64::MIN, f64::max);
                if rise - theta > 100.0 * tol {
                    let cand = (theta.exp(), self.z_in_step(j, s));
                    if tmin.is_none_or(|(t, _): (f64, f64)| cand.0 < t) {
                        tmin = Some(cand);
                    }
                }
            }
        }
        (peak_n, peak_z, tmin)
    }
}
