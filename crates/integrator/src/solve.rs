//! The profile solver's entry points: [`solve`] for a heat input, [`isothermal_atmosphere`] for
//! an elastic bed at a given temperature; both end in one profile builder that computes heights,
//! the summary and the identity residuals, and refuses a profile that fails them.

use crate::Sinks;
use crate::dilute::{self, DiluteTop, Shape, SinkTop};
use crate::equations::{AtmosphereOde, ProfileOde};
use crate::profile::{Mesh, Node};
use crate::shooting::{Cold, Integrate, NoRoot, RootHint, Run, Shooter};
use crate::{Profile, ProfileError, ProfileStats, Summary};
use granhydro_closures::{Closure, State};
use granhydro_ode::nalgebra::SVector;
use granhydro_ode::{Method, Options, Stats, brent};
use serde::{Deserialize, Serialize};

/// Options of the profile solver.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ProfileOptions {
    /// Relative accuracy of n*, T*, q* (integrator rtol = atol on ln n*, ln q*); the shooting
    /// stops when |ln(q(n_A)/q0)| ≤ tolerance/10. Default 1e-8.
    pub tolerance: f64,
    /// Integration method. Default Radau IIA(5).
    pub method: Method,
    /// s_top/n_A*: the column mass left above the top mesh point, as a fraction of the bed.
    /// Default 1e-9.
    pub top_mass_fraction: f64,
    /// A shot stops as "packed" when n* reaches (1 - packing_margin) × the densest fluid state
    /// (see `max_solid_fraction`). Default 1e-3.
    pub packing_margin: f64,
    /// The densest fluid state as a solid fraction, instead of the closure's own (random close
    /// packing φ = 0.64 for Carnahan–Starling, whose pole at φ = 1 is no fluid state; the pole
    /// for the other pair correlations, all at φ ≤ 0.644); at most the pole. Default: none (the
    /// closure's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_solid_fraction: Option<f64>,
    /// Largest σ-step (a factor e^{max_step} in column mass). Default 1.
    pub max_step: f64,
    /// Largest number of shooting integrations. Default 100.
    pub max_shots: usize,
    /// Largest number of steps per integration. Default 20 000.
    pub max_steps: usize,
}

impl Default for ProfileOptions {
    fn default() -> Self {
        ProfileOptions {
            tolerance: 1e-8,
            method: Method::Radau5,
            top_mass_fraction: 1e-9,
            packing_margin: 1e-3,
            max_solid_fraction: None,
            max_step: 1.0,
            max_shots: 100,
            max_steps: 20_000,
        }
    }
}

impl ProfileOptions {
    /// Options with the given tolerance and defaults otherwise.
    pub fn with_tolerance(tolerance: f64) -> Self {
        ProfileOptions {
            tolerance,
            ..ProfileOptions::default()
        }
    }

    /// Checks every option.
    pub fn validate(&self) -> Result<(), ProfileError> {
        let t = self.tolerance;
        if !(t.is_finite() && (1e-14..=1e-2).contains(&t)) {
            return Err(ProfileError::InvalidInput {
                name: "tolerance",
                value: t,
                expected: "between 1e-14 and 1e-2",
            });
        }
        let f = self.top_mass_fraction;
        if !(f.is_finite() && f > 0.0 && f <= 1e-3) {
            return Err(ProfileError::InvalidInput {
                name: "top mass fraction",
                value: f,
                expected: "in (0, 1e-3]",
            });
        }
        let m = self.packing_margin;
        if !(m.is_finite() && m > 0.0 && m < 0.5) {
            return Err(ProfileError::InvalidInput {
                name: "packing margin",
                value: m,
                expected: "in (0, 0.5)",
            });
        }
        if let Some(phi) = self.max_solid_fraction.filter(|p| !(*p > 0.0 && *p <= 1.0)) {
            return Err(ProfileError::InvalidInput {
                name: "max solid fraction",
                value: phi,
                expected: "in (0, 1]",
            });
        }
        let h = self.max_step;
        if !(h.is_finite() && h > 0.0) {
            return Err(ProfileError::InvalidInput {
                name: "max step",
                value: h,
                expected: "finite and > 0",
            });
        }
        if self.max_shots < 3 || self.max_steps < 10 {
            return Err(ProfileError::InvalidInput {
                name: "max shots / max steps",
                value: self.max_shots.min(self.max_steps) as f64,
                expected: "at least 3 shots and 10 steps",
            });
        }
        Ok(())
    }
}

