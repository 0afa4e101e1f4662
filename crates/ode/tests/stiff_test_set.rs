//! Radau IIA (order 5) on the stiff test set, against published reference solutions and
//! Hairer's RADAU5 work counts (`data/reference/ivp-README.md`).
// Published values keep all their digits.
#![allow(clippy::excessive_precision)]

use granhydro_ode::nalgebra::{Const, SVector, Vector1, Vector2};
use granhydro_ode::problems::{Problem, Rober, Vdpol, mescd};
use granhydro_ode::{
    Bdf, DenseSegment, Direction, Dopri5, Event, IntegrationError, OdeSystem, Options, Radau5,
    Solver, Stats, ToleranceMapping,
};
use granhydro_ode::{Method, run_problem, run_solver};

/// A run with RADAU5's tolerance mapping (the one its work counts and the earlier accuracy
/// figures refer to).
fn run(problem: Problem, rtol: f64) -> granhydro_ode::RunResult {
    run_mapped(problem, rtol, ToleranceMapping::Radau5)
}

#[test]
fn the_default_solver_delivers_the_requested_accuracy() {
    // The library's and `ivp`'s default is the direct mapping: every test-set problem then
    // keeps about -log10(rtol) - 1 correct digits (POLLU with RADAU5's mapping keeps 4.7 at 1e-6).
    assert_eq!(
        Radau5::default().tolerance_mapping,
        ToleranceMapping::Direct
    );
    for p in [Problem::Pollu, Problem::Hires] {
        for rtol in [1e-6, 1e-8, 1e-10] {
            let options = Options::with_tolerances(rtol, p.customary_atol(rtol));
            let r = run_problem(p, Method::Radau5, &options, None, None).unwrap();
            assert!(
                r.mescd >= -rtol.log10() - 1.0,
                "{} at {rtol}: {:.2}",
                p.name(),
                r.mescd
            );
        }
    }
}

/// A run with a tolerance mapping (RADAU5's default or direct).
fn run_mapped(problem: Problem, rtol: f64, mapping: ToleranceMapping) -> granhydro_ode::RunResult {
    let options = Options::with_tolerances(rtol, problem.customary_atol(rtol));
    let solver = Radau5 {
        tolerance_mapping: mapping,
        ..Radau5::new(options)
    };
    run_solver(problem, &solver, None, None)
        .unwrap_or_else(|e| panic!("{} at rtol {rtol}: {e}", problem.name()))
}

/// mescd ≥ -log10(rtol) - 1 at rtol = 1e-6, 1e-8, 1e-10, and the error falls as rtol falls.
fn accuracy_and_proportionality(problem: Problem, mapping: ToleranceMapping) {
    let mut previous = f64::NEG_INFINITY;
    for rtol in [1e-6, 1e-8, 1e-10] {
        let r = run_mapped(problem, rtol, mapping);
        println!(
            "{:>6} {mapping:?} rtol {rtol:.0e}: mescd {:.2}, scd {:.2}, {:?}",
            problem.name(),
            r.mescd,
            r.scd,
            r.stats
        );
        assert!(
            r.mescd >= -rtol.log10() - 1.0,
            "{} at rtol {rtol}: mescd {:.2} < {:.0}",
            problem.name(),
            r.mescd,
            -rtol.log10() - 1.0
        );
        assert!(
            r.mescd > previous + 0.5,
            "{}: error does not fall with rtol",
            problem.name()
        );
        previous = r.mescd;
    }
}

// With RADAU5's own tolerance mapping (which the work comparisons below need).
#[test]
fn rober_accuracy() {
    accuracy_and_proportionality(Problem::Rober, ToleranceMapping::Radau5);
}

#[test]
fn vdpol_accuracy() {
    accuracy_and_proportionality(Problem::Vdpol, ToleranceMapping::Radau5);
}

#[test]
fn orego_accuracy() {
    accuracy_and_proportionality(Problem::Orego, ToleranceMapping::Radau5);
}

// With the direct mapping (rtol bounds the local error estimate itself): all five meet the bar.
#[test]
fn accuracy_with_direct_tolerances_all_five() {
    for p in [
        Problem::Rober,
        Problem::Vdpol,
        Problem::Hires,
        Problem::Orego,
        Problem::Pollu,
    ] {
        accuracy_and_proportionality(p, ToleranceMapping::Direct);
    }
}

