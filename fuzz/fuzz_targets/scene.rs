//! Scene files, TOML and JSON: parsing and checking never panic, and a scene that is accepted
//! holds a valid bed and solver options.
#![no_main]

use granhydro_integrator::{Drive, Scene, SceneSpec};
use libfuzzer_sys::fuzz_target;

fn check(scene: Scene) {
    let n_a = scene.bed.area_density();
    assert!(n_a.is_finite() && n_a > 0.0, "accepted n_A* = {n_a}");
    match scene.bed.drive() {
        Drive::HeatInput(x) | Drive::Temperature(x) => {
            assert!(x.is_finite() && x > 0.0, "accepted drive {x}")
        }
        // a floor condition's keys are checked when it is built
        Drive::Floor(_) => {}
        other => panic!("a drive this target does not know: {other:?}"),
    }
    scene
        .temperature_model
        .validate()
        .expect("an accepted scene's temperature model is valid");
    scene
        .options
        .validate()
        .expect("an accepted scene's options are valid");
    let e = scene.closure.restitution();
    assert!(e > 0.0 && e <= 1.0, "accepted ε = {e}");
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for spec in [SceneSpec::from_toml(text), SceneSpec::from_json(text)] {
        if let Ok(spec) = spec {
            if let Ok(scene) = Scene::try_from(spec) {
                check(scene);
            }
        }
    }
});
