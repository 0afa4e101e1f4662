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
    /// How far above the floor (in σ) the cold shot at `lo` packed, when it packed.
    lo_depth: Option<f64>,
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
    /// A shot at `lo.0` that packed `lo.1` above the floor (in σ), as `lo.2`, and one on the
    /// hot side: search the packing boundary between them.
    Boundary {
        lo: (f64, f64, Cold),
        hi: (f64, f64),
    },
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
                self.lo_depth = None;
            }
        } else {
            self.set_hot(x, miss);
        }
    }

    /// A cold shot; `depth` is how far above the floor (in σ) it packed, if it did.
    fn record_cold(&mut self, x: f64, cold: Cold, depth: Option<f64>) {
        self.last_cold = Some(cold);
        if self.lo.is_none_or(|(xl, _)| x > xl) {
            self.lo = Some((x, None));
            self.lo_depth = depth;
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
            (Some((xl, None)), Some((xh, gh))) => match (self.last_cold, self.lo_depth) {
                (Some(cold), _) if xh - xl < boundary_width(xl, xh) => Next::Cold(cold),
                (Some(cold), Some(depth)) if depth > 0.0 => Next::Boundary {
                    lo: (xl, depth, cold),
                    hi: (xh, gh),
                },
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
/// evaluation): the top amplitude ln a of the root's shot, d miss/d ln a there, and the heat
/// input it was solved for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootHint {
    /// ln a of the root's shot.
    pub ln_amplitude: f64,
    /// d ln(q(n_A)/q0) / d ln a near the root (positive).
    pub slope: f64,
    /// ln q0* of the solve.
    pub ln_heat_input: f64,
}

/// Secant shots a warm start tries before it falls back to the bracket search.
const WARM_SHOTS: usize = 4;

/// Secant estimates the packing-boundary search makes before it only bisects (it needs about
/// 8 where the depth falls smoothly to 0).
const MAX_SECANT_SHOTS: usize = 16;

/// The width to which the cold and hot sides close before a bed counts as packing (no
/// amplitude between them reaches the floor).
fn boundary_width(lo: f64, hi: f64) -> f64 {
    1e-13 * (1.0 + lo.abs().max(hi.abs()))
}

/// The search for the packing boundary between a shot that packed and one on the hot side
/// ([`Shooter::boundary`]). It closes where the two sides are within [`boundary_width`] (as
/// the bisection of [`Bracket::next`] closes), or where the reached shots on the hot side rule
/// out a root in between: the smallest miss there exceeds [`RULED_OUT`] times the steepest
/// miss slope seen times the width, so that no miss of that slope can reach 0 before the
/// cold side (it is at least 3.6 where the depth at which shots pack jumps at the boundary,
/// against slopes of order 1). Where that depth instead falls continuously to 0, the next
/// shot is the secant estimate of where it reaches 0, from the last two shots that packed,
/// moved short of it by the estimate's last change (so that it packs too and the next
/// estimate is better) and kept 0.9 widths inside the bracket (so that once the estimate is
/// within a width of either end, the next shot closes the search). Bisection where the
/// estimate falls outside the bracket and after [`MAX_SECANT_SHOTS`] estimates.
struct Boundary {
    /// The largest x that packed, and how far above the floor (σ) it packed.
    cold: (f64, Option<f64>),
    /// The smallest x on the hot side, with its miss or the bound on it.
    hot: (f64, f64),
    /// The shot that packed before `cold`, deeper (for the secant).
    previous: Option<(f64, f64)>,
    /// The last secant estimate.
    estimate: Option<f64>,
    secant_shots: usize,
    /// The last reached shot on the hot side, and the steepest miss slope between such shots.
    reached: Option<(f64, f64)>,
    steepest: f64,
}

/// The margin by which the hot side's miss must exceed slope × width to rule out a root.
const RULED_OUT: f64 = 10.0;

impl Boundary {
    fn new(cold: (f64, f64), hot: (f64, f64)) -> Self {
        Boundary {
            cold: (cold.0, Some(cold.1)),
            hot,
            previous: None,
            estimate: None,
            secant_shots: 0,
            reached: None,
            steepest: 0.0,
        }
    }

    fn closed(&self) -> bool {
        let width = self.hot.0 - self.cold.0;
        let ruled_out = self.steepest > 0.0
            && self
                .reached
                .is_some_and(|(x, m)| x == self.hot.0 && m > RULED_OUT * self.steepest * width);
        width < boundary_width(self.cold.0, self.hot.0) || ruled_out
    }

    /// The next amplitude to shoot.
    fn next(&mut self) -> f64 {
        let (cold, hot) = (self.cold.0, self.hot.0);
        let bw = boundary_width(cold, hot);
        let secant = match (self.previous, self.cold) {
            (Some((x1, d1)), (x2, Some(d2))) if d1 > d2 => Some(x2 + d2 * (x2 - x1) / (d1 - d2)),
            _ => None,
        };
        match secant {
            Some(xs)
                if self.secant_shots < MAX_SECANT_SHOTS
                    && hot - cold > 2.0 * bw
                    && xs > cold - bw
                    && xs < hot + bw =>
            {
                let short = self.estimate.map_or(0.5 * (xs - cold), |p| {
                    (xs - p).abs().min(0.5 * (xs - cold).abs())
                });
                self.estimate = Some(xs);
                self.secant_shots += 1;
                (xs - short).max(cold + 0.9 * bw).min(hot - 0.9 * bw)
            }
            _ => 0.5 * (cold + hot),
        }
    }

    /// A shot that reached the floor with a positive miss.
    fn reached(&mut self, x: f64, miss: f64) {
        if let Some((xr, mr)) = self.reached {
            let slope = ((miss - mr) / (x - xr)).abs();
            if slope.is_finite() {
                self.steepest = self.steepest.max(slope);
            }
        }
        self.reached = Some((x, miss));
        self.hot = (x, miss);
    }

    /// A shot that packed `depth` above the floor (None: cold otherwise).
    fn packed(&mut self, x: f64, depth: Option<f64>) {
        if let (Some(d), (xc, Some(dc))) = (depth, self.cold) {
            self.previous = Some((xc, dc)).filter(|&(_, dc)| dc > d);
        }
        self.cold = (x, depth);
    }
}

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
                Shot::Cold(cold) => bracket.record_cold(x, cold, self.packing_depth(cold)),
                Shot::Hot { miss } => bracket.set_hot(x, miss),
            }
            x = match bracket.next(x) {
                Next::Try(x) => x,
                Next::Bracketed { lo, hi } => return self.refine(lo, hi, tol),
                Next::Boundary { lo, hi } => return self.boundary(lo, hi, tol),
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
        // A shot from the top does not depend on q0, which enters only the miss
        // ln(q(n_A)/q0): at the hint's amplitude the miss is ln(q0_hint/q0), and a Newton
        // step with the hint's slope is the first shot.
        let shift = (self.ln_q0 - hint.ln_heat_input) / hint.slope;
        let (mut x, mut slope) = (hint.ln_amplitude + shift, hint.slope);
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

    /// How far above the floor, in σ, a cold shot packed (None for the other cold shots).
    fn packing_depth(&self, cold: Cold) -> Option<f64> {
        match cold {
            Cold::Packed { s, .. } => Some((self.sigma_floor - s.ln()).max(0.0)),
            Cold::Frozen { .. } | Cold::Unphysical(_) => None,
        }
    }

    /// Between a shot at `lo` that packed `depth` above the floor (in σ) and one on the hot
    /// side at `hi`: the search for the packing boundary ([`Boundary`]). A reached shot
    /// within the miss tolerance is the root; one with a negative miss makes the bracket an
    /// ordinary one ([`Shooter::refine`]); a closed search means no amplitude reaches the
    /// floor: the bed packs.
    fn boundary(
        &mut self,
        (lo, depth, lo_cold): (f64, f64, Cold),
        hi: (f64, f64),
        tol: f64,
    ) -> Result<RootShot, NoRoot> {
        let gtol = 0.1 * tol;
        let mut search = Boundary::new((lo, depth), hi);
        let mut last_cold = lo_cold;
        while !search.closed() {
            if self.shots >= self.max_shots {
                return Err(NoRoot::Error(ProfileError::NoConvergence {
                    iterations: self.shots,
                    miss: Some(search.hot.1),
                    reason: "the search for the packing boundary did not close",
                }));
            }
            let x = search.next();
            match self.shoot(x)? {
                Shot::Reached { miss, solution } if miss.abs() <= gtol => {
                    return Ok(RootShot {
                        ln_amplitude: x,
                        solution,
                        slope: 1.0,
                    });
                }
                Shot::Reached { miss, .. } if miss < 0.0 => {
                    return self.refine((x, miss), search.hot, tol);
                }
                Shot::Reached { miss, .. } => search.reached(x, miss),
                Shot::Hot { miss } => search.hot = (x, miss),
                Shot::Cold(c) => {
                    last_cold = c;
                    search.packed(x, self.packing_depth(c));
                }
            }
        }
        Err(NoRoot::Cold(last_cold))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// What a shot at x gives in a model of the packing boundary at `x_b`: the depth at which
    /// it packs below x_b, the miss above it.
    enum Model {
        Packs(f64),
        Reaches(f64),
    }

    /// Runs the search on a model; returns the shots taken, and whether it ended on a negative
    /// miss (a root to refine) instead of closing.
    fn search(model: impl Fn(f64) -> Model, cold: (f64, f64), hot: (f64, f64)) -> (usize, bool) {
        let mut b = Boundary::new(cold, hot);
        let mut shots = 0;
        while !b.closed() {
            assert!(shots < 100, "the search did not close");
            let x = b.next();
            assert!(x > b.cold.0 && x < b.hot.0, "shot {x} outside the bracket");
            shots += 1;
            match model(x) {
                Model::Packs(d) => b.packed(x, Some(d)),
                Model::Reaches(m) if m < 0.0 => return (shots, true),
                Model::Reaches(m) => b.reached(x, m),
            }
        }
        (shots, false)
    }

    #[test]
    fn a_depth_falling_smoothly_to_zero_closes_in_a_few_shots_on_the_boundary() {
        let x_b = -0.543_612_331_295_9;
        let model = |x: f64| {
            if x < x_b {
                Model::Packs(3.6 * (x_b - x) + 2.0 * (x_b - x).powi(2))
            } else {
                Model::Reaches(0.8 + 0.5 * (x - x_b))
            }
        };
        let (shots, root) = search(
            model,
            (-0.6, 3.6 * (x_b + 0.6) + 2.0 * (x_b + 0.6f64).powi(2)),
            (0.4, 1.3),
        );
        assert!(!root);
        // bisection from a width of 1 to 1e-13 takes 44 shots
        assert!(shots <= 14, "{shots} shots");
    }

    #[test]
    fn a_depth_that_jumps_with_a_large_miss_is_ruled_out_early() {
        let x_b = -0.943_349_5;
        let model = |x: f64| {
            if x < x_b {
                Model::Packs(0.444 + 0.1 * (x_b - x))
            } else {
                Model::Reaches(3.6858 + 1.5 * (x - x_b))
            }
        };
        let (shots, root) = search(model, (-4.6, 0.8), (-0.618, 4.2));
        assert!(!root);
        assert!(shots <= 10, "{shots} shots");
    }

    #[test]
    fn a_root_next_to_the_boundary_is_not_ruled_out() {
        // reached shots with a negative miss in (x_b, x_r): the search must find one
        let (x_b, x_r) = (-0.432_1, -0.432_1 + 1e-6);
        for slope in [0.5, 3.0, 50.0] {
            let model = |x: f64| {
                if x < x_b {
                    Model::Packs(0.3 + (x_b - x))
                } else {
                    Model::Reaches(slope * (x - x_r))
                }
            };
            let (_, root) = search(model, (-1.0, 0.8), (1.0, slope * (1.0 - x_r)));
            assert!(
                root,
                "slope {slope}: the window of negative misses was not found"
            );
        }
    }
}
