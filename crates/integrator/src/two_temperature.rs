//! The two-temperature model: the vertical temperature T_z and the horizontal one T_x = T_y
//! carried apart, with the collisional exchange between them (docs/physics/two-temperature.md).
//!
//! In the column-mass coordinate σ = ln s (s the column mass above the height, grains per d²),
//! with unknowns y = (ℓ = ln n*, θ = ln T_x*, q_z*, q_x*) (q_z the upward flux of vertical
//! energy ½ m v_z², q_x that of horizontal energy ½ m (v_x² + v_y²)), the steady equations are
//! (two-temperature.md eqs. (2T1)–(2T6)):
//!
//! ```text
//! s = P_zz = n T_z + n (f − 1)(3 T_z + 2 T_x)/5          (momentum; Enskog collisional transfer)
//! q_z = −(3/5) [κ (T_z/T) dT_z/dz + μ dn/dz],   q_x = −(2/5) [κ (T_z/T) dT_x/dz + μ dn/dz]
//! dq_z/dz = −P_c/3 − X − P_s,z,                 dq_x/dz = −2P_c/3 + X − P_s,x
//! X = (ν n/3)(T_z − T_x),   ν = (4/5) √π (1 + ε)(3 − ε) χ n T^{1/2}
//! ```
//!
//! with T = (T_z + 2T_x)/3 the mean temperature at which the closure gives f, κ, μ and P_c,
//! d/dz = −(n/s) d/dσ, and the sinks' losses P_s split by [`Motion`]. The conditions are the
//! free surface, q_z = q_x = 0 at the top of the resolved column (s = top_mass_fraction · n_A),
//! and at the floor q_z = q0 (the drive feeds the vertical motion only) and q_x = 0 (a flat
//! floor leaves the horizontal velocity as it is). The problem is stiff where the bed is dense —
//! the anisotropy relaxes over a mean free path — so it is solved as a boundary-value problem
//! by collocation ([`granhydro_ode::solve_bvp`]), not by shooting, from the one-temperature
//! profile as the first guess. All quantities dimensionless (m = d = g = 1).

use crate::sink::Motion;
use crate::{ProfileError, ProfileOptions, Sinks, Summary};
use granhydro_closures::{Closure, State};
use granhydro_ode::{BvpOptions, BvpSolution, BvpStats, BvpSystem, solve_bvp};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Options of the two-temperature model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TwoTemperatureOptions {
    /// A factor on the exchange rate X (1: the Gaussian kinetic theory's). Large factors
    /// approach the one-temperature model (two-temperature.md §5); a sensitivity knob.
    pub exchange_scale: f64,
    /// The largest scaled collocation residual (granhydro_ode::BvpOptions::tolerance).
    /// Default 1e-8.
    pub tolerance: f64,
    /// The most mesh nodes. Default 20 000.
    pub max_nodes: usize,
}

impl Default for TwoTemperatureOptions {
    fn default() -> Self {
        TwoTemperatureOptions {
            exchange_scale: 1.0,
            tolerance: 1e-8,
            max_nodes: 20_000,
        }
    }
}

impl TwoTemperatureOptions {
    /// Checks every option.
    pub fn validate(&self) -> Result<(), ProfileError> {
        if !(self.exchange_scale.is_finite() && self.exchange_scale > 0.0) {
            return Err(ProfileError::InvalidInput {
                name: "exchange_scale",
                value: self.exchange_scale,
                expected: "finite and > 0 (1 is the kinetic theory's exchange rate)",
            });
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0 && self.tolerance < 1e-2) {
            return Err(ProfileError::InvalidInput {
                name: "two-temperature tolerance",
                value: self.tolerance,
                expected: "in (0, 1e-2)",
            });
        }
        if self.max_nodes < GUESS_NODES {
            return Err(ProfileError::InvalidInput {
                name: "max_nodes",
                value: self.max_nodes as f64,
                expected: "at least 200 (the first mesh's nodes)",
            });
        }
        Ok(())
    }
}

/// Nodes of the first mesh, uniform in σ, when the guess is a one-temperature profile.
const GUESS_NODES: usize = 200;

/// The anisotropic pressure's coefficients: P_zz = a n T_z + b n T_x with a = 1 + 3(f − 1)/5,
/// b = 2(f − 1)/5 (two-temperature.md eq. (2T1)), and their n-derivatives.
#[derive(Clone, Copy, Debug)]
struct Pressure {
    a: f64,
    b: f64,
    da: f64,
    db: f64,
}

