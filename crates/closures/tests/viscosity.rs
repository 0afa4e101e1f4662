//! The shear and bulk viscosities (issue 30, item 2): a reference table computed apart
//! (data/reference/viscosities/generate.py, the papers' engineering-unit form split into kinetic,
//! collisional and bulk parts), the elastic Chapman–Cowling form, the dilute limits, the
//! agreement of the theories where they must agree, and the typed error of a theory without
//! them.

use granhydro_closures::viscosity::eta0;
use granhydro_closures::{Closure, ClosureError, PairCorrelation, State, closure_by_name, kappa0};
use std::f64::consts::PI;

const TABLE: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/reference/viscosities/viscosities.csv"
));

fn closure(name: &str, e: f64) -> Box<dyn Closure> {
    closure_by_name(name, Some(e), None).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b { 0.0 } else { (a - b).abs() / b.abs() }
}

#[test]
fn viscosities_match_the_reference_table() {
    let mut rows = 0;
    for line in TABLE.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let num = |i: usize| f[i].parse::<f64>().unwrap();
        let (e, n, t, shear, bulk) = (num(1), num(2), num(3), num(4), num(5));
        let v = closure(f[0], e).viscosities(State::new(n, t)).unwrap();
        assert!(rel(v.shear, shear) < 1e-13, "{line}: η = {}", v.shear);
        assert!(rel(v.bulk, bulk) < 1e-12, "{line}: η_b = {}", v.bulk);
        rows += 1;
    }
    assert_eq!(rows, 180);
}

/// Chapman & Cowling's revised Enskog viscosities of elastic spheres, written in their own form:
/// η = η0 [1/χ + (16/5) φ + (64/25)(1 + 12/π) φ² χ], η_b = (4/9) √π n² χ √T.
fn enskog(n: f64, t: f64) -> (f64, f64) {
    let phi = PI / 6.0 * n;
    let chi = (1.0 - phi / 2.0) / (1.0 - phi).powi(3);
    (
        eta0(t) * (1.0 / chi + 3.2 * phi + 2.56 * (1.0 + 12.0 / PI) * phi * phi * chi),
        4.0 / 9.0 * PI.sqrt() * n * n * chi * t.sqrt(),
    )
}

#[test]
fn the_elastic_limit_is_revised_enskog_in_every_dense_theory() {
    for n in [0.01, 0.2, 0.5, 0.8, 1.0] {
        for t in [0.1, 2.0] {
            let (shear, bulk) = enskog(n, t);
            for c in [
                closure("garzo-dufty", 1.0),
                closure("lun", 1.0),
                closure("elastic-enskog", 1.0),
                // elastic transport whatever the loss's ε
                closure("elastic-enskog", 0.7),
            ] {
                let v = c.viscosities(State::new(n, t)).unwrap();
                assert!(
                    rel(v.shear, shear) < 2e-15,
                    "{} n* = {n}: {}",
                    c.name(),
                    v.shear
                );
                assert!(
                    rel(v.bulk, bulk) < 2e-15,
                    "{} n* = {n}: {}",
                    c.name(),
                    v.bulk
                );
            }
        }
    }
}

#[test]
fn the_dilute_limits() {
    for e in [0.5, 0.7, 0.87, 0.95, 1.0] {
        let t = 1.3;
        // Garzó–Dufty towards n* = 0 is Brey–Dufty–Kim–Santos, which has no bulk viscosity
        let dilute = closure("brey-dufty-kim-santos", e)
            .viscosities(State::new(0.3, t))
            .unwrap();
        assert_eq!(dilute.bulk, 0.0);
        let gd = closure("garzo-dufty", e)
            .viscosities(State::new(1e-9, t))
            .unwrap();
        assert!(rel(gd.shear, dilute.shear) < 1e-8, "ε = {e}");
        // BDKS: η* = 1/(ν_η* − ζ*/2), its c = 0 part (13 + 12ε − ε²)/24 in the denominator
        let c = granhydro_closures::garzo_dufty::GarzoDufty::sonine_coefficient(e);
        let nu = (1.0 - 0.25 * (1.0 - e) * (1.0 - e)) * (1.0 - c / 64.0);
        let zeta = 5.0 / 12.0 * (1.0 - e * e) * (1.0 + 3.0 * c / 32.0);
        assert!(rel(dilute.shear, eta0(t) / (nu - zeta / 2.0)) < 1e-15);

        // Lun et al.: η0/(η(2 − η)) with η = (1 + ε)/2
        let lun = closure("lun", e).viscosities(State::new(1e-12, t)).unwrap();
        let h = 0.5 * (1.0 + e);
        assert!(rel(lun.shear, eta0(t) / (h * (2.0 - h))) < 1e-10, "ε = {e}");
    }
    // at ε = 1/√2 the Sonine coefficient vanishes (1 − 2ε² = 0), so the dilute η* is the
    // first-Sonine 24/(13 + 12ε − ε²) computed by hand, independent of the code's factors
    let e = std::f64::consts::FRAC_1_SQRT_2;
    assert!(granhydro_closures::garzo_dufty::GarzoDufty::sonine_coefficient(e).abs() < 1e-16);
    let dilute = closure("brey-dufty-kim-santos", e)
        .viscosities(State::new(0.2, 1.0))
        .unwrap();
    assert!(rel(dilute.shear, eta0(1.0) * 24.0 / (13.0 + 12.0 * e - e * e)) < 1e-15);
    // the elastic dilute gas: η0 = (4/15) κ0 (Eucken's ratio for a monatomic gas)
    assert!(rel(eta0(2.0), 4.0 / 15.0 * kappa0(2.0)) < 1e-15);
}

#[test]
fn the_pair_correlation_is_the_closures_own() {
    let n = 0.9;
    let cs = closure_by_name("garzo-dufty", Some(0.9), None).unwrap();
    let ma = closure_by_name("garzo-dufty", Some(0.9), Some(PairCorrelation::MA_AHMADI)).unwrap();
    let (a, b) = (
        cs.viscosities(State::new(n, 1.0)).unwrap(),
        ma.viscosities(State::new(n, 1.0)).unwrap(),
    );
    assert!(a.shear != b.shear && a.bulk != b.bulk);
    assert!(a.longitudinal() == 4.0 / 3.0 * a.shear + a.bulk);
}

#[test]
fn a_theory_without_viscosities_says_so_and_names_those_with() {
    let err = closure("sela-goldhirsch", 0.9)
        .viscosities(State::new(0.1, 1.0))
        .unwrap_err();
    match &err {
        ClosureError::NotSupplied {
            closure, supplied, ..
        } => {
            assert_eq!(*closure, "sela-goldhirsch");
            assert_eq!(
                supplied,
                "brey-dufty-kim-santos, elastic-enskog, garzo-dufty, lun"
            );
        }
        other => panic!("{other}"),
    }
    assert!(
        err.to_string()
            .contains("does not supply the shear and bulk viscosities")
    );
    // a bad state is refused before anything is evaluated
    assert!(matches!(
        closure("garzo-dufty", 0.9).viscosities(State::new(0.1, -1.0)),
        Err(ClosureError::InvalidTemperature(_))
    ));
}
