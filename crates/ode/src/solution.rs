//! What a solve returns: end state, recorded steps, dense output, events, statistics.

use crate::{EventHit, Stats};
use nalgebra::{DefaultAllocator, Dim, OVector, allocator::Allocator};

/// One step's dense output: the collocation polynomial of Radau IIA through the step start and
/// its three stage values, y(t0 + θh) = y0 + Σ_j z_j ℓ_j(θ), with ℓ_j the Lagrange polynomials on
/// the nodes {0, c1, c2, 1} (Hairer & Wanner, *Solving ODEs II*, §IV.8, as RADAU5's CONTR5).
///
/// It is built from the method's own stage solution, so it inherits the method's stability on
/// stiff components: no derivative data enter it, which a Hermite interpolant would multiply by
/// h|λ| (and h²|λ|² for second derivatives) on a stiff component. Its local error is O(h⁴)
/// (stage order 3): between the step ends it is accurate to about the tolerance, at the step
/// ends it is the method's solution itself.
#[derive(Clone, Debug)]
pub struct DenseStep<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    /// Step start.
    pub t0: f64,
    /// Step size (the polynomial's own step).
    pub h: f64,
    /// Where the output of this step ends: t0 + h, or a terminal event's time inside it.
    pub t_end: f64,
    /// State at the step start.
    pub y0: OVector<f64, D>,
    /// Stage increments z_j = Y_j - y0.
    pub z: [OVector<f64, D>; 3],
}

/// Weights ℓ_j(θ), j = 1..3, of the cubic through (0, 0), (c1, z1), (c2, z2), (1, z3).
#[inline]
pub(crate) fn collocation_weights(c: [f64; 3], theta: f64) -> [f64; 3] {
    let nodes = [0.0, c[0], c[1], c[2]];
    let mut w = [0.0; 3];
    for (j, wj) in w.iter_mut().enumerate() {
        let xj = nodes[j + 1];
        let mut l = 1.0;
        for (m, &xm) in nodes.iter().enumerate() {
            if m != j + 1 {
                l *= (theta - xm) / (xj - xm);
            }
        }
        *wj = l;
    }
    w
}

impl<D: Dim> DenseStep<D>
where
    DefaultAllocator: Allocator<D>,
{
    /// The state at time t (meant for t in the step; extrapolates outside).
    pub fn eval(&self, t: f64) -> OVector<f64, D> {
        let mut y = self.y0.clone();
        self.eval_into(t, &mut y);
        y
    }

    /// Like [`DenseStep::eval`], writing into `out` (no allocation).
    pub fn eval_into(&self, t: f64, out: &mut OVector<f64, D>) {
        let c = crate::tableau::RADAU5.tableau.c;
        let w = collocation_weights([c[0], c[1], c[2]], (t - self.t0) / self.h);
        out.copy_from(&self.y0);
        for (wj, zj) in w.iter().zip(&self.z) {
            out.axpy(*wj, zj, 1.0);
        }
    }
}

/// One step's dense output of [`crate::Bdf`]: the polynomial of degree k that interpolates the
/// last k + 1 solution values on the step's equal spacing h, in Newton's backward-difference
/// form y(t₁ + s h) = Σⱼ₌₀ᵏ ∇ʲy₁ Πₘ₌₀ʲ⁻¹ (s + m)/(m + 1) (Hairer, Nørsett & Wanner, *Solving
/// ODEs I*, §III.1, eq. (1.5); Shampine & Reichelt 1997 §2.3). It is the polynomial the method's
/// predictor extrapolates, so its error on [t0, t1] is of the method's order.
#[derive(Clone, Debug)]
pub struct BdfStep<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    /// Step start.
    pub t0: f64,
    /// Step end (the node of ∇⁰y).
    pub t1: f64,
    /// Where the output of this step ends: t1, or a terminal event's time inside it.
    pub t_end: f64,
    /// The spacing of the differences.
    pub h: f64,
    /// ∇ʲy at t1, j = 0 … k.
    pub diffs: Vec<OVector<f64, D>>,
}

/// Writes Σⱼ ∇ʲy Πₘ₌₀ʲ⁻¹ (t - (t1 - m h))/((m + 1) h) into `out` (see [`BdfStep`]).
#[inline]
pub(crate) fn interpolate_differences<D: Dim>(
    diffs: &[OVector<f64, D>],
    t1: f64,
    h: f64,
    t: f64,
    out: &mut OVector<f64, D>,
) where
    DefaultAllocator: Allocator<D>,
{
    out.copy_from(&diffs[0]);
    let mut p = 1.0;
    for (m, dj) in diffs.iter().enumerate().skip(1) {
        let m0 = (m - 1) as f64;
        p *= (t - (t1 - m0 * h)) / ((m0 + 1.0) * h);
        out.axpy(p, dj, 1.0);
    }
}