/// With RADAU5's mapping HIRES (8.74 at 1e-10) and POLLU (4.67, 6.20, 8.54) fall short of the
/// bar; the parts that do meet it (HIRES at 1e-6 and 1e-8; proportionality for both) are
/// asserted so that a regression shows.
#[test]
fn hires_and_pollu_where_they_meet_the_bound() {
    for (p, rtol) in [(Problem::Hires, 1e-6), (Problem::Hires, 1e-8)] {
        let r = run(p, rtol);
        assert!(
            r.mescd >= -rtol.log10() - 1.0,
            "{} {rtol}: {:.2}",
            p.name(),
            r.mescd
        );
    }
    for p in [Problem::Hires, Problem::Pollu] {
        let m: Vec<f64> = [1e-6, 1e-8, 1e-10]
            .iter()
            .map(|&r| run(p, r).mescd)
            .collect();
        assert!(
            m[1] > m[0] + 0.5 && m[2] > m[1] + 0.5,
            "{}: {m:?}",
            p.name()
        );
    }
}

#[test]
fn e5_is_solved_without_failure() {
    for rtol in [1e-6, 1e-8, 1e-10] {
        let r = run(Problem::E5, rtol);
        println!(
            "e5 rtol {rtol:.0e}: mescd {:.2}, scd {:.2}, y = {:?}",
            r.mescd, r.scd, r.y
        );
        assert!(r.y.iter().all(|v| v.is_finite()));
        // y2 = y3 + y4 is an invariant of E5; it must hold to the absolute tolerance scale.
        assert!((r.y[1] - r.y[2] - r.y[3]).abs() < 1e-3 * r.y[1].abs() + 1.7e-24);
        assert!(r.mescd > 3.0);
    }
}

/// Radau IIA with RADAU5's tolerance mapping, as in Hairer's code.
fn radau5_mapped(o: Options) -> Radau5 {
    Radau5 {
        tolerance_mapping: ToleranceMapping::Radau5,
        ..Radau5::new(o)
    }
}

fn within(ours: usize, radau5: usize) -> bool {
    ours as f64 <= 1.2 * radau5 as f64
}

fn print_counts(name: &str, s: &Stats, reference: [usize; 5]) {
    println!(
        "{name}: f-evals {} (RADAU5 {}), Jacobians {} ({}), LU {} ({}), accepted {} ({}), rejected {} ({}), Newton failures {}",
        s.rhs_evals,
        reference[0],
        s.jacobian_evals,
        reference[1],
        s.lu_decompositions,
        reference[2],
        s.steps_accepted,
        reference[3],
        s.steps_rejected,
        reference[4],
        s.newton_failures
    );
}

/// VDPOL y0 = (2, -0.6), rtol = atol = 1e-4, h0 = 1e-6, analytic Jacobian: RADAU5 needs 2248
/// f-evaluations, 162 Jacobians, 252 LU decompositions and ends at (1.706163410178080,
/// -0.8927971289301173).
#[test]
fn vdpol_work_within_1_2_of_radau5() {
    let mut o = Options::with_tolerances(1e-4, 1e-4);
    o.initial_step = Some(1e-6);
    let sol = radau5_mapped(o)
        .solve(&Vdpol::default(), 0.0, Vector2::new(2.0, -0.6), 2.0)
        .unwrap();
    let s = sol.stats;
    print_counts("vdpol", &s, [2248, 162, 252, 242, 8]);
    assert!(
        within(s.rhs_evals, 2248)
            && within(s.jacobian_evals, 162)
            && within(s.lu_decompositions, 252)
    );
    // End values agree with RADAU5's to the accuracy the tolerance implies (both are ~1e-5 off
    // the true solution at this tolerance).
    let radau5 = [1.706163410178080, -0.8927971289301173];
    for (ours, theirs) in sol.y_end.iter().zip(radau5) {
        assert!(
            (ours - theirs).abs() < 1e-4 * (1.0 + theirs.abs()),
            "{ours} vs {theirs}"
        );
    }
}

