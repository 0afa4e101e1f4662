//! The BDF and ESDIRK34 methods of `diffsol` (M. Robinson,
//! <https://crates.io/crates/diffsol>, 0.19, nalgebra backend with its dense LU) as peers of
//! `ivp --sweep`.
//!
//! The problem reaches diffsol as its own equations type, not through `OdeBuilder`'s closures:
//! those take the Jacobian as a product J·v, and diffsol assembles a dense Jacobian from N such
//! products, which with our full analytic Jacobian behind each would cost N Jacobian evaluations
//! per assembly. Here diffsol's `jacobian_inplace` writes our analytic Jacobian once.

use crate::sweep::{Run, Tolerances};
use diffsol::{
    ConstantOp, NalgebraContext, NalgebraLU, NalgebraMat, NalgebraVec, NonLinearOp,
    NonLinearOpJacobian, OdeBuilder, OdeEquations, OdeEquationsRef, OdeSolverMethod,
    OdeSolverStopReason, Op, ParameterisedOp, UnitCallable, Vector,
};
use granhydro_ode::OdeSystem;
use granhydro_ode::nalgebra::{Const, SMatrix, SVector};
use granhydro_ode::problems::Problem;
use std::cell::Cell;

type M = NalgebraMat<f64>;
type V = NalgebraVec<f64>;
type Unit<'a> = ParameterisedOp<'a, UnitCallable<M>>;

/// A reference problem as diffsol's equations: y' = f(t, y), y(t0) = y0, no mass matrix, no
/// parameters; f and Jacobian evaluations are counted here.
struct Eqn<S, const N: usize> {
    system: S,
    y0: [f64; N],
    ctx: NalgebraContext,
    rhs_evals: Cell<usize>,
    jacobian_evals: Cell<usize>,
}

/// The right-hand side of [`Eqn`].
struct Rhs<'a, S, const N: usize>(&'a Eqn<S, N>);

/// The initial value of [`Eqn`].
struct Init<'a, S, const N: usize>(&'a Eqn<S, N>);

/// The operator's shape: N states in, N values out, no parameters (`$field`: where the
/// [`Eqn`] with the context is).
macro_rules! square_op {
    ($ty:ty $(, $field:tt)?) => {
        impl<S: OdeSystem<Const<N>>, const N: usize> Op for $ty {
            type T = f64;
            type V = V;
            type M = M;
            type C = NalgebraContext;
            fn context(&self) -> &NalgebraContext {
                &self$(.$field)?.ctx
            }
            fn nstates(&self) -> usize {
                N
            }
            fn nout(&self) -> usize {
                N
            }
            fn nparams(&self) -> usize {
                0
            }
        }
    };
}
square_op!(Eqn<S, N>);
square_op!(Rhs<'_, S, N>, 0);
square_op!(Init<'_, S, N>, 0);

/// A diffsol vector (one batch) as ours.
fn ours<const N: usize>(x: &V) -> SVector<f64, N> {
    SVector::from_fn(|i, _| x[i])
}

/// Ours written into a diffsol vector (one batch).
fn write<const N: usize>(d: &SVector<f64, N>, y: &mut V) {
    for (i, di) in d.iter().enumerate() {
        y[i] = *di;
    }
}

impl<S: OdeSystem<Const<N>>, const N: usize> Rhs<'_, S, N> {
    /// Our analytic Jacobian at (t, x), counted.
    fn our_jacobian(&self, x: &V, t: f64) -> SMatrix<f64, N, N> {
        self.0.jacobian_evals.set(self.0.jacobian_evals.get() + 1);
        let mut m = SMatrix::<f64, N, N>::zeros();
        self.0.system.jacobian(t, &ours(x), &mut m);
        m
    }
}

impl<S: OdeSystem<Const<N>>, const N: usize> NonLinearOp for Rhs<'_, S, N> {
    fn call_inplace(&self, x: &V, t: f64, y: &mut V) {
        self.0.rhs_evals.set(self.0.rhs_evals.get() + 1);
        let mut d = SVector::<f64, N>::zeros();
        self.0.system.rhs(t, &ours(x), &mut d);
        write(&d, y);
    }
}

