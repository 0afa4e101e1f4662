//! Twin experiments of normalization on the study's four beds, shared by `tests/normalize.rs`
//! and `examples/twin_normalize.rs` (see the test's docs for the setup).
#![allow(dead_code)]

use granhydro_closures::{Closure, closure_by_name};
use granhydro_experiment::rng::SplitMix64;
use granhydro_fit::data::ProfileData;
use granhydro_fit::study::{Dataset, Study, StudyModel, fit_study};
use granhydro_integrator::{Bed, Drive, Profile, ProfileOptions};
use granhydro_lsq::{FitResult, fit};

pub const BEDS: [(&str, f64, f64, f64); 4] = [
    ("N45 G15", 2.56, 3.3, 0.45),
    ("N60 G15", 3.42, 3.4, 0.60),
    ("N80 G15", 4.56, 3.5, 0.30),
    ("N60 G18", 3.42, 4.8, 0.75),
];
pub const EPS: f64 = 0.87;
pub const UNITS: f64 = 37.2;
pub const DRAWS: u64 = 100;

/// How the densities reach the fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Normalization {
    /// `normalize = true`: a fitted density scale per data set.
    Fitted,
    /// The old way: data rescaled so that their trapezoid integral is n_A, then fitted as exact.
    Trapezoid,
    /// The densities in the model's units (the data divided by the true scale): the reference.
    Exact,
}

/// One data set of draw `rng` from the true profile: heights from 0.1 d above the floor to the
/// height below which `mass_fraction` of the grains lie.
pub fn measure(p: &Profile, z0: f64, mass_fraction: f64, rng: &mut SplitMix64) -> ProfileData {
    let top = p.height_of_mass_fraction(mass_fraction).unwrap();
    let mut d = ProfileData {
        z: Vec::new(),
        n: Vec::new(),
        t: Vec::new(),
        n_err: Some(Vec::new()),
        t_err: Some(Vec::new()),
    };
    let mut h = 0.1;
    while h <= top {
        let pt = p.at_height(h).unwrap();
        let sn = 0.03 * pt.density + 0.005;
        let (tz, tx) = (1.10 * pt.temperature, 0.95 * pt.temperature);
        let (sz, sx) = (0.04 * tz, 0.04 * tx);
        let tz_m = tz + sz * rng.normal();
        let tx_m = tx + sx * rng.normal();
        d.z.push(z0 + h);
        d.n.push(UNITS * (pt.density + sn * rng.normal()));
        d.n_err.as_mut().unwrap().push(UNITS * sn);
        // the isotropic temperature the fit compares with, T = T_z/3 + 2 T_x/3
        d.t.push(tz_m / 3.0 + 2.0 * tx_m / 3.0);
        d.t_err
            .as_mut()
            .unwrap()
            .push((sz * sz / 9.0 + 4.0 * sx * sx / 9.0).sqrt());
        h += 0.27;
    }
    d
}

/// n and its errors multiplied by `s`.
pub fn scale_densities(d: &mut ProfileData, s: f64) {
    d.n.iter_mut().for_each(|v| *v *= s);
    d.n_err.as_mut().unwrap().iter_mut().for_each(|v| *v *= s);
}

/// The old normalization: n and its errors scaled so that ∫ n dz (trapezoid) = n_A.
pub fn rescale_by_trapezoid(d: &mut ProfileData, area_density: f64) {
    let s = area_density / d.integral_n();
    scale_densities(d, s);
}

/// How a draw measures the fit's uncertainty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Uncertainty {
    /// Standard errors only.
    Standard,
    /// The fit's 2σ profile-likelihood intervals (`profile_intervals = 2`).
    ProfileIntervals,
    /// The likelihood ratio at the truth: per parameter one fit with that parameter held at its
    /// true value; the truth lies inside the s-σ profile-likelihood interval exactly when
    /// Δχ² = χ²(truth held) − χ²_min ≤ s², so the signed root ±√Δχ² is the pull those
    /// intervals imply — at one constrained fit per parameter instead of a search.
    LikelihoodRatio,
}

