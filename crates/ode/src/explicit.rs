//! The explicit path: Dormand–Prince 5(4) from `ode_solvers`, behind [`crate::Solver`]. Its
//! stiffness detection (Hairer's test) surfaces as [`IntegrationError::StiffnessDetected`].
//! Events are located on every accepted step with the cubic Hermite interpolant of y and
//! f = y' at the step ends (local error O(h⁴)); `ode_solvers` reports each accepted step with
//! its end state and derivative, so locating events costs no extra evaluation.

use crate::events::EventTracker;
use crate::{Event, IntegrationError, OdeSystem, Options, Solution, Solver, Stats};
use nalgebra::{DefaultAllocator, Dim, OVector, allocator::Allocator};
use ode_solvers::dop_shared::{IntegrationError as OdeError, OutputType};

/// Dormand–Prince 5(4) (explicit, adaptive, from `ode_solvers`). Scalar tolerances only.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Dopri5 {
    /// Tolerances and limits (`rtol`, `atol` must be scalar).
    pub options: Options,
}

/// The end of the last accepted step: t, y, f.
struct StepEnd<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    t: f64,
    y: OVector<f64, D>,
    f: OVector<f64, D>,
}

/// The accepted steps watched for events.
struct Watch<'e, 'a, D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    tracker: EventTracker<'e, 'a, D>,
    last: StepEnd<D>,
    /// A terminal event's time and state.
    stop: Option<(f64, OVector<f64, D>)>,
}

/// Adapts a system to `ode_solvers`, reporting the accepted steps to a [`Watch`].
struct Adapter<'s, 'w, 'e, 'a, S, D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    system: &'s S,
    watch: &'w mut Watch<'e, 'a, D>,
}

/// y(t) of the cubic Hermite interpolant through (a.t, a.y, a.f) and (b.t, b.y, b.f).
fn hermite3<D: Dim>(a: &StepEnd<D>, b: &StepEnd<D>, t: f64, out: &mut OVector<f64, D>)
where
    DefaultAllocator: Allocator<D>,
{
    let h = b.t - a.t;
    let s = (t - a.t) / h;
    let (s2, s3) = (s * s, s * s * s);
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = s3 - 2.0 * s2 + s;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = s3 - s2;
    out.copy_from(&a.y);
    out.scale_mut(h00);
    out.axpy(h10 * h, &a.f, 1.0);
    out.axpy(h01, &b.y, 1.0);
    out.axpy(h11 * h, &b.f, 1.0);
}

impl<D: Dim, S: OdeSystem<D>> ode_solvers::System<f64, OVector<f64, D>>
    for Adapter<'_, '_, '_, '_, S, D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    fn system(&self, t: f64, y: &OVector<f64, D>, dy: &mut OVector<f64, D>) {
        self.system.rhs(t, y, dy);
    }

    fn solout(&mut self, t: f64, y: &OVector<f64, D>, dy: &OVector<f64, D>) -> bool {
        let w = &mut *self.watch;
        let end = StepEnd {
            t,
            y: y.clone(),
            f: dy.clone(),
        };
        let last = &w.last;
        let stop = w
            .tracker
            .step(last.t, t, y, |tt, out| hermite3(last, &end, tt, out));
        if let Some(te) = stop {
            let mut ye = y.clone();
            hermite3(&w.last, &end, te, &mut ye);
            w.stop = Some((te, ye));
        }
        w.last = end;
        stop.is_some()
    }
}

impl Dopri5 {
    /// A Dormand–Prince solver with the given options.
    pub fn new(options: Options) -> Self {
        Dopri5 { options }
    }
}

/// The typed error for an `ode_solvers` failure at the last recorded state.
fn failure(e: OdeError, max_steps: usize, y: Vec<f64>) -> IntegrationError {
    match e {
        OdeError::StiffnessDetected { x } => IntegrationError::StiffnessDetected { t: x, y },
        OdeError::StepSizeUnderflow { x } => {
            IntegrationError::StepSizeUnderflow { t: x, h: 0.0, y }
        }
        OdeError::MaxNumStepReached { x, .. } => {
            IntegrationError::TooManySteps { max_steps, t: x, y }
        }
    }
}

