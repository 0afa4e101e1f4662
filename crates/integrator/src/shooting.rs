//! Shooting from the free surface down: one integration per trial amplitude of the dilute top,
//! the classification of every shot, and the root of the heat-input miss.
//!
//! A shot is a trial ln a of the top amplitude (√T ≈ a s^{2ν} at the top). It either reaches the
//! floor with a miss ln(q(n_A)/q0), or stops on a known side of the root: *cold* when it runs
//! into the packing cap (the bed is too cold to carry its weight) or when its heat flux falls
//! below the f64 range (a cold top moved far up to be dilute), *hot* when the integration fails
//! where q already exceeds q0 (q only grows downwards, dq/dz = -P_c ≤ 0, so the miss at the floor
//! is positive). These classifications only steer the bracket: a profile is built only from a
//! shot that reaches the floor.

use crate::ProfileError;
use crate::dilute::DiluteTop;
use crate::equations::{Fault, ProfileOde};
use granhydro_ode::nalgebra::{Const, SVector};
use granhydro_ode::{
    AnySolver, Direction, Event, IntegrationError, Method, OdeSystem, Options, Sample, Solution,
    Solver, Stats, ToleranceMapping, brent_with_ftol,
};

/// ln of the smallest positive normal f64: below it q* = e^{ln q*} no longer carries 16 digits
/// and soon underflows to 0, so the right-hand side ∝ 1/q* of the flux equation is lost.
const LN_MIN_NORMAL: f64 = -708.396_418_532_264_1;

/// How a shot that was too cold ended.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Cold {
    /// At the packing cap: column mass s, density n.
    Packed { s: f64, n: f64 },
    /// The heat flux fell below the f64 range at column mass s.
    Frozen { s: f64 },
    /// The integration failed where the closure gives a non-physical coefficient or leaves
    /// its declared domain (both dense or cold: [`granhydro_closures::Domain`]). Taken for
    /// the cold side: closures break down at high density (near or beyond their range), which
    /// a hotter top avoids; a bed whose every shot is cold reports this closure error.
    Unphysical(Fault),
}

/// How an integration ended.
pub(crate) enum Run {
    /// At its end point.
    Reached(Solution<Const<2>>),
    /// On the cold side.
    Cold(Cold),
    /// The integrator failed with ln q* above the hot limit, by `excess`.
    Hot { excess: f64 },
}

/// Outcome of one shot from the top.
pub(crate) enum Shot {
    /// Reached the floor; miss = ln(q(n_A)/q0); the solution with its steps.
    Reached {
        miss: f64,
        solution: Solution<Const<2>>,
    },
    /// Stopped on the cold side.
    Cold(Cold),
    /// A shot on the hot side: the miss at the floor is at least `miss` > 0.
    Hot { miss: f64 },
}

/// A configured integration of one ODE in σ, stopped where ln n* reaches `cap_ln_n`.
pub(crate) struct Integrate {
    pub method: Method,
    pub options: Options,
    pub cap_ln_n: f64,
    /// ln q0 when shooting (a failure above it is a hot shot); +∞ for the isothermal ODE.
    pub hot_ln_q: f64,
    pub area_density: f64,
    pub stats: Stats,
    pub solves: usize,
}

impl Integrate {
    /// Integrates from (t0, y0) to t1, saving the steps; the error is a failure on no known
    /// side.
    pub fn run<S: OdeSystem<Const<2>>>(
        &mut self,
        system: &S,
        t0: f64,
        y0: SVector<f64, 2>,
        t1: f64,
    ) -> Result<Run, ProfileError> {
        self.solves += 1;
        let cap = self.cap_ln_n;
        let event = Event::new(move |_t, y: &SVector<f64, 2>| y[0] - cap)
            .direction(Direction::Rising)
            .terminal();
        let mut solver = self.method.solver(self.options.clone());
        if let AnySolver::Radau5(radau) = &mut solver {
            // The profile's `tolerance` is calibrated with RADAU5's tolerance mapping: its
            // tightening table and the identity checks are measured with it.
            radau.tolerance_mapping = ToleranceMapping::Radau5;
        }
        match solver.solve_with_events(system, t0, y0, t1, &[event]) {
            Ok(sol) => {
                self.stats += sol.stats;
                Ok(if sol.stopped_by_event {
                    Run::Cold(Cold::Packed {
                        s: sol.t_end.exp(),
                        n: sol.y_end[0].exp(),
                    })
                } else {
                    Run::Reached(sol)
                })
            }
            Err(e) => self.classify_failure(e),
        }
    }

