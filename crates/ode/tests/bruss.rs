//! The method-of-lines Brusselator (BRUSS, Hairer & Wanner II §IV.10) with its banded
//! Jacobian: the banded factorizations give the dense solves to round-off, and both implicit
//! methods meet the accuracy bar mescd ≥ -log10(rtol) - 1 against a tight reference solve whose
//! self-consistency (two methods, two tolerances) is checked first.

use granhydro_ode::nalgebra::DVector;
use granhydro_ode::nalgebra::Dyn;
use granhydro_ode::problems::{Bruss, mescd};
use granhydro_ode::{Bdf, Options, Radau5, Solution, Solver};

fn solve<M: Solver>(solver: &M, system: &Bruss) -> Solution<Dyn> {
    let (t0, t1) = Bruss::SPAN;
    solver
        .solve(system, t0, system.y0(), t1)
        .unwrap_or_else(|e| panic!("{} N = {}: {e}", solver.name(), system.dimension()))
}

/// max |a - b| / (1 + |b|).
fn difference(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    a.iter()
        .zip(b.iter())
        .map(|(x, y)| (x - y).abs() / (1.0 + y.abs()))
        .fold(0.0, f64::max)
}

#[test]
fn banded_solves_equal_the_dense_ones_to_round_off() {
    let banded = Bruss::with_dimension(100);
    let dense = Bruss {
        banded: false,
        ..banded
    };
    let o = Options::with_tolerances(1e-6, 1e-6);
    let radau = Radau5::new(o.clone());
    let bdf = Bdf::new(o);
    for (name, a, b) in [
        ("radau5", solve(&radau, &banded), solve(&radau, &dense)),
        ("bdf", solve(&bdf, &banded), solve(&bdf, &dense)),
    ] {
        let diff = difference(&a.y_end, &b.y_end);
        println!("{name}: banded vs dense {diff:.2e}, {:?}", a.stats);
        assert_eq!(a.stats, b.stats, "{name}: the same steps and work");
        assert!(diff <= 1e-13, "{name}: {diff:e}");
    }
}

#[test]
fn bruss_500_meets_the_accuracy_bar_against_a_self_consistent_reference() {
    let system = Bruss::with_dimension(500);
    let tight = |rtol: f64| Options::with_tolerances(rtol, rtol);
    let reference = solve(&Radau5::new(tight(1e-12)), &system).y_end;
    // self-consistency: another tolerance and another method agree with it to ~1e-10
    let radau_11 = solve(&Radau5::new(tight(1e-11)), &system).y_end;
    let bdf_11 = solve(&Bdf::new(tight(1e-11)), &system).y_end;
    let (d_radau, d_bdf) = (
        difference(&radau_11, &reference),
        difference(&bdf_11, &reference),
    );
    println!("reference self-consistency: radau5 1e-11 {d_radau:.2e}, bdf 1e-11 {d_bdf:.2e}");
    assert!(d_radau < 1e-10 && d_bdf < 1e-10, "{d_radau:e} {d_bdf:e}");
    let reference = reference.as_slice();
    for e in 4..=9 {
        let rtol = 10f64.powi(-e);
        let bar = -rtol.log10() - 1.0;
        for (name, y) in [
            ("radau5", solve(&Radau5::new(tight(rtol)), &system).y_end),
            ("bdf", solve(&Bdf::new(tight(rtol)), &system).y_end),
        ] {
            let m = mescd(y.as_slice(), reference, rtol, rtol);
            println!("{name} rtol {rtol:.0e}: mescd {m:.2}");
            assert!(m >= bar, "{name} at rtol {rtol}: mescd {m:.2} < {bar}");
        }
    }
}