pub(crate) fn check_positive(name: &'static str, v: f64) -> Result<(), ProfileError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ProfileError::InvalidInput {
            name,
            value: v,
            expected: "finite and > 0",
        })
    }
}

/// A wall's or floor's restitution `name` must lie in [0, 1].
pub(crate) fn check_restitution(name: &'static str, v: f64) -> Result<(), ProfileError> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(ProfileError::InvalidInput {
            name,
            value: v,
            expected: "between 0 and 1",
        })
    }
}

/// The densest fluid state n* of a profile: the closure's packing density (random close packing,
/// or the pole of its pair correlation where that lies below), or the maximum solid fraction the
/// options ask for (at most the pole); None for dilute theories, which have no packing.
fn packing_limit(closure: &dyn Closure, options: &ProfileOptions) -> Option<f64> {
    // an external closure may declare its pole by `max_density` alone
    let limit = closure.packing_density().min(closure.max_density());
    limit.is_finite().then(|| {
        options.max_solid_fraction.map_or(limit, |phi| {
            (6.0 * phi / std::f64::consts::PI).min(closure.max_density())
        })
    })
}

/// Density at which a shot counts as packed: (1 - margin) × the packing limit, or 1e100 for
/// dilute theories (whose density diverges only where T → 0).
fn packing_cap(closure: &dyn Closure, options: &ProfileOptions) -> f64 {
    match packing_limit(closure, options) {
        Some(limit) => limit * (1.0 - options.packing_margin),
        // Dilute theories have no pole. A density of 1e100 grains per d³ is a collapse (T → 0),
        // and stopping there keeps n², n³ of their transport coefficients inside the f64 range.
        None => 1e100,
    }
}

fn integrator_options(o: &ProfileOptions, span: f64) -> Options {
    Options {
        rtol: o.tolerance.into(),
        atol: o.tolerance.into(),
        initial_step: Some(1e-3 * span.abs().min(1.0)),
        max_step: Some(o.max_step),
        max_steps: o.max_steps,
        // every shot keeps its steps: the root's shot becomes the mesh
        save_steps: true,
        ..Options::default()
    }
}