/// ROBER on [0, 0.3], rtol 1e-2, atol 1e-8, h0 = 1e-6: RADAU5 needs 88 f-evaluations,
/// 8 Jacobians, 15 LU decompositions and ends at (9.886740138499884e-01, 3.447720471782070e-05,
/// 1.129150894529390e-02).
#[test]
fn rober_work_within_1_2_of_radau5() {
    let mut o = Options::with_tolerances(1e-2, 1e-8);
    o.initial_step = Some(1e-6);
    let sol = radau5_mapped(o)
        .solve(&Rober, 0.0, SVector::<f64, 3>::new(1.0, 0.0, 0.0), 0.3)
        .unwrap();
    let s = sol.stats;
    print_counts("rober", &s, [88, 8, 15, 15, 1]);
    assert!(
        within(s.rhs_evals, 88) && within(s.jacobian_evals, 8) && within(s.lu_decompositions, 15),
        "{s:?}"
    );
    let radau5 = [
        9.886740138499884e-01,
        3.447720471782070e-05,
        1.129150894529390e-02,
    ];
    let m = mescd(sol.y_end.as_slice(), &radau5, 1e-2, 1e-8);
    println!("rober: agreement with RADAU5's end value, mescd {m:.1}");
    assert!(m >= 2.0, "agreement with RADAU5's end value: mescd {m}");
}

/// Harmonic oscillator y'' = -y: exact solution (cos t, -sin t).
struct Oscillator;
impl OdeSystem<Const<2>> for Oscillator {
    fn rhs(&self, _t: f64, y: &Vector2<f64>, dy: &mut Vector2<f64>) {
        *dy = Vector2::new(y[1], -y[0]);
    }
}

#[test]
fn observed_order_at_fixed_step_is_5() {
    let mut errors = Vec::new();
    let steps = [8, 16, 32, 64];
    for &m in &steps {
        let mut s = Radau5::new(Options::with_tolerances(1e-14, 1e-16));
        s.fixed_step = Some(1.0 / m as f64);
        let sol = s
            .solve(&Oscillator, 0.0, Vector2::new(1.0, 0.0), 1.0)
            .unwrap();
        assert_eq!(sol.stats.steps_accepted, m);
        let e = ((sol.y_end[0] - 1f64.cos()).powi(2) + (sol.y_end[1] + 1f64.sin()).powi(2)).sqrt();
        errors.push(e);
    }
    for k in 1..errors.len() {
        let order = (errors[k - 1] / errors[k]).log2();
        println!(
            "h = 1/{}: error {:.3e}, observed order {order:.3}",
            steps[k], errors[k]
        );
        assert!((order - 5.0).abs() <= 0.2, "observed order {order}");
    }
}

/// The oscillator on [0, 1] with m fixed steps and dense output.
fn fixed_step_dense(m: usize) -> granhydro_ode::Solution<Const<2>> {
    let mut s = Radau5::new(Options {
        dense_output: true,
        ..Options::with_tolerances(1e-14, 1e-16)
    });
    s.fixed_step = Some(1.0 / m as f64);
    s.solve(&Oscillator, 0.0, Vector2::new(1.0, 0.0), 1.0)
        .unwrap()
}

/// log2 of successive error ratios, asserted within ±tol of `expected`.
fn assert_orders(label: &str, errs: &[f64], expected: f64, tol: f64) {
    for k in 1..errs.len() {
        let order = (errs[k - 1] / errs[k]).log2();
        println!("{label} {:.3e}, order {order:.2}", errs[k]);
        assert!((order - expected).abs() <= tol, "{label}: {order}");
    }
}

#[test]
fn dense_output_is_accurate_between_steps() {
    // The dense output is the collocation polynomial, of local error O(h^4) (stage order 3):
    // against the exact solution through each step's own start point (y(t) = rotation(t - t0)
    // y0) the midpoint error falls by 2^4 per halving of h, and so does the error against the
    // exact solution (the interpolation error dominates the method's O(h^5) global error).
    let mut global = Vec::new();
    let mut local = Vec::new();
    for m in [8, 16, 32] {
        let sol = fixed_step_dense(m);
        let mut worst = 0f64;
        for k in 0..m {
            let t = (k as f64 + 0.5) / m as f64;
            let y = sol.eval(t).unwrap();
            worst = worst
                .max((y[0] - t.cos()).abs())
                .max((y[1] + t.sin()).abs());
        }
        global.push(worst);
        let mut worst = 0f64;
        for seg in &sol.dense {
            let DenseSegment::Radau(d) = seg else {
                panic!("Radau5 returned another method's dense output")
            };
            let tau = 0.5 * d.h;
            let (c, sn) = (tau.cos(), tau.sin());
            let exact = [c * d.y0[0] + sn * d.y0[1], -sn * d.y0[0] + c * d.y0[1]];
            let y = d.eval(d.t0 + tau);
            worst = worst
                .max((y[0] - exact[0]).abs())
                .max((y[1] - exact[1]).abs());
        }
        local.push(worst);
    }
    assert_orders("dense output midpoint error", &global, 4.0, 0.3);
    assert_orders("dense output local midpoint error", &local, 4.0, 0.3);
    // adaptive run: between-step error stays at the tolerance scale
    let o = Options {
        dense_output: true,
        ..Options::with_tolerances(1e-8, 1e-10)
    };
    let sol = Radau5::new(o)
        .solve(&Oscillator, 0.0, Vector2::new(1.0, 0.0), 10.0)
        .unwrap();
    let worst = (0..1000)
        .map(|k| {
            let t = 10.0 * k as f64 / 1000.0;
            (sol.eval(t).unwrap()[0] - t.cos()).abs()
        })
        .fold(0.0, f64::max);
    println!("adaptive rtol 1e-8: worst dense-output error {worst:.2e}");
    assert!(worst < 1e-6, "{worst}");
    assert!(sol.eval(10.5).is_none());
}

