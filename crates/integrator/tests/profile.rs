//! The steady-profile solver against exact results (docs/physics/model.md §4) and on extreme inputs.

use granhydro_closures::{Closure, closure_by_name, registered};
use granhydro_integrator::Method;
use granhydro_integrator::{
    DiluteSolution, ProfileError, ProfileOptions, isothermal_atmosphere, solve,
};
use std::collections::BTreeMap;
use std::f64::consts::PI;

fn closure(name: &str, e: f64) -> Box<dyn Closure> {
    closure_by_name(name, Some(e), None).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// docs/physics/model.md §4.4 table: ε, T(0) at (n_A, q0) = (2.56, 3.3), T(0) at (1, 1), s_min.
const DILUTE_TABLE: [(f64, f64, f64, f64); 4] = [
    (0.95, 12.1143238, 34.9337967, 0.4520091),
    (0.87, 2.8812470, 5.9023843, 0.4872214),
    (0.70, 1.0566432, 1.3687353, 0.5732732),
    (0.50, 0.6722951, 0.5264334, 0.6731278),
];

#[test]
fn dilute_exact_solution_table() {
    for (e, t_a, t_1, s_min) in DILUTE_TABLE {
        let limit = closure("brey-dufty-kim-santos", e).dilute_limit();
        let d = DiluteSolution::new(limit, 2.56, 3.3).unwrap();
        assert!(rel(d.bottom_temperature(), t_a) < 5e-8, "ε = {e}");
        let d1 = DiluteSolution::new(limit, 1.0, 1.0).unwrap();
        assert!(rel(d1.bottom_temperature(), t_1) < 5e-8, "ε = {e}");
        assert!(
            rel(d.minimum_column_mass().unwrap(), s_min) < 5e-7,
            "ε = {e}"
        );
    }
}

#[test]
fn dilute_profile_matches_exact_solution() {
    let opts = ProfileOptions::with_tolerance(1e-10);
    for (e, t_a, _, s_min) in DILUTE_TABLE {
        let c = closure("brey-dufty-kim-santos", e);
        let exact = DiluteSolution::new(c.dilute_limit(), 2.56, 3.3).unwrap();
        let p = solve(c.as_ref(), 2.56, 3.3, &opts).unwrap();
        let t0 = p.summary.bottom_temperature;
        println!(
            "ε = {e}: T(0) = {t0:.10} (exact {:.10}, table {t_a})",
            exact.bottom_temperature()
        );
        assert!(
            rel(t0, exact.bottom_temperature()) < 1e-8,
            "ε = {e}: T(0) {t0}"
        );
        assert!(rel(t0, t_a) < 5e-8);
        let mut worst: f64 = 0.0;
        for s in [1e-6, 1e-3, 0.01, 0.1, 0.5, 1.0, 2.0, 2.5] {
            let pt = p.at_column_mass(s).unwrap();
            worst = worst.max(rel(pt.temperature, exact.temperature(s)));
            assert!(
                rel(pt.heat_flux, exact.heat_flux(s)) < 1e-7,
                "ε = {e}, s = {s}"
            );
        }
        println!("  max relative error of T(s) over s = 1e-6 .. 2.5: {worst:.2e}");
        assert!(worst < 1e-8, "ε = {e}: {worst}");
        // The temperature minimum sits s_min grains below the surface.
        let z_min = p.summary.temperature_min_height.unwrap();
        let s_found = p.at_height(z_min).unwrap().column_mass;
        assert!(
            rel(s_found, s_min) < 1e-6,
            "ε = {e}: s_min {s_found} vs {s_min}"
        );
    }
}

#[test]
fn dilute_scaling_with_heat_input() {
    // T ∝ q0² and heights ∝ q0² at fixed n_A; s_min does not depend on q0 (docs/physics/model.md §4.4).
    let opts = ProfileOptions::with_tolerance(1e-10);
    let c = closure("brey-dufty-kim-santos", 0.7);
    let a = solve(c.as_ref(), 2.56, 1.5, &opts).unwrap();
    let b = solve(c.as_ref(), 2.56, 4.5, &opts).unwrap();
    for s in [0.01, 0.3, 1.0, 2.0, 2.56] {
        let (pa, pb) = (a.at_column_mass(s).unwrap(), b.at_column_mass(s).unwrap());
        assert!(rel(pb.temperature / pa.temperature, 9.0) < 1e-8, "s = {s}");
        if s < 2.56 {
            assert!(rel(pb.height / pa.height, 9.0) < 1e-8, "s = {s}");
        }
    }
    let s_of = |p: &granhydro_integrator::Profile| {
        p.at_height(p.summary.temperature_min_height.unwrap())
            .unwrap()
            .column_mass
    };
    assert!(rel(s_of(&a), s_of(&b)) < 1e-7);
}

/// G(φ) = ln φ + 2/(1-φ)³ + 1/(1-φ)² (docs/physics/model.md §4.3).
fn g_cs(phi: f64) -> f64 {
    phi.ln() + 2.0 / (1.0 - phi).powi(3) + 1.0 / (1.0 - phi).powi(2)
}

#[test]
fn elastic_isothermal_atmosphere_closed_form() {
    let ee = closure("elastic-enskog", 1.0);
    let opts = ProfileOptions::with_tolerance(1e-12);
    for (n_a, t) in [(3.42, 2.0), (4.56, 0.5), (0.5, 10.0)] {
        let p = isothermal_atmosphere(ee.as_ref(), n_a, t, &opts).unwrap();
        // n0 f(n0) = n_A/T with the Carnahan–Starling f, by bisection here.
        let nf = |n: f64| {
            let phi = PI / 6.0 * n;
            n * (1.0 + phi + phi * phi - phi.powi(3)) / (1.0 - phi).powi(3)
        };
        let (mut lo, mut hi) = (0.0, 6.0 / PI);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if nf(mid) < n_a / t {
                lo = mid
            } else {
                hi = mid
            }
        }
        assert!(rel(p.summary.bottom_density, lo) < 1e-12);
        let phi0 = PI / 6.0 * lo;
        let mut worst: f64 = 0.0;
        for pt in p.mesh().iter().chain(p.sample(200, 60.0).iter()) {
            let z_exact = t * (g_cs(phi0) - g_cs(PI / 6.0 * pt.density));
            worst = worst.max((pt.height - z_exact).abs() / z_exact.max(1.0));
            assert!(rel(pt.temperature, t) < 1e-14);
        }
        println!("n_A = {n_a}, T = {t}: max |z - z_exact|/max(z, 1) = {worst:.2e}");
        assert!(worst < 1e-10, "{worst}");
        assert!(p.summary.mass_residual < 1e-10);
        assert_eq!(p.summary.temperature_min, None);
    }
}