/// Mesh nodes from saved steps (σ ascending), with first derivatives from the equations and
/// second derivatives by a central difference along the trajectory.
fn build_nodes(
    ts: &[f64],
    ys: &[SVector<f64, 2>],
    deriv: impl Fn(f64, f64, f64) -> Option<([f64; 3], f64)>,
    extra: &mut usize,
) -> Result<Vec<Node>, ProfileError> {
    let mut nodes: Vec<Node> = Vec::with_capacity(ts.len());
    for (&sigma, y) in ts.iter().zip(ys) {
        if nodes.last().is_some_and(|nd| sigma <= nd.sigma) {
            continue;
        }
        let (d, theta) = deriv(sigma, y[0], y[1]).ok_or(ProfileError::NonFinite {
            quantity: "right-hand side on the mesh",
            column_mass: Some(sigma.exp()),
        })?;
        *extra += 1;
        nodes.push(Node {
            sigma,
            y: [y[0], y[1], theta],
            d,
            dd: [0.0; 3],
        });
    }
    let count = nodes.len();
    for i in 0..count {
        let nd = nodes[i];
        let h_near = [i.checked_sub(1), (i + 1 < count).then_some(i + 1)]
            .into_iter()
            .flatten()
            .map(|k| (nodes[k].sigma - nd.sigma).abs())
            .fold(f64::INFINITY, f64::min);
        let delta = 1e-4 * h_near.min(1.0);
        let at = |sign: f64| {
            deriv(
                nd.sigma + sign * delta,
                nd.y[0] + sign * delta * nd.d[0],
                nd.y[1] + sign * delta * nd.d[1],
            )
            .map(|(d, _)| d)
        };
        *extra += 2;
        let dd = match (at(1.0), at(-1.0)) {
            (Some(p), Some(m)) => [0, 1, 2].map(|k| (p[k] - m[k]) / (2.0 * delta)),
            (Some(p), None) => [0, 1, 2].map(|k| (p[k] - nd.d[k]) / delta),
            (None, Some(m)) => [0, 1, 2].map(|k| (nd.d[k] - m[k]) / delta),
            (None, None) => [0.0; 3],
        };
        nodes[i].dd = dd;
    }
    if nodes.len() < 2 {
        return Err(ProfileError::NonFinite {
            quantity: "mesh (fewer than two points)",
            column_mass: ts.first().map(|t| t.exp()),
        });
    }
    Ok(nodes)
}

/// The steady profile for a closure, area density n_A* and heat input q0* (docs/physics/model.md §1).
///
/// ```
/// use granhydro_closures::closure_by_name;
/// use granhydro_integrator::{solve, ProfileOptions};
/// let gd = closure_by_name("garzo-dufty", Some(0.87), None).unwrap();
/// let p = solve(gd.as_ref(), 3.42, 3.4, &ProfileOptions::default()).unwrap();
/// assert!(p.summary.mass_residual < 1e-6 && p.summary.energy_residual < 1e-6);
/// assert!(p.summary.temperature_min.is_some()); // the temperature inversion
/// ```
pub fn solve(
    closure: &dyn Closure,
    area_density: f64,
    heat_input: f64,
    options: &ProfileOptions,
) -> Result<Profile, ProfileError> {
    solve_from(closure, area_density, heat_input, options, None)
}

/// [`solve`] from a warm start: the root of a nearby bed's solve ([`Profile::root_hint`]),
/// for a sequence of solves that change little (a fit's evaluations). The shooting then
/// starts with secant shots from the hint instead of the bracket search from the dilute
/// estimate; the profile is the same to the tolerance (the same convergence test), and the
/// bracket search takes over where the secant shots neither converge nor bracket.
pub fn solve_from(
    closure: &dyn Closure,
    area_density: f64,
    heat_input: f64,
    options: &ProfileOptions,
    hint: Option<RootHint>,
) -> Result<Profile, ProfileError> {
    solve_with_sinks(
        closure,
        &Sinks::none(),
        area_density,
        heat_input,
        options,
        hint,
    )
}

/// The inputs of a heat-driven solve: valid options, n_A* > 0, a dissipative closure (ε < 1)
/// and q0* > 0.
fn check_heat_driven(
    closure: &dyn Closure,
    area_density: f64,
    heat_input: f64,
    options: &ProfileOptions,
) -> Result<(), ProfileError> {
    options.validate()?;
    check_positive("area density n_A*", area_density)?;
    if !(heat_input.is_finite() && heat_input >= 0.0) {
        return Err(ProfileError::InvalidInput {
            name: "heat input q0*",
            value: heat_input,
            expected: "finite and > 0",
        });
    }
    let e = closure.restitution();
    granhydro_closures::Restitution::new(e)?;
    if e == 1.0 {
        return Err(ProfileError::NoDissipation {
            closure: closure.name(),
            heat_input,
        });
    }
    check_positive("heat input q0*", heat_input)
}

