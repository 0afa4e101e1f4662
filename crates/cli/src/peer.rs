//! The external peer of the stiff-solver comparison: Radau5 of the `differential-equations`
//! crate (R. D. Gast, <https://crates.io/crates/differential-equations>, 0.7), run on the same
//! reference problems through an adapter. Used by `granhydro ivp --sweep` only.

use differential_equations::prelude::{IVP, ImplicitRungeKutta, Matrix, ODE};
use granhydro_ode::OdeSystem;
use granhydro_ode::nalgebra::{Const, SMatrix, SVector};
use granhydro_ode::problems::{E5, Hires, Orego, Pollu, Problem, Rober, Vdpol};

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

/// End state and work of one peer run.
pub struct PeerRun {
    /// y(t_end).
    pub y: Vec<f64>,
    /// f evaluations.
    pub rhs_evals: usize,
    /// Jacobian evaluations.
    pub jacobian_evals: usize,
    /// LU decompositions.
    pub lu_decompositions: usize,
    /// Accepted steps.
    pub steps_accepted: usize,
    /// Rejected steps.
    pub steps_rejected: usize,
}

fn run<S: OdeSystem<Const<N>>, const N: usize>(
    system: S,
    problem: Problem,
    rtol: f64,
    atol: f64,
) -> Result<PeerRun, String> {
    let (t0, t1) = problem.span();
    let mut y0 = [0.0; N];
    y0.copy_from_slice(&problem.y0());
    let model = Peer(system);
    // Tolerances as per-component arrays, never scalars: the peer maps its tolerances as
    // RADAU5 does (rtol → 0.1 rtol^{2/3}, atol scaled alike) in a loop over the components,
    // and a scalar tolerance is one shared value that the loop maps N times, so its effective
    // rtol tends to about 1e-3 whatever is asked (HIRES then gave 4.0–4.5 digits and POLLU
    // 2.2–2.9 at every rtol).
    let method = ImplicitRungeKutta::radau5()
        .rtol([rtol; N])
        .atol([atol; N])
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
    Ok(PeerRun {
        y,
        rhs_evals: sol.evals.function,
        jacobian_evals: sol.evals.jacobian,
        lu_decompositions: sol.evals.decompositions,
        steps_accepted: sol.steps.accepted,
        steps_rejected: sol.steps.rejected,
    })
}

/// Solves a reference problem over its span with the peer's Radau5.
pub fn run_peer(problem: Problem, rtol: f64, atol: f64) -> Result<PeerRun, String> {
    match problem {
        Problem::Rober => run::<_, 3>(Rober, problem, rtol, atol),
        Problem::Vdpol => run::<_, 2>(Vdpol::default(), problem, rtol, atol),
        Problem::Hires => run::<_, 8>(Hires, problem, rtol, atol),
        Problem::Orego => run::<_, 3>(Orego, problem, rtol, atol),
        Problem::E5 => run::<_, 4>(E5, problem, rtol, atol),
        Problem::Pollu => run::<_, 20>(Pollu, problem, rtol, atol),
    }
}
