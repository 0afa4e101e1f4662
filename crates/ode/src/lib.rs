//! # granhydro-ode
//!
//! Adaptive integration of y' = f(t, y): Radau IIA of order 5 in the design of Hairer's RADAU5
//! ([`Radau5`], implicit, L-stable, for stiff problems), variable-order BDF/NDF 1–5 in the
//! backward-difference form of Shampine & Reichelt's `ode15s` ([`Bdf`], implicit, one real
//! factorization reused over many steps) and Dormand–Prince 5(4) ([`Dopri5`], explicit, from
//! `ode_solvers`), behind one [`Solver`] interface with events located on every method's
//! dense output, work counters ([`Stats`]) and typed errors; banded Jacobians
//! ([`OdeSystem::band`]) are factored in O(N·bandwidth²) and sparse ones ([`OdeSystem::sparsity`],
//! a [`Sparsity`]) with Markowitz-ordered diagonal pivots by both implicit methods; and the
//! stiff test set ([`problems`]: ROBER, VDPOL, HIRES, OREGO, E5, POLLU with reference
//! solutions, and the method-of-lines Brusselator [`problems::Bruss`] of any dimension) that
//! tests and benchmarks share.
//!
//! Radau5 is the faster method on ROBER, VDPOL, OREGO and E5; on POLLU (N = 20) BDF reaches
//! each accuracy in 0.54–0.94 of Radau5's time, on HIRES it is ahead at tight tolerances
//! (`cargo bench --bench ivp_levels`). Any method is one line:
//! `Bdf::new(options).solve(&system, t0, y0, t1)`.
//!
//! The crate knows nothing of granular physics. The nalgebra it is written with is re-exported
//! as [`nalgebra`], so a system is implemented against the same version:
//!
//! ```
//! use granhydro_ode::nalgebra::{Const, OVector, SVector};
//! use granhydro_ode::{OdeSystem, Options, Radau5, Solver};
//!
//! /// y' = -50 (y - cos t): stiff relaxation onto a slow forcing.
//! struct Relax;
//! impl OdeSystem<Const<1>> for Relax {
//!     fn rhs(&self, t: f64, y: &OVector<f64, Const<1>>, dy: &mut OVector<f64, Const<1>>) {
//!         dy[0] = -50.0 * (y[0] - t.cos());
//!     }
//! }
//!
//! let solver = Radau5::new(Options::with_tolerances(1e-8, 1e-10));
//! let sol = solver.solve(&Relax, 0.0, SVector::<f64, 1>::new(0.0), 1.5).unwrap();
//! // exact: y = (2500 cos t + 50 sin t)/2501 - (2500/2501) e^{-50 t}
//! let exact = (2500.0 * 1.5f64.cos() + 50.0 * 1.5f64.sin()) / 2501.0;
//! assert!((sol.y_end[0] - exact).abs() < 1e-7);
//! assert!(sol.stats.rhs_evals > 0 && sol.stats.lu_decompositions > 0); // work is counted
//! ```

mod bdf;
mod bvp;
mod counted;
mod error;
mod events;
mod explicit;
mod linalg;
mod options;
pub mod problems;
mod radau5;
mod roots;
mod run;
mod solution;
mod solver;
mod sparse;
mod stats;
mod system;
mod tableau;

pub use nalgebra;

pub use bdf::{BDF_MAX_ORDER, Bdf};
pub use bvp::{BvpError, BvpOptions, BvpSolution, BvpStats, BvpSystem, solve_bvp};
pub use error::IntegrationError;
pub use events::{Direction, Event, EventFn, EventHit};
pub use explicit::Dopri5;
pub use linalg::BandMatrix;
pub use options::{Options, Tolerance};
pub use radau5::{Radau5, ToleranceMapping};
pub use roots::{Root, Sample, brent, brent_with_ftol};
pub use run::{RunResult, run_problem, run_solver};
pub use solution::{BdfStep, DenseSegment, DenseStep, Solution, hermite5};
pub use solver::{AnySolver, Method, Solver, UnknownName};
pub use sparse::{PIVOT_THRESHOLD, Sparsity};
pub use stats::Stats;
pub use system::{Band, OdeSystem};