/// [`solve_from`] for a model with energy sinks besides the collisional cooling
/// (docs/physics/sinks.md): the same shooting on dq/dz = -P_c - Σ P_s, with the sinks' dilute
/// form in the top state, and the energy identity q0 = ∫ (P_c + Σ P_s) dz checked.
pub fn solve_with_sinks(
    closure: &dyn Closure,
    sinks: &Sinks,
    area_density: f64,
    heat_input: f64,
    options: &ProfileOptions,
    hint: Option<RootHint>,
) -> Result<Profile, ProfileError> {
    check_heat_driven(closure, area_density, heat_input, options)?;
    let e = closure.restitution();
    let limit = closure.dilute_limit();
    let (nu, b) = dilute::exponents(&limit, closure.name(), Some(e))?;
    let shape = Shape { limit, nu, b };
    let c = sinks.dilute_coefficient();
    let sink = if c == 0.0 {
        None
    } else {
        Some(SinkTop::new(c, &shape, closure.name())?)
    };
    let sigma_a = area_density.ln();
    let sigma_top = (options.top_mass_fraction * area_density).ln();
    let cap = packing_cap(closure, options);
    let mut shooter = Shooter {
        ode: ProfileOde {
            closure,
            sinks,
            n_max: closure.max_density(),
            domain: closure.domain(),
            fault: std::cell::Cell::new(None),
        },
        top: DiluteTop {
            closure,
            shape,
            sigma_top,
            dense: closure.max_density().is_finite(),
            sink,
        },
        integrate: Integrate {
            method: options.method,
            options: integrator_options(options, sigma_a - sigma_top),
            cap_ln_n: cap.ln(),
            hot_ln_q: heat_input.ln(),
            area_density,
            stats: Stats::default(),
            solves: 0,
        },
        sigma_floor: sigma_a,
        ln_q0: heat_input.ln(),
        shots: 0,
        max_shots: options.max_shots,
    };
    let x0 = shape.amplitude_for_heat_input(area_density, heat_input);
    let found = match hint {
        Some(h) => shooter.find_root_warm(h, options.tolerance),
        None => shooter.find_root(x0, options.tolerance),
    };
    let root = found.map_err(|no_root| match no_root {
        NoRoot::Cold(cold) => cold_error(closure, options, cold, area_density, heat_input),
        NoRoot::Error(e) => e,
    })?;
    let ode = &shooter.ode;
    let deriv = |sigma: f64, l: f64, lam: f64| ode.local(sigma, l, lam).map(|p| (p.d, p.t.ln()));
    let mut extra = 0;
    let nodes = build_nodes(&root.solution.t, &root.solution.y, deriv, &mut extra)?;
    let bed = Built {
        closure,
        area_density,
        heat_input,
        nu,
        tolerance: options.tolerance,
    };
    let d = |sigma: f64, y: [f64; 3]| ode.local(sigma, y[0], y[1]).map(|p| p.d);
    let loss = |p: &crate::Point| {
        let state = State::new(p.density, p.temperature);
        closure.evaluate(state).pc + sinks.loss(closure, state)
    };
    let mesh = Mesh {
        nodes,
        z: Vec::new(),
        isothermal: false,
    };
    let mut profile = bed.profile(mesh, &d, Some(&loss), &mut extra)?;
    profile.root = Some(RootHint {
        ln_amplitude: root.ln_amplitude,
        slope: root.slope,
        ln_heat_input: heat_input.ln(),
    });
    profile.stats = ProfileStats {
        ivp_solves: shooter.integrate.solves,
        shooting_iterations: shooter.shots,
        extra_rhs_evals: extra,
        integrator: shooter.integrate.stats,
    };
    Ok(profile)
}

/// The error for a bed whose every shot was too cold.
fn cold_error(
    closure: &dyn Closure,
    options: &ProfileOptions,
    cold: Cold,
    area_density: f64,
    heat_input: f64,
) -> ProfileError {
    match cold {
        Cold::Packed { s, n } => {
            packing_error(closure, options, (s, n), area_density, "heat input")
        }
        Cold::Unphysical(fault) => ProfileError::Closure(fault.error(closure.name())),
        Cold::Frozen { s } => ProfileError::FluxUnderflow {
            column_mass: s,
            area_density,
            heat_input,
        },
    }
}