impl Solver for Dopri5 {
    fn name(&self) -> &'static str {
        "dopri5"
    }

    fn options(&self) -> &Options {
        &self.options
    }

    fn solve_with_events<D: Dim, S: OdeSystem<D>>(
        &self,
        system: &S,
        t0: f64,
        y0: OVector<f64, D>,
        t_end: f64,
        events: &[Event<'_, D>],
    ) -> Result<Solution<D>, IntegrationError>
    where
        DefaultAllocator: Allocator<D> + Allocator<D, D>,
    {
        let o = &self.options;
        o.validate_problem(t0, t_end, y0.as_slice())?;
        let (crate::Tolerance::Scalar(rtol), crate::Tolerance::Scalar(atol)) = (&o.rtol, &o.atol)
        else {
            return Err(IntegrationError::InvalidInput(
                "dopri5 (ode_solvers) takes scalar rtol and atol only".into(),
            ));
        };
        // f(t0, y0) for the first step's interpolant, only when there are events to locate.
        let mut f0 = y0.clone();
        if !events.is_empty() {
            system.rhs(t0, &y0, &mut f0);
        }
        let mut watch = Watch {
            tracker: EventTracker::new(events, t0, &y0, (t_end - t0).signum(), o.event_tolerance),
            last: StepEnd {
                t: t0,
                y: y0.clone(),
                f: f0,
            },
            stop: None,
        };
        let adapter = Adapter {
            system,
            watch: &mut watch,
        };
        let span = t_end - t0;
        let max_steps = u32::try_from(o.max_steps).unwrap_or(u32::MAX);
        let mut solver = ode_solvers::Dopri5::from_param(
            adapter,
            t0,
            t_end,
            span,
            y0.clone(),
            *rtol,
            *atol,
            0.9,
            0.04,
            0.2,
            10.0,
            o.max_step.unwrap_or(span.abs()).min(span.abs()),
            // ode_solvers takes a given first step with its sign: point it along the span
            o.initial_step.map_or(0.0, |h| h.copysign(span)),
            max_steps,
            1000,
            // Sparse records every accepted step; the last record is the end point. (Dense output
            // with one interval of the whole span does not end at t_end in ode_solvers 0.6.)
            OutputType::Sparse,
        );
        let result = solver.integrate();
        let (ts, ys) = solver.results().get();
        let (mut ts, mut ys) = (ts.clone(), ys.clone());
        drop(solver);
        let last_y = ys.last().unwrap_or(&y0).as_slice().to_vec();
        let ode_stats = result.map_err(|e| failure(e, o.max_steps, last_y))?;
        let stats = Stats {
            rhs_evals: ode_stats.num_eval as usize + usize::from(!events.is_empty()),
            steps_accepted: ode_stats.accepted_steps as usize,
            steps_rejected: ode_stats.rejected_steps as usize,
            ..Stats::default()
        };
        let Watch { tracker, stop, .. } = watch;
        let stopped_by_event = stop.is_some();
        if let Some((te, ye)) = stop {
            let keep = ts.partition_point(|&t| (t - te) * span.signum() < 0.0);
            ts.truncate(keep);
            ys.truncate(keep);
            ts.push(te);
            ys.push(ye);
        }
        let (t_last, y_end) = (*ts.last().unwrap_or(&t0), ys.last().cloned().unwrap_or(y0));
        if y_end.iter().any(|v| !v.is_finite()) {
            return Err(IntegrationError::NonFiniteState {
                t: t_last,
                y: y_end.as_slice().to_vec(),
            });
        }
        let t_final = if stopped_by_event { t_last } else { t_end };
        Ok(Solution {
            t_end: t_final,
            y_end,
            t: if o.save_steps { ts } else { Vec::new() },
            y: if o.save_steps { ys } else { Vec::new() },
            events: tracker.hits,
            stopped_by_event,
            stats,
            dense: Vec::new(),
        })
    }
}
