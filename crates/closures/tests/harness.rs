//! One harness every closure runs through: reference tables, elastic and dilute limits, signs,
//! analytic derivatives against central differences, serde round trips.

use granhydro_closures::brey_dufty_kim_santos::BreyDuftyKimSantos;
use granhydro_closures::elastic_enskog::ElasticEnskog;
use granhydro_closures::garzo_dufty::GarzoDufty;
use granhydro_closures::sela_goldhirsch::SelaGoldhirsch;
use granhydro_closures::{
    Closure, ClosureError, Coefficients, PairCorrelation, State, central_difference_derivatives,
    closure_by_name, registered,
};
use proptest::prelude::*;

const DATA: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/reference/closures/"
);

/// Every built-in closure at restitution `e` (Carnahan–Starling χ for the dense ones).
fn all_closures(e: f64) -> Vec<Box<dyn Closure>> {
    registered()
        .iter()
        .map(|info| closure_by_name(info.name, Some(e), None).unwrap())
        .collect()
}

fn dense(name: &str) -> bool {
    registered()
        .into_iter()
        .find(|i| i.name == name)
        .unwrap()
        .dense
}

fn rel_err(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
    }
}

struct Row {
    e: f64,
    n: f64,
    t: f64,
    values: [f64; 5],
}

fn read_table(file: &str) -> Vec<Row> {
    let text = std::fs::read_to_string(format!("{DATA}{file}")).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines.next().unwrap();
    assert_eq!(header, "restitution,n,T,f,dfdn,pc,kappa,mu");
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            Row {
                e: v[0],
                n: v[1],
                t: v[2],
                values: [v[3], v[4], v[5], v[6], v[7]],
            }
        })
        .collect()
}

fn five(c: &Coefficients) -> [f64; 5] {
    [c.f, c.dfdn, c.pc, c.kappa, c.mu]
}

#[test]
fn reference_tables_to_1e_12() {
    let files = [
        ("garzo-dufty", "garzo_dufty.csv"),
        ("lun", "lun.csv"),
        ("sela-goldhirsch", "sela_goldhirsch.csv"),
        ("elastic-enskog", "elastic_enskog.csv"),
        ("brey-dufty-kim-santos", "brey_dufty_kim_santos.csv"),
    ];
    let names = ["f", "dfdn", "pc", "kappa", "mu"];
    for (name, file) in files {
        let rows = read_table(file);
        assert!(rows.len() > 200, "{file}: {} rows", rows.len());
        let mut worst = (0.0_f64, "", 0.0, 0.0, 0.0);
        for r in &rows {
            let closure = closure_by_name(name, Some(r.e), None).unwrap();
            let c = closure.coefficients(State::new(r.n, r.t)).unwrap();
            for (k, (got, want)) in five(&c).into_iter().zip(r.values).enumerate() {
                let err = rel_err(got, want);
                if err > worst.0 {
                    worst = (err, names[k], r.e, r.n, r.t);
                }
                assert!(
                    err <= 1e-12,
                    "{name} {} at e={} n={} T={}: got {got:e}, reference {want:e} (rel {err:e})",
                    names[k],
                    r.e,
                    r.n,
                    r.t
                );
            }
        }
        println!(
            "{name:>22}: {} rows, largest relative deviation {:.2e} ({} at e={}, n={}, T={})",
            rows.len(),
            worst.0,
            worst.1,
            worst.2,
            worst.3,
            worst.4
        );
    }
}

