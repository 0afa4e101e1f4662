//! The two-temperature model (docs/physics/two-temperature.md): its exchange rate against a
//! Monte Carlo average of the collision rule, its isotropic limit against the one-temperature
//! solver, the side wall's share, and its errors.

use granhydro_closures::{Closure, closure_by_name};
use granhydro_integrator::two_temperature::anisotropy_relaxation_rate;
use granhydro_integrator::{
    Profile, ProfileError, ProfileOptions, SideWall, Sinks, TwoTemperatureOptions,
    TwoTemperatureProfile, solve_two_temperature, solve_with_sinks,
};

fn gd() -> Box<dyn Closure> {
    closure_by_name("garzo-dufty", Some(0.87), None).unwrap()
}

/// The study's tube (9 mm / 1.84 mm) with ε_sw = 0.9.
fn tube() -> Sinks {
    Sinks::new(vec![Box::new(SideWall::new(4.891, 0.9).unwrap())])
}

fn two(
    sinks: &Sinks,
    q0: f64,
    scale: f64,
    guess: Option<&TwoTemperatureProfile>,
) -> Result<TwoTemperatureProfile, ProfileError> {
    let options = TwoTemperatureOptions {
        exchange_scale: scale,
        ..TwoTemperatureOptions::default()
    };
    solve_two_temperature(
        gd().as_ref(),
        sinks,
        3.417,
        q0,
        &ProfileOptions::default(),
        &options,
        guess,
    )
}

/// Largest relative difference of n and T between the two models at heights 0..8 d.
fn difference(two: &TwoTemperatureProfile, one: &Profile) -> f64 {
    (0..=40)
        .map(|i| {
            let z = 0.2 * i as f64;
            let (a, b) = (two.at_height(z).unwrap(), one.at_height(z).unwrap());
            let dn = (a.density / b.density - 1.0).abs();
            dn.max((a.temperature / b.temperature - 1.0).abs())
        })
        .fold(0.0, f64::max)
}

/// SplitMix64 and Box–Muller: a seeded normal sampler for the Monte Carlo.
struct Normal(u64);

impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn pair(&mut self) -> (f64, f64) {
        let (u, v) = (1.0 - self.uniform(), self.uniform());
        let r = (-2.0 * u.ln()).sqrt();
        let a = 2.0 * std::f64::consts::PI * v;
        (r * a.cos(), r * a.sin())
    }
}

/// The anisotropic part of the collisional production of Σ m v_z² per volume at n = χ = 1,
/// R_z − R/3, for Gaussian relative velocities of variances 2T_i and the collision rule
/// g' = g − (1 + ε)(g·σ̂)σ̂, by Monte Carlo over g and σ̂ (the same samples for every T_i).
fn anisotropic_production(samples: &[[f64; 6]], t_z: f64, t_x: f64, e: f64) -> f64 {
    let (sz, sx) = ((2.0 * t_z).sqrt(), (2.0 * t_x).sqrt());
    let mut sum = 0.0;
    for v in samples {
        let g = [v[0] * sx, v[1] * sx, v[2] * sz];
        let norm = (v[3] * v[3] + v[4] * v[4] + v[5] * v[5]).sqrt();
        let s = [v[3] / norm, v[4] / norm, v[5] / norm];
        let w = g[0] * s[0] + g[1] * s[1] + g[2] * s[2];
        if w <= 0.0 {
            continue;
        }
        // the change of v1² + v2² component by component is half that of g²
        let change =
            |i: usize| -(1.0 + e) * w * s[i] * g[i] + 0.5 * (1.0 + e).powi(2) * w * w * s[i] * s[i];
        let (dz, dx, dy) = (change(2), change(0), change(1));
        sum += w * (dz - (dz + dx + dy) / 3.0);
    }
    // ½ n² χ σ² ∫ dσ̂ (4π times the mean over directions)
    0.5 * 4.0 * std::f64::consts::PI * sum / samples.len() as f64
}

#[test]
fn the_exchange_rate_is_the_collision_rules_relaxation_of_the_anisotropy() {
    let mut rng = Normal(29);
    let samples: Vec<[f64; 6]> = (0..2_000_000)
        .map(|_| {
            let (a, b) = rng.pair();
            let (c, d) = rng.pair();
            let (e, f) = rng.pair();
            [a, b, c, d, e, f]
        })
        .collect();
    let (t, delta) = (1.3, 0.05);
    for e in [1.0, 0.87, 0.5] {
        // ∂_t(n T_z) − (1/3)∂_t(n T Σ) = −ν n (T_z − T): central difference in δ = T_z/T − 1
        let up = anisotropic_production(&samples, t * (1.0 + 2.0 * delta), t * (1.0 - delta), e);
        let down = anisotropic_production(&samples, t * (1.0 - 2.0 * delta), t * (1.0 + delta), e);
        let measured = -(up - down) / (2.0 * 2.0 * delta * t);
        let formula = anisotropy_relaxation_rate(e, 1.0, 1.0, t);
        assert!(
            (measured / formula - 1.0).abs() < 0.01,
            "ε = {e}: Monte Carlo ν = {measured}, formula {formula}"
        );
    }
}

