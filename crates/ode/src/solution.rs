//! What a solve returns: end state, recorded steps, dense output, events, statistics.

use crate::{EventHit, Stats};
use nalgebra::{DefaultAllocator, Dim, OVector, allocator::Allocator};

/// One step's collocation polynomial: y(t0 + θh) = y0 + Σ_j z_j ℓ_j(θ), θ ∈ [0, 1], where ℓ_j
/// are the Lagrange polynomials on the nodes {0, c1, c2, 1} for the nodes c_j.
#[derive(Clone, Debug)]
pub(crate) struct StepPolynomial<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    /// Step start.
    pub(crate) t0: f64,
    /// Step size.
    pub(crate) h: f64,
    /// State at the step start.
    pub(crate) y0: OVector<f64, D>,
    /// Stage increments z_j = Y_j - y0.
    pub(crate) z: [OVector<f64, D>; 3],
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

impl<D: Dim> StepPolynomial<D>
where
    DefaultAllocator: Allocator<D>,
{
    /// The state at time t (meant for t in [t0, t0 + h]; extrapolates outside).
    pub(crate) fn eval(&self, t: f64) -> OVector<f64, D> {
        let mut y = self.y0.clone();
        self.eval_into(t, &mut y);
        y
    }

    /// Like [`StepPolynomial::eval`], writing into `out` (no allocation).
    pub(crate) fn eval_into(&self, t: f64, out: &mut OVector<f64, D>) {
        let c = crate::tableau::RADAU5.tableau.c;
        let w = collocation_weights([c[0], c[1], c[2]], (t - self.t0) / self.h);
        out.copy_from(&self.y0);
        for (wj, zj) in w.iter().zip(&self.z) {
            out.axpy(*wj, zj, 1.0);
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

/// One step's dense output: the quintic Hermite interpolant of y, y' = f and y'' at both ends
/// (y'' by a central directional difference of f). With exact end data its error is O(h⁶) per
/// step, so the dense output carries the method's order 5 (the collocation polynomial of Radau
/// IIA, used for event location, is only O(h⁴): stage order 3).
#[derive(Clone, Debug)]
pub struct DenseStep<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    /// Step start.
    pub t0: f64,
    /// Step size.
    pub h: f64,
    /// y, y', y'' at the start.
    pub y0: OVector<f64, D>,
    /// f(t0, y0).
    pub f0: OVector<f64, D>,
    /// y''(t0).
    pub a0: OVector<f64, D>,
    /// y at the end.
    pub y1: OVector<f64, D>,
    /// f at the end.
    pub f1: OVector<f64, D>,
    /// y'' at the end.
    pub a1: OVector<f64, D>,
}

impl<D: Dim> DenseStep<D>
where
    DefaultAllocator: Allocator<D>,
{
    /// The state at time t (meant for t in the step).
    pub fn eval(&self, t: f64) -> OVector<f64, D> {
        let h = self.h;
        let w = hermite5((t - self.t0) / h);
        let mut y = self.y0.scale(w[0]);
        y.axpy(w[1] * h, &self.f0, 1.0);
        y.axpy(w[2] * h * h, &self.a0, 1.0);
        y.axpy(w[3] * h * h, &self.a1, 1.0);
        y.axpy(w[4] * h, &self.f1, 1.0);
        y.axpy(w[5], &self.y1, 1.0);
        y
    }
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
    /// Dense output of every step, when `dense_output` is set (implicit method only).
    pub dense: Vec<DenseStep<D>>,
}

impl<D: Dim> Solution<D>
where
    DefaultAllocator: Allocator<D>,
{
    /// The state at any time in the integrated span, from the dense output (None outside it or
    /// when `dense_output` was off).
    pub fn eval(&self, t: f64) -> Option<OVector<f64, D>> {
        let first = self.dense.first()?;
        let forward = first.h > 0.0;
        let idx = self.dense.partition_point(|s| {
            if forward {
                s.t0 + s.h < t
            } else {
                s.t0 + s.h > t
            }
        });
        let seg = self.dense.get(idx)?;
        let inside = if forward {
            t >= first.t0 && t <= seg.t0 + seg.h
        } else {
            t <= first.t0 && t >= seg.t0 + seg.h
        };
        inside.then(|| seg.eval(t))
    }
}
