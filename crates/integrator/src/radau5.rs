//! Radau IIA of order 5 with adaptive steps, in the design of Hairer's RADAU5 (Hairer & Wanner,
//! *Solving ODEs II*, §IV.8): simplified Newton iterations on the transformed stage system (one
//! real and one complex n×n factorization per step size), Jacobian reuse while the Newton
//! contraction is fast, LU reuse while the step size barely changes, the (I - hγ0 J)⁻¹-filtered
//! embedded error estimate, and Gustafsson's predictive step-size controller.
//!
//! Written from the book's description; the control constants are the book's defaults, and the
//! transformation T of the stage system has RADAU5's normalization (the Newton test is taken in
//! the transformed coordinates; see `tableau`).

use crate::linalg::Lu;
use crate::solution::{
    DenseStep, Direction, Event, EventHit, Solution, StepPolynomial, collocation_weights,
};
use crate::tableau::RADAU5;
use crate::{IntegrationError, OdeSystem, Options, Stats};
use nalgebra::{Complex, DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// Radau IIA (order 5) solver and its control parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Radau5 {
    /// Tolerances, step limits, output options.
    pub options: Options,
    /// Maximum Newton iterations per step (RADAU5 NIT, default 7).
    pub max_newton: usize,
    /// Safety factor of the step-size controller (default 0.9).
    pub safety: f64,
    /// Recompute the Jacobian only when the Newton contraction θ exceeds this (default 0.001).
    pub jacobian_reuse: f64,
    /// Keep step size and LU when h_new/h lies in [quot1, quot2] (default [1, 1.2]).
    pub keep_step: (f64, f64),
    /// Step-size ratio limits h_new/h ∈ [1/facl, 1/facr] (default 1/5 … 8).
    pub step_ratio: (f64, f64),
    /// Gustafsson's predictive controller (default on); off: classical.
    pub predictive: bool,
    /// Constant step size with no error control (for convergence studies); the Newton
    /// iteration then runs to the tolerance implied by `rtol`, and its failure is an error.
    pub fixed_step: Option<f64>,
    /// How the requested tolerances become the local error tolerances (default RADAU5's).
    pub tolerance_mapping: ToleranceMapping,
}

/// How requested tolerances map to the tolerances of the embedded error estimate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ToleranceMapping {
    /// RADAU5's rtol' = 0.1 rtol^{2/3}, atol' = rtol' atol/rtol (Hairer & Wanner, *Solving
    /// ODEs II*, §IV.8): the embedded estimate is of order 3, and this mapping makes the global
    /// error roughly proportional to rtol; it is looser than rtol below rtol ≈ 1e-3 (at
    /// rtol = 1e-10 the local tolerance is 2e-8). Work counts compare with RADAU5's.
    #[default]
    Radau5,
    /// rtol' = rtol, atol' = atol: the requested tolerance bounds the local error estimate
    /// itself. More steps, and the global error stays within about one digit of rtol on every
    /// problem of the test set.
    Direct,
}

impl Default for Radau5 {
    fn default() -> Self {
        Radau5 {
            options: Options::default(),
            max_newton: 7,
            safety: 0.9,
            jacobian_reuse: 0.001,
            keep_step: (1.0, 1.2),
            step_ratio: (0.2, 8.0),
            predictive: true,
            fixed_step: None,
            tolerance_mapping: ToleranceMapping::Radau5,
        }
    }
}

/// Counts right-hand-side evaluations of a system.
struct Counted<'s, S> {
    system: &'s S,
    stats: Stats,
}