#[test]
fn pair_correlation_reference_table() {
    let text = std::fs::read_to_string(format!("{DATA}pair_correlation.csv")).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    assert_eq!(
        lines.next().unwrap(),
        "phi,cs,cs_d,ma,ma_d,torquato,torquato_d,lun_savage,lun_savage_d"
    );
    let mut rows = 0;
    for l in lines {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        let phi = v[0];
        // the table's columns, in its order
        let columns = [
            PairCorrelation::CARNAHAN_STARLING,
            PairCorrelation::MA_AHMADI,
            PairCorrelation::TORQUATO,
            PairCorrelation::LUN_SAVAGE,
        ];
        for (k, model) in columns.into_iter().enumerate() {
            let (chi, dchi) = (v[1 + 2 * k], v[2 + 2 * k]);
            assert!(rel_err(model.chi(phi), chi) <= 1e-12, "{model} chi({phi})");
            // The table's Ma–Ahmadi derivative is itself a central difference with h = 1e-7.
            let tol = if model == PairCorrelation::MA_AHMADI {
                1e-6
            } else {
                1e-12
            };
            assert!(
                rel_err(model.dchi(phi), dchi) <= tol,
                "{model} chi'({phi}) = {} vs {dchi}",
                model.dchi(phi)
            );
        }
        rows += 1;
    }
    assert_eq!(rows, 14);
}

#[test]
fn chi_derivative_matches_central_differences() {
    for model in PairCorrelation::registered() {
        for i in 1..60 {
            let phi = model.pole() * 0.98 * i as f64 / 60.0;
            if model == PairCorrelation::TORQUATO && (phi - 0.49).abs() < 1e-3 {
                continue; // χ' jumps at the freezing point by construction
            }
            let h = 1e-6 * phi.max(1e-3);
            let fd = (model.chi(phi + h) - model.chi(phi - h)) / (2.0 * h);
            assert!(rel_err(model.dchi(phi), fd) < 1e-7, "{model} at phi={phi}");
        }
    }
}

#[test]
fn elastic_limit_equals_enskog() {
    let enskog = ElasticEnskog::elastic(PairCorrelation::CARNAHAN_STARLING);
    for name in ["garzo-dufty", "lun"] {
        let closure = closure_by_name(name, Some(1.0), None).unwrap();
        for &n in &[1e-6, 0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0, 1.1] {
            for &t in &[0.01, 1.0, 100.0] {
                let s = State::new(n, t);
                let a = closure.coefficients(s).unwrap();
                let b = enskog.coefficients(s).unwrap();
                assert_eq!(a.pc, 0.0, "{name} P_c at e = 1");
                assert_eq!(a.mu, 0.0, "{name} mu at e = 1");
                for ((q, x), (_, y)) in a.fields().into_iter().zip(b.fields()) {
                    assert!(rel_err(x, y) <= 1e-13, "{name} {q} at n={n}: {x} vs {y}");
                }
            }
        }
    }
}

/// The dilute table of docs/physics/closures.md §1.4 (κ*_dil, μ*_dil), given to 7 decimals.
const DILUTE: [(f64, f64, f64); 4] = [
    (0.95, 1.0282614, 0.0536762),
    (0.87, 1.0984492, 0.1575801),
    (0.70, 1.3579675, 0.4837346),
    (0.50, 1.9114213, 1.1749136),
];

#[test]
fn dilute_limit_of_garzo_dufty() {
    let n = 1e-9;
    for (e, kappa_star, mu_star) in DILUTE {
        let t = 1.7;
        let gd = GarzoDufty::new(e, PairCorrelation::CARNAHAN_STARLING).unwrap();
        let bdks = BreyDuftyKimSantos::new(e).unwrap();
        let a = gd.coefficients(State::new(n, t)).unwrap();
        let b = bdks.coefficients(State::new(n, t)).unwrap();
        for (q, x, y) in [
            ("pc", a.pc, b.pc),
            ("kappa", a.kappa, b.kappa),
            ("n_mu", a.n_mu, b.n_mu),
        ] {
            assert!(rel_err(x, y) <= 1e-8, "e={e} {q}: {x} vs {y}");
        }
        assert!((a.f - 1.0).abs() < 1e-8);
        let k0 = granhydro_closures::kappa0(t);
        let ks = a.kappa / k0;
        let ms = a.n_mu / (t * k0);
        assert!(
            (ks - kappa_star).abs() < 5e-8,
            "e={e}: kappa* {ks} vs {kappa_star}"
        );
        assert!((ms - mu_star).abs() < 5e-8, "e={e}: mu* {ms} vs {mu_star}");
        let (ks_b, ms_b) = BreyDuftyKimSantos::reduced_coefficients(e);
        assert!((ks_b - kappa_star).abs() < 5e-8 && (ms_b - mu_star).abs() < 5e-8);
    }
}

