//! One Radau IIA solve per reference problem at rtol 1e-6 and 1e-10 (customary atol), with
//! RADAU5's tolerance mapping (group `radau5`, the rows earlier sessions measured) and with the
//! direct mapping, the default (group `radau5-direct`), plus the two RADAU5 comparison runs. Work counts are printed beside the criterion timings; the
//! throughput criterion reports is accepted steps per second, so 1/throughput is the time per
//! step.
//!
//! Run: `cargo bench --bench ivp -- --noplot`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use granhydro_ode::nalgebra::{SVector, Vector2};
use granhydro_ode::problems::{Problem, Rober, Vdpol};
use granhydro_ode::{Options, Radau5, Solver, Stats, ToleranceMapping, run_solver};

fn report(label: &str, mescd: Option<f64>, s: &Stats) {
    let m = mescd.map_or(String::new(), |m| format!("mescd {m:.2}, "));
    eprintln!(
        "{label:>22}: {m}f {}, jac {}, lu {}, steps {}/{}",
        s.rhs_evals, s.jacobian_evals, s.lu_decompositions, s.steps_accepted, s.steps_rejected
    );
}

/// Radau IIA with a tolerance mapping.
fn radau5(o: Options, mapping: ToleranceMapping) -> Radau5 {
    Radau5 {
        tolerance_mapping: mapping,
        ..Radau5::new(o)
    }
}

fn problems(c: &mut Criterion) {
    for (name, mapping) in [
        ("radau5", ToleranceMapping::Radau5),
        ("radau5-direct", ToleranceMapping::Direct),
    ] {
        let mut group = c.benchmark_group(name);
        group.sample_size(20);
        for problem in Problem::ALL {
            for rtol in [1e-6, 1e-10] {
                let o = Options::with_tolerances(rtol, problem.customary_atol(rtol));
                let solver = radau5(o, mapping);
                let r = run_solver(problem, &solver, None, None).unwrap();
                let label = format!("{}/{rtol:.0e}", problem.name());
                report(&format!("{name} {label}"), Some(r.mescd), &r.stats);
                group.throughput(Throughput::Elements(r.stats.steps_accepted as u64));
                group.bench_function(label, |b| {
                    b.iter(|| run_solver(problem, &solver, None, None).unwrap())
                });
            }
        }
        group.finish();
    }
}

/// The two runs of the reference README with RADAU5's work counts.
fn radau5_runs(c: &mut Criterion) {
    let mut group = c.benchmark_group("radau5-runs");
    group.sample_size(50);
    let mut vdpol = Options::with_tolerances(1e-4, 1e-4);
    vdpol.initial_step = Some(1e-6);
    let solve_vdpol = || {
        radau5(vdpol.clone(), ToleranceMapping::Radau5)
            .solve(&Vdpol::default(), 0.0, Vector2::new(2.0, -0.6), 2.0)
            .unwrap()
    };
    let mut rober = Options::with_tolerances(1e-2, 1e-8);
    rober.initial_step = Some(1e-6);
    let solve_rober = || {
        radau5(rober.clone(), ToleranceMapping::Radau5)
            .solve(&Rober, 0.0, SVector::<f64, 3>::new(1.0, 0.0, 0.0), 0.3)
            .unwrap()
    };
    let s = solve_vdpol().stats;
    report("vdpol RADAU5 run", None, &s);
    group.throughput(Throughput::Elements(s.steps_accepted as u64));
    group.bench_function("vdpol", |b| b.iter(solve_vdpol));
    let s = solve_rober().stats;
    report("rober RADAU5 run", None, &s);
    group.throughput(Throughput::Elements(s.steps_accepted as u64));
    group.bench_function("rober", |b| b.iter(solve_rober));
    group.finish();
}

criterion_group!(benches, problems, radau5_runs);
criterion_main!(benches);
