//! The joint four-data-set fit (9 parameters: ε, and q0*, z0 per data set) of the study, on
//! data synthesized from Garzó–Dufty at ε = 0.87 (3 % noise, heights every 0.27 d), from a
//! start off by 10 % in ε (low) and 20 % in q0* and z0 (high). Target: median ≤ 2 s. Prints the
//! median of 7 fits and the evaluation counts. (ε 20 % low, 0.696, puts the N80 bed at random
//! close packing: no fluid start, and the fit refuses it.)
//!
//! Run: `cargo bench --bench fit`.

use granhydro_closures::closure_by_name;
use granhydro_experiment::rng::SplitMix64;
use granhydro_fit::study::{Dataset, Study, fit_study};
use granhydro_fit::synth::synthesize;
use granhydro_integrator::{Bed, Drive, ProfileOptions, solve};
use std::time::Instant;

fn main() {
    let beds = [
        ("N45 G15", 2.56, 3.3, 0.4),
        ("N60 G15", 3.42, 3.4, 0.6),
        ("N80 G15", 4.56, 3.5, 0.5),
        ("N60 G18", 3.42, 4.8, 0.7),
    ];
    for closure in ["garzo-dufty", "lun"] {
        let truth = closure_by_name(closure, Some(0.87), None).unwrap();
        let mut rng = SplitMix64::new(42);
        let datasets: Vec<Dataset> = beds
            .iter()
            .map(|&(name, n_a, q0, z0)| {
                let p = solve(
                    truth.as_ref(),
                    n_a,
                    q0,
                    &ProfileOptions::with_tolerance(1e-10),
                )
                .unwrap();
                // every 0.27 d from 0.1 d above the floor, within the profile's resolved top
                let top = z0 + p.summary.resolved_top_height;
                let heights: Vec<f64> = (0..34)
                    .map(|k| z0 + 0.1 + 0.27 * k as f64)
                    .filter(|&z| z <= top)
                    .collect();
                Dataset {
                    name: name.into(),
                    bed: Bed::new(n_a, Drive::HeatInput(q0 * 1.2)).unwrap(),
                    floor: z0 * 1.2,
                    normalize: false,
                    data: synthesize(&p, &heights, z0, 0.03, &mut rng).unwrap(),
                }
            })
            .collect();
        let study = Study {
            closure: closure_by_name(closure, Some(0.87 * 0.9), None).unwrap(),
            fit_restitution: true,
            tolerance: 1e-10,
            profile_intervals: None,
            sinks: granhydro_integrator::Sinks::none(),
            temperature_model: granhydro_integrator::one_temperature(),
            datasets,
        };
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..7 {
            let t = Instant::now();
            let f = fit_study(&study, None, None).unwrap();
            times.push(t.elapsed().as_secs_f64());
            last = Some(f);
        }
        times.sort_by(f64::total_cmp);
        let f = last.unwrap();
        println!(
            "{closure}: median {:.3} s (min {:.3}, max {:.3}) | {:?} after {} iterations, {} residual evaluations, {} Jacobians, {} profile solves | ε = {:.5} ± {:.5}",
            times[3],
            times[0],
            times[6],
            f.result.termination,
            f.result.stats.iterations,
            f.result.stats.residual_evals,
            f.result.stats.jacobian_evals,
            f.profiles_solved,
            f.result.parameters[0].value,
            f.result.parameters[0].stderr.unwrap_or(f64::NAN)
        );
    }
}