/// The pulls of every parameter of one draw, in the study's parameter order.
pub struct Draw {
    /// (fitted − true)/σ, σ the standard error.
    pub standard: Vec<f64>,
    /// The pulls of the profile likelihood, when measured: for
    /// [`Uncertainty::ProfileIntervals`] 2(fitted − true)/(half-width of the 2σ interval on
    /// the truth's side), for [`Uncertainty::LikelihoodRatio`] sign(fitted − true) √Δχ²; a pull
    /// within ±2 means the truth lies inside the 2σ interval.
    pub profile: Option<Vec<f64>>,
}

/// The study of draw `seed`: the four beds measured as [`measure`] does, start values 20 % off
/// (ε from 0.75).
pub fn study_of(
    name: &str,
    truth: &[Profile],
    seed: u64,
    mass_fraction: f64,
    how: Normalization,
) -> Study {
    let mut rng = SplitMix64::new(seed);
    let datasets: Vec<Dataset> = BEDS
        .iter()
        .zip(truth)
        .map(|(&(label, n_a, q0, z0), p)| {
            let mut data = measure(p, z0, mass_fraction, &mut rng);
            match how {
                Normalization::Trapezoid => rescale_by_trapezoid(&mut data, n_a),
                Normalization::Exact => scale_densities(&mut data, 1.0 / UNITS),
                Normalization::Fitted => {}
            }
            Dataset {
                name: label.into(),
                bed: Bed::new(n_a, Drive::HeatInput(1.2 * q0)).unwrap(),
                floor: 1.2 * z0,
                normalize: how == Normalization::Fitted,
                data,
            }
        })
        .collect();
    Study {
        closure: closure_by_name(name, Some(0.75), None).unwrap(),
        fit_restitution: true,
        tolerance: 1e-10,
        profile_intervals: None,
        sinks: granhydro_integrator::Sinks::none(),
        temperature_model: granhydro_integrator::one_temperature(),
        datasets,
    }
}

/// The true values of the study's parameters, in its order.
pub fn truths(how: Normalization) -> Vec<f64> {
    let mut t = vec![EPS];
    for &(_, _, q0, z0) in &BEDS {
        t.extend([q0, z0]);
        if how == Normalization::Fitted {
            t.push(UNITS);
        }
    }
    t
}

/// One draw, its uncertainties measured as `by` says.
pub fn draw(
    name: &str,
    truth: &[Profile],
    seed: u64,
    mass_fraction: f64,
    how: Normalization,
    by: Uncertainty,
) -> Draw {
    let mut study = study_of(name, truth, seed, mass_fraction, how);
    if by == Uncertainty::ProfileIntervals {
        study.profile_intervals = Some(2.0);
    }
    let fit = fit_study(&study, None, None).unwrap_or_else(|e| panic!("{name} draw {seed}: {e}"));
    let truths = truths(how);
    let ps = &fit.result.parameters;
    let standard = ps
        .iter()
        .zip(&truths)
        .map(|(p, t)| (p.value - t) / p.stderr.expect("a standard error"))
        .collect();
    let profile = match by {
        Uncertainty::Standard => None,
        Uncertainty::ProfileIntervals => Some(
            ps.iter()
                .zip(&truths)
                .map(|(p, t)| {
                    let iv = p.interval.as_ref().expect("a profile interval");
                    let end = if *t > p.value { iv.upper } else { iv.lower };
                    2.0 * (p.value - t) / (end.value() - p.value).abs()
                })
                .collect(),
        ),
        Uncertainty::LikelihoodRatio => Some(signed_roots(&study, &fit.result, &truths)),
    };
    Draw { standard, profile }
}