struct Decay;
impl OdeSystem<Const<1>> for Decay {
    fn rhs(&self, _t: f64, y: &Vector1<f64>, dy: &mut Vector1<f64>) {
        dy[0] = -y[0];
    }
}

/// The same event checks for every method: events are located on each method's own
/// interpolant by one shared mechanism.
fn events_are_located<M: Solver>(solver: impl Fn(Options) -> M) {
    // the event time is as accurate as y near it (δt = δy/|y'| = 2 δy): ask for y to 1e-12
    let o = Options::with_tolerances(1e-12, 1e-14);
    let events = [Event::new(|_t, y: &Vector1<f64>| y[0] - 0.5)
        .direction(Direction::Falling)
        .terminal()];
    let sol = solver(o)
        .solve_with_events(&Decay, 0.0, Vector1::new(1.0), 5.0, &events)
        .unwrap();
    assert!(sol.stopped_by_event);
    assert!(
        (sol.t_end - 2f64.ln()).abs() < 1e-10,
        "{}",
        sol.t_end - 2f64.ln()
    );
    assert!((sol.y_end[0] - 0.5).abs() < 1e-10);
    assert_eq!(sol.events.len(), 1);
    // non-terminal events in both directions on the oscillator: zeros of cos at π/2, 3π/2, ...
    let events = [
        Event::new(|_t, y: &Vector2<f64>| y[0]).direction(Direction::Falling),
        Event::new(|_t, y: &Vector2<f64>| y[0]).direction(Direction::Rising),
    ];
    let sol = solver(Options::with_tolerances(1e-10, 1e-12))
        .solve_with_events(&Oscillator, 0.0, Vector2::new(1.0, 0.0), 10.0, &events)
        .unwrap();
    assert!(!sol.stopped_by_event && sol.t_end == 10.0);
    let times: Vec<(usize, f64)> = sol.events.iter().map(|e| (e.index, e.t)).collect();
    assert_eq!(times.len(), 3, "{times:?}");
    for (k, (idx, t)) in times.iter().enumerate() {
        let want = std::f64::consts::PI * (0.5 + k as f64);
        assert_eq!(*idx, k % 2);
        assert!((t - want).abs() < 1e-8, "{t} vs {want}");
    }
}

#[test]
fn event_located_at_ln2() {
    events_are_located(Radau5::new);
}

#[test]
fn events_work_the_same_with_the_explicit_method() {
    events_are_located(Dopri5::new);
    // a terminal event truncates the recorded steps at its root
    let o = Options {
        save_steps: true,
        ..Options::with_tolerances(1e-8, 1e-10)
    };
    let events = [Event::new(|_t, y: &Vector1<f64>| y[0] - 0.5).terminal()];
    let sol = Dopri5::new(o)
        .solve_with_events(&Decay, 0.0, Vector1::new(1.0), 5.0, &events)
        .unwrap();
    assert_eq!(sol.t.last(), Some(&sol.t_end));
    assert!(sol.t.iter().all(|&t| t <= sol.t_end));
    assert!((sol.t_end - 2f64.ln()).abs() < 1e-7);
}