fn packing_error(
    closure: &dyn Closure,
    options: &ProfileOptions,
    (s, n): (f64, f64),
    area_density: f64,
    drive: &'static str,
) -> ProfileError {
    match (closure.pair_correlation(), packing_limit(closure, options)) {
        (Some(model), Some(limit)) => ProfileError::ReachesPacking {
            model: model.name(),
            limit,
            limit_phi: std::f64::consts::PI / 6.0 * limit,
            pole_phi: model.pole(),
            // No density below the limit solves the equation of state at the top (the fixed
            // point diverged): the top is at the limit already.
            density: if n.is_finite() && n > 0.0 { n } else { limit },
            column_mass: s,
            area_density,
            drive,
        },
        _ => ProfileError::Collapse {
            closure: closure.name(),
            density: n,
            column_mass: s,
            area_density,
        },
    }
}

/// What a profile is built from besides its mesh.
struct Built<'c> {
    closure: &'c dyn Closure,
    area_density: f64,
    /// q0* (0 for the isothermal atmosphere).
    heat_input: f64,
    /// The dilute exponent ν of the top (0 for the isothermal atmosphere).
    nu: f64,
    tolerance: f64,
}

/// The σ-derivatives [dℓ/dσ, dλ/dσ, d ln T/dσ] of the equations at a mesh state.
type Derivatives<'a> = dyn Fn(f64, [f64; 3]) -> Option<[f64; 3]> + 'a;