impl<S> Counted<'_, S> {
    fn rhs<D: Dim>(&mut self, t: f64, y: &OVector<f64, D>, dy: &mut OVector<f64, D>) -> bool
    where
        S: OdeSystem<D>,
        DefaultAllocator: Allocator<D> + Allocator<D, D>,
    {
        self.stats.rhs_evals += 1;
        self.system.rhs(t, y, dy);
        dy.iter().all(|v| v.is_finite())
    }

    /// y'' = (∂f/∂y) f + ∂f/∂t along the solution, by a central difference in the direction
    /// (1, f): (f(t + δ, y + δ f) - f(t - δ, y - δ f))/(2δ), δ = ε^{1/3} (1 + ‖y‖∞)/(1 + ‖f‖∞)
    /// (two evaluations, counted in `rhs_evals`). Used for the quintic dense output.
    fn second_derivative<D: Dim>(
        &mut self,
        t: f64,
        y: &OVector<f64, D>,
        f: &OVector<f64, D>,
    ) -> Option<OVector<f64, D>>
    where
        S: OdeSystem<D>,
        DefaultAllocator: Allocator<D> + Allocator<D, D>,
    {
        let ny = y.amax();
        let nf = f.amax();
        let delta = f64::EPSILON.cbrt() * (1.0 + ny) / (1.0 + nf);
        let mut yp = y.clone();
        yp.axpy(delta, f, 1.0);
        let mut ym = y.clone();
        ym.axpy(-delta, f, 1.0);
        let mut fp = y.clone();
        let mut fm = y.clone();
        let ok = self.rhs(t + delta, &yp, &mut fp) && self.rhs(t - delta, &ym, &mut fm);
        ok.then(|| (fp - fm) / (2.0 * delta))
    }

    fn jacobian<D: Dim>(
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
        jac.iter().all(|v| v.is_finite())
    }
}

/// dst_i = Σ_j m_ij src_j for the three stage vectors (the T and T⁻¹ transformations).
fn transform<D: Dim>(
    m: &nalgebra::Matrix3<f64>,
    src: &[OVector<f64, D>; 3],
    dst: &mut [OVector<f64, D>; 3],
) where
    DefaultAllocator: Allocator<D>,
{
    let [d0, d1, d2] = dst;
    for r in 0..src[0].len() {
        let (a, b, c) = (src[0][r], src[1][r], src[2][r]);
        d0[r] = m[(0, 0)] * a + m[(0, 1)] * b + m[(0, 2)] * c;
        d1[r] = m[(1, 0)] * a + m[(1, 1)] * b + m[(1, 2)] * c;
        d2[r] = m[(2, 0)] * a + m[(2, 1)] * b + m[(2, 2)] * c;
    }
}

fn rms_norm<D: Dim>(v: &OVector<f64, D>, scal: &OVector<f64, D>) -> f64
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

impl Radau5 {
    /// A solver with the given options and the book's default controls.
    pub fn new(options: Options) -> Self {
        Radau5 {
            options,
            ..Radau5::default()
        }
    }

