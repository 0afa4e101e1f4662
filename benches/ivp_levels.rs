//! Work-precision of the implicit methods on the stiff test set: every method on the
//! Hairer–Wanner tolerance grid rtol = 10^(-2-m/4), m = 0 … 32 (customary atol), the runs
//! interleaved over many rounds (each round runs every method at every tolerance once) and
//! the median wall time kept; then, per problem, the time each method needs to reach
//! mescd ≥ 4 … 10 (the fastest grid point at that accuracy or better) and the ratio of BDF to
//! the faster Radau IIA.
//!
//! Run: `cargo bench --bench ivp_levels` (options after `--`: `--rounds N` (default 21),
//! `--problem NAME`, `--method NAME` (both repeatable; methods radau5, radau5-direct, bdf),
//! `--rows` to print every grid point with its work counts).

use granhydro_ode::problems::Problem;
use granhydro_ode::{AnySolver, Bdf, Options, Radau5, RunResult, ToleranceMapping, run_solver};
use std::time::Instant;

const METHODS: [&str; 3] = ["radau5", "radau5-direct", "bdf"];

fn solver(method: &str, o: Options) -> AnySolver {
    match method {
        "bdf" => AnySolver::Bdf(Bdf::new(o)),
        m => AnySolver::Radau5(Radau5 {
            tolerance_mapping: if m == "radau5" {
                ToleranceMapping::Radau5
            } else {
                ToleranceMapping::Direct
            },
            ..Radau5::new(o)
        }),
    }
}

struct Point {
    method: &'static str,
    rtol: f64,
    solver: AnySolver,
    result: RunResult,
    times: Vec<f64>,
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &'static str| {
        args.iter()
            .zip(args.iter().skip(1))
            .filter(move |(a, _)| a.as_str() == flag)
            .map(|(_, v)| v.clone())
    };
    let rounds: usize = value("--rounds").next().map_or(21, |v| v.parse().unwrap());
    let chosen: Vec<Problem> = value("--problem").map(|p| p.parse().unwrap()).collect();
    let rows = args.iter().any(|a| a == "--rows");
    let only: Vec<String> = value("--method").collect();
    let problems = if chosen.is_empty() {
        Problem::ALL.to_vec()
    } else {
        chosen
    };
    for problem in problems {
        let mut points = Vec::new();
        for m in 0..=32 {
            let rtol = 10f64.powf(-2.0 - m as f64 / 4.0);
            for method in METHODS {
                if !only.is_empty() && !only.iter().any(|m| m == method) {
                    continue;
                }
                let o = Options {
                    max_steps: 1_000_000,
                    ..Options::with_tolerances(rtol, problem.customary_atol(rtol))
                };
                let solver = solver(method, o);
                match run_solver(problem, &solver, None, None) {
                    Ok(result) => points.push(Point {
                        method,
                        rtol,
                        solver,
                        result,
                        times: Vec::new(),
                    }),
                    Err(e) => eprintln!("{} {method} rtol {rtol:.2e}: {e}", problem.name()),
                }
            }
        }
        for _ in 0..rounds {
            for p in points.iter_mut() {
                let t = Instant::now();
                let _ = std::hint::black_box(run_solver(problem, &p.solver, None, None));
                p.times.push(t.elapsed().as_secs_f64());
            }
        }
        let medians: Vec<f64> = points.iter_mut().map(|p| median(&mut p.times)).collect();
        println!(
            "\n## {} ({rounds} interleaved rounds, median µs)",
            problem.name()
        );
        if rows {
            println!(
                "{:>14} {:>9} {:>6} {:>7} {:>5} {:>5} {:>6} {:>9}",
                "method", "rtol", "mescd", "f", "jac", "lu", "steps", "µs"
            );
            for (p, t) in points.iter().zip(&medians) {
                let s = &p.result.stats;
                println!(
                    "{:>14} {:>9.2e} {:>6.2} {:>7} {:>5} {:>5} {:>6} {:>9.1}",
                    p.method,
                    p.rtol,
                    p.result.mescd,
                    s.rhs_evals + s.rhs_evals_jacobian,
                    s.jacobian_evals,
                    s.lu_decompositions,
                    s.steps_accepted + s.steps_rejected,
                    t * 1e6
                );
            }
        }
        println!(
            "{:>6} {:>16} {:>16} {:>16} {:>10}",
            "mescd", "radau5 µs", "radau5-direct µs", "bdf µs", "bdf/radau"
        );
        for level in 4..=10 {
            let best = |method: &str| {
                points
                    .iter()
                    .zip(&medians)
                    .filter(|(p, _)| p.method == method && p.result.mescd >= level as f64)
                    .map(|(_, &t)| t)
                    .fold(f64::INFINITY, f64::min)
            };
            let [r, rd, b] = METHODS.map(best);
            let cell = |t: f64| {
                if t.is_finite() {
                    format!("{:.1}", t * 1e6)
                } else {
                    "-".to_string()
                }
            };
            let ratio = b / r.min(rd);
            let ratio = if ratio.is_finite() {
                format!("{ratio:.2}")
            } else {
                "-".to_string()
            };
            println!(
                "{:>6} {:>16} {:>16} {:>16} {:>10}",
                format!("≥ {level}"),
                cell(r),
                cell(rd),
                cell(b),
                ratio
            );
        }
    }
}
