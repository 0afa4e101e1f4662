//! A Garzó–Dufty profile (ε = 0.87) of each of the study's four beds at tolerance 1e-8, with
//! Radau IIA; work counts printed beside the criterion timings. Target ≤ 1 ms per profile.
//!
//! Run: `cargo bench --bench profile -- --noplot`.

use criterion::{Criterion, criterion_group, criterion_main};
use granhydro_closures::closure_by_name;
use granhydro_integrator::{ProfileOptions, solve};

const BEDS: [(&str, f64, f64); 4] = [
    ("n45g15", 2.56, 3.3),
    ("n60g15", 3.42, 3.4),
    ("n80g15", 4.56, 3.5),
    ("n60g18", 3.42, 4.8),
];

fn beds(c: &mut Criterion) {
    let gd = closure_by_name("garzo-dufty", Some(0.87), None).unwrap();
    let opts = ProfileOptions::with_tolerance(1e-8);
    let mut group = c.benchmark_group("profile-gd-1e-8");
    group.sample_size(50);
    for (name, n_a, q0) in BEDS {
        let p = solve(gd.as_ref(), n_a, q0, &opts).unwrap();
        let s = p.stats;
        eprintln!(
            "{name}: shots {}, IVPs {}, f {} (+{} for Jacobians, +{} mesh/quadrature), \
             Jacobians {}, LU {}, steps {}/{}, mesh {}",
            s.shooting_iterations,
            s.ivp_solves,
            s.integrator.rhs_evals,
            s.integrator.rhs_evals_jacobian,
            s.extra_rhs_evals,
            s.integrator.jacobian_evals,
            s.integrator.lu_decompositions,
            s.integrator.steps_accepted,
            s.integrator.steps_rejected,
            p.len()
        );
        group.bench_function(name, |b| {
            b.iter(|| solve(gd.as_ref(), n_a, q0, &opts).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, beds);
criterion_main!(benches);
