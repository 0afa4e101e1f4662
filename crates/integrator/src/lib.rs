//! # granhydro-integrator
//!
//! A stiff adaptive ODE integrator (Radau IIA of order 5 in the design of Hairer's RADAU5) and an
//! explicit Dormand–Prince 5(4) path (from `ode_solvers`) behind one interface; reference stiff
//! problems; and the steady-profile solver of vibrofluidized granular beds.

mod error;
mod explicit;
mod linalg;
mod options;
pub mod problems;
pub mod profile;
pub mod radau5;
pub mod roots;
pub mod run;
mod solution;
mod stats;
mod system;
pub mod tableau;

pub use error::IntegrationError;
pub use explicit::Dopri5;
pub use options::{Options, Tolerance};
pub use radau5::{Radau5, ToleranceMapping};
pub use solution::{DenseStep, Direction, Event, EventHit, Solution, StepPolynomial};
pub use stats::Stats;
pub use system::OdeSystem;