    /// Integrates y' = f(t, y) from (t0, y0) to t_end (either direction).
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
        self.solve_with_events(system, t0, y0, t_end, &[])
    }

    /// Integrates with event location (see [`Event`]).
    pub fn solve_with_events<D: Dim, S: OdeSystem<D>>(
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
        let opts = &self.options;
        let n = y0.len();
        opts.validate_problem(t0, t_end, y0.as_slice())?;
        let k = &*RADAU5;
        let c = k.tableau.c;
        let (c1, c2) = (c[0], c[1]);
        let uround = f64::EPSILON;
        let posneg = (t_end - t0).signum();
        let hmax = opts
            .max_step
            .unwrap_or(f64::INFINITY)
            .min((t_end - t0).abs());
        let (dim, _) = y0.shape_generic();
        let zeros = || OVector::<f64, D>::zeros_generic(dim, nalgebra::Const::<1>);
        // RADAU5's tolerance transformation: rtol' = 0.1 rtol^{2/3}, atol' = rtol' atol/rtol.
        let mut rtol_t = zeros();
        let mut atol_t = zeros();
        for i in 0..n {
            let r = opts.rtol.get(i);
            let rt = match self.tolerance_mapping {
                ToleranceMapping::Radau5 => 0.1 * r.powf(2.0 / 3.0),
                ToleranceMapping::Direct => r,
            };
            rtol_t[i] = rt;
            atol_t[i] = rt * opts.atol.get(i) / r;
        }
        let rtol_min = rtol_t.iter().cloned().fold(f64::INFINITY, f64::min);
        let fnewt = (10.0 * uround / rtol_min).max(0.03f64.min(rtol_min.sqrt()));
        let nit = self.max_newton;
        let (facl, facr) = (1.0 / self.step_ratio.0, 1.0 / self.step_ratio.1);
        let safe = self.safety;
        let thet = self.jacobian_reuse;
        let (quot1, quot2) = self.keep_step;
        let cfac = safe * (1 + 2 * nit) as f64;

        let mut counted = Counted {
            system,
            stats: Stats::default(),
        };
        let mut x = t0;
        let mut y = y0;
        let mut f0 = zeros();
        let mut scratch = zeros();
        if !counted.rhs(x, &y, &mut f0) {
            return Err(IntegrationError::NonFiniteState {
                t: x,
                y: y.as_slice().to_vec(),
            });
        }
        // Dense output: y'' at the start of the current step, and f at its end once known.
        let mut a0 = zeros();
        let mut f_next: Option<OVector<f64, D>> = None;
        if opts.dense_output {
            a0 = counted.second_derivative(x, &y, &f0).ok_or_else(|| {
                IntegrationError::NonFiniteState {
                    t: x,
                    y: y.as_slice().to_vec(),
                }
            })?;
        }
        let mut scal = zeros();
        let update_scal = |scal: &mut OVector<f64, D>, y: &OVector<f64, D>| {
            for i in 0..n {
                scal[i] = atol_t[i] + rtol_t[i] * y[i].abs();
            }
        };
        update_scal(&mut scal, &y);

        let fixed = self.fixed_step;
        if let Some(hf) = fixed.filter(|h| !(h.is_finite() && *h > 0.0)) {
            return Err(IntegrationError::InvalidInput(format!(
                "fixed_step must be > 0, got {hf}"
            )));
        }
        let mut h = fixed.or(opts.initial_step).unwrap_or(1e-6).min(hmax) * posneg;
        let mut last = false;
        if (x + h * 1.0001 - t_end) * posneg >= 0.0 {
            h = t_end - x;
            last = true;
        }
        let mut jac: OMatrix<f64, D, D> = OMatrix::zeros_generic(dim, dim);
        // γ̂/h I - J and (α + iβ)/h I - J, factored in place
        let mut lu_real = Lu::<f64, D>::new(dim);
        let mut lu_complex = Lu::<Complex<f64>, D>::new(dim);
        let (mut need_jac, mut need_lu) = (true, true);
        let mut caljac = false;
        let mut first = true;
        let mut reject = false;
        let mut faccon = 1.0f64;
        let mut theta;
        let (mut hacc, mut erracc) = (h, 1e-2);
        let mut z = [zeros(), zeros(), zeros()];
        let mut w = [zeros(), zeros(), zeros()];
        let mut fz = [zeros(), zeros(), zeros()];
        let mut dz = [zeros(), zeros(), zeros()];
        // The last accepted step's collocation polynomial (valid once `first` is false): source
        // of the Newton starting values and of dense output. Allocated once, copied into.
        let mut step = StepPolynomial {
            t0,
            h,
            y0: zeros(),
            z: [zeros(), zeros(), zeros()],
        };
        let mut f2 = zeros();
        let mut cont = zeros();
        let mut cplx = OVector::<Complex<f64>, D>::zeros_generic(dim, nalgebra::Const::<1>);
        let mut yst = zeros();
        let mut consecutive_failures = 0usize;

        let mut sol = Solution {
            t_end: t0,
            y_end: y.clone(),
            t: Vec::new(),
            y: Vec::new(),
            events: Vec::new(),
            stopped_by_event: false,
            stats: Stats::default(),
            dense: Vec::new(),
        };
        if opts.save_steps {
            sol.t.push(x);
            sol.y.push(y.clone());
        }
        let mut g_prev: Vec<f64> = events.iter().map(|e| (e.g)(x, &y)).collect();

        let fail_state = |y: &OVector<f64, D>| y.as_slice().to_vec();

        loop {
            let attempts = counted.stats.steps_accepted
                + counted.stats.steps_rejected
                + counted.stats.newton_failures;
            if attempts >= opts.max_steps {
                return Err(IntegrationError::TooManySteps {
                    max_steps: opts.max_steps,
                    t: x,
                    y: fail_state(&y),
                });
            }
            if h.abs() <= opts.min_step.max(10.0 * uround * x.abs()) || h.abs() < f64::MIN_POSITIVE
            {
                return Err(IntegrationError::StepSizeUnderflow {
                    t: x,
                    h,
                    y: fail_state(&y),
                });
            }
            if need_jac {
                if !counted.jacobian(x, &mut y, &f0, &mut scratch, &mut jac) {
                    return Err(IntegrationError::NonFiniteState {
                        t: x,
                        y: fail_state(&y),
                    });
                }
                caljac = true;
                need_jac = false;
                need_lu = true;
            }
            if need_lu {
                let fac1 = k.gamma / h;
                let (alphn, betan) = (k.alpha / h, k.beta / h);
                counted.stats.lu_decompositions += 1;
                let diag = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };
                let ok_real = lu_real.factor(|i, j| fac1 * diag(i, j) - jac[(i, j)]);
                let ok_complex = ok_real
                    && lu_complex.factor(|i, j| {
                        Complex::new(alphn * diag(i, j) - jac[(i, j)], betan * diag(i, j))
                    });
                if !ok_complex {
                    consecutive_failures += 1;
                    if consecutive_failures > 5 {
                        return Err(IntegrationError::SingularMatrix {
                            t: x,
                            y: fail_state(&y),
                        });
                    }
                    h *= 0.5;
                    last = false;
                    continue;
                }
                need_lu = false;
            }
            let (l1, l2) = (&lu_real, &lu_complex);
            let fac1 = k.gamma / h;
            let (alphn, betan) = (k.alpha / h, k.beta / h);

            // Starting values: extrapolate the previous step's collocation polynomial.
            if first {
                for zi in z.iter_mut() {
                    zi.fill(0.0);
                }
            } else {
                let p = &step;
                for i in 0..3 {
                    let theta_i = 1.0 + c[i] * h / p.h;
                    let wgt = collocation_weights([c1, c2, 1.0], theta_i);
                    z[i].copy_from(&p.z[0]);
                    z[i].scale_mut(wgt[0]);
                    z[i].axpy(wgt[1], &p.z[1], 1.0);
                    z[i].axpy(wgt[2], &p.z[2], 1.0);
                    z[i].axpy(-1.0, &p.z[2], 1.0);
                }
            }
            transform(&k.t_inv, &z, &mut w);

            // Simplified Newton iteration.
            faccon = faccon.max(uround).powf(0.8);
            theta = thet.abs();
            let mut newt = 0usize;
            let mut dynold = 0.0f64;
            let mut thqold = 0.0f64;
            let mut newton_failed = false;
            let mut hhfac = 0.5;
            loop {
                if newt >= nit {
                    newton_failed = true;
                    break;
                }
                let mut finite = true;
                for i in 0..3 {
                    yst.copy_from(&y);
                    yst += &z[i];
                    finite &= counted.rhs(x + c[i] * h, &yst, &mut fz[i]);
                }
                if !finite {
                    newton_failed = true;
                    break;
                }
                // transformed right-hand sides minus the linear part
                transform(&k.t_inv, &fz, &mut dz);
                for r in 0..n {
                    dz[0][r] -= fac1 * w[0][r];
                    let re = dz[1][r] - alphn * w[1][r] + betan * w[2][r];
                    let im = dz[2][r] - betan * w[1][r] - alphn * w[2][r];
                    cplx[r] = Complex::new(re, im);
                }
                l1.solve_mut(&mut dz[0]);
                l2.solve_mut(&mut cplx);
                counted.stats.linear_solves += 1;
                for r in 0..n {
                    dz[1][r] = cplx[r].re;
                    dz[2][r] = cplx[r].im;
                }
                newt += 1;
                counted.stats.newton_iterations += 1;
                let dyno =
                    ((0..3).map(|i| rms_norm(&dz[i], &scal).powi(2)).sum::<f64>() / 3.0).sqrt();
                if !dyno.is_finite() {
                    newton_failed = true;
                    break;
                }
                if newt > 1 && newt < nit {
                    let thq = dyno / dynold;
                    theta = if newt == 2 {
                        thq
                    } else {
                        (thq * thqold).sqrt()
                    };
                    thqold = thq;
                    if theta < 0.99 {
                        faccon = theta / (1.0 - theta);
                        let dyth = faccon * dyno * theta.powi((nit - 1 - newt) as i32) / fnewt;
                        if dyth >= 1.0 {
                            let qnewt = dyth.clamp(1e-4, 20.0);
                            hhfac = 0.8 * qnewt.powf(-1.0 / (4 + nit - 1 - newt) as f64);
                            newton_failed = true;
                            break;
                        }
                    } else {
                        newton_failed = true;
                        hhfac = 0.5;
                        break;
                    }
                }
                dynold = dyno.max(uround);
                for (wi, dzi) in w.iter_mut().zip(&dz) {
                    *wi += dzi;
                }
                transform(&k.t, &w, &mut z);
                if faccon * dyno <= fnewt {
                    break;
                }
            }
            if newton_failed && fixed.is_some() {
                return Err(IntegrationError::NewtonFailure {
                    t: x,
                    failures: 1,
                    y: fail_state(&y),
                });
            }
            if newton_failed {
                consecutive_failures += 1;
                if consecutive_failures > 20 {
                    return Err(IntegrationError::NewtonFailure {
                        t: x,
                        failures: consecutive_failures,
                        y: fail_state(&y),
                    });
                }
                h *= hhfac;
                reject = true;
                last = false;
                counted.stats.newton_failures += 1;
                need_lu = true;
                need_jac = !caljac;
                continue;
            }

            // Error estimate, filtered by (γ̂/h I - J)⁻¹.
            f2.fill(0.0);
            for (ddj, zj) in k.dd.iter().zip(&z) {
                f2.axpy(ddj / h, zj, 1.0);
            }
            cont.copy_from(&f2);
            cont += &f0;
            l1.solve_mut(&mut cont);
            counted.stats.linear_solves += 1;
            let mut err = rms_norm(&cont, &scal).max(1e-10);
            if err >= 1.0 && (first || reject) {
                yst.copy_from(&y);
                yst += &cont;
                if counted.rhs(x, &yst, &mut scratch) {
                    cont.copy_from(&scratch);
                    cont += &f2;
                    l1.solve_mut(&mut cont);
                    counted.stats.linear_solves += 1;
                    err = rms_norm(&cont, &scal).max(1e-10);
                }
            }
            if !err.is_finite() {
                err = 1e10;
            }
            if fixed.is_some() {
                err = 0.5; // accept every step; the step size is held below
            }

            let fac = safe.min(cfac / (newt + 2 * nit) as f64);
            let mut quot = facr.max(facl.min(err.sqrt().sqrt() / fac));
            let mut hnew = h / quot;
            if err < 1.0 {
                consecutive_failures = 0;
                first = false;
                counted.stats.steps_accepted += 1;
                if self.predictive && counted.stats.steps_accepted > 1 {
                    let facgus = (hacc / h) * (err * err / erracc).sqrt().sqrt() / safe;
                    quot = quot.max(facgus.clamp(facr, facl));
                    hnew = h / quot;
                }
                hacc = h;
                erracc = err.max(1e-2);
                let x_old = x;
                step.t0 = x_old;
                step.h = h;
                step.y0.copy_from(&y);
                for (sz, zi) in step.z.iter_mut().zip(&z) {
                    sz.copy_from(zi);
                }
                x += h;
                y += &z[2];
                if y.iter().any(|v| !v.is_finite()) {
                    return Err(IntegrationError::NonFiniteState {
                        t: x_old,
                        y: step.y0.as_slice().to_vec(),
                    });
                }
                // events on [x_old, x]
                let mut stop_at: Option<(f64, usize)> = None;
                let hits_before = sol.events.len();
                for (idx, ev) in events.iter().enumerate() {
                    let g1 = (ev.g)(x, &y);
                    let g0 = g_prev[idx];
                    let crosses = match ev.direction {
                        Direction::Rising => g0 < 0.0 && g1 >= 0.0,
                        Direction::Falling => g0 > 0.0 && g1 <= 0.0,
                        Direction::Either => (g0 < 0.0 && g1 >= 0.0) || (g0 > 0.0 && g1 <= 0.0),
                    };
                    g_prev[idx] = g1;
                    if crosses {
                        let mut yy = step.y0.clone();
                        let root = crate::roots::brent(
                            |t| {
                                step.eval_into(t, &mut yy);
                                (ev.g)(t, &yy)
                            },
                            x_old,
                            x,
                            g0,
                            g1,
                            opts.event_tolerance,
                            200,
                        );
                        if let Some(r) = root {
                            sol.events.push(EventHit {
                                index: idx,
                                t: r.x,
                                y: step.eval(r.x),
                            });
                            if ev.terminal && stop_at.is_none_or(|(t, _)| (r.x - t) * posneg < 0.0)
                            {
                                stop_at = Some((r.x, idx));
                            }
                        }
                    }
                }
                sol.events[hits_before..].sort_by(|a, b| ((a.t - b.t) * posneg).total_cmp(&0.0));
                if opts.dense_output {
                    let (te, ye) = match stop_at {
                        Some((te, _)) => (te, step.eval(te)),
                        None => (x, y.clone()),
                    };
                    let mut f1 = zeros();
                    let a1 = if counted.rhs(te, &ye, &mut f1) {
                        counted.second_derivative(te, &ye, &f1)
                    } else {
                        None
                    };
                    let Some(a1) = a1 else {
                        return Err(IntegrationError::NonFiniteState {
                            t: te,
                            y: ye.as_slice().to_vec(),
                        });
                    };
                    sol.dense.push(DenseStep {
                        t0: step.t0,
                        h: te - step.t0,
                        y0: step.y0.clone(),
                        f0: f0.clone(),
                        a0: std::mem::replace(&mut a0, a1.clone()),
                        y1: ye,
                        f1: f1.clone(),
                        a1,
                    });
                    f_next = Some(f1);
                }
                if let Some((te, _)) = stop_at {
                    sol.events.retain(|e| (e.t - te) * posneg <= 0.0);
                    let ye = step.eval(te);
                    if opts.save_steps {
                        sol.t.push(te);
                        sol.y.push(ye.clone());
                    }
                    sol.t_end = te;
                    sol.y_end = ye;
                    sol.stopped_by_event = true;
                    sol.stats = counted.stats;
                    return Ok(sol);
                }
                if opts.save_steps {
                    sol.t.push(x);
                    sol.y.push(y.clone());
                }
                update_scal(&mut scal, &y);
                if last {
                    sol.t_end = x;
                    sol.y_end = y;
                    sol.stats = counted.stats;
                    return Ok(sol);
                }
                if let Some(f1) = f_next.take() {
                    f0 = f1; // already evaluated for the dense output
                } else if !counted.rhs(x, &y, &mut f0) {
                    return Err(IntegrationError::NonFiniteState {
                        t: x,
                        y: fail_state(&y),
                    });
                }
                hnew = posneg * hnew.abs().min(hmax);
                if let Some(hf) = fixed {
                    hnew = posneg * hf;
                }
                if reject {
                    hnew = posneg * hnew.abs().min(h.abs());
                }
                reject = false;
                caljac = false;
                if (x + hnew / quot1 - t_end) * posneg >= 0.0 {
                    h = t_end - x;
                    last = true;
                } else {
                    let qt = hnew / h;
                    if theta <= thet && qt >= quot1 && qt <= quot2 {
                        continue; // same h, same LU, same Jacobian
                    }
                    h = hnew;
                }
                need_lu = true;
                need_jac = theta > thet;
            } else {
                reject = true;
                last = false;
                if first {
                    h *= 0.1;
                } else {
                    h = hnew;
                }
                if counted.stats.steps_accepted >= 1 {
                    counted.stats.steps_rejected += 1;
                }
                need_lu = true;
                need_jac = !caljac;
            }
        }
    }
}