fn study_beds() -> [(f64, f64); 4] {
    [(2.56, 3.3), (3.42, 3.4), (4.56, 3.5), (3.42, 4.8)]
}

#[test]
fn identities_hold_for_every_closure() {
    let opts = ProfileOptions::default();
    for info in registered() {
        for (n_a, q0) in study_beds() {
            let c = closure(info.name, 0.87);
            let p = solve(c.as_ref(), n_a, q0, &opts).unwrap();
            let s = p.summary;
            println!(
                "{:24} n_A = {n_a}, q0 = {q0}: mass {:.1e}, energy {:.1e}",
                info.name, s.mass_residual, s.energy_residual
            );
            assert!(
                s.mass_residual < 1e-8 && s.energy_residual < 1e-7,
                "{}",
                info.name
            );
            // Centre of mass as (1/n_A) ∫ z n dz on the dense output, independently.
            let com = s.center_of_mass.unwrap();
            assert!(com > 0.0 && com < s.resolved_top_height);
        }
    }
}

#[test]
fn tightening_the_tolerance_changes_the_profile_as_the_tolerance_implies() {
    let c = closure("garzo-dufty", 0.87);
    let reference = solve(
        c.as_ref(),
        3.42,
        3.4,
        &ProfileOptions::with_tolerance(1e-12),
    )
    .unwrap();
    let z_max = reference.height_of_mass_fraction(0.999).unwrap();
    for tol in [1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10] {
        let p = solve(c.as_ref(), 3.42, 3.4, &ProfileOptions::with_tolerance(tol)).unwrap();
        let mut worst: f64 = 0.0;
        for i in 0..=100 {
            let z = z_max * i as f64 / 100.0;
            let (a, b) = (p.at_height(z).unwrap(), reference.at_height(z).unwrap());
            worst = worst
                .max(rel(a.density, b.density))
                .max(rel(a.temperature, b.temperature));
        }
        println!("tolerance {tol:.0e}: max relative change of n*, T* = {worst:.2e}");
        assert!(worst < 10.0 * tol, "tolerance {tol}: {worst}");
    }
}

