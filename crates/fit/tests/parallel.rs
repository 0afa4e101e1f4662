//! The study model evaluates the points of a finite-difference Jacobian in one batch, solving
//! the profiles they need in parallel: the residuals do not depend on the number of threads,
//! they agree with point-by-point evaluation to the solver's tolerance, and each profile is
//! solved once.

use granhydro_fit::study::{Study, StudyModel};
use granhydro_lsq::Model;
use std::path::Path;

fn study() -> Study {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/study/study.toml");
    Study::load(&path).unwrap()
}

/// The base point and its central-difference neighbours in ε and in every q0*.
fn points(s: &Study) -> Vec<Vec<f64>> {
    let x: Vec<f64> = s.parameters().unwrap().iter().map(|p| p.value).collect();
    let mut indices = vec![0];
    indices.extend(s.layout().iter().filter_map(|d| d.heat_input));
    let mut out = vec![x.clone()];
    for i in indices {
        for sign in [1.0, -1.0] {
            let mut xp = x.clone();
            xp[i] *= 1.0 + sign * 1e-4;
            out.push(xp);
        }
    }
    out
}

/// The residuals of `points` from one batch on a pool of `threads` threads, after the base
/// point was evaluated alone (as a fit does before its Jacobian); and the profiles solved.
fn batch(s: &Study, points: &[Vec<f64>], threads: usize) -> (Vec<Vec<f64>>, usize) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let model = StudyModel::new(s, None).unwrap();
        let mut base = vec![0.0; model.residual_count()];
        model.residuals(&points[0], &mut base).unwrap();
        let mut outs = vec![vec![0.0; model.residual_count()]; points.len()];
        let results = model.residuals_batch(points, &mut outs);
        assert!(results.iter().all(Result::is_ok));
        (outs, model.profiles_solved())
    })
}

#[test]
fn a_batch_gives_the_same_residuals_on_one_thread_and_on_two() {
    let s = study();
    let pts = points(&s);
    let (one, solved_one) = batch(&s, &pts, 1);
    let (two, solved_two) = batch(&s, &pts, 2);
    assert_eq!(one, two, "bit for bit");
    // the base point's profiles, then every data set at ε ± h and each at its q0* ± h
    let datasets = s.layout().len();
    assert_eq!(solved_one, datasets + 2 * datasets + 2 * datasets);
    assert_eq!(solved_one, solved_two);
}

#[test]
fn a_batch_agrees_with_evaluating_point_after_point() {
    let s = study();
    let pts = points(&s);
    let (batched, _) = batch(&s, &pts, 2);
    let model = StudyModel::new(&s, None).unwrap();
    let tolerance = s.tolerance;
    for (x, b) in pts.iter().zip(&batched) {
        let mut r = vec![0.0; model.residual_count()];
        model.residuals(x, &mut r).unwrap();
        // residuals are (model − data)/σ with σ of a few % of the data: a profile solved to
        // the tolerance moves them by at most about tolerance/σ_rel
        let worst = r
            .iter()
            .zip(b)
            .map(|(u, v)| (u - v).abs())
            .fold(0.0, f64::max);
        println!("largest difference {worst:e} (tolerance {tolerance:e})");
        assert!(worst < 1e3 * tolerance, "{worst:e}");
    }
}
