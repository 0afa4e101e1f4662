//! Work and time against the dimension N on the method-of-lines Brusselator (BRUSS, Hairer &
//! Wanner II §IV.10) at rtol = atol = 1e-6 over t ∈ [0, 10], for Radau IIA and BDF, each with
//! the dense LU and with the banded LU (half-bandwidths 2, 2); the accuracy as mescd against
//! a Radau IIA solve at rtol = atol = 1e-12 of the same N. Median wall time over repeated
//! runs (at least 3, until 1 s has passed, at most 11); the dense runs stop at N = 1000 (one
//! dense Radau solve at N = 2000 takes minutes).
//!
//! Run: `cargo bench --bench mol_scaling` (options after `--`: `--max-dense N`, `--sizes a,b,…`,
//! `--rtol R`).

use granhydro_ode::problems::{Bruss, mescd};
use granhydro_ode::{AnySolver, Bdf, Options, Radau5, Solver, Stats};
use std::time::Instant;

fn median_time(mut f: impl FnMut()) -> f64 {
    let mut times = Vec::new();
    let start = Instant::now();
    while times.len() < 3 || (times.len() < 11 && start.elapsed().as_secs_f64() < 1.0) {
        let t = Instant::now();
        f();
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let max_dense: usize = value("--max-dense").map_or(1000, |v| v.parse().unwrap());
    let rtol: f64 = value("--rtol").map_or(1e-6, |v| v.parse().unwrap());
    let sizes: Vec<usize> = value("--sizes").map_or(vec![50, 100, 200, 500, 1000, 2000], |v| {
        v.split(',').map(|s| s.parse().unwrap()).collect()
    });
    let o = Options::with_tolerances(rtol, rtol);
    println!("BRUSS, rtol = atol = {rtol:e}, t in [0, 10]: median ms per solve");
    println!(
        "{:>5} {:>7} {:>7} {:>6} {:>7} {:>5} {:>5} {:>6} {:>10} {:>8} {:>12}",
        "N", "method", "LU", "mescd", "f", "jac", "lu", "steps", "ms", "µs/step", "dense/banded"
    );
    for &n in &sizes {
        let reference = {
            let system = Bruss::with_dimension(n);
            let (t0, t1) = Bruss::SPAN;
            let tight = Radau5::new(Options::with_tolerances(1e-12, 1e-12));
            tight.solve(&system, t0, system.y0(), t1).unwrap().y_end
        };
        for (name, solver) in [
            ("radau5", AnySolver::Radau5(Radau5::new(o.clone()))),
            ("bdf", AnySolver::Bdf(Bdf::new(o.clone()))),
        ] {
            let mut banded_ms = f64::NAN;
            for banded in [true, false] {
                if !banded && n > max_dense {
                    continue;
                }
                let system = Bruss {
                    banded,
                    ..Bruss::with_dimension(n)
                };
                let (t0, t1) = Bruss::SPAN;
                let run = || solver.solve(&system, t0, system.y0(), t1);
                let (s, digits): (Stats, f64) = match run() {
                    Ok(sol) => (
                        sol.stats,
                        mescd(sol.y_end.as_slice(), reference.as_slice(), rtol, rtol),
                    ),
                    Err(e) => {
                        println!("{n:>5} {name:>7}: {e}");
                        continue;
                    }
                };
                let ms = 1e3
                    * median_time(|| {
                        let _ = std::hint::black_box(run());
                    });
                let steps = s.steps_accepted + s.steps_rejected;
                let ratio = if banded {
                    banded_ms = ms;
                    String::new()
                } else {
                    format!("{:.1}", ms / banded_ms)
                };
                println!(
                    "{:>5} {:>7} {:>7} {:>6.2} {:>7} {:>5} {:>5} {:>6} {:>10.2} {:>8.1} {:>12}",
                    n,
                    name,
                    if banded { "banded" } else { "dense" },
                    digits,
                    s.rhs_evals + s.rhs_evals_jacobian,
                    s.jacobian_evals,
                    s.lu_decompositions,
                    steps,
                    ms,
                    1e3 * ms / steps as f64,
                    ratio
                );
            }
        }
    }
}