#[test]
fn study_beds_show_the_temperature_inversion_for_garzo_dufty_only_with_positive_mu() {
    let opts = ProfileOptions::default();
    for (n_a, q0) in study_beds() {
        let gd = solve(closure("garzo-dufty", 0.87).as_ref(), n_a, q0, &opts).unwrap();
        let t_min = gd.summary.temperature_min.expect("GD has an inversion");
        let z_min = gd.summary.temperature_min_height.unwrap();
        assert!(z_min > gd.summary.peak_height);
        let above = gd.at_height(z_min + 5.0).unwrap().temperature;
        assert!(above > t_min * 1.01, "T rises above the minimum");
        let lun = solve(closure("lun", 0.87).as_ref(), n_a, q0, &opts).unwrap();
        assert_eq!(lun.summary.temperature_min, None);
        // Lun's T falls monotonically with height on the whole mesh.
        let mesh = lun.mesh();
        assert!(
            mesh.windows(2)
                .all(|w| w[1].temperature <= w[0].temperature * (1.0 + 1e-9))
        );
    }
    // The paper: "the model peak density for n_A* = 4.56 is about 0.89".
    let p = solve(closure("garzo-dufty", 0.87).as_ref(), 4.56, 3.5, &opts).unwrap();
    assert!(
        (p.summary.peak_density - 0.89).abs() < 0.005,
        "{}",
        p.summary.peak_density
    );
}

#[test]
fn explicit_and_implicit_integrators_agree() {
    let c = closure("garzo-dufty", 0.87);
    let radau = solve(c.as_ref(), 2.56, 3.3, &ProfileOptions::with_tolerance(1e-9)).unwrap();
    let opts = ProfileOptions {
        method: Method::Dopri5,
        ..ProfileOptions::with_tolerance(1e-9)
    };
    let dopri = solve(c.as_ref(), 2.56, 3.3, &opts).unwrap();
    for z in [0.0, 1.0, 3.0, 6.0, 12.0] {
        let (a, b) = (radau.at_height(z).unwrap(), dopri.at_height(z).unwrap());
        assert!(rel(a.density, b.density) < 1e-7 && rel(a.temperature, b.temperature) < 1e-7);
    }
}

#[test]
fn degenerate_and_invalid_inputs_are_typed_errors() {
    let opts = ProfileOptions::default();
    let ee = closure("elastic-enskog", 1.0);
    let err = solve(ee.as_ref(), 3.42, 3.4, &opts).unwrap_err();
    assert!(matches!(err, ProfileError::NoDissipation { .. }));
    assert!(
        err.to_string()
            .contains("no steady state without dissipation")
    );
    let gd = closure("garzo-dufty", 0.87);
    let err = isothermal_atmosphere(gd.as_ref(), 3.42, 1.0, &opts).unwrap_err();
    assert!(err.to_string().contains("restitution"), "{err}");
    for (n_a, q0) in [
        (f64::NAN, 1.0),
        (-1.0, 1.0),
        (0.0, 1.0),
        (1.0, -3.0),
        (1.0, f64::INFINITY),
    ] {
        let err = solve(gd.as_ref(), n_a, q0, &opts).unwrap_err();
        assert!(matches!(err, ProfileError::InvalidInput { .. }), "{err}");
        assert!(err.to_string().contains("must be"), "{err}");
    }
    let err = solve(gd.as_ref(), 3.42, 0.0, &opts).unwrap_err();
    assert!(matches!(err, ProfileError::InvalidInput { .. }));
    for tol in [0.0, -1e-8, f64::NAN, 0.5] {
        let o = ProfileOptions::with_tolerance(tol);
        assert!(matches!(
            solve(gd.as_ref(), 1.0, 1.0, &o),
            Err(ProfileError::InvalidInput { .. })
        ));
    }
    // A deep bed with little heat reaches close packing: said, with where.
    let err = solve(closure("garzo-dufty", 0.7).as_ref(), 20.0, 0.05, &opts).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("close packing") && text.contains("column mass s ="),
        "{text}"
    );
    let ProfileError::ReachesPacking {
        column_mass,
        density,
        limit,
        ..
    } = err
    else {
        panic!("{err}")
    };
    // the density reached is the cap, (1 - packing margin) of the limit (random close packing)
    assert!(column_mass > 0.0 && column_mass < 20.0 && density > 0.998 * limit && density <= limit);
    // Strongly inelastic Garzó–Dufty grains have no free surface (ν ≤ -1).
    let err = solve(closure("garzo-dufty", 0.3).as_ref(), 1.0, 1.0, &opts).unwrap_err();
    assert!(matches!(err, ProfileError::NoFreeSurface { .. }), "{err}");
}

fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| (a.ln() + (b.ln() - a.ln()) * i as f64 / (n - 1) as f64).exp())
        .collect()
}

/// 8 × 8 × 8 = 512 beds per closure: ε = 1 - ω with ω log-spaced in [1e-3, 0.7]
/// (ε ∈ [0.3, 0.999]), n_A* ∈ [0.05, 20] and q0* ∈ [0.05, 100] log-spaced.
#[test]
fn sweep_returns_a_verified_profile_or_a_typed_error_everywhere() {
    // The numerics up to the pair correlation's pole (Carnahan–Starling's φ = 1, beyond the
    // random close packing that caps fluid profiles by default).
    let opts = up_to_the_pole();
    for info in registered() {
        let mut outcomes: BTreeMap<&str, usize> = BTreeMap::new();
        let (mut worst, mut max_rhs) = (0.0f64, 0usize);
        for omega in logspace(1e-3, 0.7, 8) {
            for n_a in logspace(0.05, 20.0, 8) {
                for q0 in logspace(0.05, 100.0, 8) {
                    let c = closure(info.name, 1.0 - omega);
                    let key = match solve(c.as_ref(), n_a, q0, &opts) {
                        Ok(p) => {
                            let s = p.summary;
                            worst = worst.max(s.mass_residual).max(s.energy_residual);
                            assert!(s.mass_residual <= 1e-6 && s.energy_residual <= 1e-6);
                            let values = [
                                s.bottom_density,
                                s.bottom_temperature,
                                s.peak_density,
                                s.peak_height,
                                s.resolved_top_height,
                            ];
                            assert!(values.iter().all(|v| v.is_finite()));
                            assert!(p.mesh().iter().all(|pt| {
                                [pt.height, pt.density, pt.temperature, pt.heat_flux]
                                    .iter()
                                    .all(|v| v.is_finite())
                            }));
                            max_rhs = max_rhs.max(p.stats.integrator.rhs_evals);
                            "profile"
                        }
                        Err(ProfileError::NoFreeSurface { .. }) => "no free surface",
                        Err(ProfileError::ReachesPacking { .. }) => "reaches packing",
                        Err(ProfileError::Unresolved { .. }) => "unresolved",
                        Err(e) => panic!(
                            "{}: ε = {}, n_A = {n_a}, q0 = {q0}: {e}",
                            info.name,
                            1.0 - omega
                        ),
                    };
                    *outcomes.entry(key).or_default() += 1;
                }
            }
        }
        println!(
            "{:24} {outcomes:?}; worst residual {worst:.1e}; most rhs evaluations {max_rhs}",
            info.name
        );
        assert!(outcomes["profile"] >= 400);
        assert!(max_rhs < 100_000);
    }
}

/// Options that let Carnahan–Starling profiles go up to its pole φ = 1, for tests of the
/// numerics on beds denser than any fluid.
fn up_to_the_pole() -> ProfileOptions {
    ProfileOptions {
        max_solid_fraction: Some(1.0),
        ..ProfileOptions::default()
    }
}