impl Pressure {
    fn new(closure: &dyn Closure, n: f64) -> Pressure {
        let (f, dfdn) = closure.equation_of_state(n);
        Pressure {
            a: 1.0 + 0.6 * (f - 1.0),
            b: 0.4 * (f - 1.0),
            da: 0.6 * dfdn,
            db: 0.4 * dfdn,
        }
    }

    /// T_z from P_zz = s, n and T_x.
    fn vertical_temperature(&self, s: f64, n: f64, t_x: f64) -> f64 {
        (s - self.b * n * t_x) / (self.a * n)
    }
}

/// The relaxation rate of the temperature anisotropy, ν (per time), of inelastic hard spheres
/// with an anisotropic Gaussian velocity distribution, to first order in T_z − T_x:
/// ∂_t(n T_z)|coll = −(2/3) P_c − ν n (T_z − T) (two-temperature.md eq. (2T5)); ν =
/// (4/5) √π (1 + ε)(3 − ε) χ n T^{1/2} — the Enskog collision frequency of the shear stress,
/// (16/5) √π χ n T^{1/2} at ε = 1 (Chapman & Cowling's first approximation to the viscosity,
/// η = n T/ν), with the factor (1 + ε)(3 − ε)/4 of inelastic collisions (Garzó & Dufty,
/// Phys. Rev. E 59, 5895 (1999), ν_η at a₂ = 0).
pub fn anisotropy_relaxation_rate(
    restitution: f64,
    chi: f64,
    density: f64,
    temperature: f64,
) -> f64 {
    0.8 * PI.sqrt() * (1.0 + restitution) * (3.0 - restitution) * chi * density * temperature.sqrt()
}

/// The state of a two-temperature bed at one height, in the units of [`crate::Point`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TwoTemperaturePoint {
    /// z*.
    pub height: f64,
    /// s = P_zz* (grains per d² above the point).
    pub column_mass: f64,
    /// n*.
    pub density: f64,
    /// T_z* = m⟨v_z²⟩.
    pub vertical_temperature: f64,
    /// T_x* = m⟨v_x²⟩ = m⟨v_y²⟩.
    pub horizontal_temperature: f64,
    /// T* = (T_z* + 2 T_x*)/3.
    pub temperature: f64,
    /// q_z*, the upward flux of vertical energy.
    pub vertical_flux: f64,
    /// q_x*, the upward flux of horizontal energy.
    pub horizontal_flux: f64,
}

/// Everything the equations give at one point.
#[derive(Clone, Copy, Debug)]
struct Local {
    n: f64,
    t_z: f64,
    t_x: f64,
    /// d ln T_z/dσ.
    dln_tz: f64,
    /// dy/dσ.
    d: [f64; 4],
}

/// The two-temperature equations of one closure, its sinks and the drive.
struct Equations<'c> {
    closure: &'c dyn Closure,
    sinks: &'c Sinks,
    restitution: f64,
    exchange_scale: f64,
    n_max: f64,
    heat_input: f64,
}

