//! The side-wall sink (docs/physics/sinks.md): its limits, the energy balance with it, the top
//! of the bed, and the scene file.

use granhydro_closures::{Closure, State, closure_by_name};
use granhydro_integrator::{
    Bed, Drive, Profile, ProfileError, ProfileOptions, Scene, SideWall, Sink, Sinks,
};

/// The study's N60 Γ15 bed (n_A* = 3.42, q0* = 3.4) with Garzó–Dufty at ε = 0.87.
fn study_bed() -> (Box<dyn Closure>, Bed) {
    let gd = closure_by_name("garzo-dufty", Some(0.87), None).unwrap();
    (gd, Bed::new(3.42, Drive::HeatInput(3.4)).unwrap())
}

/// The tube of the study (D = 9 mm / 1.84 mm) with ε_sw = 0.9.
fn tube(restitution: f64) -> Sinks {
    Sinks::new(vec![Box::new(
        SideWall::new(9.0 / 1.84, restitution).unwrap(),
    )])
}

fn solve(sinks: &Sinks, options: &ProfileOptions) -> Profile {
    let (gd, bed) = study_bed();
    bed.solve_with_sinks(gd.as_ref(), sinks, options, None)
        .unwrap()
}

/// Largest relative difference of n and T between two profiles at heights 0..8 d (a tube
/// whose wall takes energy has its top at s = 1e-7 n_A below 9 d).
fn largest_difference(a: &Profile, b: &Profile) -> f64 {
    (0..=32)
        .map(|i| {
            let z = 0.25 * i as f64;
            let (p, q) = (a.at_height(z).unwrap(), b.at_height(z).unwrap());
            let dn = (p.density / q.density - 1.0).abs();
            let dt = (p.temperature / q.temperature - 1.0).abs();
            dn.max(dt)
        })
        .fold(0.0, f64::max)
}

#[test]
fn an_elastic_wall_is_no_sink_bit_for_bit() {
    let options = ProfileOptions::default();
    let plain = solve(&Sinks::none(), &options);
    let elastic = solve(&tube(1.0), &options);
    assert_eq!(plain.mesh(), elastic.mesh());
}

#[test]
fn a_wide_tube_tends_to_no_sink() {
    // P_wall ∝ 1/(D − 1): the change in the profile falls in proportion
    let options = ProfileOptions::default();
    let plain = solve(&Sinks::none(), &options);
    let wide = |d: f64| {
        let s = Sinks::new(vec![Box::new(SideWall::new(d, 0.9).unwrap())]);
        largest_difference(&solve(&s, &options), &plain)
    };
    let (a, b) = (wide(1e4), wide(1e5));
    assert!(a > 1e-5 && a < 1e-2, "D = 1e4 d: {a}");
    assert!((a / b - 10.0).abs() < 0.1, "ratio {}", a / b);
    assert!(wide(1e12) < 1e-8);
}

#[test]
fn the_wall_takes_its_share_and_the_energy_balances() {
    let options = ProfileOptions::default();
    let profile = solve(&tube(0.9), &options);
    // the solver's own identity: q0 = ∫ (P_c + P_wall) dz + q(top)
    assert!(profile.summary.energy_residual < 1e-7);
    // independently: q(z) = q0 − ∫_0^z (P_c + P_wall) dz' by Simpson's rule on the dense
    // output, and the wall's share of the dissipation
    let (gd, _) = study_bed();
    let wall = SideWall::new(9.0 / 1.84, 0.9).unwrap();
    let (mut collisional, mut at_wall) = (0.0, 0.0);
    let h = 0.01;
    for k in 0..1000 {
        for (w, z) in [
            (1.0, k as f64 * h),
            (4.0, (k as f64 + 0.5) * h),
            (1.0, (k + 1) as f64 * h),
        ] {
            let p = profile.at_height(z).unwrap();
            let state = State::new(p.density, p.temperature);
            collisional += w * h / 6.0 * gd.evaluate(state).pc;
            at_wall += w * h / 6.0 * wall.loss(gd.as_ref(), state);
        }
        if k == 499 || k == 999 {
            let z = (k + 1) as f64 * h;
            let q = profile.at_height(z).unwrap().heat_flux;
            let expected = 3.4 - collisional - at_wall;
            assert!(
                (q - expected).abs() < 1e-6 * 3.4,
                "z = {z}: q = {q}, q0 − ∫P = {expected}"
            );
        }
    }
    let share = at_wall / (collisional + at_wall);
    // the simulated study beds lose 18–25 % of the floor's power at the wall
    assert!(share > 0.1 && share < 0.35, "wall share {share}");
}

#[test]
fn the_top_of_the_bed_is_exact_to_the_tolerance() {
    // the sink's closed-form top term: moving the top by a factor 100 in column mass changes
    // nothing beyond the tolerance
    let sinks = tube(0.5);
    let near = |fraction: f64| {
        let options = ProfileOptions {
            top_mass_fraction: fraction,
            tolerance: 1e-10,
            ..ProfileOptions::default()
        };
        solve(&sinks, &options)
    };
    let d = largest_difference(&near(1e-9), &near(1e-7));
    assert!(d < 1e-8, "{d}");
}

#[test]
fn a_scene_file_names_its_sinks() {
    let text = r#"
        closure = { type = "garzo-dufty", restitution = 0.87 }
        area_density = 3.42
        heat_input = 3.4
        [[sinks]]
        type = "side-wall"
        diameter = 4.891
        restitution = 0.9
    "#;
    let scene = Scene::from_toml(text).unwrap();
    assert_eq!(
        scene.sinks.describe(),
        "side wall (D = 4.891 d, ε_sw = 0.9)"
    );
    assert!(
        scene
            .title()
            .ends_with("sinks: side wall (D = 4.891 d, ε_sw = 0.9)")
    );
    let profile = scene.solve().unwrap();
    assert!(profile.summary.energy_residual < 1e-7);
    // and reads back from its own serialization
    let again: Scene = serde_json::from_str(&serde_json::to_string(&scene).unwrap()).unwrap();
    assert_eq!(again.sinks.describe(), scene.sinks.describe());

    let bad = text.replace("4.891", "0.5");
    let e = Scene::from_toml(&bad).unwrap_err();
    assert!(e.to_string().contains("side-wall diameter D"), "{e}");
    assert!(e.is_input());
    let unknown = text.replace("side-wall", "lid");
    assert!(Scene::from_toml(&unknown).unwrap_err().is_input());
}

#[test]
fn a_lossy_sink_has_no_isothermal_atmosphere() {
    let enskog = closure_by_name("elastic-enskog", Some(1.0), None).unwrap();
    let bed = Bed::new(3.42, Drive::Temperature(2.0)).unwrap();
    let options = ProfileOptions::default();
    let e = bed
        .solve_with_sinks(enskog.as_ref(), &tube(0.9), &options, None)
        .unwrap_err();
    assert!(
        matches!(e, ProfileError::SinkWithoutHeatInput { .. }),
        "{e}"
    );
    assert!(e.is_input());
    // an elastic wall takes nothing
    assert!(
        bed.solve_with_sinks(enskog.as_ref(), &tube(1.0), &options, None)
            .is_ok()
    );
}