/// Sela–Goldhirsch is BDKS to first order in ε̃ = 1 - ε²: the difference falls as ε̃².
#[test]
fn sela_goldhirsch_is_first_order_in_one_minus_e_squared() {
    let s = State::new(0.2, 1.3);
    let mut previous: Option<(f64, [f64; 3])> = None;
    println!(
        "  eps_tilde   |d kappa|/kappa   |d n_mu|/kappa0 T   |d P_c|/P_c   (ratios to eps_tilde^2)"
    );
    for k in 0..6 {
        let et = 0.1 / 2f64.powi(k);
        let e = (1.0 - et).sqrt();
        let a = SelaGoldhirsch::new(e).unwrap().coefficients(s).unwrap();
        let b = BreyDuftyKimSantos::new(e).unwrap().coefficients(s).unwrap();
        let k0t = granhydro_closures::kappa0(s.temperature) * s.temperature;
        let d = [
            ((a.kappa - b.kappa) / b.kappa).abs(),
            ((a.n_mu - b.n_mu) / k0t).abs(),
            ((a.pc - b.pc) / b.pc).abs(),
        ];
        println!(
            "  {et:.5}     {:.3e} ({:.4})   {:.3e} ({:.4})   {:.3e} ({:.4})",
            d[0],
            d[0] / (et * et),
            d[1],
            d[1] / (et * et),
            d[2],
            d[2] / (et * et)
        );
        if let Some((et0, d0)) = previous {
            for (j, (x, x0)) in d.iter().zip(d0).enumerate() {
                let slope = (x / x0).ln() / (et / et0).ln();
                assert!(
                    (slope - 2.0).abs() < 0.1,
                    "quantity {j}: log-log slope {slope} at {et}"
                );
            }
        }
        previous = Some((et, d));
    }
}

#[test]
fn invalid_input_is_a_typed_error() {
    for e in [0.0, -0.1, 1.0000001, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            GarzoDufty::new(e, PairCorrelation::default()),
            Err(ClosureError::InvalidRestitution(_))
        ));
    }
    let gd = GarzoDufty::new(0.9, PairCorrelation::MA_AHMADI).unwrap();
    let bad = [
        (State::new(-1e-3, 1.0), "density"),
        (State::new(f64::NAN, 1.0), "density"),
        (State::new(0.5, 0.0), "temperature"),
        (State::new(0.5, -1.0), "temperature"),
        (State::new(0.5, f64::NAN), "temperature"),
        (State::new(1.3, 1.0), "packing"),
    ];
    for (s, what) in bad {
        let err = gd.coefficients(s).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains(what) || (what == "packing" && msg.contains("pole")),
            "{msg}"
        );
    }
    let msg = gd
        .coefficients(State::new(1.3, 1.0))
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("ma-ahmadi") && msg.contains("0.64356"),
        "{msg}"
    );
    // n* = 0 is valid: μ is infinite there for μ ∝ 1/n theories, n μ is finite.
    let c = gd.coefficients(State::new(0.0, 1.0)).unwrap();
    assert!(c.mu.is_infinite() && c.n_mu.is_finite() && c.pc == 0.0);
}

#[test]
fn unknown_names_list_the_valid_ones() {
    let msg = closure_by_name("garzo-duffy", Some(0.9), None)
        .unwrap_err()
        .to_string();
    for info in registered() {
        assert!(msg.contains(info.name), "{msg}");
    }
    let msg = granhydro_closures::closure_from_toml(
        "type = \"lun\"\nrestitution = 0.9\npair_correlation = \"percus-yevick\"",
    )
    .unwrap_err()
    .to_string();
    for m in PairCorrelation::registered() {
        assert!(msg.contains(m.name()), "{msg}");
    }
    let msg = granhydro_closures::closure_from_toml("type = \"lun\"\nrestitution = 1.5")
        .unwrap_err()
        .to_string();
    assert!(msg.contains("(0, 1]") && msg.contains("1.5"), "{msg}");
    let msg = closure_by_name(
        "sela-goldhirsch",
        Some(0.9),
        Some(PairCorrelation::TORQUATO),
    )
    .unwrap_err()
    .to_string();
    assert!(msg.contains("pair_correlation"), "{msg}");
}