    /// A failed integration: a stop on a known side, or the error.
    fn classify_failure(&self, e: IntegrationError) -> Result<Run, ProfileError> {
        let cap = self.cap_ln_n;
        let integration = |column_mass| ProfileError::Integration {
            column_mass,
            area_density: self.area_density,
            source: e.clone(),
        };
        let Some((t, y)) = e.state() else {
            return Err(integration(None));
        };
        if y[0] > cap - 0.1 {
            // failing right at the cap is packing too
            Ok(Run::Cold(Cold::Packed {
                s: t.exp(),
                n: y[0].exp(),
            }))
        } else if y[1] < LN_MIN_NORMAL {
            Ok(Run::Cold(Cold::Frozen { s: t.exp() }))
        } else if y[1] > self.hot_ln_q {
            Ok(Run::Hot {
                excess: y[1] - self.hot_ln_q,
            })
        } else {
            Err(integration(Some(t.exp())))
        }
    }
}

/// Shots of one bed: the equations, the dilute top and the integration.
pub(crate) struct Shooter<'c> {
    pub ode: ProfileOde<'c>,
    pub top: DiluteTop<'c>,
    pub integrate: Integrate,
    pub sigma_floor: f64,
    pub ln_q0: f64,
    pub shots: usize,
    pub max_shots: usize,
}

impl Shooter<'_> {
    /// One shot with top amplitude ln a.
    pub fn shoot(&mut self, ln_a: f64) -> Result<Shot, ProfileError> {
        self.shots += 1;
        let (sigma0, y0) = match self.top.state(ln_a) {
            Ok(top) => top,
            Err(_) if !self.top.dense => {
                // The exact dilute solution itself left the f64 range (T(top)/T(0) ~ e^{-2 b n_A}).
                return Err(ProfileError::NonFinite {
                    quantity: "dilute top state (the free surface is colder than the floor by more \
                               than the range of f64: e^{-2 b n_A} underflows)",
                    column_mass: Some(self.top.sigma_top.exp()),
                });
            }
            Err(out) => {
                return Ok(Shot::Cold(Cold::Packed {
                    s: self.top.sigma_top.exp(),
                    n: out.density,
                }));
            }
        };
        if y0[0] >= self.integrate.cap_ln_n {
            // A top already at the cap (a dilute theory's cold top denser than 1e100): the
            // cap event, which fires on crossing it, would never see it.
            return Ok(Shot::Cold(Cold::Packed {
                s: sigma0.exp(),
                n: y0[0].exp(),
            }));
        }
        self.ode.fault.set(None);
        let run = match self.integrate.run(&self.ode, sigma0, y0, self.sigma_floor) {
            Err(ProfileError::Integration { .. }) if self.ode.fault.get().is_some() => {
                let fault = self.ode.fault.get().expect("checked");
                return Ok(Shot::Cold(Cold::Unphysical(fault)));
            }
            other => other?,
        };
        Ok(match run {
            Run::Reached(solution) => Shot::Reached {
                miss: solution.y_end[1] - self.ln_q0,
                solution,
            },
            Run::Cold(cold) => Shot::Cold(cold),
            Run::Hot { excess } => Shot::Hot { miss: excess },
        })
    }
}

/// The bracket of the miss's root in x = ln a, as it is found.
#[derive(Default)]
struct Bracket {
    /// The largest x on the cold side, with its miss (None: a cold shot without a miss).
    lo: Option<(f64, Option<f64>)>,
    /// The smallest x on the hot side, with its miss or the bound on it.
    hi: Option<(f64, f64)>,
    /// The last shot that reached the floor.
    last_good: Option<(f64, f64)>,
    last_cold: Option<Cold>,
    /// d miss/dx from the last two shots that reached the floor.
    slope: f64,
    up_step: f64,
}

/// Where the bracket search goes next.
enum Next {
    /// Shoot at this amplitude.
    Try(f64),
    /// Both sides have a miss: refine by Brent.
    Bracketed { lo: (f64, f64), hi: (f64, f64) },
    /// The cold and hot sides met: no amplitude gives a fluid bed.
    Cold(Cold),
}

impl Bracket {
    fn record_reached(&mut self, x: f64, miss: f64) {
        if let Some((xp, gp)) = self.last_good
            && (x - xp).abs() > 1e-12
        {
            let sl = (miss - gp) / (x - xp);
            if sl.is_finite() && sl > 0.0 {
                self.slope = sl;
            }
        }
        self.last_good = Some((x, miss));
        if miss < 0.0 {
            if self.lo.is_none_or(|(xl, _)| x > xl) {
                self.lo = Some((x, Some(miss)));
            }
        } else {
            self.set_hot(x, miss);
        }
    }