impl Equations<'_> {
    /// χ at density n (1 for a closure without a pair correlation).
    fn chi(&self, n: f64) -> f64 {
        self.closure
            .pair_correlation()
            .map_or(1.0, |pc| pc.chi(PI * n / 6.0))
    }

    /// The sinks' losses (vertical, horizontal) at density n and temperatures T_z, T_x, T.
    fn sink_losses(&self, n: f64, t_z: f64, t_x: f64, t: f64) -> (f64, f64) {
        let (mut vertical, mut horizontal) = (0.0, 0.0);
        for sink in self.sinks.iter() {
            match sink.motion() {
                Motion::Vertical => vertical += sink.loss(self.closure, State::new(n, t_z)),
                Motion::Horizontal => horizontal += sink.loss(self.closure, State::new(n, t_x)),
                Motion::All => {
                    let p = sink.loss(self.closure, State::new(n, t));
                    vertical += p / 3.0;
                    horizontal += 2.0 * p / 3.0;
                }
            }
        }
        (vertical, horizontal)
    }

    /// The local state and dy/dσ at (σ, y); None where undefined (beyond the packing pole,
    /// a temperature ≤ 0, a non-physical coefficient, a singular flux relation).
    fn local(&self, sigma: f64, y: &[f64]) -> Option<Local> {
        let (s, n, t_x) = (sigma.exp(), y[0].exp(), y[1].exp());
        let (q_z, q_x) = (y[2], y[3]);
        if n.is_nan() || n >= self.n_max || t_x.is_nan() || t_x <= 0.0 {
            return None;
        }
        let pr = Pressure::new(self.closure, n);
        let t_z = pr.vertical_temperature(s, n, t_x);
        if t_z.is_nan() || t_z <= 0.0 {
            return None;
        }
        let t = (t_z + 2.0 * t_x) / 3.0;
        let c = self.closure.evaluate(State::new(n, t));
        if c.unphysical().is_some() {
            return None;
        }
        // dT_z/dσ = dzs + dzn ℓ' + dzx θ' from T_z = (s − b n T_x)/(a n)
        let dzs = s / (pr.a * n);
        let dzn = -s * (pr.a + n * pr.da) / (pr.a * pr.a * n)
            - n * t_x * (pr.db * pr.a - pr.b * pr.da) / (pr.a * pr.a);
        let dzx = -pr.b * t_x / pr.a;
        let kr = c.kappa * t_z / t;
        // (n/s)[κ r dT_z/dσ + nμ ℓ'] = (5/3) q_z, (n/s)[κ r T_x θ' + nμ ℓ'] = (5/2) q_x
        let big_a = 5.0 / 3.0 * s / n * q_z - kr * dzs;
        let big_b = 2.5 * s / n * q_x;
        let (m11, m12, m21, m22) = (kr * dzn + c.n_mu, kr * dzx, c.n_mu, kr * t_x);
        // det < 0 where conduction outweighs the density-gradient flux (in the isotropic limit
        // det = κ T [nμ f/a − κ T (1 + n f'/f) a⁻¹ …]: the one-temperature denominator's sign)
        let det = m11 * m22 - m12 * m21;
        if det.is_nan() || det >= 0.0 {
            return None;
        }
        let dl = (big_a * m22 - m12 * big_b) / det;
        let dth = (m11 * big_b - m21 * big_a) / det;
        let exchange = self.exchange_scale
            * anisotropy_relaxation_rate(self.restitution, self.chi(n), n, t)
            * n
            * (t_z - t_x)
            / 3.0;
        let (sink_z, sink_x) = self.sink_losses(n, t_z, t_x, t);
        let w = s / n;
        let d = [
            dl,
            dth,
            w * (c.pc / 3.0 + exchange + sink_z),
            w * (2.0 * c.pc / 3.0 - exchange + sink_x),
        ];
        let dln_tz = (dzs + dzn * dl + dzx * dth) / t_z;
        (d.iter().all(|v| v.is_finite()) && dln_tz.is_finite()).then_some(Local {
            n,
            t_z,
            t_x,
            dln_tz,
            d,
        })
    }
}

impl BvpSystem for Equations<'_> {
    fn dimension(&self) -> usize {
        4
    }
    fn rhs(&self, x: f64, y: &[f64], dy: &mut [f64]) -> bool {
        match self.local(x, y) {
            Some(l) => {
                dy.copy_from_slice(&l.d);
                true
            }
            None => false,
        }
    }
    fn left_count(&self) -> usize {
        2
    }
    /// The free surface: no flux of either energy out of the top.
    fn left(&self, ya: &[f64], r: &mut [f64]) {
        r[0] = ya[2];
        r[1] = ya[3];
    }
    /// The floor: q_z = q0, q_x = 0.
    fn right(&self, yb: &[f64], r: &mut [f64]) {
        r[0] = yb[2] / self.heat_input - 1.0;
        r[1] = yb[3] / self.heat_input;
    }
}

/// A solved two-temperature profile. Serialized as it is; a deserialized one is checked
/// whole (as many points as slopes and collocation nodes, heights increasing from 0, states
/// positive and finite), so that a stored profile cannot make a later call fail.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawProfile")]
pub struct TwoTemperatureProfile {
    /// The mesh, from the floor up.
    points: Vec<TwoTemperaturePoint>,
    /// At each point, d/dz* of [`Smooth`]'s fields (from the equations, dσ/dz* = −n*/s).
    slopes: Vec<Smooth>,
    /// n_A*.
    pub area_density: f64,
    /// q0*.
    pub heat_input: f64,
    /// Derived quantities, as a one-temperature profile's with T the mean (T_z + 2 T_x)/3
    /// ([`TwoTemperatureProfile::summary`] says how each is found here).
    pub summary: Summary,
    /// Where the profile leaves the closure's range of validity (its largest solid fraction),
    /// one sentence each.
    pub warnings: Vec<String>,
    /// The collocation solver's work.
    pub stats: BvpStats,
    /// The collocation solution in σ (a guess for a neighbouring solve).
    solution: BvpSolution,
}

