//! Profile-likelihood intervals of a study fit, end to end, on one twin-experiment draw whose data
//! cover only the lower two thirds of each bed's mass (densities in exact units; see
//! `tests/normalize.rs` for the setup). With the model clamped at its floor, the fit of draw 1002
//! from the start 20 % off stopped in a spurious minimum on the kink (χ² ≈ 136.44 where a fit
//! from the truth reached ≈ 135.70); with the model continued below the floor both fits must
//! reach one minimum, and the profile search must return closed intervals that hold the fitted
//! value, with no restart (the search restarting from a lower χ² is tested on a model with two
//! true minima in `granhydro-lsq`'s `tests/profile.rs`).

mod common;

use common::twin::{BEDS, EPS, Normalization, study_of, truths};
use granhydro_closures::closure_by_name;
use granhydro_fit::study::{StudyModel, fit_study};
use granhydro_integrator::{Bed, Drive, Profile, ProfileOptions};
use granhydro_lsq::fit;

fn truth_profiles() -> Vec<Profile> {
    let gd = closure_by_name("garzo-dufty", Some(EPS), None).unwrap();
    let options = ProfileOptions::with_tolerance(1e-10);
    BEDS.iter()
        .map(|&(_, n_a, q0, _)| {
            let bed = Bed::new(n_a, Drive::HeatInput(q0)).unwrap();
            bed.solve(gd.as_ref(), &options).unwrap()
        })
        .collect()
}

#[test]
fn one_minimum_from_any_start_and_closed_intervals_for_every_parameter() {
    let truth = truth_profiles();
    let mut study = study_of("garzo-dufty", &truth, 1002, 0.667, Normalization::Exact);
    let plain = fit_study(&study, None, None).unwrap();
    // the reference: the fit started at the truth
    let model = StudyModel::new(&study, None).unwrap();
    let mut start = study.parameters().unwrap();
    for (p, t) in start.iter_mut().zip(truths(Normalization::Exact)) {
        p.value = t;
    }
    let from_truth = fit(&model, &start, &study.fit_options()).unwrap();
    assert!(
        (plain.result.chi2 - from_truth.chi2).abs() < 1e-3,
        "two minima: {} from 20 % off, {} from the truth",
        plain.result.chi2,
        from_truth.chi2
    );
    study.profile_intervals = Some(2.0);
    let profiled = fit_study(&study, None, None).unwrap();
    let r = &profiled.result;
    assert_eq!(r.stats.restarts, 0, "{:?}", profiled.warnings);
    assert!((r.chi2 - from_truth.chi2).abs() < 1e-3);
    for p in &r.parameters {
        let iv = p.interval.as_ref().unwrap();
        assert!(
            iv.lower.is_found() && iv.upper.is_found(),
            "{}: {iv:?}",
            p.name
        );
        assert!(
            iv.contains(p.value),
            "{}: {} outside {iv:?}",
            p.name,
            p.value
        );
    }
}