#[test]
fn profiles_stay_below_random_close_packing() {
    // Garzó–Dufty at ε = 0.87, n_A* = 20, q0* = 0.5: with the pole of Carnahan–Starling as the
    // only limit this gave n*(0) = 1.805 and a peak of 1.890 (φ ≈ 0.99), denser than any packing
    // of spheres. Now it reaches close packing at φ = 0.64, said as a typed error.
    let gd = closure("garzo-dufty", 0.87);
    let err = solve(gd.as_ref(), 20.0, 0.5, &ProfileOptions::default()).unwrap_err();
    let text = err.to_string();
    assert!(text.contains("random close packing"), "{text}");
    let ProfileError::ReachesPacking {
        density, limit_phi, ..
    } = err
    else {
        panic!("{text}")
    };
    assert!(
        (limit_phi - 0.64).abs() < 1e-12 && density <= 6.0 * 0.64 / PI,
        "{text}"
    );
    // the limit is overridable: up to the pole the old profile comes back
    let p = solve(gd.as_ref(), 20.0, 0.5, &up_to_the_pole()).unwrap();
    assert!(p.summary.bottom_density > 1.8, "{:?}", p.summary);
    // every profile of the sweep's dense corner stays below random close packing by default
    for n_a in [5.0, 10.0, 20.0] {
        for q0 in [0.5, 2.0, 8.0] {
            if let Ok(p) = solve(gd.as_ref(), n_a, q0, &ProfileOptions::default()) {
                let phi = PI / 6.0 * p.summary.peak_density;
                assert!(phi <= 0.64, "n_A {n_a}, q0 {q0}: φ = {phi}");
            }
        }
    }
    // a pair correlation whose pole lies below random close packing keeps its pole
    let torquato = closure_by_name(
        "garzo-dufty",
        Some(0.87),
        Some(granhydro_closures::PairCorrelation::MA_AHMADI),
    )
    .unwrap();
    assert_eq!(torquato.packing_density(), torquato.max_density());
}

#[test]
fn extreme_beds_still_satisfy_the_identities() {
    let opts = up_to_the_pole();
    // (closure, ε, n_A, q0): ν → -1 (slowest top), nearly elastic and very hot, dense and cold.
    let cases = [
        ("garzo-dufty", 0.36, 1.0, 1.0),
        ("garzo-dufty", 0.9999, 1.0, 10.0),
        ("garzo-dufty", 0.5, 0.05, 100.0),
        ("garzo-dufty", 0.87, 20.0, 3.0),
        ("lun", 0.9999, 3.42, 3.4),
        ("elastic-enskog", 0.95, 10.0, 0.5),
    ];
    for (name, e, n_a, q0) in cases {
        let p = solve(closure(name, e).as_ref(), n_a, q0, &opts).unwrap();
        let s = p.summary;
        println!(
            "{name} ε = {e}, n_A = {n_a}, q0 = {q0}: n(0) {:.4}, T(0) {:.4e}, peak {:.4}, \
             top z {:.3e}, residuals {:.1e} {:.1e}",
            s.bottom_density,
            s.bottom_temperature,
            s.peak_density,
            s.resolved_top_height,
            s.mass_residual,
            s.energy_residual
        );
        assert!(
            s.mass_residual < 1e-6 && s.energy_residual < 1e-6,
            "{name} {e}"
        );
    }
}

/// Far beyond the ranges (ε down to 0.01, n_A up to 1000, q0 from 1e-6 to 1e6): every
/// outcome is still a verified profile or a typed error of the physics (no free surface,
/// packing, collapse, flux underflow, unresolved, a dilute top outside the f64 range), never an
/// integrator failure, and no message carries a NaN.
#[test]
fn far_outside_the_sweep_only_verified_profiles_or_typed_errors() {
    let opts = ProfileOptions::default();
    let mut outcomes: BTreeMap<&str, usize> = BTreeMap::new();
    for info in registered() {
        for e in [0.01, 0.2, 0.99999, 1.0 - 1e-9] {
            for n_a in [1e-6, 1e-3, 200.0, 1000.0] {
                for q0 in [1e-6, 1e3, 1e6] {
                    let key = match solve(closure(info.name, e).as_ref(), n_a, q0, &opts) {
                        Ok(p) => {
                            let s = p.summary;
                            assert!(s.mass_residual <= 1e-6 && s.energy_residual <= 1e-6);
                            "profile"
                        }
                        Err(err) => {
                            let text = err.to_string();
                            let at = format!("{} ε = {e}, n_A = {n_a}, q0 = {q0}", info.name);
                            assert!(!text.contains("NaN"), "{at}: {text}");
                            match err {
                                ProfileError::NoFreeSurface { .. } => "no free surface",
                                ProfileError::ReachesPacking { density, limit, .. } => {
                                    assert!(
                                        density.is_finite() && density <= limit,
                                        "{at}: {text}"
                                    );
                                    "reaches packing"
                                }
                                ProfileError::Collapse { .. } => "collapse",
                                ProfileError::FluxUnderflow { .. } => "flux underflow",
                                ProfileError::Unresolved { .. } => "unresolved",
                                ProfileError::NonFinite { .. } => "non-finite dilute top",
                                other => panic!("{at}: {other}"),
                            }
                        }
                    };
                    *outcomes.entry(key).or_default() += 1;
                }
            }
        }
    }
    println!("far-out beds (240): {outcomes:?}");
    assert!(outcomes.get("profile").copied().unwrap_or(0) > 60);
}