#[test]
fn a_strong_exchange_tends_to_the_one_temperature_model_as_its_inverse_square_root() {
    for (sinks, q0) in [(Sinks::none(), 3.4), (tube(), 7.606)] {
        let one = solve_with_sinks(
            gd().as_ref(),
            &sinks,
            3.417,
            q0,
            &ProfileOptions::default(),
            None,
        )
        .unwrap();
        // continuation in the exchange scale: each solve starts from the one before
        let mut guess = two(&sinks, q0, 1.0, None).unwrap();
        let mut gaps = Vec::new();
        for scale in [1e2, 1e4, 1e6] {
            guess = two(&sinks, q0, scale, Some(&guess)).unwrap();
            gaps.push(difference(&guess, &one));
        }
        // the boundary layer at the floor, where q_x rises from 0, is ν^{-1/2} thick
        assert!(gaps[2] < 3e-4, "{} sinks: gaps {gaps:?}", sinks.describe());
        // the summary tends to the one-temperature summary with them
        let (a, b) = (&guess.summary, &one.summary);
        let close = |x: f64, y: f64| (x / y - 1.0).abs() < 1e-3;
        assert!(close(a.bottom_density, b.bottom_density), "{a:?}\n{b:?}");
        assert!(close(a.peak_density, b.peak_density), "{a:?}\n{b:?}");
        assert!(close(a.center_of_mass.unwrap(), b.center_of_mass.unwrap()));
        assert_eq!(a.temperature_min.is_some(), b.temperature_min.is_some());
        if let (Some(x), Some(y)) = (a.temperature_min_height, b.temperature_min_height) {
            assert!((x - y).abs() < 0.05 * y, "T minimum at {x} and {y}");
        }
        assert!(a.mass_residual < 1e-7 && a.energy_residual < 1e-6, "{a:?}");
        for w in gaps.windows(2) {
            let rate = w[0] / w[1];
            assert!(
                (6.0..16.0).contains(&rate),
                "gaps {gaps:?}: a factor 100 in ν gains {rate}"
            );
        }
    }
}

#[test]
fn the_floor_feeds_the_vertical_motion_and_the_exchange_shares_it() {
    let p = two(&Sinks::none(), 3.4, 1.0, None).unwrap();
    let floor = p.points()[0];
    assert_eq!(floor.height, 0.0);
    assert!((floor.vertical_flux / 3.4 - 1.0).abs() < 1e-9 && floor.horizontal_flux.abs() < 1e-9);
    assert!(
        floor.vertical_temperature > 1.5 * floor.horizontal_temperature,
        "{floor:?}"
    );
    // the horizontal flux is the exchange's gain, carried up and dissipated
    let above = p.at_height(1.0).unwrap();
    assert!(above.horizontal_flux > 0.1 * 3.4, "{above:?}");
    // p = s: the column mass is the vertical pressure, the weight above
    assert!((floor.column_mass / 3.417 - 1.0).abs() < 1e-12);
}

#[test]
fn the_side_wall_takes_horizontal_energy_so_the_bed_keeps_more() {
    // at the same heat input the wall's loss at T_x^{3/2} < T^{3/2} near the floor leaves a
    // hotter bed than the one-temperature model's loss at T
    let q0 = 7.606;
    let p = two(&tube(), q0, 1.0, None).unwrap();
    let one = solve_with_sinks(
        gd().as_ref(),
        &tube(),
        3.417,
        q0,
        &ProfileOptions::default(),
        None,
    )
    .unwrap();
    let (a, b) = (p.at_height(3.0).unwrap(), one.at_height(3.0).unwrap());
    assert!(a.temperature > 1.3 * b.temperature, "{a:?} against {b:?}");
}

#[test]
fn bad_options_are_input_errors_that_say_what_is_valid() {
    let options = TwoTemperatureOptions {
        exchange_scale: 0.0,
        ..TwoTemperatureOptions::default()
    };
    let e = solve_two_temperature(
        gd().as_ref(),
        &Sinks::none(),
        3.4,
        3.4,
        &ProfileOptions::default(),
        &options,
        None,
    )
    .unwrap_err();
    assert!(
        e.is_input() && e.to_string().contains("exchange_scale"),
        "{e}"
    );
    let options = TwoTemperatureOptions {
        tolerance: f64::NAN,
        ..TwoTemperatureOptions::default()
    };
    let e = solve_two_temperature(
        gd().as_ref(),
        &Sinks::none(),
        3.4,
        3.4,
        &ProfileOptions::default(),
        &options,
        None,
    )
    .unwrap_err();
    assert!(e.is_input() && e.to_string().contains("(0, 1e-2)"), "{e}");
}

