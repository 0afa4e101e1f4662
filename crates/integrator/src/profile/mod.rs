//! The steady profile of a vibrofluidized granular bed (model.md §1), for any closure.
//!
//! # Method
//!
//! The profile with q(∞) = 0 is a separatrix of the equations integrated upwards (model.md §5):
//! from the floor, a slightly wrong n(0) runs out of heat or into close packing, and in double
//! precision plain shooting follows the true profile only part of the way up. This solver turns
//! the problem around.
//!
//! * **Column-mass coordinate.** The independent variable is σ = ln s, with s = p* the number of
//!   grains per d² above the point (dp/dz = -n, paper eq. dpdz). The semi-infinite height maps to
//!   s ∈ (0, n_A*]; near the free surface the equations tend to their dilute form, whose
//!   solutions are power laws in s (model.md §4.4), i.e. straight lines in σ. Unknowns ln n* and
//!   ln q* (see the `ode` module for the equations); z* follows by quadrature from the floor.
//! * **Shooting from the free surface down.** Near s = 0 the bed is dilute and the exact dilute
//!   solution √T = C s^ν I_ν(b s) gives the state at a small column mass s_top up to one
//!   amplitude C (the other solution of the linear dilute problem carries a finite heat flux
//!   through the top and is excluded). Integrated downwards (s increasing), the wanted solution is
//!   the *dominant* one (I_ν grows where K_ν decays), so errors made at the top are damped
//!   rather than amplified: single shooting is well conditioned all the way and no multiple
//!   shooting or collocation is needed. The one unknown, ln C, is fixed by q(n_A*) = q0* with
//!   Brent's method on the smooth miss ln(q(n_A*)/q0*); the dilute solution supplies the first
//!   guess (exact for dilute closures) and the bracket is grown by secant steps. A shot that runs
//!   into the packing pole means C is too small (the bed too cold), and so does one whose heat
//!   flux falls below the f64 range (a cold top moved far up to be dilute). A shot that fails
//!   where q already exceeds q0 is too hot: q only grows downwards (dq/dz = -P_c ≤ 0), so its
//!   miss at the floor is positive. These classifications only steer the bracket; a profile is
//!   returned only from a shot that reaches the floor and passes the identity checks.
//! * **Integrator.** Radau IIA(5) (default) or Dormand–Prince 5(4), rtol = atol = `tolerance` on
//!   (ln n*, ln q*), so the error control is relative in n* and q* everywhere from the floor to
//!   the top. The mesh stores values and first and second σ-derivatives; dense output is quintic
//!   Hermite (order 6 interpolation error per step), heights and integrals are composite
//!   5-point Gauss–Legendre.
//!
//! Exactness checks (tests/profile.rs): the dilute exact solution, the elastic isothermal
//! atmosphere, and the identities ∫n dz = n_A, ∫P_c dz = q0 (model.md §4.1) for every closure.
//!
//! All quantities are dimensionless (m = d = g = 1, model.md §2).

mod dilute;
mod error;
mod ode;
#[allow(clippy::module_inception)]
mod profile;
mod scene;

pub use dilute::{DiluteSolution, bessel_series};
pub use error::ProfileError;
pub use profile::{Point, Profile, ProfileStats, Summary};
pub use scene::{Scene, SolverSection};

use crate::run::Method;
use crate::{Dopri5, Event, IntegrationError, Options, Radau5, Stats, roots};
use granhydro_closures::{Closure, State};
use nalgebra::{Const, SVector};
use ode::{AtmosphereOde, ProfileOde};
use profile::Node;

/// Options of the profile solver.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileOptions {
    /// Relative accuracy of n*, T*, q* (integrator rtol = atol on ln n*, ln q*); the shooting
    /// stops when |ln(q(n_A)/q0)| ≤ tolerance/10. Default 1e-8.
    pub tolerance: f64,
    /// Integration method. Default Radau IIA(5).
    pub method: Method,
    /// s_top/n_A*: the column mass left above the top mesh point, as a fraction of the bed.
    /// Default 1e-9.
    pub top_mass_fraction: f64,
    /// A shot stops as "packed" when φ reaches (1 - packing_margin) × the pole of the pair
    /// correlation. Default 1e-3.
    pub packing_margin: f64,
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