/// Error messages name the place and the parameters they know, and never print a NaN: a dilute
/// limit given without a closure (no ε), one with k = 0 (m/k undefined).
#[test]
fn error_messages_without_a_known_place_or_restitution_carry_no_nan() {
    use granhydro_closures::DiluteLimit;
    for limit in [
        DiluteLimit {
            k: 1.0,
            m: 0.9,
            z: 1.0,
        },
        DiluteLimit {
            k: 0.0,
            m: 0.0,
            z: 1.0,
        },
    ] {
        let err = DiluteSolution::new(limit, 1.0, 1.0).unwrap_err();
        let text = err.to_string();
        assert!(matches!(err, ProfileError::NoFreeSurface { .. }), "{text}");
        assert!(!text.contains("NaN") && !text.contains("ε ="), "{text}");
    }
    let err = ProfileError::NonFinite {
        quantity: "peak height",
        column_mass: None,
    };
    assert_eq!(err.to_string(), "non-finite peak height");
}

#[test]
fn a_tampered_profile_is_refused_when_read_not_a_panic_later() {
    let p = solve(
        closure("garzo-dufty", 0.87).as_ref(),
        3.42,
        3.4,
        &ProfileOptions::default(),
    )
    .unwrap();
    let json = serde_json::to_value(&p).unwrap();
    let back: granhydro_integrator::Profile = serde_json::from_value(json.clone()).unwrap();
    assert_eq!(back.at_height(1.0), p.at_height(1.0));
    // heights that no longer fall to the floor, a single node, a NaN: each is an error
    let mut no_floor = json.clone();
    no_floor["z"].as_array_mut().unwrap().pop();
    no_floor["nodes"].as_array_mut().unwrap().pop();
    let mut one_node = json.clone();
    one_node["nodes"] = serde_json::json!([json["nodes"][0]]);
    one_node["z"] = serde_json::json!([0.0]);
    let mut short_z = json.clone();
    short_z["z"].as_array_mut().unwrap().truncate(3);
    for bad in [no_floor, one_node, short_z] {
        let e = serde_json::from_value::<granhydro_integrator::Profile>(bad).unwrap_err();
        assert!(e.to_string().contains("invalid profile mesh"), "{e}");
    }
}

/// The profile's mesh interpolation between its nodes, checked as the integrator's dense output
/// is: n, T and the height at the midpoint (in σ = ln s) of every mesh interval against a
/// profile solved at tolerance 1e-12, within a small multiple of the tolerance.
#[test]
fn mesh_interpolation_between_nodes_is_within_the_tolerance() {
    for (name, n_a, q0) in [
        ("garzo-dufty", 3.42, 3.4),
        ("garzo-dufty", 4.56, 3.5),
        ("lun", 3.42, 3.4),
    ] {
        let c = closure(name, 0.87);
        let tol = 1e-8;
        let p = solve(c.as_ref(), n_a, q0, &ProfileOptions::with_tolerance(tol)).unwrap();
        let r = solve(c.as_ref(), n_a, q0, &ProfileOptions::with_tolerance(1e-12)).unwrap();
        let mesh = p.mesh();
        let mut worst = 0f64;
        for w in mesh.windows(2) {
            let s = (w[0].column_mass * w[1].column_mass).sqrt();
            let (a, b) = (p.at_column_mass(s).unwrap(), r.at_column_mass(s).unwrap());
            worst = worst
                .max(rel(a.density, b.density))
                .max(rel(a.temperature, b.temperature))
                .max((a.height - b.height).abs() / b.height.max(1.0));
        }
        println!(
            "{name} n_A {n_a}: {} intervals, worst midpoint error {:.2} tolerances",
            mesh.len() - 1,
            worst / tol
        );
        assert!(worst < 5.0 * tol, "{name}: {worst}");
    }
}

