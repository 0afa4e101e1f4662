//! Error against run time of the profile solver: Garzó–Dufty (ε = 0.87) on the study's N60 G15
//! bed (n_A* = 3.42, q0* = 3.4) at tolerances 1e-4 … 1e-12, stiff (Radau IIA) and explicit
//! (Dormand–Prince) integrators side by side. The error is the largest relative deviation of
//! n* and T* at 201 heights (floor to the height below which 99.9 % of the grains lie) from a
//! Radau solve at tolerance 1e-13; the time is the median of repeated solves.
//!
//! Run: `cargo bench --bench profile_work` (prints a table; no criterion).

use granhydro_closures::closure_by_name;
use granhydro_integrator::Method;
use granhydro_integrator::{Profile, ProfileOptions, solve};
use std::time::Instant;

fn error(p: &Profile, reference: &Profile, z_max: f64) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..=200 {
        let z = z_max * i as f64 / 200.0;
        let (a, b) = (p.at_height(z).unwrap(), reference.at_height(z).unwrap());
        worst = worst
            .max(((a.density - b.density) / b.density).abs())
            .max(((a.temperature - b.temperature) / b.temperature).abs());
    }
    worst
}

fn median_seconds(mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    f();
    let once = start.elapsed().as_secs_f64();
    let reps = ((0.3 / once.max(1e-6)) as usize).clamp(5, 500);
    let mut times: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[reps / 2]
}

fn main() {
    let gd = closure_by_name("garzo-dufty", Some(0.87), None).unwrap();
    let (n_a, q0) = (3.42, 3.4);
    let reference = solve(gd.as_ref(), n_a, q0, &ProfileOptions::with_tolerance(1e-13)).unwrap();
    let z_max = reference.height_of_mass_fraction(0.999).unwrap();
    println!("Garzó–Dufty ε = 0.87, n_A* = {n_a}, q0* = {q0}; reference: Radau tolerance 1e-13");
    println!(
        "{:>8} {:>7} {:>10} {:>10} {:>6} {:>8} {:>6} {:>6}",
        "method", "tol", "error", "median ms", "shots", "f-evals", "jac", "LU"
    );
    for method in [Method::Radau5, Method::Dopri5] {
        for k in 0..=8 {
            let tol = 10f64.powi(-4 - k);
            let opts = ProfileOptions {
                method,
                ..ProfileOptions::with_tolerance(tol)
            };
            let p = match solve(gd.as_ref(), n_a, q0, &opts) {
                Ok(p) => p,
                Err(e) => {
                    println!("{:>8} {tol:>7.0e} error: {e}", method.name());
                    continue;
                }
            };
            let t = median_seconds(|| {
                std::hint::black_box(solve(gd.as_ref(), n_a, q0, &opts).unwrap());
            });
            let s = p.stats;
            println!(
                "{:>8} {tol:>7.0e} {:>10.2e} {:>10.3} {:>6} {:>8} {:>6} {:>6}",
                method.name(),
                error(&p, &reference, z_max),
                t * 1e3,
                s.shooting_iterations,
                s.integrator.rhs_evals + s.integrator.rhs_evals_jacobian,
                s.integrator.jacobian_evals,
                s.integrator.lu_decompositions
            );
        }
    }
}