impl TwoTemperatureProfile {
    /// The mesh points, from the floor (z* = 0) up.
    pub fn points(&self) -> &[TwoTemperaturePoint] {
        &self.points
    }

    /// The state at height z* (0 ≤ z* ≤ the resolved top): ln n*, ln T_z*, ln T_x*, ln s and
    /// the fluxes by cubic Hermite interpolation in z* between mesh points, with the equations'
    /// slopes there (continuous with its first derivative, fourth-order accurate; the mesh
    /// spacing is the collocation's); T* = (T_z* + 2 T_x*)/3. None outside.
    pub fn at_height(&self, z: f64) -> Option<TwoTemperaturePoint> {
        interpolate(&self.points, &self.slopes, z)
    }

    /// The profile continued below the floor, at −[`crate::CONTINUATION_DEPTH`] ≤ z* < 0: the
    /// second-order Taylor expansion at the floor of the lowest interval's cubic (as
    /// [`crate::Profile::below_floor`] for one temperature, so a fitted floor that rises above a
    /// data point sees a smooth model); the column's smooth extension, not a solution of the
    /// bed. None elsewhere.
    pub fn below_floor(&self, z: f64) -> Option<TwoTemperaturePoint> {
        if !(-crate::CONTINUATION_DEPTH..0.0).contains(&z) {
            return None;
        }
        let p = &self.points;
        let h = p.get(1)?.height - p[0].height;
        if h <= 0.0 {
            return None;
        }
        let (a, b) = (Smooth::of(&p[0]), Smooth::of(&p[1]));
        let (da, db) = (&self.slopes[0], &self.slopes[1]);
        let v = Smooth::combine(|k| {
            // the cubic's second derivative at its left end
            let curvature = 6.0 * (b.0[k] - a.0[k]) / (h * h) - (4.0 * da.0[k] + 2.0 * db.0[k]) / h;
            a.0[k] + z * da.0[k] + 0.5 * z * z * curvature
        });
        Some(v.point(z))
    }

    /// z* of the resolved top.
    pub fn resolved_top_height(&self) -> f64 {
        self.points[self.points.len() - 1].height
    }
}

/// A [`TwoTemperatureProfile`] as read, before its check.
#[derive(Deserialize)]
struct RawProfile {
    points: Vec<TwoTemperaturePoint>,
    slopes: Vec<Smooth>,
    area_density: f64,
    heat_input: f64,
    summary: Summary,
    warnings: Vec<String>,
    stats: BvpStats,
    solution: BvpSolution,
}

impl TryFrom<RawProfile> for TwoTemperatureProfile {
    type Error = String;
    fn try_from(r: RawProfile) -> Result<Self, String> {
        let m = r.points.len();
        let positive = |p: &TwoTemperaturePoint| {
            [
                p.column_mass,
                p.density,
                p.vertical_temperature,
                p.horizontal_temperature,
                p.temperature,
            ]
            .iter()
            .all(|v| v.is_finite() && *v > 0.0)
                && p.vertical_flux.is_finite()
                && p.horizontal_flux.is_finite()
        };
        let whole = m >= 2
            && r.slopes.len() == m
            && r.solution.x.len() == m
            && r.solution.dimension() == 4
            && r.points[0].height == 0.0
            && r.points.windows(2).all(|w| w[0].height < w[1].height)
            && r.points.iter().all(positive)
            && r.slopes.iter().flat_map(|s| s.0).all(f64::is_finite)
            && r.area_density.is_finite()
            && r.area_density > 0.0
            && r.heat_input.is_finite()
            && r.heat_input > 0.0;
        if !whole {
            return Err(
                "not a whole two-temperature profile (points, slopes and collocation \
                        nodes must agree in number, heights increase from 0, states are \
                        positive and finite)"
                    .into(),
            );
        }
        Ok(TwoTemperatureProfile {
            points: r.points,
            slopes: r.slopes,
            area_density: r.area_density,
            heat_input: r.heat_input,
            summary: r.summary,
            warnings: r.warnings,
            stats: r.stats,
            solution: r.solution,
        })
    }
}

