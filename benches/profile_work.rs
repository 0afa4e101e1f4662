//! Error against run time of the profile solver: Garzó–Dufty (ε = 0.87) on the study's N60 G15
//! bed (n_A* = 3.42, q0* = 3.4) at tolerances 1e-4 … 1e-12, every integration method side by
//! side (`granhydro_integrator::work`). The error is the largest relative deviation of n* and
//! T* at 201 heights (floor to the height below which 99.9 % of the grains lie) from a Radau
//! solve at tolerance 1e-13; the time is the median of repeated solves.
//!
//! Run: `cargo bench --bench profile_work` (prints a table; no criterion). The same report as
//! a plot: `granhydro work-precision --example n60g15 --plot wp.svg`.

use granhydro_closures::closure_by_name;
use granhydro_integrator::work::{WorkPlan, table, work_precision};
use granhydro_integrator::{Bed, Drive, ProfileOptions};

fn main() {
    let gd = closure_by_name("garzo-dufty", Some(0.87), None).unwrap();
    let bed = Bed::new(3.42, Drive::HeatInput(3.4)).unwrap();
    let points = work_precision(
        &bed,
        gd.as_ref(),
        &ProfileOptions::default(),
        &WorkPlan::default(),
    )
    .expect("the reference solve");
    println!("Garzó–Dufty ε = 0.87, n_A* = 3.42, q0* = 3.4; reference: Radau tolerance 1e-13");
    print!("{}", table(&points));
}
