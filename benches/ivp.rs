//! One Radau IIA solve per reference problem at rtol 1e-6 and 1e-10 (customary atol), plus the
//! two RADAU5 comparison runs. Work counts are printed beside the criterion timings.
//!
//! Run: `cargo bench --bench ivp -- --noplot`.

use criterion::{Criterion, criterion_group, criterion_main};
use granhydro_integrator::Options;
use granhydro_integrator::problems::Problem;
use granhydro_integrator::run::{Method, run_problem};

fn problems(c: &mut Criterion) {
    let mut group = c.benchmark_group("radau5");
    group.sample_size(20);
    for problem in Problem::ALL {
        for rtol in [1e-6, 1e-10] {
            let o = Options::with_tolerances(rtol, problem.customary_atol(rtol));
            let r = run_problem(problem, Method::Radau5, &o, None, None).unwrap();
            let s = r.stats;
            eprintln!(
                "{:>6} rtol {rtol:.0e}: mescd {:.2}, f {}, jac {}, lu {}, steps {}/{}",
                problem.name(),
                r.mescd,
                s.rhs_evals,
                s.jacobian_evals,
                s.lu_decompositions,
                s.steps_accepted,
                s.steps_rejected
            );
            group.bench_function(format!("{}/{rtol:.0e}", problem.name()), |b| {
                b.iter(|| run_problem(problem, Method::Radau5, &o, None, None).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, problems);
criterion_main!(benches);
