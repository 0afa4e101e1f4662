//! # granhydro-integrator
//!
//! The steady profile of a vibrofluidized granular bed (docs/physics/model.md §1), for any
//! closure: the bed description ([`Scene`], [`Bed`], [`Drive`]), the solver ([`solve`],
//! [`isothermal_atmosphere`]) and the computed [`Profile`] with its dense output, summary and
//! identity residuals.
//!
//! ```
//! use granhydro_closures::closure_by_name;
//! use granhydro_integrator::{Bed, Drive, ProfileOptions};
//! let gd = closure_by_name("garzo-dufty", Some(0.87), None).unwrap();
//! // the study's N60 G15 bed: n_A* = 3.42, q0* = 3.4
//! let bed = Bed::new(3.42, Drive::HeatInput(3.4)).unwrap();
//! let p = bed.solve(gd.as_ref(), &ProfileOptions::default()).unwrap();
//! assert!(p.summary.mass_residual < 1e-6 && p.summary.energy_residual < 1e-6);
//! assert!(p.summary.temperature_min.is_some()); // the temperature inversion
//! let floor = p.at_height(0.0).unwrap();
//! assert!((floor.column_mass - 3.42).abs() < 1e-9); // p(0) = n_A
//! ```
//!
//! # Method
//!
//! The profile with q(∞) = 0 is a separatrix of the equations integrated upwards (docs/physics/model.md §5):
//! from the floor, a slightly wrong n(0) runs out of heat or into close packing, and in double
//! precision plain shooting follows the true profile only part of the way up. This solver turns
//! the problem around.
//!
//! * **Column-mass coordinate.** The independent variable is σ = ln s, with s = p* the number of
//!   grains per d² above the point (dp/dz = -n, Huan et al. 2004 eq. (5)). The semi-infinite height maps to
//!   s ∈ (0, n_A*]; near the free surface the equations tend to their dilute form, whose
//!   solutions are power laws in s (docs/physics/model.md §4.4), i.e. straight lines in σ. Unknowns ln n* and
//!   ln q* (see the `ode` module for the equations); z* follows by quadrature from the floor.
//! * **Shooting from the free surface down.** Near s = 0 the bed is dilute and the exact dilute
//!   solution √T = C s^ν I_ν(b s) gives the state at a small column mass s_top up to one
//!   amplitude C (the other solution of the linear dilute problem carries a finite heat flux
//!   through the top and is excluded). Integrated downwards (s increasing), the wanted solution is
//!   the *dominant* one (I_ν grows where K_ν decays), so errors made at the top are damped
//!   rather than amplified: single shooting is well conditioned all the way and no multiple
//!   shooting or collocation is needed. The one unknown, ln C, is fixed by q(n_A*) = q0* with
//!   Brent's method on the smooth miss ln(q(n_A*)/q0*); the dilute solution supplies the first
//!   guess (exact for dilute closures) and the bracket is grown by secant steps. A shot that runs
//!   into the packing pole means C is too small (the bed too cold), and so does one whose heat
//!   flux falls below the f64 range (a cold top moved far up to be dilute). A shot that fails
//!   where q already exceeds q0 is too hot: q only grows downwards (dq/dz = -P_c ≤ 0), so its
//!   miss at the floor is positive. These classifications only steer the bracket; a profile is
//!   returned only from a shot that reaches the floor and passes the identity checks.
//! * **Integrator.** Radau IIA(5) (default) or Dormand–Prince 5(4), rtol = atol = `tolerance` on
//!   (ln n*, ln q*), so the error control is relative in n* and q* everywhere from the floor to
//!   the top. The mesh stores values and first and second σ-derivatives; dense output is quintic
//!   Hermite (order 6 interpolation error per step), heights and integrals are composite
//!   5-point Gauss–Legendre; the identity check inverts z(σ) through the antiderivative of a
//!   Chebyshev interpolant on each quadrature piece.
//! - [`work`]: error against run time of every method at a range of tolerances.
//!
//! Exactness checks (tests/profile.rs): the dilute exact solution, the elastic isothermal
//! atmosphere, and the identities ∫n dz = n_A, ∫P_c dz = q0 (docs/physics/model.md §4.1) for every closure.
//!
//! All quantities are dimensionless (m = d = g = 1, docs/physics/model.md §2).

mod chebyshev;
mod dilute;
mod equations;
mod error;
pub mod examples;
pub mod floor;
mod profile;
mod scene;
mod shooting;
pub mod sink;
mod solve;
pub mod temperature_model;
pub mod two_temperature;
pub mod work;

pub use dilute::DiluteSolution;
pub use error::ProfileError;
pub use floor::{
    FloorCondition, SineFloor, SmallAmplitudeFloor, solve_floor, solve_floor_two_temperature,
};
pub use granhydro_ode::Method;
pub use profile::{
    CONTINUATION_DEPTH, INVERSION_REACH, InvalidMesh, Point, Profile, ProfileStats, Summary,
};
pub use scene::{
    AREA_DENSITY_RANGE, Bed, DRIVE_RANGE, Drive, Floor, Scene, SceneSpec, short_number,
};
pub use shooting::RootHint;
pub use sink::{Motion, SideWall, Sink, Sinks};
pub use solve::{ProfileOptions, isothermal_atmosphere, solve, solve_from, solve_with_sinks};
pub use temperature_model::{
    ColumnState, HeightProfile, ModelProfile, Near, OneTemperature, TemperatureModel,
    one_temperature,
};
pub use two_temperature::{
    TwoTemperatureOptions, TwoTemperaturePoint, TwoTemperatureProfile, solve_two_temperature,
};
