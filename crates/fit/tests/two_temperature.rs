//! The study fit in the two-temperature model (docs/physics/two-temperature.md): twin data
//! synthesized from the two-temperature profiles of two of the study's beds with the side wall
//! of its tube (Garzó–Dufty at ε = 0.87, heights every 0.27 d, 3 % noise in n and in the mean
//! temperature), fitted jointly from a start 10-15 % off, recover ε, q0* and z0 within three
//! standard errors; the study file names the model; the fitted profiles are two-temperature
//! ones that give the data's temperature as (T_z + 2 T_x)/3; and a data set may take q0* from a
//! floor condition, in either model, leaving ε and z0 to the fit.

use granhydro_closures::closure_by_name;
use granhydro_experiment::rng::SplitMix64;
use granhydro_fit::study::{Dataset, Study, fit_study};
use granhydro_fit::synth::{model_state_at, synthesize};
use granhydro_integrator::{
    Bed, Drive, ModelProfile, ProfileOptions, SideWall, Sink, Sinks, TwoTemperatureOptions,
    solve_two_temperature,
};

const BEDS: [(&str, f64, f64, f64); 2] = [("N45 G15", 2.56, 3.3, 0.4), ("N60 G15", 3.42, 3.4, 0.6)];
const EPS: f64 = 0.87;

fn wall() -> Sinks {
    let wall: Box<dyn Sink> = Box::new(SideWall::new(4.891, 0.9).unwrap());
    Sinks::new(vec![wall])
}

fn study(seed: u64) -> Study {
    let truth = closure_by_name("garzo-dufty", Some(EPS), None).unwrap();
    let opts = ProfileOptions::with_tolerance(1e-10);
    let two = TwoTemperatureOptions::default();
    let mut rng = SplitMix64::new(seed);
    let datasets = BEDS
        .iter()
        .map(|&(label, n_a, q0, z0)| {
            let p =
                solve_two_temperature(truth.as_ref(), &wall(), n_a, q0, &opts, &two, None).unwrap();
            let heights: Vec<f64> = (0..30).map(|k| z0 + 0.1 + 0.27 * k as f64).collect();
            Dataset {
                name: label.into(),
                bed: Bed::new(n_a, Drive::HeatInput(q0 * 1.1)).unwrap(),
                floor: z0 * 1.15,
                normalize: false,
                data: synthesize(&p, &heights, z0, 0.03, &mut rng).unwrap(),
            }
        })
        .collect();
    let mut s = Study::new(
        "twin",
        closure_by_name("garzo-dufty", Some(EPS * 0.9), None).unwrap(),
        true,
        Some(1e-10),
        None,
        datasets,
    )
    .unwrap();
    s.sinks = wall();
    s.temperature_model = Box::new(two);
    s
}

#[test]
fn a_two_temperature_fit_recovers_its_twin() {
    let s = study(11);
    let fit = fit_study(&s, None, None).unwrap();
    let r = &fit.result;
    let within = |i: usize, truth: f64| {
        let p = &r.parameters[i];
        let se = p.stderr.expect("a standard error");
        println!("{}: {:.5} ± {:.5} (truth {truth})", p.name, p.value, se);
        assert!((p.value - truth).abs() < 3.0 * se, "{}", p.name);
    };
    within(0, EPS);
    for (i, &(_, _, q0, z0)) in BEDS.iter().enumerate() {
        within(fit.layout[i].heat_input.unwrap(), q0);
        within(fit.layout[i].floor, z0);
    }
    println!(
        "χ²/dof = {:.3}, {} profiles solved",
        r.chi2 / r.dof as f64,
        fit.profiles_solved
    );
    assert!(r.converged);
    assert!(
        fit.profiles
            .iter()
            .all(|p| matches!(p, ModelProfile::Two(_)))
    );
    let ModelProfile::Two(p) = &fit.profiles[0] else {
        unreachable!()
    };
    let z = 2.0 + fit.floor(0);
    let m = model_state_at(&fit.profiles[0], z, fit.floor(0)).unwrap();
    let (t_z, t_x) = m.components.unwrap();
    assert!((m.temperature - (t_z + 2.0 * t_x) / 3.0).abs() < 1e-14 * m.temperature);
    assert!(t_z > t_x, "the floor heats the vertical motion");
    assert_eq!(m.density, p.at_height(2.0).unwrap().density);
}

