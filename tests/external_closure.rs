//! A closure defined outside `crates/closures` plugs in by name exactly like the built-ins:
//! implement `Closure` with `#[typetag::serde(name = ...)]` and it (de)serializes from TOML and
//! JSON, is found by `closure_by_name`, and is checked by the same `coefficients` entry point.

use granhydro_closures::{
    Closure, Coefficients, PairCorrelation, Restitution, State, closure_by_name, closure_from_toml,
    haff_loss, kappa0,
};
use serde::{Deserialize, Serialize};

/// A toy dilute theory: elastic transport, Haff loss with a tunable prefactor, constant μ*.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ToyDilute {
    restitution: Restitution,
    /// Prefactor of the Haff loss (default 1).
    #[serde(default = "unit_loss")]
    loss_factor: f64,
}

fn unit_loss() -> f64 {
    1.0
}

impl Default for ToyDilute {
    fn default() -> Self {
        ToyDilute {
            restitution: Restitution::default(),
            loss_factor: unit_loss(),
        }
    }
}

#[typetag::serde(name = "toy-dilute")]
impl Closure for ToyDilute {
    fn paper(&self) -> &'static str {
        "a toy theory of this test"
    }
    fn restitution(&self) -> f64 {
        self.restitution.get()
    }
    fn evaluate(&self, s: State) -> Coefficients {
        let k0 = kappa0(s.temperature);
        let n_mu = 0.1 * k0 * s.temperature;
        Coefficients {
            f: 1.0,
            dfdn: 0.0,
            pc: self.loss_factor * haff_loss(self.restitution(), 1.0, s.density, s.temperature),
            kappa: k0,
            mu: n_mu / s.density,
            n_mu,
        }
    }
}

granhydro_closures::register_closure!(ToyDilute);

#[test]
fn external_closure_plugs_in_by_name() {
    let c =
        closure_from_toml("type = \"toy-dilute\"\nrestitution = 0.8\nloss_factor = 2.0").unwrap();
    assert_eq!(c.name(), "toy-dilute");
    let v = c.coefficients(State::new(0.1, 1.0)).unwrap();
    let reference = 2.0 * haff_loss(0.8, 1.0, 0.1, 1.0);
    assert_eq!(v.pc, reference);
    // the default derivatives (central differences) work for it too
    let d = c.derivatives(State::new(0.1, 1.0));
    assert!((d.d_temperature.pc - 1.5 * v.pc).abs() < 1e-7 * v.pc);
    // JSON round trip through the trait object
    let json = serde_json::to_string(&c).unwrap();
    assert!(json.contains("\"type\":\"toy-dilute\""), "{json}");
    let back: Box<dyn Closure> = serde_json::from_str(&json).unwrap();
    assert_eq!(
        back.evaluate(State::new(0.3, 2.0)),
        c.evaluate(State::new(0.3, 2.0))
    );
    // the registry lists it among the valid names, and validates its restitution
    let msg = closure_by_name("no-such-theory", Some(0.9), None)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("toy-dilute") && msg.contains("garzo-dufty"),
        "{msg}"
    );
    let msg = closure_from_toml("type = \"toy-dilute\"\nrestitution = 0\nloss_factor = 1")
        .unwrap_err()
        .to_string();
    assert!(msg.contains("(0, 1]"), "{msg}");
}