impl Built<'_> {
    /// The profile on a mesh whose nodes are set: heights, summary and the identity checks.
    /// `loss` gives P_c at a point (None for the isothermal atmosphere, which has q ≡ 0).
    fn profile(
        &self,
        mut mesh: Mesh,
        deriv: &Derivatives<'_>,
        loss: Option<&dyn Fn(&crate::Point) -> f64>,
        extra: &mut usize,
    ) -> Result<Profile, ProfileError> {
        mesh.compute_heights();
        let count = std::cell::Cell::new(0usize);
        let component = |k: usize| {
            let count = &count;
            move |s: f64, y: [f64; 3]| {
                count.set(count.get() + 1);
                deriv(s, y).map(|d| d[k])
            }
        };
        let (peak_density, peak_height, tmin) =
            mesh.extrema(component(0), component(2), self.tolerance);
        let [mass_mesh, dissipated] = mesh.integrate_height(|pt| {
            let pc = loss.map_or(0.0, |loss| {
                count.set(count.get() + 1);
                loss(pt)
            });
            [pt.density, pc]
        });
        *extra += count.get();
        let top = mesh.nodes[0];
        let bottom = mesh.nodes[mesh.nodes.len() - 1];
        let s_top = top.sigma.exp();
        let mass_residual = ((mass_mesh + s_top - self.area_density) / self.area_density).abs();
        let energy_residual = match loss {
            None => 0.0,
            Some(_) => {
                let q_top = top.y[1].exp();
                ((dissipated + q_top - self.heat_input) / self.heat_input).abs()
            }
        };
        let summary = Summary {
            bottom_density: bottom.y[0].exp(),
            bottom_temperature: bottom.y[2].exp(),
            peak_density,
            max_solid_fraction: std::f64::consts::PI / 6.0 * peak_density,
            peak_height,
            temperature_min: tmin.map(|t| t.0),
            temperature_min_height: tmin.map(|t| t.1),
            center_of_mass: self.center_of_mass(&mesh),
            resolved_top_height: mesh.z[0],
            mass_above_top: s_top,
            mass_residual,
            energy_residual,
        };
        self.check(&mesh, &summary)?;
        let (name, restitution) = (self.closure.name(), self.closure.restitution());
        let warnings =
            self.closure
                .validity()
                .violations(name, restitution, summary.max_solid_fraction);
        Ok(Profile {
            closure: name.to_owned(),
            restitution,
            area_density: self.area_density,
            heat_input: self.heat_input,
            summary,
            warnings,
            stats: ProfileStats::default(),
            root: None,
            mesh,
        })
    }

    /// ⟨z⟩ n_A = ∫_0^{n_A} z ds = ∫ s/n ds over the mesh + the asymptotic top T s_top/(1 + 4ν);
    /// None where that diverges (ν ≤ -1/4).
    fn center_of_mass(&self, mesh: &Mesh) -> Option<f64> {
        let nu = self.nu;
        (1.0 + 4.0 * nu > 0.0).then(|| {
            let body: f64 = (0..mesh.nodes.len() - 1)
                .map(|j| {
                    let (a, b) = (mesh.nodes[j].sigma, mesh.nodes[j + 1].sigma);
                    mesh.integrate_sigma(j, a, b, |s, y| (2.0 * s - y[0]).exp())
                })
                .sum();
            let top = mesh.nodes[0];
            let tail = top.y[2].exp() * top.sigma.exp() / (1.0 + 4.0 * nu);
            (body + tail) / self.area_density
        })
    }

    /// Every summary number finite, every height finite, and both identities within
    /// max(100 tolerance, 1e-6).
    fn check(&self, mesh: &Mesh, s: &Summary) -> Result<(), ProfileError> {
        // (quantity, value, column mass where it lives if it is one place)
        let floor = Some(self.area_density);
        let finite = [
            ("bottom density", s.bottom_density, floor),
            ("bottom temperature", s.bottom_temperature, floor),
            ("peak density", s.peak_density, None),
            ("peak height", s.peak_height, None),
            ("top height", s.resolved_top_height, Some(s.mass_above_top)),
            ("mass residual", s.mass_residual, None),
            ("energy residual", s.energy_residual, None),
        ];
        for (quantity, v, column_mass) in finite {
            if !v.is_finite() {
                return Err(ProfileError::NonFinite {
                    quantity,
                    column_mass,
                });
            }
        }
        if let Some(j) = mesh.z.iter().position(|z| !z.is_finite()) {
            return Err(ProfileError::NonFinite {
                quantity: "height",
                column_mass: Some(mesh.nodes[j].sigma.exp()),
            });
        }
        let limit = (100.0 * self.tolerance).max(1e-6);
        if s.mass_residual > limit || s.energy_residual > limit {
            return Err(ProfileError::Unresolved {
                mass_residual: s.mass_residual,
                energy_residual: s.energy_residual,
                limit,
                peak_density: s.peak_density,
                top_height: s.resolved_top_height,
            });
        }
        Ok(())
    }
}

