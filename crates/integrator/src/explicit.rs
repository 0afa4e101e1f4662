//! The explicit path: Dormand–Prince 5(4) from `ode_solvers`, behind the same interface as
//! [`crate::Radau5`]. Its stiffness detection (Hairer's test) surfaces as
//! [`IntegrationError::StiffnessDetected`].

use crate::{IntegrationError, OdeSystem, Options, Solution, Stats};
use nalgebra::{DefaultAllocator, Dim, OVector, allocator::Allocator};
use ode_solvers::dop_shared::{IntegrationError as OdeError, OutputType};

/// Dormand–Prince 5(4) (explicit, adaptive, from `ode_solvers`). Scalar tolerances only.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Dopri5 {
    /// Tolerances and limits (`rtol`, `atol` must be scalar).
    pub options: Options,
}

struct Adapter<'s, S> {
    system: &'s S,
}

impl<D: Dim, S: OdeSystem<D>> ode_solvers::System<f64, OVector<f64, D>> for Adapter<'_, S>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    fn system(&self, t: f64, y: &OVector<f64, D>, dy: &mut OVector<f64, D>) {
        self.system.rhs(t, y, dy);
    }
}

impl Dopri5 {
    /// A Dormand–Prince solver with the given options.
    pub fn new(options: Options) -> Self {
        Dopri5 { options }
    }

    /// Integrates y' = f(t, y) from (t0, y0) to t_end.
    pub fn solve<D: Dim, S: OdeSystem<D>>(
        &self,
        system: &S,
        t0: f64,
        y0: OVector<f64, D>,
        t_end: f64,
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
        let span = t_end - t0;
        let max_steps = u32::try_from(o.max_steps).unwrap_or(u32::MAX);
        let mut solver = ode_solvers::Dopri5::from_param(
            Adapter { system },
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
            o.initial_step.unwrap_or(0.0),
            max_steps,
            1000,
            // Sparse records every accepted step; the last record is the end point. (Dense output
            // with one interval of the whole span does not end at t_end in ode_solvers 0.6.)
            OutputType::Sparse,
        );
        let result = solver.integrate();
        let (ts, ys) = solver.results().get();
        let last_y = || {
            ys.last()
                .map(|y| y.as_slice().to_vec())
                .unwrap_or_else(|| y0.as_slice().to_vec())
        };
        let ode_stats = match result {
            Ok(s) => s,
            Err(OdeError::StiffnessDetected { x }) => {
                return Err(IntegrationError::StiffnessDetected { t: x, y: last_y() });
            }
            Err(OdeError::StepSizeUnderflow { x }) => {
                return Err(IntegrationError::StepSizeUnderflow {
                    t: x,
                    h: 0.0,
                    y: last_y(),
                });
            }
            Err(OdeError::MaxNumStepReached { x, .. }) => {
                return Err(IntegrationError::TooManySteps {
                    max_steps: o.max_steps,
                    t: x,
                    y: last_y(),
                });
            }
        };
        let y_end = ys.last().cloned().unwrap_or_else(|| y0.clone());
        if y_end.iter().any(|v| !v.is_finite()) {
            return Err(IntegrationError::NonFiniteState {
                t: *ts.last().unwrap_or(&t0),
                y: last_y(),
            });
        }
        let stats = Stats {
            rhs_evals: ode_stats.num_eval as usize,
            steps_accepted: ode_stats.accepted_steps as usize,
            steps_rejected: ode_stats.rejected_steps as usize,
            ..Stats::default()
        };
        Ok(Solution {
            t_end,
            y_end,
            t: if o.save_steps { ts.clone() } else { Vec::new() },
            y: if o.save_steps { ys.clone() } else { Vec::new() },
            events: Vec::new(),
            stopped_by_event: false,
            stats,
            dense: Vec::new(),
        })
    }
}