/// The fields interpolated between mesh points: ln s, ln n*, ln T_z*, ln T_x*, q_z*, q_x*.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Smooth([f64; 6]);

impl Smooth {
    fn of(p: &TwoTemperaturePoint) -> Smooth {
        Smooth([
            p.column_mass.ln(),
            p.density.ln(),
            p.vertical_temperature.ln(),
            p.horizontal_temperature.ln(),
            p.vertical_flux,
            p.horizontal_flux,
        ])
    }

    fn combine(f: impl Fn(usize) -> f64) -> Smooth {
        Smooth(std::array::from_fn(f))
    }

    fn point(&self, z: f64) -> TwoTemperaturePoint {
        let (t_z, t_x) = (self.0[2].exp(), self.0[3].exp());
        TwoTemperaturePoint {
            height: z,
            column_mass: self.0[0].exp(),
            density: self.0[1].exp(),
            vertical_temperature: t_z,
            horizontal_temperature: t_x,
            temperature: (t_z + 2.0 * t_x) / 3.0,
            vertical_flux: self.0[4],
            horizontal_flux: self.0[5],
        }
    }
}

/// [`TwoTemperatureProfile::at_height`] on a mesh (floor first) and its slopes.
fn interpolate(
    p: &[TwoTemperaturePoint],
    slopes: &[Smooth],
    z: f64,
) -> Option<TwoTemperaturePoint> {
    if z.is_nan() || z < 0.0 || z > p[p.len() - 1].height {
        return None;
    }
    let j = p.partition_point(|q| q.height <= z).clamp(1, p.len() - 1);
    let (za, zb) = (p[j - 1].height, p[j].height);
    let h = zb - za;
    let t = if h > 0.0 { (z - za) / h } else { 0.0 };
    let (a, b) = (Smooth::of(&p[j - 1]), Smooth::of(&p[j]));
    let (da, db) = (&slopes[j - 1], &slopes[j]);
    let v = Smooth::combine(|k| hermite(t, h, a.0[k], da.0[k], b.0[k], db.0[k]));
    Some(v.point(z))
}

/// The cubic Hermite interpolant at t ∈ [0, 1] of an interval of length h with values (a, b)
/// and slopes (da, db) at its ends.
fn hermite(t: f64, h: f64, a: f64, da: f64, b: f64, db: f64) -> f64 {
    let (t2, t3) = (t * t, t * t * t);
    (2.0 * t3 - 3.0 * t2 + 1.0) * a
        + (t3 - 2.0 * t2 + t) * h * da
        + (-2.0 * t3 + 3.0 * t2) * b
        + (t3 - t2) * h * db
}

/// Solves the two-temperature model of `closure` with `sinks` for area density n_A* and heat
/// input q0* (docs/physics/two-temperature.md); `two` sets the collocation. The first guess is
/// `guess`, a neighbouring bed's solution (continuation: its mesh stretched onto this bed's
/// column), or without one the one-temperature profile of the same model
/// ([`crate::solve_with_sinks`] with `options`).
pub fn solve_two_temperature(
    closure: &dyn Closure,
    sinks: &Sinks,
    area_density: f64,
    heat_input: f64,
    options: &ProfileOptions,
    two: &TwoTemperatureOptions,
    guess: Option<&TwoTemperatureProfile>,
) -> Result<TwoTemperatureProfile, ProfileError> {
    two.validate()?;
    options.validate()?;
    crate::solve::check_positive("area density n_A*", area_density)?;
    crate::solve::check_positive("heat input q0*", heat_input)?;
    let (top, floor) = (
        (options.top_mass_fraction * area_density).ln(),
        area_density.ln(),
    );
    let (mesh, y0) = match guess {
        Some(g) => stretched(&g.solution, top, floor, heat_input / g.heat_input),
        None => {
            let one =
                crate::solve_with_sinks(closure, sinks, area_density, heat_input, options, None)?;
            isotropic_guess(&one, top, floor)
        }
    };
    let eq = Equations {
        closure,
        sinks,
        restitution: closure.restitution(),
        exchange_scale: two.exchange_scale,
        n_max: closure.max_density(),
        heat_input,
    };
    let bvp = BvpOptions {
        tolerance: two.tolerance,
        max_nodes: two.max_nodes,
        ..BvpOptions::default()
    };
    let sol = solve_bvp(&eq, mesh, y0, bvp).map_err(|source| ProfileError::BoundaryValue {
        area_density,
        heat_input,
        source,
    })?;
    profile(&eq, sol, area_density)
}