/// The isothermal atmosphere of an elastic bed (ε = 1, q0 = 0) at a prescribed temperature T*
/// (docs/physics/model.md §4.3): n(0) solves n0 f(n0) = n_A/T, and d ln n/d ln s = 1/(1 + n f'/f), i.e.
/// z = T ∫_n^{n0} (f + n f')/n dn. With Carnahan–Starling Enskog f this is
/// z = T [G(φ0) - G(φ)], G(φ) = ln φ + 2/(1-φ)³ + 1/(1-φ)².
pub fn isothermal_atmosphere(
    closure: &dyn Closure,
    area_density: f64,
    temperature: f64,
    options: &ProfileOptions,
) -> Result<Profile, ProfileError> {
    options.validate()?;
    check_positive("area density n_A*", area_density)?;
    check_positive("temperature T*", temperature)?;
    let e = closure.restitution();
    if e != 1.0 {
        return Err(ProfileError::InvalidInput {
            name: "restitution ε",
            value: e,
            expected: "1 for the isothermal atmosphere (with ε < 1 grains dissipate and the \
                       bed needs a heat input: use the profile solver)",
        });
    }
    let ode = AtmosphereOde {
        closure,
        n_max: closure.max_density(),
    };
    let l0 = atmosphere_bottom_density(closure, area_density, temperature, options)?;
    // the atmosphere's densest state is its bottom, at its one temperature: the closure's
    // domain is checked there (the ODE evaluates the equation of state alone)
    if let Some(e) = closure
        .domain()
        .check(closure.name(), State::new(l0.exp(), temperature))
    {
        return Err(ProfileError::Closure(e));
    }
    let sigma_a = area_density.ln();
    let sigma_top = (options.top_mass_fraction * area_density).ln();
    let mut integrate = Integrate {
        method: options.method,
        options: integrator_options(options, sigma_a - sigma_top),
        cap_ln_n: f64::INFINITY,
        hot_ln_q: f64::INFINITY,
        area_density,
        stats: Stats::default(),
        solves: 0,
    };
    let y0 = SVector::<f64, 2>::new(l0, 0.0);
    let sol = match integrate.run(&ode, sigma_a, y0, sigma_top)? {
        Run::Reached(sol) => sol,
        Run::Cold(Cold::Packed { s, n }) => {
            return Err(packing_error(
                closure,
                options,
                (s, n),
                area_density,
                "temperature",
            ));
        }
        // The isothermal ODE holds its flux component at 0, so it can neither freeze nor
        // overheat; should it ever, the floor is where its integration started.
        Run::Cold(Cold::Frozen { .. } | Cold::Unphysical(_)) | Run::Hot { .. } => {
            return Err(ProfileError::NonFinite {
                quantity: "isothermal state",
                column_mass: Some(area_density),
            });
        }
    };
    let (mut ts, mut ys) = (sol.t, sol.y);
    ts.reverse();
    ys.reverse();
    let ln_t = temperature.ln();
    let deriv = |_s: f64, l: f64, _lam: f64| ode.slope(l).map(|d| ([d, 0.0, 0.0], ln_t));
    let mut extra = 0;
    let nodes = build_nodes(&ts, &ys, deriv, &mut extra)?;
    let mesh = Mesh {
        nodes,
        z: Vec::new(),
        isothermal: true,
    };
    let bed = Built {
        closure,
        area_density,
        heat_input: 0.0,
        nu: 0.0,
        tolerance: options.tolerance,
    };
    let d = |_s: f64, y: [f64; 3]| ode.slope(y[0]).map(|d| [d, 0.0, 0.0]);
    let mut profile = bed.profile(mesh, &d, None, &mut extra)?;
    profile.stats = ProfileStats {
        ivp_solves: integrate.solves,
        shooting_iterations: 0,
        extra_rhs_evals: extra,
        integrator: integrate.stats,
    };
    Ok(profile)
}

/// ln n(0) of the isothermal atmosphere: n0 f(n0) = n_A/T, by Brent on ln n (n f(n) increases
/// from 0 to ∞ below the pole).
fn atmosphere_bottom_density(
    closure: &dyn Closure,
    area_density: f64,
    temperature: f64,
    options: &ProfileOptions,
) -> Result<f64, ProfileError> {
    let cap = packing_cap(closure, options);
    let target = area_density / temperature;
    let g = |l: f64| {
        let n = l.exp();
        (n * closure.equation_of_state(n).0 / target).ln()
    };
    let (a, b) = ((1e-3 * target.min(cap)).ln(), cap.ln());
    let (ga, gb) = (g(a), g(b));
    if gb < 0.0 {
        return Err(packing_error(
            closure,
            options,
            (area_density, cap),
            area_density,
            "temperature",
        ));
    }
    Ok(brent(g, a, b, ga, gb, 1e-15, 300)
        .ok_or(ProfileError::NonFinite {
            quantity: "bottom density",
            column_mass: Some(area_density),
        })?
        .x)
}