/// Density at which a shot counts as packed: (1 - margin) × the pole, or 1e6 for dilute
/// theories (whose density diverges only where T → 0).
fn packing_cap(closure: &dyn Closure, margin: f64) -> f64 {
    let pole = closure.max_density();
    if pole.is_finite() {
        pole * (1.0 - margin)
    } else {
        // Dilute theories have no pole. A density of 1e100 grains per d³ is a collapse (T → 0),
        // and stopping there keeps n², n³ of their transport coefficients inside the f64 range.
        1e100
    }
}

/// The (t, y) an integration error happened at.
fn error_state(e: &IntegrationError) -> Option<(f64, &[f64])> {
    match e {
        IntegrationError::StepSizeUnderflow { t, y, .. }
        | IntegrationError::NewtonFailure { t, y, .. }
        | IntegrationError::TooManySteps { t, y, .. }
        | IntegrationError::NonFiniteState { t, y }
        | IntegrationError::SingularMatrix { t, y }
        | IntegrationError::StiffnessDetected { t, y } => Some((*t, y)),
        IntegrationError::InvalidInput(_) => None,
    }
}

/// Outcome of one shot from the top.
enum Shot {
    /// Reached the floor; miss = ln(q(n_A)/q0); the saved steps when asked for.
    Reached {
        miss: f64,
        steps: Option<(Vec<f64>, Vec<SVector<f64, 2>>)>,
    },
    /// Stopped on the cold side (the top too cold for this bed).
    Cold(Cold),
    /// The integration failed where the flux already exceeded q0: since q only grows downwards
    /// (dq/dz = -P_c ≤ 0), the miss at the floor is at least `miss` > 0, a shot on the hot side.
    Hot { miss: f64 },
}

/// How a shot that was too cold ended.
#[derive(Clone, Copy)]
enum Cold {
    /// At the packing cap: column mass s, density n.
    Packed { s: f64, n: f64 },
    /// The heat flux fell below the f64 range at column mass s (a top far too cold, moved far
    /// up to be dilute).
    Frozen { s: f64 },
}

/// Why an integration stopped before its end.
enum Stop {
    /// On the cold side.
    Cold(Cold),
    /// The integrator failed with ln q* above `Integrate::hot_ln_q`, by `excess`.
    Hot { excess: f64 },
}

/// ln of the smallest positive normal f64: below it q* = e^{ln q*} no longer carries 16 digits
/// and soon underflows to 0, so the right-hand side ∝ 1/q* of the flux equation is lost.
const LN_MIN_NORMAL: f64 = -708.396_418_532_264_1;

/// A configured integration of one ODE in σ with an optional terminal upper bound on ln n.
struct Integrate<'a> {
    method: Method,
    options: Options,
    cap_ln_n: f64,
    /// ln q0 when shooting (a failure above it is a hot shot); +∞ for the isothermal ODE.
    hot_ln_q: f64,
    area_density: f64,
    stats: &'a mut Stats,
    solves: &'a mut usize,
}

