//! Events: roots of g(t, y) along a solution, located on each accepted step by Brent's method on
//! the method's own interpolant of that step. Every [`crate::Solver`] reports its steps to one
//! [`EventTracker`], so events behave the same whatever the method.

use crate::roots::brent;
use nalgebra::{DefaultAllocator, Dim, OVector, allocator::Allocator};

/// Event search direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Direction {
    /// g goes from negative to positive.
    Rising,
    /// g goes from positive to negative.
    Falling,
    /// Either.
    #[default]
    Either,
}

impl Direction {
    /// Whether g going from `g0` to `g1` over a step is a crossing in this direction.
    fn crosses(self, g0: f64, g1: f64) -> bool {
        let rising = g0 < 0.0 && g1 >= 0.0;
        let falling = g0 > 0.0 && g1 <= 0.0;
        match self {
            Direction::Rising => rising,
            Direction::Falling => falling,
            Direction::Either => rising || falling,
        }
    }
}

/// An event function g(t, y).
pub type EventFn<'a, D> = Box<dyn Fn(f64, &OVector<f64, D>) -> f64 + 'a>;

/// An event: a root of g(t, y), located to the solver's `event_tolerance` through the step's
/// interpolant. A terminal event ends the integration there.
pub struct Event<'a, D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    /// The event function.
    pub g: EventFn<'a, D>,
    /// Which sign changes count.
    pub direction: Direction,
    /// Stop the integration at the first occurrence.
    pub terminal: bool,
}

impl<'a, D: Dim> Event<'a, D>
where
    DefaultAllocator: Allocator<D>,
{
    /// A non-terminal event on any sign change of g.
    pub fn new(g: impl Fn(f64, &OVector<f64, D>) -> f64 + 'a) -> Self {
        Event {
            g: Box::new(g),
            direction: Direction::Either,
            terminal: false,
        }
    }
    /// Sets the direction.
    pub fn direction(mut self, d: Direction) -> Self {
        self.direction = d;
        self
    }
    /// Makes the event terminal.
    pub fn terminal(mut self) -> Self {
        self.terminal = true;
        self
    }
}

/// An event occurrence.
#[derive(Clone, Debug)]
pub struct EventHit<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    /// Index of the event in the list given to the solver.
    pub index: usize,
    /// Time of the root.
    pub t: f64,
    /// State there.
    pub y: OVector<f64, D>,
}

/// Watches the sign of every event function from step to step.
pub(crate) struct EventTracker<'e, 'a, D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    events: &'e [Event<'a, D>],
    g_prev: Vec<f64>,
    /// +1 forward in time, -1 backward.
    posneg: f64,
    tolerance: f64,
    /// Occurrences so far, in time order.
    pub hits: Vec<EventHit<D>>,
}

impl<'e, 'a, D: Dim> EventTracker<'e, 'a, D>
where
    DefaultAllocator: Allocator<D>,
{
    /// A tracker starting at (t0, y0).
    pub fn new(
        events: &'e [Event<'a, D>],
        t0: f64,
        y0: &OVector<f64, D>,
        posneg: f64,
        tolerance: f64,
    ) -> Self {
        EventTracker {
            g_prev: events.iter().map(|e| (e.g)(t0, y0)).collect(),
            events,
            posneg,
            tolerance,
            hits: Vec::new(),
        }
    }

    /// Checks the accepted step [t_old, t_new] that ends at y_new, with `interp(t, out)` the
    /// step's interpolant. Records every crossing and returns the time of the earliest terminal
    /// one, if any (later occurrences in the step are dropped).
    pub fn step(
        &mut self,
        t_old: f64,
        t_new: f64,
        y_new: &OVector<f64, D>,
        interp: impl Fn(f64, &mut OVector<f64, D>),
    ) -> Option<f64> {
        if self.events.is_empty() {
            return None;
        }
        let mut stop: Option<f64> = None;
        let first_new = self.hits.len();
        for (idx, ev) in self.events.iter().enumerate() {
            let g1 = (ev.g)(t_new, y_new);
            let g0 = std::mem::replace(&mut self.g_prev[idx], g1);
            if !ev.direction.crosses(g0, g1) {
                continue;
            }
            let mut yy = y_new.clone();
            let g = |t: f64| {
                interp(t, &mut yy);
                (ev.g)(t, &yy)
            };
            let Some(root) = brent(g, t_old, t_new, g0, g1, self.tolerance, 200) else {
                continue;
            };
            interp(root.x, &mut yy);
            self.hits.push(EventHit {
                index: idx,
                t: root.x,
                y: yy.clone(),
            });
            if ev.terminal && stop.is_none_or(|t| (root.x - t) * self.posneg < 0.0) {
                stop = Some(root.x);
            }
        }
        let posneg = self.posneg;
        self.hits[first_new..].sort_by(|a, b| {
            if posneg > 0.0 {
                a.t.total_cmp(&b.t)
            } else {
                b.t.total_cmp(&a.t)
            }
        });
        if let Some(te) = stop {
            self.hits.retain(|e| (e.t - te) * posneg <= 0.0);
        }
        stop
    }
}