/// The external closure with its extra parameter survives being rebuilt at a new ε by the fit
/// and by a comparison: the fit of data made with loss_factor = 1.5 recovers ε with a reduced χ²
/// near 1 and returns the closure with loss_factor = 1.5; `closure_like` (what `compare` and
/// `fit --closures` use) keeps it too. Before, both rebuilt the closure by name and reset the
/// field to its default.
#[test]
fn an_external_closure_keeps_its_extra_parameter_through_fit_and_compare() {
    use granhydro_closures::closure_like;
    use granhydro_experiment::rng::SplitMix64;
    use granhydro_fit::study::{Dataset, Study, fit_study};
    use granhydro_fit::synth::synthesize;
    use granhydro_integrator::{Bed, Drive, ProfileOptions, Scene, SceneSpec};

    let truth =
        closure_from_toml("type = \"toy-dilute\"\nrestitution = 0.8\nloss_factor = 1.5").unwrap();
    let bed = Bed::new(0.5, Drive::HeatInput(1.0)).unwrap();
    let options = ProfileOptions::with_tolerance(1e-10);
    let profile = bed.solve(truth.as_ref(), &options).unwrap();
    let top = profile.height_of_mass_fraction(0.99).unwrap();
    let heights: Vec<f64> = (0..30)
        .map(|k| 0.3 + (top - 0.3) * k as f64 / 29.0)
        .collect();
    let data = synthesize(&profile, &heights, 0.2, 0.02, &mut SplitMix64::new(7)).unwrap();
    let start = truth.with_restitution(0.7).unwrap();
    assert_eq!(start.parameters()["loss_factor"], 1.5);
    let study = Study {
        closure: start,
        fit_restitution: true,
        tolerance: 1e-10,
        profile_intervals: None,
        sinks: granhydro_integrator::Sinks::none(),
        temperature_model: granhydro_integrator::one_temperature(),
        datasets: vec![Dataset {
            name: "toy".into(),
            bed: Bed::new(0.5, Drive::HeatInput(0.8)).unwrap(),
            floor: 0.3,
            normalize: false,
            data,
        }],
    };
    let fit = fit_study(&study, None, None).unwrap();
    let e = &fit.result.parameters[0];
    let reduced = fit.result.reduced_chi2;
    println!(
        "toy fit: ε = {} ± {:?}, reduced χ² {reduced:.3}",
        e.value, e.stderr
    );
    assert!((e.value - 0.8).abs() < 3.0 * e.stderr.unwrap(), "{e:?}");
    assert!(reduced > 0.5 && reduced < 1.6, "reduced χ² {reduced}");
    assert_eq!(fit.fitted_closure.parameters()["loss_factor"], 1.5);
    assert_eq!(fit.fitted_closure.restitution(), e.value);
    // what the fit did before: the closure rebuilt by name, loss_factor back at its default 1
    let reset_study = Study {
        closure: closure_by_name("toy-dilute", Some(0.7), None).unwrap(),
        fit_restitution: true,
        tolerance: 1e-10,
        profile_intervals: None,
        sinks: granhydro_integrator::Sinks::none(),
        temperature_model: granhydro_integrator::one_temperature(),
        datasets: study.datasets.clone(),
    };
    // (here the loss factor trades against 1 - ε², so the fit stays good but ε is wrong: it
    // should go to ε ≈ 0.68, from (1 - ε²)·1 = (1 - 0.8²)·1.5)
    let wrong = fit_study(&reset_study, None, None).unwrap();
    let we = &wrong.result.parameters[0];
    println!(
        "with loss_factor reset: ε = {} ± {:?}, reduced χ² {:.3}",
        we.value, we.stderr, wrong.result.reduced_chi2
    );
    assert!(we.value < 0.75 && (we.value - 0.8).abs() > 4.0 * we.stderr.unwrap());
    // the same fit by name (`fit --closures toy-dilute`) starts from the study's closure too
    let by_name = fit_study(&study, Some("toy-dilute"), None).unwrap();
    assert_eq!(by_name.result.parameters[0].value, e.value);

    // compare: the scene's own closure keeps its field; another theory gets its ε
    let mut spec = SceneSpec::new(truth.try_clone().unwrap(), 0.5);
    spec.heat_input = Some(1.0);
    spec.solver = options;
    let scene = Scene::try_from(spec).unwrap();
    let same = closure_like("toy-dilute", scene.closure.as_ref()).unwrap();
    assert_eq!(same.parameters(), truth.parameters());
    let compared = scene.solve_with(same.as_ref()).unwrap();
    assert_eq!(compared.summary, profile.summary);
    let reset = closure_by_name("toy-dilute", Some(0.8), None).unwrap();
    assert_ne!(
        scene.solve_with(reset.as_ref()).unwrap().summary,
        profile.summary
    );
    let gd = closure_like("garzo-dufty", scene.closure.as_ref()).unwrap();
    assert_eq!(gd.restitution(), 0.8);
}