#[test]
fn events_within_one_step_come_back_in_time_order() {
    // a loose tolerance makes one step span both crossings; event 0 (y = 0.4) comes after
    // event 1 (y = 0.6)
    let o = Options::with_tolerances(1e-2, 1e-2);
    let events = [
        Event::new(|_t, y: &Vector1<f64>| y[0] - 0.4),
        Event::new(|_t, y: &Vector1<f64>| y[0] - 0.6),
    ];
    let sol = Radau5::new(o)
        .solve_with_events(&Decay, 0.0, Vector1::new(1.0), 3.0, &events)
        .unwrap();
    let got: Vec<usize> = sol.events.iter().map(|e| e.index).collect();
    assert_eq!(got, [1, 0]);
    assert!(sol.events[0].t < sol.events[1].t);
}

#[test]
fn errors_are_typed_and_carry_the_state() {
    // invalid options
    let bad = [
        Options::with_tolerances(-1.0, 1e-6),
        Options::with_tolerances(1e-6, f64::NAN),
    ];
    for o in bad {
        let e = Radau5::new(o)
            .solve(&Decay, 0.0, Vector1::new(1.0), 1.0)
            .unwrap_err();
        assert!(matches!(e, IntegrationError::InvalidInput(_)), "{e}");
    }
    // too many steps
    let o = Options {
        max_steps: 5,
        ..Options::with_tolerances(1e-10, 1e-12)
    };
    match Radau5::new(o).solve(&Vdpol::default(), 0.0, Vector2::new(2.0, 0.0), 2.0) {
        Err(IntegrationError::TooManySteps { t, y, .. }) => assert!(t > 0.0 && y.len() == 2),
        other => panic!("{other:?}"),
    }
    // blow-up in finite time: y' = y², y(0) = 1 explodes at t = 1
    struct Blowup;
    impl OdeSystem<Const<1>> for Blowup {
        fn rhs(&self, _t: f64, y: &Vector1<f64>, dy: &mut Vector1<f64>) {
            dy[0] = y[0] * y[0];
        }
    }
    let e = Radau5::new(Options::with_tolerances(1e-8, 1e-8))
        .solve(&Blowup, 0.0, Vector1::new(1.0), 2.0)
        .unwrap_err();
    let t = match &e {
        IntegrationError::StepSizeUnderflow { t, .. }
        | IntegrationError::NewtonFailure { t, .. }
        | IntegrationError::NonFiniteState { t, .. }
        | IntegrationError::TooManySteps { t, .. } => *t,
        other => panic!("{other:?}"),
    };
    assert!(t > 0.9 && t < 1.0 + 1e-6, "{e}"); // the exact blow-up is at t = 1
    // minimum step
    let o = Options {
        min_step: 1e-3,
        ..Options::with_tolerances(1e-8, 1e-8)
    };
    let e = Radau5::new(o)
        .solve(&Blowup, 0.0, Vector1::new(1.0), 2.0)
        .unwrap_err();
    assert!(
        matches!(e, IntegrationError::StepSizeUnderflow { .. }),
        "{e}"
    );
}

#[test]
fn explicit_path_runs_the_same_systems_and_reports_stiffness() {
    // non-stiff: both methods agree
    let o = Options::with_tolerances(1e-9, 1e-11);
    let a = granhydro_ode::Dopri5::new(o.clone())
        .solve(&Oscillator, 0.0, Vector2::new(1.0, 0.0), 3.0)
        .unwrap();
    let b = Radau5::new(o)
        .solve(&Oscillator, 0.0, Vector2::new(1.0, 0.0), 3.0)
        .unwrap();
    println!(
        "dopri5 {:?} radau5 {:?} exact {}",
        a.y_end,
        b.y_end,
        3f64.cos()
    );
    assert!((a.y_end - b.y_end).amax() < 1e-7);
    assert!((a.y_end[0] - 3f64.cos()).abs() < 1e-7);
    assert!(a.stats.rhs_evals > 0 && a.stats.steps_accepted > 0);
    // stiff: Dormand–Prince reports stiffness as a typed error
    let o = Options::with_tolerances(1e-6, 1e-6);
    let e = granhydro_ode::Dopri5::new(o)
        .solve(&Vdpol::default(), 0.0, Vector2::new(2.0, 0.0), 2.0)
        .unwrap_err();
    assert!(
        matches!(e, IntegrationError::StiffnessDetected { .. }),
        "{e}"
    );
}

/// The oscillator as a dynamically sized system.
struct DynOsc;
impl OdeSystem<nalgebra::Dyn> for DynOsc {
    fn rhs(&self, _t: f64, y: &nalgebra::DVector<f64>, dy: &mut nalgebra::DVector<f64>) {
        dy[0] = y[1];
        dy[1] = -y[0];
    }
}

