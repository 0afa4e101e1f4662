//! Normalization of densities in arbitrary units, by twin experiments on the study's four beds
//! (Huan et al. 2004, Table I: ε = 0.87 and its q0*; floors 0.45, 0.60, 0.30, 0.75 d).
//!
//! Data as a measurement gives them: heights every 0.27 d from 0.1 d above the floor up to where
//! the column mass falls to 1e-3 n_A (or, for partial coverage, only the lower two thirds of the
//! mass), densities in arbitrary units (× 37.2) with one-sigma errors 3 % + 0.005 n*,
//! T_z = 1.10 T and T_x = 0.95 T with 4 % errors each. The joint fit of ε, and per bed q0*, z0
//! and the density scale, starts 15-20 % off. Over 100 noise draws: the mean pull
//! (ε − 0.87)/σ_ε must lie within ±0.2 and every parameter must be within 2σ of its truth in at
//! least 90 % of the draws, for Garzó–Dufty and for elastic Enskog. The old normalization (data
//! rescaled so that their trapezoid integral is n_A) is run on the same draws and must show its
//! bias. The same holds when the data cover only the lower two thirds of each bed's mass, where
//! some fitted floors rise above the lowest data points (the model continues smoothly below
//! the floor there; `granhydro_fit::synth::model_at`). `examples/twin_normalize.rs` measures
//! any closure, coverage and normalization.
//!
//! `cargo test --release -p granhydro-fit --test normalize -- --nocapture` prints the tables.

mod common;

use common::twin::{EPS, Normalization, assert_unbiased, campaign, measure, report};
use granhydro_closures::closure_by_name;
use granhydro_experiment::rng::SplitMix64;
use granhydro_fit::study::{Dataset, Study, StudyError, StudyFitError, fit_study};
use granhydro_integrator::{Bed, Drive, ProfileOptions};

#[test]
fn a_fitted_density_scale_is_unbiased_where_the_trapezoid_was_not() {
    let fitted = campaign("garzo-dufty", 0.999, Normalization::Fitted);
    let trapezoid = campaign("garzo-dufty", 0.999, Normalization::Trapezoid);
    report("garzo-dufty, whole bed, fitted scale", &fitted);
    report("garzo-dufty, whole bed, trapezoid rescaling", &trapezoid);
    assert_unbiased("garzo-dufty whole bed", &fitted);
    // the test has the power to see the old bias
    assert!(trapezoid.0 > 0.5, "trapezoid mean pull {}", trapezoid.0);
}

#[test]
fn a_fitted_density_scale_is_unbiased_for_a_second_closure() {
    let r = campaign("elastic-enskog", 0.999, Normalization::Fitted);
    report("elastic-enskog, whole bed, fitted scale", &r);
    assert_unbiased("elastic-enskog whole bed", &r);
}

#[test]
fn a_fitted_density_scale_is_unbiased_on_the_lower_two_thirds_of_the_bed() {
    let r = campaign("garzo-dufty", 0.667, Normalization::Fitted);
    report("garzo-dufty, lower two thirds, fitted scale", &r);
    assert_unbiased("garzo-dufty lower two thirds", &r);
}

#[test]
fn a_fitted_density_scale_is_unbiased_on_part_of_the_bed_for_a_second_closure() {
    let r = campaign("elastic-enskog", 0.667, Normalization::Fitted);
    report("elastic-enskog, lower two thirds, fitted scale", &r);
    assert_unbiased("elastic-enskog lower two thirds", &r);
}

#[test]
fn too_little_mass_in_the_measured_range_is_a_clear_error() {
    let gd = closure_by_name("garzo-dufty", Some(EPS), None).unwrap();
    let bed = Bed::new(3.42, Drive::HeatInput(3.4)).unwrap();
    let p = bed.solve(gd.as_ref(), &ProfileOptions::default()).unwrap();
    // only the dilute top: heights above 99.5 % of the mass
    let from = p.height_of_mass_fraction(0.995).unwrap();
    let mut rng = SplitMix64::new(3);
    let mut data = measure(&p, 0.6, 0.9999, &mut rng);
    let keep: Vec<usize> = (0..data.z.len())
        .filter(|&i| data.z[i] - 0.6 > from)
        .collect();
    for v in [&mut data.z, &mut data.n, &mut data.t] {
        *v = keep.iter().map(|&i| v[i]).collect();
    }
    for v in [data.n_err.as_mut().unwrap(), data.t_err.as_mut().unwrap()] {
        *v = keep.iter().map(|&i| v[i]).collect();
    }
    let study = Study {
        closure: closure_by_name("garzo-dufty", Some(0.8), None).unwrap(),
        fit_restitution: true,
        tolerance: 1e-10,
        profile_intervals: None,
        sinks: granhydro_integrator::Sinks::none(),
        temperature_model: granhydro_integrator::one_temperature(),
        datasets: vec![Dataset {
            name: "top only".into(),
            bed: Bed::new(3.42, Drive::HeatInput(3.0)).unwrap(),
            floor: 0.6,
            normalize: true,
            data,
        }],
    };
    let err = fit_study(&study, None, None).unwrap_err();
    assert!(
        matches!(
            err,
            StudyFitError::Setup(StudyError::TooLittleMass { fraction, .. }) if fraction < 0.1
        ),
        "{err}"
    );
    let text = err.to_string();
    assert!(
        text.contains("top only") && text.contains("normalize = false"),
        "{text}"
    );
}