    fn record_cold(&mut self, x: f64, cold: Cold) {
        self.last_cold = Some(cold);
        if self.lo.is_none_or(|(xl, _)| x > xl) {
            self.lo = Some((x, None));
        }
    }

    /// A hot shot's bound (not its miss) sets the hot side but not the slope.
    fn set_hot(&mut self, x: f64, miss: f64) {
        if self.hi.is_none_or(|(xh, _)| x < xh) {
            self.hi = Some((x, miss));
        }
    }

    /// The next move after a shot at x.
    fn next(&mut self, x: f64) -> Next {
        match (self.lo, self.hi) {
            (Some((xl, Some(gl))), Some((xh, gh))) => Next::Bracketed {
                lo: (xl, gl),
                hi: (xh, gh),
            },
            (Some((xl, None)), Some((xh, _))) => match self.last_cold {
                Some(cold) if xh - xl < 1e-13 * (1.0 + xh.abs()) => Next::Cold(cold),
                _ => Next::Try(0.5 * (xl + xh)),
            },
            (Some((xl, Some(gl))), None) => Next::Try(xl - 1.2 * gl / self.slope + 1e-3),
            (None, Some((xh, gh))) => Next::Try(xh - 1.2 * gh / self.slope - 1e-3),
            // only cold shots so far (every shot sets a side, so `None, None` does not occur):
            // a hotter top, by steps that double
            (Some((_, None)), None) | (None, None) => {
                self.up_step *= 2.0;
                Next::Try(self.lo.map_or(x, |(xl, _)| xl) + self.up_step)
            }
        }
    }
}

/// The root's shot: its miss is within `gtol`, and it carries the solution.
pub(crate) struct RootShot {
    pub ln_amplitude: f64,
    pub solution: Solution<Const<2>>,
    /// d miss/d ln a near the root, from the last two shots that reached the floor (1 when
    /// fewer reached it).
    pub slope: f64,
}

/// Where a solve found its root, as a warm start for the solve of a nearby bed (a fit's next
/// evaluation): the top amplitude ln a of the root's shot and d miss/d ln a there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootHint {
    /// ln a of the root's shot.
    pub ln_amplitude: f64,
    /// d ln(q(n_A)/q0) / d ln a near the root (positive).
    pub slope: f64,
}

/// Secant shots a warm start tries before it falls back to the bracket search.
const WARM_SHOTS: usize = 4;

/// Why no root was found.
pub(crate) enum NoRoot {
    /// Every amplitude tried packed or froze.
    Cold(Cold),
    /// The search itself failed.
    Error(ProfileError),
}

impl From<ProfileError> for NoRoot {
    fn from(e: ProfileError) -> Self {
        NoRoot::Error(e)
    }
}