/// The oscillator solved as `Dyn` and as `Const<2>`: the same end state and work; returns the
/// fixed-size solution.
fn dynamic_equals_fixed<M: Solver>(solver: M) -> granhydro_ode::Solution<Const<2>> {
    let a = solver
        .solve(
            &DynOsc,
            0.0,
            nalgebra::DVector::from_vec(vec![1.0, 0.0]),
            3.0,
        )
        .unwrap();
    let b = solver
        .solve(&Oscillator, 0.0, Vector2::new(1.0, 0.0), 3.0)
        .unwrap();
    assert_eq!(a.y_end.as_slice(), b.y_end.as_slice());
    assert_eq!(a.stats, b.stats);
    b
}

#[test]
fn dynamic_dimension_gives_the_same_answer() {
    dynamic_equals_fixed(Radau5::new(Options::with_tolerances(1e-9, 1e-11)));
}

/// The reference at `times`: the problem integrated from checkpoint to checkpoint at rtol 1e-12
/// (a direct solve to each time, with no interpolation).
fn checkpoints<const N: usize, S: OdeSystem<Const<N>>>(
    system: &S,
    y0: SVector<f64, N>,
    times: &[f64],
    atol: &[f64],
) -> Vec<SVector<f64, N>> {
    let o = Options::with_tolerances(1e-12, atol.iter().map(|a| a * 1e-4).collect::<Vec<_>>());
    let mut out = Vec::new();
    let (mut t, mut y) = (0.0, y0);
    for &tk in times {
        if tk > t {
            let o = Options {
                initial_step: Some(1e-6 * (tk - t)),
                ..o.clone()
            };
            y = Radau5::new(o).solve(system, t, y, tk).unwrap().y_end;
            t = tk;
        }
        out.push(y);
    }
    out
}

/// The largest error of the dense output at `times` in units of the tolerance,
/// |y - y_ref| / (atol + rtol |y_ref|), over every component.
fn dense_error_in_tolerances<const N: usize, S: OdeSystem<Const<N>>, M: Solver>(
    solver: impl Fn(Options) -> M,
    system: &S,
    y0: SVector<f64, N>,
    times: &[f64],
    (rtol, atol): (f64, &[f64]),
) -> f64 {
    let o = Options {
        dense_output: true,
        ..Options::with_tolerances(rtol, atol.to_vec())
    };
    let t_end = *times.last().unwrap();
    let sol = solver(o).solve(system, 0.0, y0, t_end).unwrap();
    let reference = checkpoints(system, y0, times, atol);
    let mut worst = 0f64;
    for (&t, yr) in times.iter().zip(&reference) {
        let y = sol.eval(t).unwrap();
        for i in 0..N {
            worst = worst.max((y[i] - yr[i]).abs() / (atol[i] + rtol * yr[i].abs()));
        }
    }
    worst
}

/// Log-spaced times from `a` to `b`, `count` of them.
fn log_times(a: f64, b: f64, count: usize) -> Vec<f64> {
    (0..count)
        .map(|k| a * (b / a).powf(k as f64 / (count - 1) as f64))
        .collect()
}

#[test]
fn dense_output_is_stable_on_stiff_components() {
    // ROBER to 4e10 at rtol 1e-8, atol 1e-10/1e-14/1e-10: the quintic Hermite output used before
    // was off by a relative 11 in y2 at t = 4000 and 410 at 4e4.
    dense_output_within_tolerances(Radau5::new, "radau5");
}

/// The dense output of `solver` on ROBER, E5 and POLLU stays within 5 tolerances of a
/// checkpointed tight solve.
fn dense_output_within_tolerances<M: Solver>(solver: impl Fn(Options) -> M + Copy, name: &str) {
    use granhydro_ode::problems::{E5, Pollu};
    let rober = dense_error_in_tolerances(
        solver,
        &Rober,
        SVector::<f64, 3>::new(1.0, 0.0, 0.0),
        &log_times(1e-5, 4e10, 160),
        (1e-8, &[1e-10, 1e-14, 1e-10]),
    );
    // E5 over its whole span (the test set's atol 1.7e-24 on the tiny components).
    let e5y0 = SVector::<f64, 4>::from_column_slice(&Problem::E5.y0());
    let e5_times = log_times(1e-3, 1e13, 160);
    let e5 = dense_error_in_tolerances(solver, &E5, e5y0, &e5_times, (1e-8, &[1.7e-24; 4]));
    // POLLU on [0, 60] at many points.
    let py0 = SVector::<f64, 20>::from_column_slice(&Problem::Pollu.y0());
    let times: Vec<f64> = (1..=240).map(|k| 0.25 * k as f64 - 0.1).collect();
    let pollu = dense_error_in_tolerances(solver, &Pollu, py0, &times, (1e-8, &[1e-8; 20]));
    println!(
        "{name}: dense output error in tolerances: ROBER {rober:.2}, E5 {e5:.2}, POLLU {pollu:.2}"
    );
    for (problem, err) in [("ROBER", rober), ("E5", e5), ("POLLU", pollu)] {
        assert!(
            err < 5.0,
            "{name} {problem}: dense output error {err} tolerances"
        );
    }
}