/// A pair correlation written outside the crate plugs in by name like the built-ins.
#[derive(Debug)]
struct HalfCarnahanStarling;

impl granhydro_closures::pair_correlation::ContactValue for HalfCarnahanStarling {
    fn name(&self) -> &'static str {
        "half-carnahan-starling"
    }
    fn citation(&self) -> &'static str {
        "a test model: 1 + (χ_CS - 1)/2"
    }
    fn chi(&self, phi: f64) -> f64 {
        1.0 + 0.5 * (PairCorrelation::CARNAHAN_STARLING.chi(phi) - 1.0)
    }
    fn dchi(&self, phi: f64) -> f64 {
        0.5 * PairCorrelation::CARNAHAN_STARLING.dchi(phi)
    }
    fn pole(&self) -> f64 {
        1.0
    }
}

granhydro_closures::register_pair_correlation!(HalfCarnahanStarling);

#[test]
fn an_external_pair_correlation_plugs_in_by_name() {
    let names: Vec<&str> = PairCorrelation::registered()
        .iter()
        .map(|m| m.name())
        .collect();
    assert!(names.contains(&"half-carnahan-starling"), "{names:?}");
    let gd = closure_from_toml(
        "type = \"garzo-dufty\"\nrestitution = 0.9\npair_correlation = \"half-carnahan-starling\"",
    )
    .unwrap();
    let m = gd.pair_correlation().unwrap();
    assert_eq!(m.name(), "half-carnahan-starling");
    let phi = 0.3;
    assert_eq!(
        m.chi(phi),
        1.0 + 0.5 * (PairCorrelation::CARNAHAN_STARLING.chi(phi) - 1.0)
    );
    // f = 1 + 2(1+ε)φχ uses the plugged-in χ
    let n = 6.0 * phi / std::f64::consts::PI;
    let c = gd.coefficients(State::new(n, 1.0)).unwrap();
    assert!((c.f - (1.0 + 2.0 * 1.9 * phi * m.chi(phi))).abs() < 1e-14);
    // and it survives a JSON round trip and a rebuild at another ε
    let back = gd.with_restitution(0.8).unwrap();
    assert_eq!(back.pair_correlation(), Some(m));
}

/// A deliberately broken theory (issue 13, item 12): the toy's κ with its sign flipped above
/// n* = `limit` (0.2 by default), below it the toy's (Haff loss, elastic κ, no μ).
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct BrokenToy {
    restitution: Restitution,
    #[serde(default = "broken_limit")]
    limit: f64,
    /// A declared hard range n* ≤ max_density ([`Closure::domain`]), if given.
    #[serde(default)]
    max_density: Option<f64>,
}

fn broken_limit() -> f64 {
    0.2
}

#[typetag::serde(name = "broken-toy")]
impl Closure for BrokenToy {
    fn paper(&self) -> &'static str {
        "a broken toy theory of this test"
    }
    fn restitution(&self) -> f64 {
        self.restitution.get()
    }
    fn domain(&self) -> granhydro_closures::Domain {
        self.max_density
            .map_or(granhydro_closures::Domain::EVERYWHERE, |max_density| {
                granhydro_closures::Domain {
                    max_density,
                    min_temperature: 0.0,
                    basis: "declared by the test",
                }
            })
    }
    fn evaluate(&self, s: State) -> Coefficients {
        let k0 = kappa0(s.temperature);
        Coefficients {
            f: 1.0,
            dfdn: 0.0,
            pc: haff_loss(self.restitution(), 1.0, s.density, s.temperature),
            kappa: if s.density > self.limit { -k0 } else { k0 },
            mu: 0.0,
            n_mu: 0.0,
        }
    }
}

