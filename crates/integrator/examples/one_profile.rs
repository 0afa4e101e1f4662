//! Solves the study's N60 G15 bed with Garzó–Dufty (ε = 0.87, n_A* = 3.42, q0* = 3.4) `COUNT`
//! times at tolerance `TOL`, for counting the work of one profile with callgrind: build with
//! `cargo build --release -p granhydro-integrator --example one_profile`, then run
//! `valgrind --tool=callgrind target/release/examples/one_profile 1e-8 COUNT` for COUNT = 1 and
//! 11; the difference of the instruction counts over 10 is the work of one profile.

use granhydro_closures::closure_by_name;
use granhydro_integrator::{ProfileOptions, solve};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let tol: f64 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(1e-8);
    let count: usize = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(1);
    let gd = closure_by_name("garzo-dufty", Some(0.87), None).expect("garzo-dufty");
    let options = ProfileOptions::with_tolerance(tol);
    let mut top = 0.0;
    for _ in 0..count {
        let p = solve(gd.as_ref(), 3.42, 3.4, &options).expect("the N60 G15 profile");
        top = p.summary.resolved_top_height;
    }
    println!("{count} profiles at tolerance {tol:e}; resolved top z* = {top:.6}");
}
