//! One full coefficient evaluation (f, df/dn*, P_c, κ, μ, nμ) per closure, in ns per call.
//!
//! Run: `cargo bench --bench closures -- --noplot`.

use criterion::{Criterion, criterion_group, criterion_main};
use granhydro_closures::{PairCorrelation, State, closure_by_name, registered};
use std::hint::black_box;

fn evaluate(c: &mut Criterion) {
    let mut group = c.benchmark_group("closure_evaluate");
    // A state in the middle of the study's beds: n* = 0.5, T* = 1.
    let state = State::new(0.5, 1.0);
    for info in registered() {
        let closure = closure_by_name(info.name, Some(0.87), None).unwrap();
        group.bench_function(info.name, |b| b.iter(|| closure.evaluate(black_box(state))));
        group.bench_function(format!("{}/checked", info.name), |b| {
            b.iter(|| closure.coefficients(black_box(state)).unwrap())
        });
    }
    for model in PairCorrelation::registered() {
        let closure = closure_by_name("garzo-dufty", Some(0.87), Some(model)).unwrap();
        group.bench_function(format!("garzo-dufty/{model}"), |b| {
            b.iter(|| closure.evaluate(black_box(state)))
        });
    }
    group.finish();
}

criterion_group!(benches, evaluate);
criterion_main!(benches);