#[test]
fn a_non_physical_conductivity_is_a_typed_error_naming_closure_value_and_state() {
    let c = closure_from_toml("type = \"broken-toy\"\nrestitution = 0.8").unwrap();
    assert!(c.coefficients(State::new(0.1, 2.0)).is_ok());
    let e = c.coefficients(State::new(0.3, 2.0)).unwrap_err();
    let granhydro_closures::ClosureError::NonPhysical {
        closure,
        quantity,
        value,
        density,
        temperature,
        ..
    } = &e
    else {
        panic!("not NonPhysical: {e}");
    };
    assert_eq!(
        (*closure, *quantity, *density, *temperature),
        ("broken-toy", "kappa", 0.3, 2.0)
    );
    assert_eq!(*value, -kappa0(2.0));
    let text = e.to_string();
    assert!(
        text.contains("broken-toy") && text.contains("kappa") && text.contains("n* = 0.3"),
        "{text}"
    );
}

/// Issue 13, item 12: trial shots that enter the broken toy's region (κ < 0 above n* = 0.0718)
/// narrow the bracket, so a bed whose profile stays below it (its densest point is n* = 0.07175)
/// is solved, to the profile of the same theory without the break (before, the first such shot
/// ended the solve with "non-finite state or right-hand side"); a bed that must go there gets
/// the closure's typed error with the state.
#[test]
fn a_shot_into_a_non_physical_region_narrows_the_bracket() {
    let e = bracket_narrowed_by(|limit| format!("limit = {limit}"));
    let granhydro_integrator::ProfileError::Closure(
        granhydro_closures::ClosureError::NonPhysical {
            closure,
            quantity,
            density,
            temperature,
            ..
        },
    ) = &e
    else {
        panic!("not the closure's error: {e}");
    };
    assert_eq!((*closure, *quantity), ("broken-toy", "kappa"));
    assert!(*density >= 0.2 && *temperature > 0.0, "{e}");
}

/// The broken toy (restitution 0.9) with the bound `bound(b)` at n* = b, on two beds: the bed
/// n_A* = 0.7, q0* = 0.5, whose densest point is n* = 0.07175, is solved with the bound at
/// 0.0718 to the profile of the toy without it, in more integrations (trial shots went past
/// the bound); the error of the bed n_A* = 0.5, q0* = 0.1 with the bound at 0.2, which its
/// profile must pass, is returned.
fn bracket_narrowed_by(bound: impl Fn(f64) -> String) -> granhydro_integrator::ProfileError {
    use granhydro_integrator::{Bed, Drive, ProfileOptions};
    let toy = |b: f64| {
        closure_from_toml(&format!(
            "type = \"broken-toy\"\nrestitution = 0.9\n{}",
            bound(b)
        ))
        .unwrap()
    };
    let options = ProfileOptions::with_tolerance(1e-8);
    let bed = Bed::new(0.7, Drive::HeatInput(0.5)).unwrap();
    let whole = bed.solve(toy(1e9).as_ref(), &options).unwrap();
    let bounded = bed
        .solve(toy(0.0718).as_ref(), &options)
        .expect("a profile below the bound is solved");
    let bottom = |p: &granhydro_integrator::Profile| p.mesh()[0].density;
    assert!(bottom(&whole) < 0.0718, "{}", bottom(&whole));
    assert!(
        (bottom(&bounded) - bottom(&whole)).abs() < 1e-6 * bottom(&whole),
        "{} vs {}",
        bottom(&bounded),
        bottom(&whole)
    );
    assert!(
        bounded.stats.ivp_solves > whole.stats.ivp_solves,
        "no shot went past the bound"
    );
    let dense = Bed::new(0.5, Drive::HeatInput(0.1)).unwrap();
    dense.solve(toy(0.2).as_ref(), &options).unwrap_err()
}