/// A solution's mesh and values mapped linearly onto [top, floor] in σ, the fluxes scaled by
/// the ratio of heat inputs.
fn stretched(sol: &BvpSolution, top: f64, floor: f64, flux_ratio: f64) -> (Vec<f64>, Vec<f64>) {
    let (a, b) = (sol.x[0], sol.x[sol.x.len() - 1]);
    let mesh = sol
        .x
        .iter()
        .map(|x| top + (x - a) / (b - a) * (floor - top))
        .collect();
    let y = (0..sol.x.len())
        .flat_map(|i| {
            let v = sol.node(i);
            [v[0], v[1], v[2] * flux_ratio, v[3] * flux_ratio]
        })
        .collect();
    (mesh, y)
}

/// 200 nodes uniform in σ from the resolved top to the floor, with the one-temperature profile
/// there: T_z = T_x = T, and its flux shared as the degrees of freedom (3/5 vertical, 2/5
/// horizontal, the split of an isotropic gas, two-temperature.md eq. (2T3)).
fn isotropic_guess(guess: &crate::Profile, top: f64, floor: f64) -> (Vec<f64>, Vec<f64>) {
    let area_density = floor.exp();
    let nodes = GUESS_NODES;
    let mut mesh = Vec::with_capacity(nodes);
    let mut y = Vec::with_capacity(4 * nodes);
    let points = guess.mesh();
    for i in 0..nodes {
        let sigma = top + (floor - top) * i as f64 / (nodes - 1) as f64;
        // within the guess's own column (its top may differ from this one's by rounding)
        let s = sigma
            .exp()
            .clamp(guess.summary.mass_above_top.min(area_density), area_density);
        let nearest_end = if i == 0 {
            points[points.len() - 1]
        } else {
            points[0]
        };
        let p = guess.at_column_mass(s).unwrap_or(nearest_end);
        mesh.push(sigma);
        y.extend_from_slice(&[
            p.density.ln(),
            p.temperature.ln(),
            0.6 * p.heat_flux,
            0.4 * p.heat_flux,
        ]);
    }
    (mesh, y)
}

/// The profile from the collocation solution: heights by Simpson's rule on dz/dσ = −s/n
/// (the cubic's midpoint value in each interval).
fn profile(
    eq: &Equations,
    sol: BvpSolution,
    area_density: f64,
) -> Result<TwoTemperatureProfile, ProfileError> {
    let m = sol.x.len();
    let local = |sigma: f64, y: &[f64]| {
        eq.local(sigma, y).ok_or(ProfileError::NonFinite {
            quantity: "two-temperature state",
            column_mass: Some(sigma.exp()),
        })
    };
    let states: Vec<Local> = (0..m)
        .map(|i| local(sol.x[i], sol.node(i)))
        .collect::<Result<_, _>>()?;
    // z from the floor up: the last node is the floor
    let mut z = vec![0.0; m];
    for i in (0..m - 1).rev() {
        let (xa, xb) = (sol.x[i], sol.x[i + 1]);
        let h = xb - xa;
        let mid = local(0.5 * (xa + xb), &sol.eval(0.5 * (xa + xb)))?;
        let dz = |sigma: f64, l: &Local| sigma.exp() / l.n;
        let dzdsigma = [
            dz(xa, &states[i]),
            dz(0.5 * (xa + xb), &mid),
            dz(xb, &states[i + 1]),
        ];
        z[i] = z[i + 1] + h / 6.0 * (dzdsigma[0] + 4.0 * dzdsigma[1] + dzdsigma[2]);
    }
    // d/dz* = (d/dσ)(−n*/s)
    let slopes = (0..m)
        .rev()
        .map(|i| {
            let l = &states[i];
            let w = -l.n / sol.x[i].exp();
            Smooth([
                w,
                w * l.d[0],
                w * l.dln_tz,
                w * l.d[1],
                w * l.d[2],
                w * l.d[3],
            ])
        })
        .collect::<Vec<Smooth>>();
    let points = (0..m)
        .rev()
        .map(|i| {
            let (l, y) = (&states[i], sol.node(i));
            TwoTemperaturePoint {
                height: z[i],
                column_mass: sol.x[i].exp(),
                density: l.n,
                vertical_temperature: l.t_z,
                horizontal_temperature: l.t_x,
                temperature: (l.t_z + 2.0 * l.t_x) / 3.0,
                vertical_flux: y[2],
                horizontal_flux: y[3],
            }
        })
        .collect();
    let points: Vec<TwoTemperaturePoint> = points;
    let top = sol.node(0);
    let dissipated = dissipation(eq, &points, &slopes).ok_or(ProfileError::NonFinite {
        quantity: "two-temperature dissipation",
        column_mass: None,
    })?;
    let energy_residual = ((dissipated + top[2] + top[3] - eq.heat_input) / eq.heat_input).abs();
    let summary = summarize(&points, &slopes, area_density, energy_residual);
    let warnings = eq.closure.validity().violations(
        eq.closure.name(),
        eq.restitution,
        summary.max_solid_fraction,
    );
    Ok(TwoTemperatureProfile {
        points,
        slopes,
        area_density,
        heat_input: eq.heat_input,
        summary,
        warnings,
        stats: sol.stats,
        solution: sol,
    })
}