impl Shooter<'_> {
    /// The amplitude whose shot carries q0 to the floor, from the first guess `x0`, to a miss
    /// within `tol`/10: the bracket is grown by secant steps, then refined by Brent's method.
    pub fn find_root(&mut self, x0: f64, tol: f64) -> Result<RootShot, NoRoot> {
        let gtol = 0.1 * tol;
        let mut bracket = Bracket {
            slope: 1.0,
            up_step: 1.0,
            ..Bracket::default()
        };
        let mut x = x0;
        while self.shots < self.max_shots {
            match self.shoot(x)? {
                Shot::Reached { miss, solution } => {
                    if miss.abs() <= gtol {
                        return Ok(RootShot {
                            ln_amplitude: x,
                            solution,
                            slope: bracket.slope,
                        });
                    }
                    bracket.record_reached(x, miss);
                }
                Shot::Cold(cold) => bracket.record_cold(x, cold),
                Shot::Hot { miss } => bracket.set_hot(x, miss),
            }
            x = match bracket.next(x) {
                Next::Try(x) => x,
                Next::Bracketed { lo, hi } => return self.refine(lo, hi, tol),
                Next::Cold(cold) => return Err(NoRoot::Cold(cold)),
            };
        }
        match (bracket.last_good, bracket.last_cold) {
            // Every shot, however hot its top, packed or froze before the floor: no fluid state.
            (None, Some(cold)) => Err(NoRoot::Cold(cold)),
            (last_good, _) => Err(NoRoot::Error(ProfileError::NoConvergence {
                iterations: self.shots,
                miss: last_good.map(|g| g.1),
                reason: "no bracket of the heat-input miss found",
            })),
        }
    }

    /// The root from a warm start: secant shots from the hint's amplitude with its slope,
    /// Brent's method as soon as two shots bracket the root, and the bracket search of
    /// [`Shooter::find_root`] from the hint when the secant shots neither converge nor bracket
    /// within [`WARM_SHOTS`] (or one does not reach the floor).
    pub fn find_root_warm(&mut self, hint: RootHint, tol: f64) -> Result<RootShot, NoRoot> {
        let gtol = 0.1 * tol;
        let (mut x, mut slope) = (hint.ln_amplitude, hint.slope);
        let mut prev: Option<(f64, f64)> = None;
        for _ in 0..WARM_SHOTS {
            let Shot::Reached { miss, solution } = self.shoot(x)? else {
                break;
            };
            if miss.abs() <= gtol {
                return Ok(RootShot {
                    ln_amplitude: x,
                    solution,
                    slope,
                });
            }
            if let Some((xp, mp)) = prev {
                if (mp < 0.0) != (miss < 0.0) {
                    let (lo, hi) = if miss < 0.0 {
                        ((x, miss), (xp, mp))
                    } else {
                        ((xp, mp), (x, miss))
                    };
                    return self.refine(lo, hi, tol);
                }
                let s = (miss - mp) / (x - xp);
                if s.is_finite() && s > 0.0 {
                    slope = s;
                }
            }
            prev = Some((x, miss));
            x -= miss / slope;
            if !x.is_finite() {
                break;
            }
        }
        self.find_root(hint.ln_amplitude, tol)
    }

    /// Brent's method on the bracket [lo, hi] of the miss; a cold shot inside counts as a
    /// negative miss of unknown size, a hot one by its bound.
    fn refine(&mut self, lo: (f64, f64), hi: (f64, f64), tol: f64) -> Result<RootShot, NoRoot> {
        let gtol = 0.1 * tol;
        // every reached shot is kept, so that the root Brent returns (always one of the points
        // it evaluated) needs no second integration
        let mut reached: Vec<(f64, RootShot)> = Vec::new();
        let max_shots = self.max_shots;
        let root = brent_with_ftol(
            |x| match self.shoot(x)? {
                Shot::Reached { miss, solution } => {
                    reached.push((
                        miss,
                        RootShot {
                            ln_amplitude: x,
                            solution,
                            slope: 1.0,
                        },
                    ));
                    Ok::<_, ProfileError>(Sample::Value(miss))
                }
                Shot::Cold(_) => Ok(Sample::Sign(-1.0)),
                Shot::Hot { miss } => Ok(Sample::Value(miss)),
            },
            (lo.0, hi.0),
            (lo.1, hi.1),
            0.01 * tol,
            gtol,
            max_shots,
        )?;
        let Some(root) = root else {
            return Err(NoRoot::Error(ProfileError::NoConvergence {
                iterations: self.shots,
                miss: Some(lo.1),
                reason: "Brent's method failed",
            }));
        };
        let slope = secant_slope(&reached, lo, hi);
        let shot = match reached
            .into_iter()
            .rev()
            .find(|s| s.1.ln_amplitude == root.x)
        {
            Some((_, shot)) => Ok(shot),
            None => self.final_shot(root.x),
        }?;
        Ok(RootShot { slope, ..shot })
    }

    /// The shot at the root found by Brent when its own evaluation was not kept.
    fn final_shot(&mut self, x: f64) -> Result<RootShot, NoRoot> {
        match self.shoot(x)? {
            Shot::Reached { solution, .. } => Ok(RootShot {
                ln_amplitude: x,
                solution,
                slope: 1.0,
            }),
            Shot::Cold(cold) => Err(NoRoot::Cold(cold)),
            Shot::Hot { miss } => Err(NoRoot::Error(ProfileError::NoConvergence {
                iterations: self.shots,
                miss: Some(miss),
                reason: "the integration of the final pass failed",
            })),
        }
    }
}

/// d miss/d ln a from the two reached shots of a refinement nearest the root (by |miss|), or
/// the bracket's secant when fewer than two reached the floor.
fn secant_slope(reached: &[(f64, RootShot)], lo: (f64, f64), hi: (f64, f64)) -> f64 {
    let mut by_miss: Vec<(f64, f64)> = reached.iter().map(|(m, s)| (*m, s.ln_amplitude)).collect();
    by_miss.sort_by(|a, b| a.0.abs().total_cmp(&b.0.abs()));
    let (a, b) = match by_miss.as_slice() {
        [a, b, ..] => (*a, *b),
        _ => ((lo.1, lo.0), (hi.1, hi.0)),
    };
    let s = (a.0 - b.0) / (a.1 - b.1);
    if s.is_finite() && s > 0.0 { s } else { 1.0 }
}
