//! Work-counted evaluations of a system (the right-hand side and its Jacobian, analytic or by
//! forward differences) and the scaled RMS norm, shared by the implicit methods.

use crate::{OdeSystem, Stats};
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// Counts right-hand-side evaluations of a system.
pub(crate) struct Counted<'s, S> {
    pub(crate) system: &'s S,
    pub(crate) stats: Stats,
}

impl<S> Counted<'_, S> {
    pub(crate) fn rhs<D: Dim>(
        &mut self,
        t: f64,
        y: &OVector<f64, D>,
        dy: &mut OVector<f64, D>,
    ) -> bool
    where
        S: OdeSystem<D>,
        DefaultAllocator: Allocator<D> + Allocator<D, D>,
    {
        self.stats.rhs_evals += 1;
        self.system.rhs(t, y, dy);
        dy.iter().all(|v| v.is_finite())
    }

    pub(crate) fn jacobian<D: Dim>(
        &mut self,
        t: f64,
        y: &mut OVector<f64, D>,
        f0: &OVector<f64, D>,
        scratch: &mut OVector<f64, D>,
        jac: &mut OMatrix<f64, D, D>,
    ) -> bool
    where
        S: OdeSystem<D>,
        DefaultAllocator: Allocator<D> + Allocator<D, D>,
    {
        self.stats.jacobian_evals += 1;
        if self.system.has_jacobian() {
            self.system.jacobian(t, y, jac);
        } else {
            // forward differences, δ_j = √(ε_mach max(1e-5, |y_j|)) (RADAU5's choice)
            for j in 0..y.len() {
                let saved = y[j];
                let delta = (f64::EPSILON * saved.abs().max(1e-5)).sqrt();
                y[j] = saved + delta;
                self.stats.rhs_evals_jacobian += 1;
                self.system.rhs(t, y, scratch);
                y[j] = saved;
                for i in 0..y.len() {
                    jac[(i, j)] = (scratch[i] - f0[i]) / delta;
                }
            }
        }
        match self.system.band() {
            // only the band is read (and written, by a banded system): O(N·bandwidth)
            Some(b) => (0..y.len()).all(|j| {
                let rows = j.saturating_sub(b.upper)..(j + b.lower + 1).min(y.len());
                rows.into_iter().all(|i| jac[(i, j)].is_finite())
            }),
            None => jac.iter().all(|v| v.is_finite()),
        }
    }
}

/// √(Σ (v_i/s_i)²/n), the norm of the error tests (Hairer & Wanner, *Solving ODEs II*, §IV.8).
#[inline]
pub(crate) fn rms_norm<D: Dim>(v: &OVector<f64, D>, scal: &OVector<f64, D>) -> f64
where
    DefaultAllocator: Allocator<D>,
{
    let n = v.len() as f64;
    (v.iter()
        .zip(scal.iter())
        .map(|(x, s)| (x / s) * (x / s))
        .sum::<f64>()
        / n)
        .sqrt()
}

/// The Newton stopping tolerance on the scaled increment, max(10 ε/rtol, min(0.03, √rtol))
/// (RADAU5's FNEWT, Hairer & Wanner, *Solving ODEs II*, §IV.8; `ode15s` uses the same).
#[inline]
pub(crate) fn newton_tolerance(rtol_min: f64) -> f64 {
    (10.0 * f64::EPSILON / rtol_min).max(0.03f64.min(rtol_min.sqrt()))
}

/// √(Σ (v_i w_i)²/n) with weights w_i = 1/s_i: [`rms_norm`] with the divisions done once per
/// step (CVODE's weighted RMS norm, SUNDIALS §2.1).
#[inline]
pub(crate) fn weighted_rms<D: Dim>(v: &OVector<f64, D>, weight: &OVector<f64, D>) -> f64
where
    DefaultAllocator: Allocator<D>,
{
    let sum: f64 = v
        .iter()
        .zip(weight.iter())
        .map(|(x, w)| (x * w) * (x * w))
        .sum();
    (sum / v.len() as f64).sqrt()
}