#[test]
fn a_floor_condition_balances_at_the_vertical_temperature() {
    use granhydro_integrator::{FloorCondition, SineFloor, solve_floor_two_temperature};
    // the study's drive: Γ = 15 at 50 Hz with 1.84 mm grains, V = 15/4.30, ε_w = 0.9
    let floor = SineFloor::new(15.0 / 4.30, 0.9).unwrap();
    let p = solve_floor_two_temperature(
        gd().as_ref(),
        &tube(),
        3.417,
        &floor,
        &ProfileOptions::default(),
        &TwoTemperatureOptions::default(),
    )
    .unwrap();
    let bottom = p.points()[0];
    let t_z = bottom.vertical_temperature;
    let input = floor.heat_input(3.417 / t_z, t_z);
    assert!(
        (input / p.heat_input - 1.0).abs() < 1e-6,
        "{input} against {}",
        p.heat_input
    );
    assert!((bottom.vertical_flux / p.heat_input - 1.0).abs() < 1e-9);
}

#[test]
fn a_scene_names_its_temperature_model_and_round_trips_with_it() {
    use granhydro_integrator::{ModelProfile, Scene};
    let text = "area_density = 3.42\nheat_input = 3.4\n\
                closure = { type = \"garzo-dufty\", restitution = 0.87 }\n\
                temperature_model = { type = \"two-temperature\", exchange_scale = 2.0 }\n";
    let scene = Scene::from_toml(text).unwrap();
    assert_eq!(scene.temperature_model.name(), "two-temperature");
    assert!(
        scene
            .title()
            .ends_with("two temperatures (T_z, T_x; exchange × 2)"),
        "{}",
        scene.title()
    );
    let again = Scene::from_toml(&toml::to_string(&scene).unwrap()).unwrap();
    assert_eq!(again.title(), scene.title());
    // the scene's own model solves it; the one-temperature entry point refuses it
    let ModelProfile::Two(p) = scene.solve_model().unwrap() else {
        panic!("a two-temperature scene gave one temperature");
    };
    assert_eq!(p.heat_input, 3.4);
    let e = scene.solve().unwrap_err();
    assert!(
        e.is_input() && e.to_string().contains("one-temperature model only"),
        "{e}"
    );
    // without the key the study's model, which serializes to nothing
    let plain =
        Scene::from_toml(&text.replace("temperature_model", "# temperature_model")).unwrap();
    assert!(plain.temperature_model.is_isotropic());
    assert!(
        !toml::to_string(&plain)
            .unwrap()
            .contains("temperature_model")
    );
    // unknown keys are refused with the model's name
    let bad = text.replace("exchange_scale", "exchange");
    assert!(Scene::from_toml(&bad).is_err());
}

/// Between mesh points the profile obeys the hydrostatic balance dP_zz/dz = −n (P_zz = s, the
/// column mass; two-temperature.md eq. (2T1)) as the interpolant's own derivative (measured
/// worst 6e-9 relative at the mid-intervals); its first derivative is continuous across the
/// nodes and into the continuation below the floor.
#[test]
fn the_interpolant_is_smooth_and_keeps_the_hydrostatic_balance() {
    let p = two(&tube(), 3.4, 1.0, None).unwrap();
    let nodes: Vec<f64> = p.points().iter().map(|q| q.height).collect();
    let h = 1e-5;
    let slope = |f: &dyn Fn(f64) -> f64, z: f64| (f(z + h) - f(z - h)) / (2.0 * h);
    let s = |z: f64| p.at_height(z).unwrap().column_mass;
    let n = |z: f64| p.at_height(z).unwrap().density;
    let mut worst: f64 = 0.0;
    for w in nodes.windows(2).take_while(|w| w[1] < 8.0) {
        let mid = 0.5 * (w[0] + w[1]);
        worst = worst.max((slope(&s, mid) + n(mid)).abs() / n(mid));
    }
    println!("hydrostatic balance at mid-intervals: worst relative residual {worst:.2e}");
    println!(
        "mass residual {:.1e}, energy residual {:.1e}",
        p.summary.mass_residual, p.summary.energy_residual
    );
    assert!(worst < 1e-4, "{worst}");
    // first derivative continuous at a node: the one-sided quotients agree
    let tz = |z: f64| p.at_height(z).unwrap().vertical_temperature;
    let node = nodes[nodes.len() / 3];
    let d = 1e-6;
    let (left, right) = ((tz(node) - tz(node - d)) / d, (tz(node + d) - tz(node)) / d);
    assert!(
        (left - right).abs() < 1e-3 * left.abs().max(1e-3),
        "{left} {right}"
    );
    // below the floor: continuous in value and slope
    let (floor, below) = (p.at_height(0.0).unwrap(), p.below_floor(-1e-9).unwrap());
    assert!((below.density / floor.density - 1.0).abs() < 1e-7);
    let up = (n(d) - floor.density) / d;
    let down = (floor.density - p.below_floor(-d).unwrap().density) / d;
    assert!((up - down).abs() < 1e-3 * up.abs(), "{up} {down}");
    assert!(p.below_floor(-2.5).is_none() && p.below_floor(0.0).is_none());
}