#[test]
fn serde_round_trip_toml_and_json() {
    for e in [0.3, 0.87, 1.0] {
        for model in PairCorrelation::registered() {
            for info in registered() {
                let m = info.dense.then_some(model);
                let closure = closure_by_name(info.name, Some(e), m).unwrap();
                let json = serde_json::to_string(&closure).unwrap();
                let back: Box<dyn Closure> = serde_json::from_str(&json).unwrap();
                let toml_text = toml::to_string(&closure).unwrap();
                let back_toml: Box<dyn Closure> = toml::from_str(&toml_text).unwrap();
                for b in [back, back_toml] {
                    assert_eq!(b.name(), info.name);
                    assert_eq!(b.restitution(), e);
                    assert_eq!(b.pair_correlation(), closure.pair_correlation());
                    let s = State::new(0.4, 2.0);
                    assert_eq!(b.evaluate(s), closure.evaluate(s), "{json}");
                }
            }
        }
    }
    // the issue's example spec, inline-table form
    #[derive(serde::Deserialize)]
    struct Scene {
        closure: Box<dyn Closure>,
    }
    let scene: Scene = toml::from_str(
        r#"closure = { type = "garzo-dufty", restitution = 0.87, pair_correlation = "carnahan-starling" }"#,
    )
    .unwrap();
    assert_eq!(scene.closure.name(), "garzo-dufty");
    // elastic-enskog's restitution defaults to 1
    let c = granhydro_closures::closure_from_json(r#"{"type": "elastic-enskog"}"#).unwrap();
    assert_eq!(c.restitution(), 1.0);
}

#[test]
fn specifications_bare_or_as_in_a_scene_file_in_toml_and_json() {
    use granhydro_closures::{closure_from_json, closure_from_toml};
    let toml_forms = [
        "type = \"lun\"\nrestitution = 0.9\npair_correlation = \"torquato\"",
        "closure = { type = \"lun\", restitution = 0.9, pair_correlation = \"torquato\" }",
        "[closure]\ntype = \"lun\"\nrestitution = 0.9\npair_correlation = \"torquato\"",
    ];
    let json_forms = [
        r#"{"type": "lun", "restitution": 0.9, "pair_correlation": "torquato"}"#,
        r#"{"closure": {"type": "lun", "restitution": 0.9, "pair_correlation": "torquato"}}"#,
    ];
    let closures = toml_forms
        .iter()
        .map(|t| closure_from_toml(t))
        .chain(json_forms.iter().map(|j| closure_from_json(j)));
    for c in closures {
        let c = c.unwrap();
        assert_eq!(c.name(), "lun");
        assert_eq!(c.restitution(), 0.9);
        assert_eq!(c.pair_correlation(), Some(PairCorrelation::TORQUATO));
    }
    // errors in the scene form still name the line and what is wrong
    let msg = closure_from_toml("# comment\nclosure = { type = \"lun\", restitution = 1.5 }")
        .unwrap_err()
        .to_string();
    assert!(msg.contains("line 2") && msg.contains("(0, 1]"), "{msg}");
    // a scene file is not a closure specification: its other keys are named
    let msg =
        closure_from_toml("closure = { type = \"lun\", restitution = 0.9 }\narea_density = 3")
            .unwrap_err()
            .to_string();
    assert!(msg.contains("area_density"), "{msg}");
    let msg = closure_from_json(r#"{"type": "lun", "restitution": "high"}"#)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("line 1"), "{msg}");
}

fn arb_state() -> impl Strategy<Value = (f64, f64, f64)> {
    // n* over [0, 1.15] (φ up to 0.6), T over 1e-3..1e3 log-uniform, ε over (0.05, 1]
    (0.0..1.15f64, -3.0..3.0f64, 0.05..=1.0f64).prop_map(|(n, lt, e)| (n, 10f64.powf(lt), e))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn signs_and_positivity((n, t, e) in arb_state()) {
        for closure in all_closures(e) {
            let c = closure.coefficients(State::new(n.max(1e-12), t)).unwrap();
            if dense(closure.name()) {
                prop_assert!(c.f >= 1.0, "{} f = {}", closure.name(), c.f);
                prop_assert!(c.dfdn > 0.0);
            } else {
                prop_assert_eq!(c.f, 1.0);
            }
            prop_assert!(c.kappa > 0.0, "{} kappa = {}", closure.name(), c.kappa);
            prop_assert!(c.pc >= 0.0);
            for (q, v) in c.fields() {
                prop_assert!(v.is_finite(), "{} {q} = {v}", closure.name());
            }
        }
        for closure in all_closures(1.0) {
            let c = closure.coefficients(State::new(n, t)).unwrap();
            prop_assert_eq!(c.pc, 0.0);
            prop_assert_eq!(c.n_mu, 0.0);
        }
    }

    #[test]
    fn derivatives_match_central_differences((n, t, e) in arb_state()) {
        let n = n.max(1e-3);
        for closure in all_closures(e) {
            let s = State::new(n, t);
            let c = closure.evaluate(s);
            let d = closure.derivatives(s);
            // df/dn* from the formula against a high-order difference of f
            let h = 1e-4 * n;
            let f = |x: f64| closure.evaluate(State::new(x, t)).f;
            let fd = (8.0 * (f(n + h) - f(n - h)) - (f(n + 2.0 * h) - f(n - 2.0 * h))) / (12.0 * h);
            prop_assert!((c.dfdn - fd).abs() <= 1e-7 * c.dfdn.abs().max(1.0),
                "{} dfdn {} vs {}", closure.name(), c.dfdn, fd);
            prop_assert_eq!(d.d_density.f, c.dfdn);
            // ∂/∂T (analytic scaling) and ∂/∂n (trait) against the generic central differences
            let cd = central_difference_derivatives(closure.as_ref(), s);
            for ((q, x), (_, y)) in d.d_temperature.fields().into_iter().zip(cd.d_temperature.fields()) {
                prop_assert!((x - y).abs() <= 1e-6 * y.abs().max(1e-12), "{} d{q}/dT {x} vs {y}", closure.name());
            }
            for ((q, x), (_, y)) in d.d_density.fields().into_iter().zip(cd.d_density.fields()) {
                if q == "mu" { continue; }
                prop_assert!((x - y).abs() <= 1e-5 * y.abs().max(1e-9 * c.kappa), "{} d{q}/dn {x} vs {y}", closure.name());
            }
        }
    }
}

#[test]
fn equation_of_state_and_dilute_limit_agree_with_evaluate() {
    use granhydro_closures::{State, closure_by_name, registered};
    for info in registered() {
        for e in [0.3, 0.87, 1.0] {
            let c = closure_by_name(info.name, Some(e), None).unwrap();
            for n in [0.0, 1e-6, 0.3, 0.9, 1.5] {
                let full = c.evaluate(State::new(n, 1.7));
                let (f, dfdn) = c.equation_of_state(n);
                assert!(
                    (f - full.f).abs() <= 1e-15 * full.f,
                    "{} f at n = {n}",
                    info.name
                );
                assert!((dfdn - full.dfdn).abs() <= 1e-14 * full.dfdn.abs().max(1.0));
            }
            // The dilute limit: closed forms (GD, BDKS) against the trait's numerical default.
            let d = c.dilute_limit();
            let c0 = c.evaluate(State::new(0.0, 1.0));
            assert!((d.k - c0.kappa).abs() <= 1e-12 * d.k, "{} k", info.name);
            assert!((d.m - c0.n_mu).abs() <= 1e-12 * d.k, "{} m", info.name);
            let n = 1e-8;
            let z_fd = c.evaluate(State::new(n, 1.0)).pc / (n * n);
            assert!(
                (d.z - z_fd).abs() <= 1e-7 * d.z.max(1e-300),
                "{} Z: {} vs {z_fd}",
                info.name,
                d.z
            );
        }
    }
}

#[test]
fn the_catalogue_lists_every_registered_closure_and_pair_correlation() {
    let names: Vec<&str> = registered().iter().map(|i| i.name).collect();
    for name in [
        "brey-dufty-kim-santos",
        "elastic-enskog",
        "garzo-dufty",
        "lun",
        "sela-goldhirsch",
    ] {
        assert!(names.contains(&name), "{names:?}");
    }
    for info in registered() {
        // ε is required except for the elastic fluid, whose default is ε = 1
        let eps_required = info.required.iter().any(|r| r == "restitution");
        assert_eq!(eps_required, info.name != "elastic-enskog", "{}", info.name);
        assert!(!info.paper.is_empty(), "{}", info.name);
        assert!(info.parameters.contains_key("restitution"), "{}", info.name);
        assert_eq!(info.dense, info.parameters.contains_key("pair_correlation"));
    }
    let models: Vec<&str> = PairCorrelation::registered()
        .iter()
        .map(|m| m.name())
        .collect();
    assert_eq!(
        models,
        ["carnahan-starling", "lun-savage", "ma-ahmadi", "torquato"]
    );
    assert_eq!(
        "torquato".parse::<PairCorrelation>(),
        Ok(PairCorrelation::TORQUATO)
    );
}

#[test]
fn a_closure_rebuilt_with_a_new_restitution_keeps_its_other_fields() {
    let lun = closure_by_name("lun", Some(0.8), Some(PairCorrelation::MA_AHMADI)).unwrap();
    let again = lun.with_restitution(0.9).unwrap();
    assert_eq!(again.restitution(), 0.9);
    assert_eq!(again.pair_correlation(), Some(PairCorrelation::MA_AHMADI));
    let err = lun.with_parameter("loss_factor", 2.0).unwrap_err();
    assert!(
        matches!(err, ClosureError::UnknownParameter { .. }),
        "{err}"
    );
    assert!(err.to_string().contains("pair_correlation"), "{err}");
    assert!(lun.with_restitution(1.5).is_err());
}

#[test]
fn contact_gives_chi_and_its_derivative_in_one_call() {
    for model in PairCorrelation::registered() {
        for i in 0..50 {
            let phi = model.pole() * 0.97 * i as f64 / 50.0;
            let (chi, dchi) = model.contact(phi);
            assert!(rel_err(chi, model.chi(phi)) <= 1e-15, "{model} χ({phi})");
            assert!(rel_err(dchi, model.dchi(phi)) <= 1e-14, "{model} χ'({phi})");
        }
    }
}

#[test]
fn a_missing_parameter_and_a_bad_restitution_are_refused_as_such() {
    // issue 31, item 17: "invalid closure specification: missing field `restitution`", and a
    // restitution of 1.5 refused as a parse error rather than as the range it leaves
    let err =
        granhydro_closures::closure_from_parameters("garzo-dufty", Default::default()).unwrap_err();
    assert!(
        matches!(&err, ClosureError::MissingParameter { closure, parameter }
            if closure == "garzo-dufty" && parameter == "restitution"),
        "{err}"
    );
    assert!(err.to_string().contains("needs `restitution`"), "{err}");
    let mut spec = serde_json::Map::new();
    spec.insert("restitution".into(), 1.5.into());
    let err = granhydro_closures::closure_from_parameters("lun", spec).unwrap_err();
    assert_eq!(err, ClosureError::InvalidRestitution(1.5));
    // a theory with a default needs nothing
    let enskog =
        granhydro_closures::closure_from_parameters("elastic-enskog", Default::default()).unwrap();
    assert_eq!(enskog.restitution(), 1.0);
}