#[test]
fn bdf_dense_output_is_accurate_on_stiff_problems() {
    // the backward-difference polynomial between the steps, against checkpointed Radau5 solves
    dense_output_within_tolerances(Bdf::new, "bdf");
}

/// BDF's mescd at the decades rtol = 1e-4 … 1e-10 (customary atol).
fn bdf_mescd(problem: Problem) -> Vec<(f64, f64)> {
    (4..=10)
        .map(|e| {
            let rtol = 10f64.powi(-e);
            let o = Options::with_tolerances(rtol, problem.customary_atol(rtol));
            let r = run_solver(problem, &Bdf::new(o), None, None)
                .unwrap_or_else(|err| panic!("{} at rtol {rtol}: {err}", problem.name()));
            println!(
                "{:>6} bdf rtol {rtol:.0e}: mescd {:.2}, {:?}",
                problem.name(),
                r.mescd,
                r.stats
            );
            (rtol, r.mescd)
        })
        .collect()
}

#[test]
fn bdf_meets_the_accuracy_bar_on_all_six() {
    // mescd ≥ -log10(rtol) - 1 at every decade 1e-4 … 1e-10, and the error falls with rtol
    // (by at least half a digit per decade)
    for problem in Problem::ALL {
        let runs = bdf_mescd(problem);
        for &(rtol, mescd) in &runs {
            let bar = -rtol.log10() - 1.0;
            assert!(
                mescd >= bar,
                "{} at rtol {rtol}: mescd {mescd:.2} < {bar}",
                problem.name()
            );
        }
        let (first, last) = (runs[0].1, runs[runs.len() - 1].1);
        assert!(
            last > first + 3.0,
            "{}: {first:.2} → {last:.2}",
            problem.name()
        );
    }
}

/// A test-set system without its analytic Jacobian (forward differences instead).
struct Differences<S>(S);
impl<const N: usize, S: OdeSystem<Const<N>>> OdeSystem<Const<N>> for Differences<S> {
    fn rhs(&self, t: f64, y: &SVector<f64, N>, dy: &mut SVector<f64, N>) {
        self.0.rhs(t, y, dy)
    }
}

/// The lowest margin mescd - (-log10(rtol) - 1) of BDF with difference Jacobians over the grid
/// rtol = 10^(-2-m/4), m = 8 … 32; every run must succeed.
fn bdf_margin_with_differences<const N: usize, S: OdeSystem<Const<N>>>(p: Problem, s: S) -> f64 {
    let system = Differences(s);
    let mut worst = f64::INFINITY;
    for m in 8..=32 {
        let rtol = 10f64.powf(-2.0 - m as f64 / 4.0);
        let atol = p.customary_atol(rtol);
        let y0 = SVector::<f64, N>::from_column_slice(&p.y0());
        let sol = Bdf::new(Options::with_tolerances(rtol, atol))
            .solve(&system, p.span().0, y0, p.span().1)
            .unwrap_or_else(|e| panic!("{} at rtol {rtol:.2e}: {e}", p.name()));
        let digits = mescd(sol.y_end.as_slice(), &p.reference(), rtol, atol);
        worst = worst.min(digits + rtol.log10() + 1.0);
    }
    println!("{}: lowest margin over the bar {worst:.2}", p.name());
    worst
}