impl<S: OdeSystem<Const<N>>, const N: usize> NonLinearOpJacobian for Rhs<'_, S, N> {
    fn jac_mul_inplace(&self, x: &V, t: f64, v: &V, y: &mut V) {
        write(&(self.our_jacobian(x, t) * ours::<N>(v)), y);
    }

    fn jacobian_inplace(&self, x: &V, t: f64, y: &mut M) {
        let m = self.our_jacobian(x, t);
        for c in 0..N {
            for r in 0..N {
                y[(r, c)] = m[(r, c)];
            }
        }
    }
}

impl<S: OdeSystem<Const<N>>, const N: usize> ConstantOp for Init<'_, S, N> {
    fn call_inplace(&self, _t: f64, y: &mut V) {
        write(&SVector::<f64, N>::from(self.0.y0), y);
    }
}

impl<'a, S: OdeSystem<Const<N>> + 'static, const N: usize> OdeEquationsRef<'a> for Eqn<S, N> {
    type Mass = Unit<'a>;
    type Rhs = Rhs<'a, S, N>;
    type Root = Unit<'a>;
    type Init = Init<'a, S, N>;
    type Out = Unit<'a>;
    type Reset = Unit<'a>;
}

impl<S: OdeSystem<Const<N>> + 'static, const N: usize> OdeEquations for Eqn<S, N> {
    fn rhs(&self) -> Rhs<'_, S, N> {
        Rhs(self)
    }
    fn mass(&self) -> Option<Unit<'_>> {
        None
    }
    fn init(&self) -> Init<'_, S, N> {
        Init(self)
    }
    fn set_params(&mut self, _p: &V) {}
    fn get_params(&self, _p: &mut V) {}
}

/// Which of diffsol's methods.
#[derive(Clone, Copy)]
enum Method {
    Bdf,
    Esdirk34,
}

/// Steps `solver` to `t_end` and collects the end state and its work.
fn finish<'a, S: OdeSystem<Const<N>> + 'static, const N: usize>(
    mut solver: impl OdeSolverMethod<'a, Eqn<S, N>>,
    t_end: f64,
) -> Result<Run, String> {
    let e = |e: diffsol::DiffsolError| e.to_string();
    solver.set_stop_time(t_end).map_err(e)?;
    while solver.step().map_err(e)? != OdeSolverStopReason::TstopReached {}
    let stats = solver.get_statistics();
    let eqn = &solver.problem().eqn;
    Ok(Run {
        y: solver.state().y.clone_as_vec(),
        rhs_evals: eqn.rhs_evals.get(),
        jacobian_evals: eqn.jacobian_evals.get(),
        // each linear-solver setup factorizes the iteration matrix once (dense LU)
        lu_decompositions: stats.number_of_linear_solver_setups,
        steps_accepted: stats.number_of_steps,
        steps_rejected: stats.number_of_error_test_failures,
    })
}

fn run<S: OdeSystem<Const<N>> + 'static, const N: usize>(
    system: S,
    problem: Problem,
    tol: Tolerances,
    method: Method,
) -> Result<Run, String> {
    let ((t0, t1), y0) = (problem.span(), super::initial_value::<N>(problem));
    let eqn = Eqn {
        system,
        y0,
        ctx: NalgebraContext::default(),
        rhs_evals: Cell::new(0),
        jacobian_evals: Cell::new(0),
    };
    let e = |e: diffsol::DiffsolError| e.to_string();
    let mut ode = OdeBuilder::<M>::new()
        .t0(t0)
        .rtol(tol.rtol)
        .atol([tol.atol; N])
        .build_from_eqn(eqn)
        .map_err(e)?;
    ode.ode_options.max_number_timesteps = 1_000_000;
    match method {
        Method::Bdf => finish(ode.bdf::<NalgebraLU<f64>>().map_err(e)?, t1),
        Method::Esdirk34 => finish(ode.esdirk34::<NalgebraLU<f64>>().map_err(e)?, t1),
    }
}

/// Solves a reference problem over its span with diffsol's variable-order BDF.
pub fn diffsol_bdf(problem: Problem, tol: Tolerances) -> Result<Run, String> {
    on_system!(problem, run(tol, Method::Bdf))
}

/// Solves a reference problem over its span with diffsol's ESDIRK34 (4 stages, order 3:
/// Jørgensen, Kristensen & Thomsen 2018, arXiv:1803.01613).
pub fn diffsol_esdirk34(problem: Problem, tol: Tolerances) -> Result<Run, String> {
    on_system!(problem, run(tol, Method::Esdirk34))
}
