//! The floor conditions of the model layer (`granhydro_integrator::floor`): by name, checked,
//! and made self-consistent with a model's own floor state.

use granhydro_closures::closure_by_name;
use granhydro_integrator::{
    FloorCondition, ProfileError, ProfileOptions, SineFloor, Sinks, SmallAmplitudeFloor,
    solve_floor,
};

#[test]
fn floor_conditions_are_read_by_name_and_checked() {
    let f: Box<dyn FloorCondition> = serde_json::from_str(
        r#"{"type": "sine-floor", "velocity_amplitude": 3.49, "restitution": 0.9}"#,
    )
    .unwrap();
    assert_eq!(f.name(), "sine-floor");
    assert_eq!(f.describe(), "sine floor (V = 3.49, ε_w = 0.9)");
    let back: Box<dyn FloorCondition> =
        serde_json::from_str(&serde_json::to_string(&f).unwrap()).unwrap();
    assert_eq!(back.heat_input(0.3, 10.0), f.heat_input(0.3, 10.0));
    let bad = serde_json::from_str::<Box<dyn FloorCondition>>(
        r#"{"type": "small-amplitude-floor", "velocity_amplitude": 3.49, "restitution": 1.5}"#,
    )
    .unwrap_err();
    assert!(bad.to_string().contains("floor restitution ε_w"), "{bad}");
    assert!(SineFloor::new(-1.0, 0.9).is_err() && SineFloor::new(f64::NAN, 0.9).is_err());
}

#[test]
fn the_self_consistent_heat_input_balances_the_models_floor() {
    // the study's N60 Γ15 bed: V = 15/ω*, ω* = 2π 50 Hz (1.84 mm / g)^{1/2}
    let omega = 2.0 * std::f64::consts::PI * 50.0 * (1.84e-3f64 / 9.81).sqrt();
    let v = 15.0 / omega;
    let gd = closure_by_name("garzo-dufty", Some(0.87), None).unwrap();
    let options = ProfileOptions::with_tolerance(1e-10);
    let n_a = 60.0 / (std::f64::consts::PI * (8.7f64 / 1.84).powi(2) / 4.0);
    let floors: [Box<dyn FloorCondition>; 2] = [
        Box::new(SineFloor::new(v, 0.9).unwrap()),
        Box::new(SmallAmplitudeFloor::new(v, 0.9).unwrap()),
    ];
    let mut inputs = Vec::new();
    for floor in &floors {
        let p = solve_floor(gd.as_ref(), &Sinks::none(), n_a, floor.as_ref(), &options).unwrap();
        let t0 = p.summary.bottom_temperature;
        let input = floor.heat_input(n_a / t0, t0);
        // the floor's input from the profile's own floor state is the profile's heat input
        assert!(
            (input / p.heat_input - 1.0).abs() < 1e-9,
            "{input} vs {}",
            p.heat_input
        );
        inputs.push(p.heat_input);
    }
    // the V² form gives less than the full integral at Γ = 15 (V ≈ T(0)^{1/2} there)
    assert!(inputs[1] < inputs[0], "{inputs:?}");
    // a floor at rest only takes energy: no heat input balances it
    let rest = SineFloor::new(0.0, 0.9).unwrap();
    let e = solve_floor(gd.as_ref(), &Sinks::none(), n_a, &rest, &options).unwrap_err();
    assert!(matches!(e, ProfileError::FloorUnbalanced { .. }), "{e}");
}

#[test]
fn a_scene_names_its_floor_and_solves_through_it() {
    let text = r#"
        closure = { type = "garzo-dufty", restitution = 0.87 }
        area_density = 3.42
        floor = { type = "sine-floor", velocity_amplitude = 3.4862, restitution = 0.9 }
    "#;
    let scene = granhydro_integrator::Scene::from_toml(text).unwrap();
    assert!(
        scene
            .title()
            .ends_with("q0* from the sine floor (V = 3.4862, ε_w = 0.9)")
    );
    let p = scene.solve().unwrap();
    let floor = SineFloor::new(3.4862, 0.9).unwrap();
    let direct = solve_floor(
        scene.closure.as_ref(),
        &Sinks::none(),
        3.42,
        &floor,
        &scene.options,
    )
    .unwrap();
    assert_eq!(p.heat_input, direct.heat_input);
    // the scene reads back from its own serialization, floor and all
    let again: granhydro_integrator::Scene =
        serde_json::from_str(&serde_json::to_string(&scene).unwrap()).unwrap();
    assert_eq!(again.bed, scene.bed);
    // exactly one drive
    let both = format!("{text}\nheat_input = 3.4\n");
    let e = granhydro_integrator::Scene::from_toml(&both).unwrap_err();
    assert!(
        e.to_string()
            .contains("more than one of `heat_input`, `temperature` and `floor`"),
        "{e}"
    );
    assert!(e.is_input());
}
