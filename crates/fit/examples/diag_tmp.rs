#[path = "../tests/common/twin.rs"]
mod twin;
use granhydro_closures::closure_by_name;
use granhydro_experiment::rng::SplitMix64;
use granhydro_fit::study::{Dataset, Study, fit_study};
use granhydro_integrator::{Bed, Drive, ProfileOptions};
use twin::*;
fn main() {
    let seed: u64 = std::env::args().nth(1).unwrap().parse().unwrap();
    let gd = closure_by_name("garzo-dufty", Some(EPS), None).unwrap();
    let opts = ProfileOptions::with_tolerance(1e-10);
    let truth: Vec<_> = BEDS
        .iter()
        .map(|&(_, n, q, _)| {
            Bed::new(n, Drive::HeatInput(q))
                .unwrap()
                .solve(gd.as_ref(), &opts)
                .unwrap()
        })
        .collect();
    let mut rng = SplitMix64::new(seed);
    let ds: Vec<Dataset> = BEDS
        .iter()
        .zip(&truth)
        .map(|(&(l, n, q, z0), p)| {
            let mut data = measure(p, z0, 0.667, &mut rng);
            scale_densities(&mut data, 1.0 / UNITS);
            Dataset {
                name: l.into(),
                bed: Bed::new(n, Drive::HeatInput(1.2 * q)).unwrap(),
                floor: 1.2 * z0,
                normalize: false,
                data,
            }
        })
        .collect();
    let study = Study {
        closure: closure_by_name("garzo-dufty", Some(0.75), None).unwrap(),
        fit_restitution: true,
        tolerance: 1e-10,
        profile_intervals: Some(2.0),
        datasets: ds,
    };
    let t = std::time::Instant::now();
    let f = fit_study(&study, None, None).unwrap();
    let r = &f.result;
    println!(
        "{:?} chi2 {:.4} restarts {} profiles {} evals {}",
        t.elapsed(),
        r.chi2,
        r.stats.restarts,
        f.profiles_solved,
        r.stats.residual_evals
    );
    for p in &r.parameters {
        println!(
            "  {} {:.5} ±{:.4} {:?}",
            p.name,
            p.value,
            p.stderr.unwrap(),
            p.interval
        );
    }
    println!("{:?}", f.warnings);
}
