//! Twin experiments: data synthesized from the study's four beds (ε = 0.87, q0* from its
//! table, chosen floors z0) with the study's resolution (heights every 0.27 d, 3 % noise in n
//! and T), fitted jointly (9 parameters) from a start 10-20 % off. Coverage: each parameter
//! within 2 standard errors of the truth in at least 90 % of 50 noise draws.
//!
//! `cargo test --release -p granhydro-fit --test twin -- --nocapture` prints the table.

use granhydro_closures::closure_by_name;
use granhydro_experiment::rng::SplitMix64;
use granhydro_fit::study::{Dataset, Study, fit_study};
use granhydro_fit::synth::synthesize;
use granhydro_integrator::{Bed, Drive, ProfileOptions, solve};

const BEDS: [(&str, f64, f64, f64); 4] = [
    ("N45 G15", 2.56, 3.3, 0.4),
    ("N60 G15", 3.42, 3.4, 0.6),
    ("N80 G15", 4.56, 3.5, 0.5),
    ("N60 G18", 3.42, 4.8, 0.7),
];
const EPS: f64 = 0.87;
const NOISE: f64 = 0.03;

/// The measured heights: every 0.27 d from just above the floor, up to the profile's resolved
/// top (a dilute theory's bed may end below the 34th height; data above it would only repeat
/// the top's state).
fn heights(z0: f64, top: f64) -> Vec<f64> {
    (0..34)
        .map(|k| z0 + 0.1 + 0.27 * k as f64)
        .filter(|&z| z <= z0 + top)
        .collect()
}

fn study(name: &str, seed: u64) -> Study {
    let truth = closure_by_name(name, Some(EPS), None).unwrap();
    let opts = ProfileOptions::with_tolerance(1e-10);
    let mut rng = SplitMix64::new(seed);
    let datasets = BEDS
        .iter()
        .map(|&(label, n_a, q0, z0)| {
            let p = solve(truth.as_ref(), n_a, q0, &opts).unwrap();
            Dataset {
                name: label.into(),
                bed: Bed::new(n_a, Drive::HeatInput(q0 * 1.15)).unwrap(),
                // start 15 % high in q0 and z0
                floor: z0 * 1.15,
                normalize: false,
                data: synthesize(
                    &p,
                    &heights(z0, p.summary.resolved_top_height),
                    z0,
                    NOISE,
                    &mut rng,
                )
                .unwrap(),
            }
        })
        .collect();
    Study {
        // start 15 % low in ε
        closure: closure_by_name(name, Some(EPS * 0.85), None).unwrap(),
        fit_restitution: true,
        tolerance: 1e-10,
        profile_intervals: None,
        sinks: granhydro_integrator::Sinks::none(),
        temperature_model: granhydro_integrator::one_temperature(),
        datasets,
    }
}

fn coverage(name: &str, draws: u64) {
    let truth: Vec<f64> = std::iter::once(EPS)
        .chain(BEDS.iter().flat_map(|b| [b.2, b.3]))
        .collect();
    let mut inside = vec![0usize; truth.len()];
    let mut names = Vec::new();
    let mut total_time = Vec::new();
    let mut evals = Vec::new();
    for seed in 0..draws {
        let s = study(name, 1000 + seed);
        let t = std::time::Instant::now();
        let fit = fit_study(&s, None, None).unwrap_or_else(|e| panic!("{name} draw {seed}: {e}"));
        total_time.push(t.elapsed().as_secs_f64());
        evals.push(fit.result.stats.residual_evals);
        assert!(
            fit.result.converged,
            "{name} draw {seed}: {:?}",
            fit.result.termination
        );
        assert!(fit.weighted);
        names = fit
            .result
            .parameters
            .iter()
            .map(|p| p.name.clone())
            .collect();
        for (k, p) in fit.result.parameters.iter().enumerate() {
            let se = p.stderr.expect("identifiable");
            if (p.value - truth[k]).abs() <= 2.0 * se {
                inside[k] += 1;
            }
        }
    }
    total_time.sort_by(f64::total_cmp);
    evals.sort();
    println!(
        "{name}: {draws} draws, median fit {:.3} s, median residual evaluations {}",
        total_time[total_time.len() / 2],
        evals[evals.len() / 2]
    );
    for (k, n) in names.iter().enumerate() {
        println!("  {n:<22} within 2σ in {}/{draws}", inside[k]);
        assert!(
            inside[k] as f64 >= 0.9 * draws as f64,
            "{name}: {n} covered in {}/{draws}",
            inside[k]
        );
    }
}

#[test]
fn twin_experiment_coverage_garzo_dufty() {
    coverage("garzo-dufty", 50);
}

#[test]
fn twin_experiment_coverage_lun() {
    coverage("lun", 50);
}