impl<D: Dim> BdfStep<D>
where
    DefaultAllocator: Allocator<D>,
{
    /// The state at time t (meant for t in the step; extrapolates outside).
    pub fn eval(&self, t: f64) -> OVector<f64, D> {
        let mut y = self.diffs[0].clone();
        interpolate_differences(&self.diffs, self.t1, self.h, t, &mut y);
        y
    }
}

/// One step's dense output, of the method that took it.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub enum DenseSegment<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    /// Radau IIA's collocation polynomial.
    Radau(DenseStep<D>),
    /// BDF's backward-difference polynomial.
    Bdf(BdfStep<D>),
}

impl<D: Dim> DenseSegment<D>
where
    DefaultAllocator: Allocator<D>,
{
    /// Step start.
    pub fn t0(&self) -> f64 {
        match self {
            DenseSegment::Radau(s) => s.t0,
            DenseSegment::Bdf(s) => s.t0,
        }
    }
    /// Where the output of this step ends.
    pub fn t_end(&self) -> f64 {
        match self {
            DenseSegment::Radau(s) => s.t_end,
            DenseSegment::Bdf(s) => s.t_end,
        }
    }
    /// The state at time t (meant for t in the step).
    pub fn eval(&self, t: f64) -> OVector<f64, D> {
        match self {
            DenseSegment::Radau(s) => s.eval(t),
            DenseSegment::Bdf(s) => s.eval(t),
        }
    }
}

/// Quintic Hermite basis on θ ∈ [0, 1]: the weights of y0, h y0', h² y0'', h² y1'', h y1', y1
/// in the polynomial of degree 5 that matches value, first and second derivative at both ends
/// of a step of size h (interpolation error O(h⁶) for smooth data).
#[inline]
pub fn hermite5(t: f64) -> [f64; 6] {
    let t2 = t * t;
    let t3 = t2 * t;
    let t4 = t3 * t;
    let t5 = t4 * t;
    [
        1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5,
        t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5,
        0.5 * t2 - 1.5 * t3 + 1.5 * t4 - 0.5 * t5,
        0.5 * t3 - t4 + 0.5 * t5,
        -4.0 * t3 + 7.0 * t4 - 3.0 * t5,
        10.0 * t3 - 15.0 * t4 + 6.0 * t5,
    ]
}

/// The result of a solve.
#[derive(Clone, Debug)]
pub struct Solution<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    /// Where the integration ended (the end point, or a terminal event's time).
    pub t_end: f64,
    /// The state there.
    pub y_end: OVector<f64, D>,
    /// Accepted step times (with the start), when `save_steps` is set.
    pub t: Vec<f64>,
    /// States at those times.
    pub y: Vec<OVector<f64, D>>,
    /// Event occurrences, in time order.
    pub events: Vec<EventHit<D>>,
    /// Whether a terminal event stopped the integration.
    pub stopped_by_event: bool,
    /// Work counters.
    pub stats: Stats,
    /// Dense output of every step, when `dense_output` is set (implicit methods only).
    pub dense: Vec<DenseSegment<D>>,
}

impl<D: Dim> Solution<D>
where
    DefaultAllocator: Allocator<D>,
{
    /// An empty solution at (t0, y0), holding the start as the first recorded step when
    /// `save_steps` is set.
    pub(crate) fn start(t0: f64, y0: &OVector<f64, D>, save_steps: bool) -> Self {
        Solution {
            t_end: t0,
            y_end: y0.clone(),
            t: if save_steps { vec![t0] } else { Vec::new() },
            y: if save_steps {
                vec![y0.clone()]
            } else {
                Vec::new()
            },
            events: Vec::new(),
            stopped_by_event: false,
            stats: Stats::default(),
            dense: Vec::new(),
        }
    }

    /// Ends the solution at (t, y) with the work `stats`; a terminal event's point is recorded
    /// as the last step when `save_steps` is set.
    #[inline]
    pub(crate) fn finish(
        &mut self,
        t: f64,
        y: OVector<f64, D>,
        by_event: bool,
        save_steps: bool,
        stats: Stats,
    ) {
        if by_event && save_steps {
            self.t.push(t);
            self.y.push(y.clone());
        }
        self.t_end = t;
        self.y_end = y;
        self.stopped_by_event = by_event;
        self.stats = stats;
    }

    /// The state at any time in the integrated span, from the dense output (None outside it or
    /// when `dense_output` was off).
    pub fn eval(&self, t: f64) -> Option<OVector<f64, D>> {
        let first = self.dense.first()?;
        let forward = self.dense.last()?.t_end() >= first.t0();
        let idx = self.dense.partition_point(|s| {
            if forward {
                s.t_end() < t
            } else {
                s.t_end() > t
            }
        });
        let seg = self.dense.get(idx)?;
        let inside = if forward {
            t >= first.t0() && t <= seg.t_end()
        } else {
            t <= first.t0() && t >= seg.t_end()
        };
        inside.then(|| seg.eval(t))
    }
}