/// ∫ (P_c + the sinks) dz over the resolved column, from the closure at the interpolated state
/// (two-point Gauss–Legendre in each interval of z, fourth order): independent of the
/// collocation equations, so that the energy residual measures the discretization. None where
/// a loss is not finite.
fn dissipation(eq: &Equations, points: &[TwoTemperaturePoint], slopes: &[Smooth]) -> Option<f64> {
    let gauss = 0.5 / 3f64.sqrt();
    let mut total = 0.0;
    for w in points.windows(2) {
        let (za, zb) = (w[0].height, w[1].height);
        let h = zb - za;
        for g in [-gauss, gauss] {
            let p = interpolate(points, slopes, 0.5 * (za + zb) + g * h)?;
            let (n, t) = (p.density, p.temperature);
            let pc = eq.closure.evaluate(State::new(n, t)).pc;
            let (sz, sx) = eq.sink_losses(n, p.vertical_temperature, p.horizontal_temperature, t);
            total += 0.5 * h * (pc + sz + sx);
        }
    }
    total.is_finite().then_some(total)
}

/// The summary of a two-temperature profile from its mesh (floor first) and slopes: the
/// density peak and the interior minimum of the mean T at the mesh points (the collocation
/// refines the mesh to its tolerance there); the mass ∫ n dz and ⟨z⟩ = (1/n_A) ∫ s dz over
/// the resolved column (s = P_zz; the part above its top, s_top = 1e-9 n_A by default, left
/// out) by the trapezoid rule with its end correction (h²/12)(f'_a − f'_b), fourth order with
/// the equations' slopes, f' = n d ln n/dz for n and −n for s; the energy residual
/// |∫ (P_c + sinks) dz + q_top − q0|/q0 from [`dissipation`].
fn summarize(
    points: &[TwoTemperaturePoint],
    slopes: &[Smooth],
    area_density: f64,
    energy_residual: f64,
) -> Summary {
    let m = points.len();
    let (mut mass, mut moment) = (0.0, 0.0);
    for i in 0..m - 1 {
        let (a, b) = (&points[i], &points[i + 1]);
        let h = b.height - a.height;
        let (dna, dnb) = (a.density * slopes[i].0[1], b.density * slopes[i + 1].0[1]);
        mass += 0.5 * h * (a.density + b.density) + h * h / 12.0 * (dna - dnb);
        moment +=
            0.5 * h * (a.column_mass + b.column_mass) + h * h / 12.0 * (b.density - a.density);
    }
    let peak = points
        .iter()
        .max_by(|a, b| a.density.total_cmp(&b.density))
        .unwrap_or(&points[0]);
    let (coldest, cold) = points
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.temperature.total_cmp(&b.1.temperature))
        .unwrap_or((0, &points[0]));
    let inversion = (coldest > 0 && coldest < m - 1).then_some(cold);
    let top = &points[m - 1];
    Summary {
        bottom_density: points[0].density,
        bottom_temperature: points[0].temperature,
        peak_density: peak.density,
        max_solid_fraction: PI / 6.0 * peak.density,
        peak_height: peak.height,
        temperature_min: inversion.map(|p| p.temperature),
        temperature_min_height: inversion.map(|p| p.height),
        center_of_mass: Some(moment / area_density),
        resolved_top_height: top.height,
        mass_above_top: top.column_mass,
        mass_residual: ((mass + top.column_mass - area_density) / area_density).abs(),
        energy_residual,
    }
}