impl Integrate<'_> {
    fn run<S: crate::OdeSystem<Const<2>>>(
        &mut self,
        system: &S,
        t0: f64,
        y0: SVector<f64, 2>,
        t1: f64,
        keep: bool,
    ) -> Result<Result<crate::Solution<Const<2>>, Stop>, ProfileError> {
        let mut options = self.options.clone();
        options.save_steps = keep;
        *self.solves += 1;
        let cap = self.cap_ln_n;
        let result = match self.method {
            Method::Radau5 => {
                let event = Event::new(move |_t, y: &SVector<f64, 2>| y[0] - cap)
                    .direction(crate::Direction::Rising)
                    .terminal();
                Radau5::new(options).solve_with_events(system, t0, y0, t1, &[event])
            }
            Method::Dopri5 => Dopri5::new(options).solve(system, t0, y0, t1),
        };
        match result {
            Ok(sol) => {
                *self.stats += sol.stats;
                if sol.stopped_by_event {
                    Ok(Err(Stop::Cold(Cold::Packed {
                        s: sol.t_end.exp(),
                        n: sol.y_end[0].exp(),
                    })))
                } else {
                    Ok(Ok(sol))
                }
            }
            Err(e) => match error_state(&e) {
                // Failing right at the cap (explicit method, no events) is packing too.
                Some((t, y)) if y[0] > cap - 0.1 => Ok(Err(Stop::Cold(Cold::Packed {
                    s: t.exp(),
                    n: y[0].exp(),
                }))),
                Some((t, y)) if y[1] < LN_MIN_NORMAL => {
                    Ok(Err(Stop::Cold(Cold::Frozen { s: t.exp() })))
                }
                Some((_, y)) if y[1] > self.hot_ln_q => Ok(Err(Stop::Hot {
                    excess: y[1] - self.hot_ln_q,
                })),
                Some((t, _)) => Err(ProfileError::Integration {
                    column_mass: Some(t.exp()),
                    area_density: self.area_density,
                    source: e,
                }),
                None => Err(ProfileError::Integration {
                    column_mass: None,
                    area_density: self.area_density,
                    source: e,
                }),
            },
        }
    }
}