/// Issue 13, item 12: a closure may declare the range its formulas hold in (a hard range,
/// `Closure::domain`). A state outside it is a typed error naming the closure, the bound and
/// the state; trial shots that enter it narrow the bracket as a non-physical coefficient does,
/// so a bed whose profile stays inside is solved to the profile without the bound, and a bed
/// that must leave it gets the error with the state (exit 1 in the CLI: not bad input).
#[test]
fn a_declared_range_is_a_hard_bound_that_trial_shots_respect() {
    let c = closure_from_toml(
        "type = \"broken-toy\"\nrestitution = 0.9\nlimit = 1e9\nmax_density = 0.25",
    )
    .unwrap();
    assert!(c.coefficients(State::new(0.25, 2.0)).is_ok());
    let e = c.coefficients(State::new(0.3, 2.0)).unwrap_err();
    assert!(
        matches!(
            e,
            granhydro_closures::ClosureError::OutsideDomain {
                closure: "broken-toy",
                quantity: "n*",
                bound: 0.25,
                density: 0.3,
                temperature: 2.0,
                ..
            }
        ),
        "{e:?}"
    );
    let text = e.to_string();
    assert!(
        text.contains("broken-toy")
            && text.contains("n* = 0.3, T* = 2")
            && text.contains("n* ≤ 0.25 (declared by the test)"),
        "{text}"
    );
    let e = bracket_narrowed_by(|b| format!("limit = 1e9\nmax_density = {b}"));
    let granhydro_integrator::ProfileError::Closure(
        granhydro_closures::ClosureError::OutsideDomain {
            closure,
            quantity,
            density,
            temperature,
            ..
        },
    ) = &e
    else {
        panic!("not the closure's error: {e}");
    };
    assert_eq!((*closure, *quantity), ("broken-toy", "n*"));
    assert!(*density > 0.2 && *temperature > 0.0, "{e}");
    assert!(!e.is_input(), "{e}");
    // an elastic bed's isothermal atmosphere: f = 1, so n*(0) = n_A*/T* = 1 at the floor
    use granhydro_integrator::{Bed, Drive, ProfileOptions};
    let elastic = |b: f64| {
        closure_from_toml(&format!(
            "type = \"broken-toy\"\nrestitution = 1\nlimit = 1e9\nmax_density = {b}"
        ))
        .unwrap()
    };
    let bed = Bed::new(2.0, Drive::Temperature(2.0)).unwrap();
    let options = ProfileOptions::default();
    let p = bed.solve(elastic(1.5).as_ref(), &options).unwrap();
    assert!(
        (p.mesh()[0].density - 1.0).abs() < 1e-9,
        "{}",
        p.mesh()[0].density
    );
    let e = bed.solve(elastic(0.5).as_ref(), &options).unwrap_err();
    assert!(
        matches!(
            e,
            granhydro_integrator::ProfileError::Closure(
                granhydro_closures::ClosureError::OutsideDomain {
                    quantity: "n*",
                    temperature: 2.0,
                    ..
                }
            )
        ),
        "{e}"
    );
}

/// Issue 13, item 12: a closure whose conductivity is negative down to n* = 0 has no free
/// surface, and the message says so with the number that fails (k < 0), instead of quoting
/// m/k and ν, which satisfy the condition it states (before: "m/k = -0.0000 (ν = 0.0000); a
/// heat flux that vanishes at the top needs ν > -1").
#[test]
fn a_free_surface_message_names_the_condition_that_fails() {
    use granhydro_integrator::{Bed, Drive, ProfileOptions};
    let c = closure_from_toml("type = \"broken-toy\"\nrestitution = 0.9\nlimit = -1").unwrap();
    let bed = Bed::new(1.0, Drive::HeatInput(1.0)).unwrap();
    let e = bed
        .solve(c.as_ref(), &ProfileOptions::default())
        .unwrap_err();
    let text = e.to_string();
    assert!(
        matches!(e, granhydro_integrator::ProfileError::NoFreeSurface { .. }),
        "{text}"
    );
    let k = -kappa0(1.0);
    assert!(
        text.contains(&format!("k = {k} is not > 0")) && !text.contains("ν"),
        "{text}"
    );
}