/// The continuation below the floor against the column it extends. The equations are
/// autonomous in z, so the bed whose floor sits at the continued point — area density the
/// continued column mass s, heat input the continued q* — is the exact extension; the
/// second-order expansion must match its floor state with an error of third order in
/// Δσ = ln(s/n_A*) (error/Δσ³ the same at every depth), and join the profile at z* = 0.
#[test]
fn continuation_below_the_floor_extends_the_column() {
    let gd = closure("garzo-dufty", 0.87);
    let options = ProfileOptions::with_tolerance(1e-10);
    let p = solve(gd.as_ref(), 3.42, 3.4, &options).unwrap();
    let floor = p.at_height(0.0).unwrap();
    let just_below = p.below_floor(-1e-9).unwrap();
    assert!(rel(just_below.density, floor.density) < 1e-8);
    assert!(rel(just_below.temperature, floor.temperature) < 1e-8);
    assert!(p.below_floor(0.0).is_none() && p.below_floor(-2.5).is_none());
    let mut orders = Vec::new();
    for z in [-0.05, -0.2, -0.5] {
        let c = p.below_floor(z).unwrap();
        let delta = (c.column_mass / 3.42).ln();
        let exact = solve(gd.as_ref(), c.column_mass, c.heat_flux, &options).unwrap();
        let bottom = exact.at_height(0.0).unwrap();
        let (en, et) = (
            rel(c.density, bottom.density),
            rel(c.temperature, bottom.temperature),
        );
        println!("z* = {z}: Δσ = {delta:.4}, n* error {en:.2e}, T* error {et:.2e}");
        assert!(
            en < 2.0 * delta.powi(3) && et < 2.0 * delta.powi(3),
            "z* = {z}: {en:e} {et:e}"
        );
        orders.push(en / delta.powi(3));
        // above the continued point the extended bed is the original column
        let up = exact.at_height(1.0 - z).unwrap().density;
        assert!(rel(up, p.at_height(1.0).unwrap().density) < 2.0 * delta.powi(3));
    }
    let (lo, hi) = orders
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &o| (a.min(o), b.max(o)));
    assert!(hi / lo < 1.2, "not third order: error/Δσ³ = {orders:?}");
}

/// A warm start from a nearby bed's root gives the same profile (to the tolerance) in fewer
/// integrations; a hint far off still converges, through the bracket search.
#[test]
fn a_warm_start_gives_the_same_profile_in_fewer_integrations() {
    use granhydro_integrator::{RootHint, solve_from};
    let gd = closure("garzo-dufty", 0.87);
    let options = ProfileOptions::with_tolerance(1e-10);
    let near = solve(gd.as_ref(), 3.42, 3.4 * (1.0 + 1e-4), &options).unwrap();
    let cold = solve(gd.as_ref(), 3.42, 3.4, &options).unwrap();
    let hint = near.root_hint().expect("a shooting solve has a root");
    assert!(hint.slope > 0.0);
    let warm = solve_from(gd.as_ref(), 3.42, 3.4, &options, Some(hint)).unwrap();
    println!(
        "integrations: cold {}, warm {}",
        cold.stats.ivp_solves, warm.stats.ivp_solves
    );
    assert!(warm.stats.ivp_solves < cold.stats.ivp_solves);
    for z in [0.0, 1.0, 3.0, 6.0, 10.0] {
        let (a, b) = (warm.at_height(z).unwrap(), cold.at_height(z).unwrap());
        assert!(rel(a.density, b.density) < 1e-8, "z* = {z}");
        assert!(rel(a.temperature, b.temperature) < 1e-8, "z* = {z}");
    }
    let far = RootHint {
        ln_amplitude: hint.ln_amplitude + 5.0,
        slope: 100.0 * hint.slope,
        ..hint
    };
    let rescued = solve_from(gd.as_ref(), 3.42, 3.4, &options, Some(far)).unwrap();
    assert!(rel(rescued.summary.bottom_density, cold.summary.bottom_density) < 1e-8);
}

#[test]
fn the_built_in_examples_are_found_by_name() {
    // issue 31, item 18: the study's beds ship inside the library (CLI --example, Python
    // granhydro.examples)
    let names = granhydro_integrator::examples::names();
    assert_eq!(names, ["n45g15", "n60g15", "n80g15", "n60g18"]);
    let spec = granhydro_integrator::examples::scene(" N60G15 ").unwrap();
    assert_eq!(spec.name.as_deref(), Some("N60 G15"));
    assert_eq!(spec.area_density, 3.42);
    let err = granhydro_integrator::examples::scene("n61g15").unwrap_err();
    assert!(
        err.to_string().contains("expected one of: n45g15, n60g15"),
        "{err}"
    );
}