fn integrator_options(o: &ProfileOptions, span: f64) -> Options {
    Options {
        rtol: o.tolerance.into(),
        atol: o.tolerance.into(),
        initial_step: Some(1e-3 * span.abs().min(1.0)),
        max_step: Some(o.max_step),
        max_steps: o.max_steps,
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

/// The steady profile for a closure, area density n_A* and heat input q0* (model.md §1).
///
/// ```
/// use granhydro_closures::closure_by_name;
/// use granhydro_integrator::profile::{solve, ProfileOptions};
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
    check_positive("heat input q0*", heat_input)?;
    let limit = closure.dilute_limit();
    let (nu, b) = dilute::exponents(&limit, closure.name(), e)?;

    let tol = options.tolerance;
    let sigma_a = area_density.ln();
    let s_top = options.top_mass_fraction * area_density;
    let sigma_top = s_top.ln();
    let ln_q0 = heat_input.ln();
    let ode = ProfileOde {
        closure,
        n_max: closure.max_density(),
    };
    let cap = packing_cap(closure, options.packing_margin);
    let mut stats = Stats::default();
    let mut solves = 0;
    let mut shots = 0;
    let mut integrate = Integrate {
        method: options.method,
        options: integrator_options(options, sigma_a - sigma_top),
        cap_ln_n: cap.ln(),
        hot_ln_q: heat_input.ln(),
        area_density,
        stats: &mut stats,
        solves: &mut solves,
    };

    // The state at the top for amplitude ln a: √T = a s^{2ν} S_{ν+1}(b s) and q from the same
    // exact dilute solution, n from the closure's own equation of state. For a dense closure
    // the top must be dilute for this to hold: where the nominal top is denser than 1e-6, the
    // top is moved up (n ∝ s^{1-4ν} there) until it is, so a cold bed still starts in its
    // dilute limit; the mass above the mesh is then smaller than the nominal fraction.
    let dense_closure = closure.max_density().is_finite();
    let n_dilute = 1e-6;
    let top_state = |x: f64| -> Result<(f64, SVector<f64, 2>), f64> {
        let mut sigma = sigma_top;
        let mut n = f64::NAN;
        for _ in 0..6 {
            let s = sigma.exp();
            let ln_t = 2.0 * (x + 2.0 * nu * sigma + dilute::bessel_series(nu + 1.0, b * s).ln());
            let target = (sigma - ln_t).exp(); // n f(n)
            n = target;
            if !(n.is_finite() && n > 0.0) {
                return Err(n);
            }
            if n <= 10.0 * n_dilute || !dense_closure {
                // n f(n) = target: the fixed point converges fast where f ≈ 1 + O(n).
                for _ in 0..8 {
                    n = target / closure.equation_of_state(n).0;
                }
                if !(n.is_finite() && n > 0.0) {
                    return Err(n);
                }
            }
            if !dense_closure || n <= n_dilute {
                let ln_q = x
                    + limit.z.ln()
                    + (2.0 * nu + 2.0) * sigma
                    + dilute::bessel_series(nu + 2.0, b * s).ln()
                    - (2.0 * (nu + 1.0)).ln();
                return Ok((sigma, SVector::<f64, 2>::new(n.ln(), ln_q)));
            }
            sigma += (n_dilute / n).ln() / (1.0 - 4.0 * nu) - 1.0;
            if sigma < -600.0 {
                break;
            }
        }
        Err(n)
    };
    let mut shoot = |x: f64, keep: bool, shots: &mut usize| -> Result<Shot, ProfileError> {
        *shots += 1;
        let (sigma0, y0) = match top_state(x) {
            Ok(top) => top,
            Err(_) if !dense_closure => {
                // The exact dilute solution itself left the f64 range (T(top)/T(0) ~ e^{-2 b n_A}).
                return Err(ProfileError::NonFinite {
                    quantity: "dilute top state (the free surface is colder than the floor by more \
                               than the range of f64: e^{-2 b n_A} underflows)",
                    column_mass: Some(s_top),
                });
            }
            Err(n) => return Ok(Shot::Cold(Cold::Packed { s: s_top, n })),
        };
        if y0[0] >= cap.ln() {
            // A top already at the cap (a dilute theory's cold top denser than 1e100): the
            // cap event, which fires on crossing it, would never see it.
            return Ok(Shot::Cold(Cold::Packed {
                s: sigma0.exp(),
                n: y0[0].exp(),
            }));
        }
        Ok(match integrate.run(&ode, sigma0, y0, sigma_a, keep)? {
            Ok(sol) => Shot::Reached {
                miss: sol.y_end[1] - ln_q0,
                steps: keep.then_some((sol.t, sol.y)),
            },
            Err(Stop::Cold(cold)) => Shot::Cold(cold),
            Err(Stop::Hot { excess }) => Shot::Hot { miss: excess },
        })
    };

    // Bracket the root of the miss in x = ln a.
    let gtol = 0.1 * tol;
    let mut x = dilute::amplitude_for_heat_input(&limit, nu, b, area_density, heat_input);
    let mut lo: Option<(f64, Option<f64>)> = None; // miss < 0 or packed (None)
    let mut hi: Option<(f64, f64)> = None; // miss > 0
    let mut last_good: Option<(f64, f64)> = None;
    let mut slope = 1.0;
    let mut up_step = 1.0;
    let mut last_cold: Option<Cold> = None;
    let cold_error = |cold: Cold| match cold {
        Cold::Packed { s, n } => packing_error(closure, (s, n), area_density),
        Cold::Frozen { s } => ProfileError::FluxUnderflow {
            column_mass: s,
            area_density,
            heat_input,
        },
    };
    let mut root: Option<f64> = None;
    while shots < options.max_shots {
        match shoot(x, false, &mut shots)? {
            Shot::Reached { miss, .. } => {
                if let Some((xp, gp)) = last_good
                    && (x - xp).abs() > 1e-12
                {
                    let sl = (miss - gp) / (x - xp);
                    if sl.is_finite() && sl > 0.0 {
                        slope = sl;
                    }
                }
                last_good = Some((x, miss));
                if miss.abs() <= gtol {
                    root = Some(x);
                    break;
                }
                if miss < 0.0 {
                    if lo.is_none_or(|(xl, _)| x > xl) {
                        lo = Some((x, Some(miss)));
                    }
                } else if hi.is_none_or(|(xh, _)| x < xh) {
                    hi = Some((x, miss));
                }
            }
            Shot::Cold(cold) => {
                last_cold = Some(cold);
                if lo.is_none_or(|(xl, _)| x > xl) {
                    lo = Some((x, None));
                }
            }
            // A bound, not the miss: it sets the hot side but not the slope.
            Shot::Hot { miss } => {
                if hi.is_none_or(|(xh, _)| x < xh) {
                    hi = Some((x, miss));
                }
            }
        }
        x = match (lo, hi) {
            (Some((_, Some(_))), Some(_)) => break,
            (Some((xl, None)), Some((xh, _))) => {
                if xh - xl < 1e-13 * (1.0 + xh.abs())
                    && let Some(cold) = last_cold
                {
                    return Err(cold_error(cold));
                }
                0.5 * (xl + xh)
            }
            (Some((xl, Some(gl))), None) => xl - 1.2 * gl / slope + 1e-3,
            (None, Some((xh, gh))) => xh - 1.2 * gh / slope - 1e-3,
            (Some((xl, None)), None) => {
                up_step *= 2.0;
                xl + up_step
            }
            (None, None) => unreachable!("every shot sets a side"),
        };
    }
    let root = match root {
        Some(r) => r,
        None => {
            let (Some((xl, Some(gl))), Some((xh, gh))) = (lo, hi) else {
                // Every shot, however hot its top, packed or froze before the floor: no fluid
                // state.
                if last_good.is_none()
                    && let Some(cold) = last_cold
                {
                    return Err(cold_error(cold));
                }
                return Err(ProfileError::NoConvergence {
                    iterations: shots,
                    miss: last_good.map_or(f64::INFINITY, |g| g.1),
                    reason: "no bracket of the heat-input miss found",
                });
            };
            let mut failure = None;
            let r = roots::brent_with_ftol(
                |x| match shoot(x, false, &mut shots) {
                    Ok(Shot::Reached { miss, .. }) => miss,
                    // Packed or frozen means too cold: a negative miss of fixed size keeps the
                    // sign.
                    Ok(Shot::Cold(_)) => -1e3,
                    Ok(Shot::Hot { miss }) => miss,
                    Err(e) => {
                        failure = Some(e);
                        f64::NAN
                    }
                },
                xl,
                xh,
                gl,
                gh,
                0.01 * tol,
                gtol,
                options.max_shots,
            );
            if let Some(e) = failure {
                return Err(e);
            }
            r.ok_or(ProfileError::NoConvergence {
                iterations: shots,
                miss: gl,
                reason: "Brent's method failed",
            })?
            .x
        }
    };
    let (ts, ys) = match shoot(root, true, &mut shots)? {
        Shot::Reached {
            steps: Some(st), ..
        } => st,
        Shot::Reached { miss, .. } => {
            return Err(ProfileError::NoConvergence {
                iterations: shots,
                miss,
                reason: "final pass lost its mesh",
            });
        }
        Shot::Cold(cold) => return Err(cold_error(cold)),
        Shot::Hot { miss } => {
            return Err(ProfileError::NoConvergence {
                iterations: shots,
                miss,
                reason: "the integration of the final pass failed",
            });
        }
    };

    let mut extra = 0;
    let deriv = |sigma: f64, l: f64, lam: f64| ode.local(sigma, l, lam).map(|p| (p.d, p.t.ln()));
    let nodes = build_nodes(&ts, &ys, deriv, &mut extra)?;
    let mut profile = Profile {
        closure: closure.name().to_owned(),
        restitution: e,
        area_density,
        heat_input,
        summary: empty_summary(),
        stats: ProfileStats::default(),
        nodes,
        z: Vec::new(),
        isothermal: false,
    };
    finish(&mut profile, &ode_derivs(&ode), nu, tol, &mut extra, |p| {
        closure.evaluate(State::new(p.density, p.temperature)).pc
    })?;
    profile.stats = ProfileStats {
        ivp_solves: solves,
        shooting_iterations: shots,
        extra_rhs_evals: extra,
        integrator: stats,
    };
    Ok(profile)
}

fn ode_derivs<'a>(ode: &'a ProfileOde<'a>) -> impl Fn(f64, [f64; 3]) -> Option<[f64; 3]> + 'a {
    move |sigma, y| ode.local(sigma, y[0], y[1]).map(|p| p.d)
}

fn packing_error(closure: &dyn Closure, (s, n): (f64, f64), area_density: f64) -> ProfileError {
    let pole = closure.max_density();
    match closure.pair_correlation() {
        Some(model) if pole.is_finite() => ProfileError::ReachesPacking {
            model: model.name(),
            pole,
            pole_phi: model.pole(),
            // No density below the pole solves the equation of state at the top (the fixed
            // point diverged): the top is at the pole already.
            density: if n.is_finite() && n > 0.0 { n } else { pole },
            column_mass: s,
            area_density,
        },
        _ => ProfileError::Collapse {
            closure: closure.name(),
            density: n,
            column_mass: s,
            area_density,
        },
    }
}

fn empty_summary() -> Summary {
    Summary {
        bottom_density: f64::NAN,
        bottom_temperature: f64::NAN,
        peak_density: f64::NAN,
        peak_height: f64::NAN,
        temperature_min: None,
        temperature_min_height: None,
        center_of_mass: None,
        resolved_top_height: f64::NAN,
        mass_above_top: f64::NAN,
        mass_residual: f64::NAN,
        energy_residual: f64::NAN,
    }
}

/// Heights, derived quantities and residuals of a profile whose nodes are set.
fn finish(
    p: &mut Profile,
    deriv: &dyn Fn(f64, [f64; 3]) -> Option<[f64; 3]>,
    nu: f64,
    tol: f64,
    extra: &mut usize,
    mut loss: impl FnMut(&Point) -> f64,
) -> Result<(), ProfileError> {
    p.compute_heights();
    let count = std::cell::Cell::new(0usize);
    let dl = |s: f64, y: [f64; 3]| {
        count.set(count.get() + 1);
        deriv(s, y).map_or(f64::NAN, |d| d[0])
    };
    let dtheta = |s: f64, y: [f64; 3]| {
        count.set(count.get() + 1);
        deriv(s, y).map_or(f64::NAN, |d| d[2])
    };
    let (peak_density, peak_height, tmin) = p.extrema(dl, dtheta, tol);
    let top = p.nodes[0];
    let bottom = *p.nodes.last().expect("two nodes at least");
    let s_top = top.sigma.exp();
    // ⟨z⟩ n_A = ∫_0^{n_A} z ds = ∫ s/n ds over the mesh + the asymptotic top T s_top/(1 + 4ν).
    let center_of_mass = (1.0 + 4.0 * nu > 0.0).then(|| {
        let mesh: f64 = (0..p.nodes.len() - 1)
            .map(|j| {
                let (a, b) = (p.nodes[j].sigma, p.nodes[j + 1].sigma);
                p.integrate_sigma(j, a, b, |s, y| (2.0 * s - y[0]).exp())
            })
            .sum();
        let tail = top.y[2].exp() * s_top / (1.0 + 4.0 * nu);
        (mesh + tail) / p.area_density
    });
    let isothermal = p.isothermal;
    let [mass_mesh, dissipated] = p.integrate_height(|pt| {
        let pc = if isothermal {
            0.0
        } else {
            count.set(count.get() + 1);
            loss(pt)
        };
        [pt.density, pc]
    });
    let mass = mass_mesh + s_top;
    let mass_residual = ((mass - p.area_density) / p.area_density).abs();
    let energy_residual = if isothermal {
        0.0
    } else {
        let q_top = top.y[1].exp();
        ((dissipated + q_top - p.heat_input) / p.heat_input).abs()
    };
    *extra += count.get();
    p.summary = Summary {
        bottom_density: bottom.y[0].exp(),
        bottom_temperature: bottom.y[2].exp(),
        peak_density,
        peak_height,
        temperature_min: tmin.map(|t| t.0),
        temperature_min_height: tmin.map(|t| t.1),
        center_of_mass,
        resolved_top_height: p.z[0],
        mass_above_top: s_top,
        mass_residual,
        energy_residual,
    };
    // (quantity, value, column mass where it lives if it is one place)
    let floor = Some(p.area_density);
    let finite = [
        ("bottom density", p.summary.bottom_density, floor),
        ("bottom temperature", p.summary.bottom_temperature, floor),
        ("peak density", peak_density, None),
        ("peak height", peak_height, None),
        ("top height", p.summary.resolved_top_height, Some(s_top)),
        ("mass residual", mass_residual, None),
        ("energy residual", energy_residual, None),
    ];
    for (quantity, v, column_mass) in finite {
        if !v.is_finite() {
            return Err(ProfileError::NonFinite {
                quantity,
                column_mass,
            });
        }
    }
    if let Some(j) = p.z.iter().position(|z| !z.is_finite()) {
        return Err(ProfileError::NonFinite {
            quantity: "height",
            column_mass: Some(p.nodes[j].sigma.exp()),
        });
    }
    let limit = (100.0 * tol).max(1e-6);
    if mass_residual > limit || energy_residual > limit {
        return Err(ProfileError::Unresolved {
            mass_residual,
            energy_residual,
            limit,
            peak_density,
            top_height: p.summary.resolved_top_height,
        });
    }
    Ok(())
}

/// The isothermal atmosphere of an elastic bed (ε = 1, q0 = 0) at a prescribed temperature T*
/// (model.md §4.3): n(0) solves n0 f(n0) = n_A/T, and d ln n/d ln s = 1/(1 + n f'/f), i.e.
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
    let cap = packing_cap(closure, options.packing_margin);
    // n0 f(n0) = n_A/T, by Brent on ln n (n f(n) increases from 0 to ∞ below the pole).
    let target = area_density / temperature;
    let g = |l: f64| {
        let n = l.exp();
        (n * closure.equation_of_state(n).0 / target).ln()
    };
    let (a, b) = ((1e-3 * target.min(cap)).ln(), cap.ln());
    let (ga, gb) = (g(a), g(b));
    if gb < 0.0 {
        return Err(packing_error(closure, (area_density, cap), area_density));
    }
    let l0 = roots::brent(g, a, b, ga, gb, 1e-15, 300)
        .ok_or(ProfileError::NonFinite {
            quantity: "bottom density",
            column_mass: Some(area_density),
        })?
        .x;
    let sigma_a = area_density.ln();
    let sigma_top = (options.top_mass_fraction * area_density).ln();
    let mut stats = Stats::default();
    let mut solves = 0;
    let mut integrate = Integrate {
        method: options.method,
        options: integrator_options(options, sigma_a - sigma_top),
        cap_ln_n: f64::INFINITY,
        hot_ln_q: f64::INFINITY,
        area_density,
        stats: &mut stats,
        solves: &mut solves,
    };
    let sol = integrate
        .run(
            &ode,
            sigma_a,
            SVector::<f64, 2>::new(l0, 0.0),
            sigma_top,
            true,
        )?
        .map_err(|stop| match stop {
            Stop::Cold(Cold::Packed { s, n }) => packing_error(closure, (s, n), area_density),
            // The isothermal ODE holds its flux component at 0, so it can neither freeze nor
            // overheat; should it ever, the floor is where its integration started.
            Stop::Cold(Cold::Frozen { .. }) | Stop::Hot { .. } => ProfileError::NonFinite {
                quantity: "isothermal state",
                column_mass: Some(area_density),
            },
        })?;
    let (mut ts, mut ys) = (sol.t, sol.y);
    ts.reverse();
    ys.reverse();
    let ln_t = temperature.ln();
    let deriv = |_s: f64, l: f64, _lam: f64| ode.slope(l).map(|d| ([d, 0.0, 0.0], ln_t));
    let mut extra = 0;
    let nodes = build_nodes(&ts, &ys, deriv, &mut extra)?;
    let mut profile = Profile {
        closure: closure.name().to_owned(),
        restitution: e,
        area_density,
        heat_input: 0.0,
        summary: empty_summary(),
        stats: ProfileStats::default(),
        nodes,
        z: Vec::new(),
        isothermal: true,
    };
    let d = |_s: f64, y: [f64; 3]| ode.slope(y[0]).map(|d| [d, 0.0, 0.0]);
    finish(&mut profile, &d, 0.0, options.tolerance, &mut extra, |_| {
        0.0
    })?;
    profile.stats = ProfileStats {
        ivp_solves: solves,
        shooting_iterations: 0,
        extra_rhs_evals: extra,
        integrator: stats,
    };
    Ok(profile)
}