#[test]
fn a_study_file_names_its_temperature_model() {
    let data = "z,n,T\n0.5,1.0,2.0\n1.0,0.9,1.9\n1.5,0.8,1.8\n";
    let text = |model: &str| {
        format!(
            "closure = {{ type = \"lun\", restitution = 0.9 }}\n{model}\n[[dataset]]\nname = \
             \"a\"\nfile = \"a.csv\"\narea_density = 1.0\nheat_input = 1.0\n"
        )
    };
    let read = |model: &str| {
        Study::from_toml(&text(model), "study.toml", |_| {
            Ok(granhydro_fit::data::ProfileData::parse(data, "a.csv").unwrap())
        })
    };
    assert!(read("").unwrap().temperature_model.is_isotropic());
    let s =
        read("temperature_model = { type = \"two-temperature\", exchange_scale = 2.0 }").unwrap();
    assert_eq!(s.temperature_model.name(), "two-temperature");
    let bad = read("temperature_model = { type = \"two-temperature\", exchange_scale = -1.0 }")
        .unwrap_err()
        .to_string();
    assert!(
        bad.contains("temperature_model") && bad.contains("exchange_scale"),
        "{bad}"
    );
    let unknown = read("temperature_model = { type = \"three-temperature\" }")
        .unwrap_err()
        .to_string();
    assert!(unknown.contains("three-temperature"), "{unknown}");
}

/// A data set may take q0* from a floor condition instead of fitting it: twin data of the N60
/// bed whose heat input comes from its vibrating floor (small-amplitude form, V = 3.4862,
/// ε_w = 0.9; Garzó–Dufty at ε = 0.87 with the tube's wall) are fitted with ε and z0 free and
/// no `NAME/heat_input` parameter, in both temperature models; the fit recovers ε and z0 within
/// three standard errors and reports the floor's q0*.
#[test]
fn a_floor_condition_gives_the_heat_input_and_the_fit_recovers_eps_and_the_floor() {
    use granhydro_integrator::{Floor, SmallAmplitudeFloor, one_temperature};
    let floor = Floor::new(Box::new(SmallAmplitudeFloor::new(3.4862, 0.9).unwrap()));
    let truth = closure_by_name("garzo-dufty", Some(EPS), None).unwrap();
    let opts = ProfileOptions::with_tolerance(1e-10);
    for two in [false, true] {
        let model: Box<dyn granhydro_integrator::TemperatureModel> = if two {
            Box::new(TwoTemperatureOptions::default())
        } else {
            one_temperature()
        };
        let bed = Bed::new(3.42, Drive::Floor(floor.clone())).unwrap();
        let p = model.solve(truth.as_ref(), &wall(), &bed, &opts).unwrap();
        let heights: Vec<f64> = (0..30).map(|k| 0.7 + 0.27 * k as f64).collect();
        let data = synthesize(&p, &heights, 0.6, 0.03, &mut SplitMix64::new(5)).unwrap();
        let set = Dataset::driven(
            "twin",
            "N60".into(),
            3.42,
            Drive::Floor(floor.clone()),
            0.7,
            false,
            data,
        )
        .unwrap();
        let mut s = Study::new(
            "twin",
            closure_by_name("garzo-dufty", Some(0.8), None).unwrap(),
            true,
            Some(1e-10),
            None,
            vec![set],
        )
        .unwrap();
        s.sinks = wall();
        s.temperature_model = model;
        let names: Vec<String> = s
            .parameters()
            .unwrap()
            .iter()
            .map(|p| p.name.clone())
            .collect();
        assert_eq!(names, ["restitution", "N60/floor"]);
        let fit = fit_study(&s, None, None).unwrap();
        let r = &fit.result;
        for (k, truth) in [(0, EPS), (1, 0.6)] {
            let q = &r.parameters[k];
            let se = q.stderr.unwrap();
            println!("two = {two}: {} {:.5} ± {:.5}", q.name, q.value, se);
            assert!((q.value - truth).abs() < 3.0 * se, "{}", q.name);
        }
        let (q0, se) = fit.heat_input_estimate(0);
        println!(
            "two = {two}: q0* from the floor {q0:.4} (truth {:.4}), {} profiles",
            p.heat_input(),
            fit.profiles_solved
        );
        assert!(se.is_none() && (q0 / p.heat_input() - 1.0).abs() < 0.05);
    }
}
