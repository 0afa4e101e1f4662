//! Error against run time of the profile solver: the same bed solved with every integration
//! method at a range of tolerances, each profile scored against a reference solve at a much
//! tighter tolerance and timed over repeated solves (medians). The measure behind
//! `granhydro work-precision` and `benches/profile_work.rs`.

use crate::{Bed, Method, Profile, ProfileError, ProfileOptions};
use granhydro_closures::Closure;
use std::time::Instant;

/// Heights at which a profile is compared with the reference.
const HEIGHTS: usize = 201;

/// The largest relative deviation of n* and T* from `reference` at 201 heights evenly
/// spaced from the floor to `z_max` (dimensionless); None where either profile does not reach
/// a height.
pub fn profile_error(p: &Profile, reference: &Profile, z_max: f64) -> Option<f64> {
    let mut worst: f64 = 0.0;
    for i in 0..HEIGHTS {
        let z = z_max * i as f64 / (HEIGHTS - 1) as f64;
        let (a, b) = (p.at_height(z)?, reference.at_height(z)?);
        worst = worst
            .max(((a.density - b.density) / b.density).abs())
            .max(((a.temperature - b.temperature) / b.temperature).abs());
    }
    Some(worst)
}

/// The median wall time of `f` in seconds over repeated calls: as many as fill about
/// `budget` seconds, at least 5 and at most 501.
pub fn median_seconds(budget: f64, mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    f();
    let once = start.elapsed().as_secs_f64();
    let reps = ((budget / once.max(1e-6)) as usize).clamp(5, 501) | 1;
    let mut times: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[reps / 2]
}

/// One solve of a work-precision report.
#[derive(Clone, Debug)]
pub struct WorkPoint {
    /// The integration method.
    pub method: Method,
    /// The profile tolerance.
    pub tolerance: f64,
    /// The measurement, or why the solve failed.
    pub outcome: Result<WorkMeasure, ProfileError>,
}

/// Accuracy and cost of one method at one tolerance.
#[derive(Clone, Copy, Debug)]
pub struct WorkMeasure {
    /// [`profile_error`] against the reference.
    pub error: f64,
    /// Median wall time of one solve, in seconds.
    pub seconds: f64,
    /// Shooting integrations.
    pub shots: usize,
    /// f evaluations, those of finite-difference Jacobians included.
    pub rhs_evals: usize,
    /// Jacobian evaluations.
    pub jacobians: usize,
    /// LU decompositions.
    pub lu_decompositions: usize,
}

/// What a work-precision report compares.
#[derive(Clone, Debug)]
pub struct WorkPlan {
    /// Methods, in report order.
    pub methods: Vec<Method>,
    /// Tolerances, in report order.
    pub tolerances: Vec<f64>,
    /// The reference solve's tolerance (Radau IIA).
    pub reference_tolerance: f64,
    /// Seconds of repeated solves per point.
    pub budget: f64,
}

impl Default for WorkPlan {
    /// Every method at tolerances 1e-4 … 1e-12 against a reference at 1e-13, 0.3 s per point.
    fn default() -> Self {
        WorkPlan {
            methods: Method::ALL.to_vec(),
            tolerances: (4..=12).map(|k| 10f64.powi(-k)).collect(),
            reference_tolerance: 1e-13,
            budget: 0.3,
        }
    }
}

/// The work-precision report of `bed` with `closure`: every method of `plan` at every
/// tolerance, the other options from `base`; the error up to the height below which 99.9 % of
/// the grains lie. Fails only if the reference solve fails.
pub fn work_precision(
    bed: &Bed,
    closure: &dyn Closure,
    base: &ProfileOptions,
    plan: &WorkPlan,
) -> Result<Vec<WorkPoint>, ProfileError> {
    let options = |method, tolerance| ProfileOptions {
        method,
        tolerance,
        ..base.clone()
    };
    let reference = bed.solve(closure, &options(Method::Radau5, plan.reference_tolerance))?;
    let z_max = reference
        .height_of_mass_fraction(0.999)
        .unwrap_or(reference.summary.resolved_top_height);
    let mut points = Vec::new();
    for &method in &plan.methods {
        for &tolerance in &plan.tolerances {
            let o = options(method, tolerance);
            let outcome = bed.solve(closure, &o).and_then(|p| {
                let error =
                    profile_error(&p, &reference, z_max).ok_or(ProfileError::NonFinite {
                        quantity: "profile below the reference's 99.9 % height",
                        column_mass: None,
                    })?;
                let seconds = median_seconds(plan.budget, || {
                    std::hint::black_box(bed.solve(closure, &o).ok());
                });
                let s = p.stats.integrator;
                Ok(WorkMeasure {
                    error,
                    seconds,
                    shots: p.stats.shooting_iterations,
                    rhs_evals: s.rhs_evals + s.rhs_evals_jacobian,
                    jacobians: s.jacobian_evals,
                    lu_decompositions: s.lu_decompositions,
                })
            });
            points.push(WorkPoint {
                method,
                tolerance,
                outcome,
            });
        }
    }
    Ok(points)
}

/// The report as a text table, one row per point: method, tolerance, error, median time in
/// ms, shots, f-evaluations, Jacobians, LU decompositions (a failed solve: its error).
pub fn table(points: &[WorkPoint]) -> String {
    let mut out = format!(
        "{:>8} {:>7} {:>10} {:>10} {:>6} {:>8} {:>6} {:>6}\n",
        "method", "tol", "error", "median ms", "shots", "f-evals", "jac", "LU"
    );
    for p in points {
        out += &match &p.outcome {
            Ok(m) => format!(
                "{:>8} {:>7.0e} {:>10.2e} {:>10.3} {:>6} {:>8} {:>6} {:>6}\n",
                p.method.name(),
                p.tolerance,
                m.error,
                m.seconds * 1e3,
                m.shots,
                m.rhs_evals,
                m.jacobians,
                m.lu_decompositions
            ),
            Err(e) => format!("{:>8} {:>7.0e} failed: {e}\n", p.method.name(), p.tolerance),
        };
    }
    out
}
