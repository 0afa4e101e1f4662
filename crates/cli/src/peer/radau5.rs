//! Radau5 of the `differential-equations` crate (R. D. Gast,
//! <https://crates.io/crates/differential-equations>, 0.7) as a peer of `ivp --sweep`.

use crate::sweep::{Run, Tolerances};
use differential_equations::prelude::{IVP, ImplicitRungeKutta, Matrix, ODE};
use granhydro_ode::OdeSystem;
use granhydro_ode::nalgebra::{Const, SMatrix, SVector};
use granhydro_ode::problems::Problem;

/// Our system seen as the peer's `ODE` on `[f64; N]` states, with our analytic Jacobian.
struct Peer<S, const N: usize>(S);

impl<S: OdeSystem<Const<N>>, const N: usize> ODE<f64, [f64; N]> for Peer<S, N> {
    fn diff(&self, t: f64, y: &[f64; N], dydt: &mut [f64; N]) {
        let yv = SVector::<f64, N>::from(*y);
        let mut d = SVector::<f64, N>::zeros();
        self.0.rhs(t, &yv, &mut d);
        dydt.copy_from_slice(d.as_slice());
    }

    fn jacobian(&self, t: f64, y: &[f64; N], j: &mut Matrix<f64>) {
        let yv = SVector::<f64, N>::from(*y);
        let mut m = SMatrix::<f64, N, N>::zeros();
        self.0.jacobian(t, &yv, &mut m);
        for r in 0..N {
            for c in 0..N {
                j[(r, c)] = m[(r, c)];
            }
        }
    }
}

fn run<S: OdeSystem<Const<N>>, const N: usize>(
    system: S,
    problem: Problem,
    tol: Tolerances,
) -> Result<Run, String> {
    let ((t0, t1), y0) = (problem.span(), super::initial_value::<N>(problem));
    let model = Peer(system);
    // Tolerances as per-component arrays, never scalars: the peer maps its tolerances as
    // RADAU5 does (rtol → 0.1 rtol^{2/3}, atol scaled alike) in a loop over the components,
    // and a scalar tolerance is one shared value that the loop maps N times, so its effective
    // rtol tends to about 1e-3 whatever is asked (HIRES then gave 4.0–4.5 digits and POLLU
    // 2.2–2.9 at every rtol).
    let method = ImplicitRungeKutta::radau5()
        .rtol([tol.rtol; N])
        .atol([tol.atol; N])
        .max_steps(1_000_000);
    let sol = IVP::ode(&model, t0, t1, y0)
        .t_eval([t1])
        .method(method)
        .solve()
        .map_err(|e| format!("{e:?}"))?;
    let y = sol
        .y
        .last()
        .ok_or_else(|| "no output point".to_owned())?
        .to_vec();
    Ok(Run {
        y,
        rhs_evals: sol.evals.function,
        jacobian_evals: sol.evals.jacobian,
        lu_decompositions: sol.evals.decompositions,
        steps_accepted: sol.steps.accepted,
        steps_rejected: sol.steps.rejected,
    })
}

/// Solves a reference problem over its span with the `differential-equations` Radau5.
pub fn de_radau5(problem: Problem, tol: Tolerances) -> Result<Run, String> {
    on_system!(problem, run(tol))
}