#[test]
fn bdf_with_difference_jacobians_runs_the_whole_grid_and_meets_the_bar() {
    // ROBER at h ≈ 1e10 with a difference Jacobian: the Newton increments sit at the rounding
    // floor and their ratios are noise (this failed before the floor test)
    use granhydro_ode::problems::{E5, Hires, Orego, Pollu};
    let margins = [
        bdf_margin_with_differences(Problem::Rober, Rober),
        bdf_margin_with_differences(Problem::Vdpol, Vdpol::default()),
        bdf_margin_with_differences(Problem::Hires, Hires),
        bdf_margin_with_differences(Problem::Orego, Orego),
        bdf_margin_with_differences(Problem::E5, E5),
        bdf_margin_with_differences(Problem::Pollu, Pollu),
    ];
    assert!(margins.iter().all(|&m| m >= 0.0), "{margins:?}");
}

#[test]
fn bdf_events_are_located() {
    events_are_located(Bdf::new);
}

#[test]
fn bdf_counts_its_work_and_takes_the_dynamic_path_alike() {
    let o = Options {
        save_steps: true,
        ..Options::with_tolerances(1e-9, 1e-11)
    };
    let b = dynamic_equals_fixed(Bdf::new(o));
    let s = b.stats;
    // one f per Newton iteration, plus f0 and the initial-step probe; n finite-difference
    // evaluations per Jacobian
    assert_eq!(s.rhs_evals, s.newton_iterations + 2);
    assert_eq!(s.rhs_evals_jacobian, 2 * s.jacobian_evals);
    assert_eq!(s.linear_solves, s.newton_iterations);
    assert!(s.lu_decompositions >= 1 && s.lu_decompositions < s.steps_accepted);
    assert_eq!(b.t.len(), s.steps_accepted + 1);
    assert!(
        (b.y_end[0] - 3f64.cos()).abs() < 1e-7,
        "{}",
        b.y_end[0] - 3f64.cos()
    );
}

#[test]
fn bdf_integrates_backward_in_time() {
    // from the exact state at t = 3 back to 0, with dense output and an event on the way
    let o = Options {
        dense_output: true,
        ..Options::with_tolerances(1e-9, 1e-11)
    };
    let y3 = Vector2::new(3f64.cos(), -3f64.sin());
    let events = [Event::new(|_t, y: &Vector2<f64>| y[0])];
    let sol = Bdf::new(o)
        .solve_with_events(&Oscillator, 3.0, y3, 0.0, &events)
        .unwrap();
    assert_eq!(sol.t_end, 0.0);
    assert!(
        (sol.y_end - Vector2::new(1.0, 0.0)).amax() < 1e-7,
        "{}",
        sol.y_end
    );
    let y = sol.eval(1.0).unwrap();
    assert!((y[0] - 1f64.cos()).abs() < 1e-7, "{}", y[0] - 1f64.cos());
    // cos t = 0 at π/2 only, in [0, 3]
    assert_eq!(sol.events.len(), 1);
    assert!((sol.events[0].t - std::f64::consts::FRAC_PI_2).abs() < 1e-7);
}

#[test]
fn bdf_errors_are_typed() {
    let o = Options::with_tolerances(1e-6, 1e-8);
    let y0 = SVector::<f64, 3>::new(1.0, 0.0, 0.0);
    for bad in [
        Bdf {
            max_order: 0,
            ..Bdf::new(o.clone())
        },
        Bdf {
            max_order: 6,
            ..Bdf::new(o.clone())
        },
        Bdf {
            tolerance_scale: 0.0,
            ..Bdf::new(o.clone())
        },
        Bdf {
            step_ratio: (0.5, 0.9),
            ..Bdf::new(o.clone())
        },
    ] {
        let e = bad.solve(&Rober, 0.0, y0, 1.0).unwrap_err();
        assert!(matches!(e, IntegrationError::InvalidInput(_)), "{e}");
    }
    let few = Options {
        max_steps: 5,
        ..o.clone()
    };
    let e = Bdf::new(few).solve(&Rober, 0.0, y0, 1e11).unwrap_err();
    assert!(
        matches!(e, IntegrationError::TooManySteps { max_steps: 5, .. }),
        "{e}"
    );
    // y' = y² blows up at t = 1
    struct Blowup;
    impl OdeSystem<Const<1>> for Blowup {
        fn rhs(&self, _t: f64, y: &Vector1<f64>, dy: &mut Vector1<f64>) {
            dy[0] = y[0] * y[0];
        }
    }
    let e = Bdf::new(o)
        .solve(&Blowup, 0.0, Vector1::new(1.0), 2.0)
        .unwrap_err();
    let (t, y) = e.state().expect("a numerical failure carries its state");
    assert!(t < 1.0 && t > 0.9 && y.iter().all(|v| v.is_finite()), "{e}");
}