/// sign(fitted − true) √(χ²(parameter k held at its truth) − χ²_min) for every parameter k,
/// each constrained fit started from the best fit; χ²_min is the lowest χ² seen (a constrained
/// fit below the fit's own minimum shows that the fit stopped in a local one).
pub fn signed_roots(study: &Study, best: &FitResult, truths: &[f64]) -> Vec<f64> {
    let model = StudyModel::new(study, None).unwrap();
    let options = study.fit_options();
    let mut start = study.parameters().unwrap();
    for (p, b) in start.iter_mut().zip(&best.parameters) {
        p.value = b.value;
    }
    let held: Vec<f64> = (0..start.len())
        .map(|k| {
            let mut p = start.clone();
            p[k].value = truths[k];
            p[k].fixed = true;
            fit(&model, &p, &options)
                .unwrap_or_else(|e| panic!("{} held at its truth: {e}", p[k].name))
                .chi2
        })
        .collect();
    let chi2_min = held.iter().cloned().fold(best.chi2, f64::min);
    held.iter()
        .zip(&best.parameters)
        .zip(truths)
        .map(|((c, p), t)| (p.value - t).signum() * (c - chi2_min).max(0.0).sqrt())
        .collect()
}

/// `draws` draws, on two threads.
pub fn pulls(
    name: &str,
    mass_fraction: f64,
    how: Normalization,
    by: Uncertainty,
    draws: u64,
) -> Vec<Draw> {
    let truth_closure: Box<dyn Closure> = closure_by_name(name, Some(EPS), None).unwrap();
    let options = ProfileOptions::with_tolerance(1e-10);
    let truth: Vec<Profile> = BEDS
        .iter()
        .map(|&(_, n_a, q0, _)| {
            let bed = Bed::new(n_a, Drive::HeatInput(q0)).unwrap();
            bed.solve(truth_closure.as_ref(), &options).unwrap()
        })
        .collect();
    std::thread::scope(|scope| {
        let workers: Vec<_> = (0..2u64)
            .map(|w| {
                let truth = &truth;
                scope.spawn(move || {
                    (0..draws)
                        .filter(|s| s % 2 == w)
                        .map(|s| draw(name, truth, 1000 + s, mass_fraction, how, by))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    })
}

/// Mean pull of ε and the 2σ coverage of every parameter over the draws, by standard errors.
pub fn campaign(name: &str, mass_fraction: f64, how: Normalization) -> (f64, Vec<f64>) {
    let all: Vec<Vec<f64>> = pulls(name, mass_fraction, how, Uncertainty::Standard, DRAWS)
        .into_iter()
        .map(|d| d.standard)
        .collect();
    summarize(&all)
}

/// Mean pull of ε and the 2σ coverage of every parameter of the given pulls.
pub fn summarize(pulls: &[Vec<f64>]) -> (f64, Vec<f64>) {
    let n = pulls.len() as f64;
    let mean_pull = pulls.iter().map(|p| p[0]).sum::<f64>() / n;
    let coverage = (0..pulls[0].len())
        .map(|k| pulls.iter().filter(|p| p[k].abs() <= 2.0).count() as f64 / n)
        .collect();
    (mean_pull, coverage)
}

pub fn report(label: &str, (mean_pull, coverage): &(f64, Vec<f64>)) {
    let min = coverage.iter().cloned().fold(f64::INFINITY, f64::min);
    println!(
        "{label}: mean pull of ε {mean_pull:+.2}, 2σ coverage ε {:.0} %, lowest over all \
         parameters {:.0} %",
        100.0 * coverage[0],
        100.0 * min
    );
}

pub fn assert_unbiased(label: &str, (mean_pull, coverage): &(f64, Vec<f64>)) {
    assert!(mean_pull.abs() <= 0.2, "{label}: mean pull {mean_pull}");
    for (k, c) in coverage.iter().enumerate() {
        assert!(*c >= 0.9, "{label}: parameter {k} coverage {c}");
    }
}
