//! `granhydro solve` and `granhydro compare` end to end.

mod common;
use common::{granhydro, granhydro_json};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("granhydro-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn examples(name: &str) -> String {
    format!("{}/../../examples/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn solve_json_has_the_documented_keys() {
    let scene = examples("n60g15.toml");
    let (code, out, err) = granhydro(&["solve", &scene, "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    for key in [
        "bottom_density",
        "bottom_temperature",
        "peak_density",
        "peak_height",
        "temperature_min",
        "temperature_min_height",
        "center_of_mass",
        "resolved_top_height",
        "mass_residual",
        "energy_residual",
        "stats",
    ] {
        assert!(v.get(key).is_some(), "missing {key} in {out}");
    }
    assert!(
        v["temperature_min"].as_f64().is_some(),
        "GD shows the inversion"
    );
    assert!(v["mass_residual"].as_f64().unwrap() < 1e-6);
    assert!(v["energy_residual"].as_f64().unwrap() < 1e-6);
    assert!(v["stats"]["rhs_evals"].as_u64().unwrap() > 0);
    // Lun: no interior minimum -> null.
    let (code, out, _) = granhydro(&[
        "solve",
        "--closure",
        "lun",
        "--restitution",
        "0.87",
        "--area-density",
        "3.42",
        "--heat-input",
        "3.4",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert!(v["temperature_min"].is_null() && v["temperature_min_height"].is_null());
}

#[test]
fn scene_file_and_flags_give_the_same_profile() {
    let (_, a, _) = granhydro(&["solve", "--example", "n45g15", "--format", "json"]);
    let (_, b, _) = granhydro(&[
        "solve",
        "--closure",
        "garzo-dufty",
        "--restitution",
        "0.87",
        "--area-density",
        "2.56",
        "--heat-input",
        "3.3",
        "--tolerance",
        "1e-8",
        "--format",
        "json",
    ]);
    let (a, b): (serde_json::Value, serde_json::Value) = (
        serde_json::from_str(&a).unwrap(),
        serde_json::from_str(&b).unwrap(),
    );
    assert_eq!(a["bottom_density"], b["bottom_density"]);
    assert_eq!(a["peak_density"], b["peak_density"]);
}

#[test]
fn csv_and_plot_are_written_with_units() {
    let csv = tmp("profile.csv");
    let svg = tmp("profile.svg");
    let (code, _, err) = granhydro(&[
        "solve",
        "--example",
        "n80g15",
        "--output",
        csv.to_str().unwrap(),
        "--points",
        "50",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "z [d],n [d^-3],T [m g d],p [m g d^-2],q [m (g/d)^(3/2)],column_mass [d^-2]"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 50);
    assert!(
        rows.iter()
            .all(|r| r.len() == 6 && r.iter().all(|v| v.is_finite()))
    );
    assert!(rows.windows(2).all(|w| w[1][0] > w[0][0]), "heights ascend");
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.starts_with("<svg") && svg_text.contains("polyline"));
}

#[test]
fn compare_runs_every_closure() {
    let svg = tmp("compare.svg");
    let v = granhydro_json(&[
        "compare",
        "--example",
        "n60g15",
        "--plot",
        svg.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let items = v.as_array().unwrap();
    assert_eq!(items.len(), 5);
    for it in items {
        assert!(it["mass_residual"].as_f64().unwrap() < 1e-6, "{it}");
    }
    let (code, out, _) = granhydro(&[
        "compare",
        "--example",
        "n60g15",
        "--closures",
        "lun,garzo-dufty",
    ]);
    assert_eq!(code, 0);
    assert!(out.contains("lun") && out.contains("garzo-dufty") && !out.contains("sela"));
    assert!(
        std::fs::read_to_string(&svg)
            .unwrap()
            .contains("brey-dufty-kim-santos")
    );
}

/// Command-line words of a flags string (no word here contains a space).
fn split(args: &str) -> Vec<&str> {
    args.split_whitespace().collect()
}

#[test]
fn bad_input_exits_2_with_a_message_and_writes_nothing() {
    let csv = tmp("never.csv");
    // `solve` with the given flags; each case has exactly one bad input.
    let cases: Vec<Vec<&str>> = vec![
        split("solve --closure nope --restitution 0.9 --area-density 1 --heat-input 1"),
        split("solve --closure lun --restitution 1.5 --area-density 1 --heat-input 1"),
        split("solve --closure lun --restitution 0.9 --area-density -1 --heat-input 1"),
        split("solve --closure lun --restitution 0.9 --area-density NaN --heat-input 1"),
        split("solve --closure lun --restitution 0.9 --area-density 1"),
        split("solve --example nope"),
        split("solve --example n60g15 --tolerance 0"),
        split("solve --closure elastic-enskog --area-density 3 --heat-input 3"),
        split("solve /nonexistent/scene.toml"),
    ];
    for args in cases {
        let mut args = args.clone();
        args.extend(["--output", csv.to_str().unwrap()]);
        let (code, out, err) = granhydro(&args);
        assert_eq!(code, 2, "{args:?}: {out} {err}");
        assert!(
            err.starts_with("error: ") && err.len() > 20,
            "{args:?}: {err}"
        );
        assert!(!csv.exists(), "{args:?} left a file");
    }
    let (_, _, err) = granhydro(&[
        "solve",
        "--closure",
        "elastic-enskog",
        "--area-density",
        "3",
        "--heat-input",
        "3",
    ]);
    assert!(err.contains("no steady state without dissipation"), "{err}");
    // A malformed scene names the problem.
    let bad = tmp("bad.toml");
    std::fs::write(
        &bad,
        "closure = { type = \"garzo-dufty\", restitution = 0.87 }\narea_densty = 3\n",
    )
    .unwrap();
    let (code, _, err) = granhydro(&["solve", bad.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("area_densty"), "{err}");
    // Scenes with a bad choice: the message says what was found and what is valid, no NaN.
    let gd = "closure = { type = \"garzo-dufty\", restitution = 0.87 }\narea_density = 3.42\n";
    for (text, found, valid) in [
        (
            "heat_input = 3.4\ntemperature = 2\n",
            "more than one",
            "give exactly one",
        ),
        (
            "heat_input = 3.4\n[solver]\nmethod = \"euler\"\n",
            "\"euler\"",
            "\"radau5\" or \"dopri5\"",
        ),
    ] {
        std::fs::write(&bad, format!("{gd}{text}")).unwrap();
        let (code, _, err) = granhydro(&["solve", bad.to_str().unwrap()]);
        assert_eq!(code, 2, "{text}: {err}");
        assert!(err.contains(found) && err.contains(valid), "{text}: {err}");
        assert!(!err.contains("NaN"), "{text}: {err}");
    }
}

#[test]
fn numerical_failures_exit_1_and_name_the_cause() {
    let (code, _, err) = granhydro(&[
        "solve",
        "--closure",
        "garzo-dufty",
        "--restitution",
        "0.7",
        "--area-density",
        "20",
        "--heat-input",
        "0.05",
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("close packing"), "{err}");
    let (code, _, err) = granhydro(&[
        "solve",
        "--closure",
        "garzo-dufty",
        "--restitution",
        "0.3",
        "--area-density",
        "1",
        "--heat-input",
        "1",
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("free surface"), "{err}");
}

#[test]
fn isothermal_atmosphere_by_flag() {
    let v = granhydro_json(&[
        "solve",
        "--closure",
        "elastic-enskog",
        "--area-density",
        "3.42",
        "--temperature",
        "2",
        "--format",
        "json",
    ]);
    assert!((v["bottom_temperature"].as_f64().unwrap() - 2.0).abs() < 1e-12);
    assert!(v["temperature_min"].is_null());
}

/// `solve --example n60g15` with `extra` flags, as JSON.
fn example_json(extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["solve", "--example", "n60g15", "--format", "json"];
    args.extend_from_slice(extra);
    granhydro_json(&args)
}

#[test]
fn flags_override_the_fields_of_an_example() {
    let default = example_json(&[]);
    assert_eq!(default["restitution"], 0.87);
    for (flag, value, key) in [
        ("--restitution", "0.9", "restitution"),
        ("--heat-input", "5", "heat_input"),
        ("--area-density", "3", "area_density"),
    ] {
        let v = example_json(&[flag, value]);
        assert_eq!(v[key].as_f64(), value.parse().ok(), "{flag}: {v}");
        assert_ne!(v["bottom_density"], default["bottom_density"], "{flag}");
        // the other fields stay the example's
        for other in ["restitution", "heat_input", "area_density"] {
            if other != key {
                assert_eq!(v[other], default[other], "{flag} changed {other}");
            }
        }
    }
    // the same bed as given by flags alone
    let flags = granhydro_json(&split(
        "solve --closure garzo-dufty --restitution 0.9 --area-density 3.42 --heat-input 3.4 \
         --format json",
    ));
    assert_eq!(
        example_json(&["--restitution", "0.9"])["bottom_density"],
        flags["bottom_density"]
    );
    // another theory keeps the example's restitution; a pair correlation is named in the title
    let v = example_json(&["--closure", "lun"]);
    assert_eq!(
        (v["closure"].as_str(), v["restitution"].as_f64()),
        (Some("lun"), Some(0.87))
    );
    let (code, out, err) = granhydro(&split(
        "solve --example n60g15 --pair-correlation torquato --restitution 0.9",
    ));
    assert_eq!(code, 0, "{err}");
    assert!(
        out.starts_with("N60 G15: garzo-dufty (ε = 0.9, pair correlation torquato), n_A* = 3.42"),
        "{out}"
    );
    // a parameter the theory does not take is refused, naming the valid ones
    let (code, _, err) = granhydro(&split(
        "solve --example n60g15 --closure sela-goldhirsch --pair-correlation torquato",
    ));
    assert_eq!(code, 2);
    assert!(
        err.contains("pair_correlation") && err.contains("restitution"),
        "{err}"
    );
}

#[test]
fn title_lines_name_the_pair_correlation_once_and_an_isothermal_bed() {
    let (code, out, err) = granhydro(&split("solve --example n60g15"));
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        out.lines().next(),
        Some(
            "N60 G15: garzo-dufty (ε = 0.87, pair correlation carnahan-starling), n_A* = 3.42, q0* = 3.4"
        )
    );
    // a bed by flags alone is not labelled with its closure's name twice
    let (_, out, _) = granhydro(&split(
        "solve --closure sela-goldhirsch --restitution 0.9 --area-density 0.3 --heat-input 1",
    ));
    assert_eq!(
        out.lines().next(),
        Some("sela-goldhirsch (ε = 0.9), n_A* = 0.3, q0* = 1")
    );
    let (_, out, _) = granhydro(&split(
        "solve --closure elastic-enskog --area-density 3.42 --temperature 2",
    ));
    let line = out
        .lines()
        .find(|l| l.contains("temperature minimum"))
        .unwrap();
    assert!(
        line.contains("isothermal: T* = 2 at every height"),
        "{line}"
    );
    assert!(!out.contains("falls monotonically"), "{out}");
}

#[test]
fn json_scene_files_are_read_and_parse_errors_name_the_file_and_format() {
    let json = tmp("n60g15.json");
    std::fs::write(
        &json,
        r#"{"name": "N60 G15", "closure": {"type": "garzo-dufty", "restitution": 0.87},
            "area_density": 3.42, "heat_input": 3.4, "solver": {"tolerance": 1e-8}}"#,
    )
    .unwrap();
    let from_json = granhydro_json(&["solve", json.to_str().unwrap(), "--format", "json"]);
    let from_toml = granhydro_json(&["solve", &examples("n60g15.toml"), "--format", "json"]);
    assert_eq!(from_json["bottom_density"], from_toml["bottom_density"]);
    assert_eq!(from_json["restitution"], 0.87);
    // flags override a JSON scene too
    let v = granhydro_json(&[
        "solve",
        json.to_str().unwrap(),
        "--restitution",
        "0.9",
        "--format",
        "json",
    ]);
    assert_eq!(v["restitution"], 0.9);
    for (name, text, format) in [
        ("bad.json", "{\"area_density\": 3.42,}", "JSON"),
        ("bad-scene.toml", "area_density = = 3", "TOML"),
        ("toml-in.json", "area_density = 3.42", "JSON"),
    ] {
        let path = tmp(name);
        std::fs::write(&path, text).unwrap();
        let (code, _, err) = granhydro(&["solve", path.to_str().unwrap()]);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(
            err.contains(name) && err.contains(&format!("invalid {format} scene file")),
            "{name}: {err}"
        );
        assert!(err.contains("line 1"), "{name}: {err}");
    }
}

#[test]
fn compare_says_none_where_there_is_no_temperature_minimum() {
    let (code, out, err) = granhydro(&split(
        "compare --example n60g15 --closures garzo-dufty,lun",
    ));
    assert_eq!(code, 0, "{err}");
    let lun = out.lines().find(|l| l.starts_with("lun")).unwrap();
    assert_eq!(lun.matches(" none").count(), 2, "{lun}");
    assert!(!lun.contains(" - "), "{lun}");
}

#[test]
fn work_precision_reports_every_method_with_an_error_that_follows_the_tolerance() {
    let plot = tmp("wp.svg");
    let (code, out, err) = granhydro(&[
        "work-precision",
        "--example",
        "n60g15",
        "--budget",
        "0.001",
        "--format",
        "json",
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let points = v["points"].as_array().unwrap();
    for method in ["radau5", "dopri5", "bdf"] {
        let errors: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p["method"] == method)
            .map(|p| {
                (
                    p["tolerance"].as_f64().unwrap(),
                    p["error"].as_f64().unwrap(),
                )
            })
            .collect();
        assert_eq!(errors.len(), 9, "{method}: tolerances 1e-4 … 1e-12");
        // the error delivered follows the tolerance asked for: within a factor 30 of it, and
        // a thousand times smaller at 1e-12 than at 1e-6
        for (tol, e) in &errors {
            assert!(*e < 30.0 * tol && *e > 0.0, "{method} at {tol:e}: {e:e}");
        }
        assert!(errors[8].1 < 1e-3 * errors[2].1, "{method}: {errors:?}");
    }
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.contains("radau5") && svg.contains("dopri5") && svg.contains("bdf"));
}

#[test]
fn work_precision_refuses_a_meaningless_budget() {
    for budget in ["0", "-1", "nan", "61"] {
        let (code, _, err) =
            granhydro(&["work-precision", "--example", "n60g15", "--budget", budget]);
        assert_eq!(code, 2, "--budget {budget}: {err}");
        assert!(err.contains("--budget"), "{err}");
    }
}

#[test]
fn a_scene_with_a_side_wall_solves_with_it() {
    // examples/n60g15-wall.toml: the study's bed with its tube's wall (docs/physics/sinks.md)
    let (code, out, err) = granhydro(&["solve", &examples("n60g15-wall.toml")]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("sinks: side wall (D = 4.891 d, ε_sw = 0.9)"),
        "{out}"
    );
    let wall = granhydro_json(&["solve", &examples("n60g15-wall.toml"), "--format", "json"]);
    let open = granhydro_json(&["solve", &examples("n60g15.toml"), "--format", "json"]);
    assert!(wall["energy_residual"].as_f64().unwrap() < 1e-6);
    let t = |v: &serde_json::Value| v["bottom_temperature"].as_f64().unwrap();
    assert!(
        t(&wall) < t(&open),
        "the wall takes heat: {} against {}",
        t(&wall),
        t(&open)
    );
    // a bad wall is an input error naming the key and what is valid
    let text = std::fs::read_to_string(examples("n60g15-wall.toml"))
        .unwrap()
        .replace("diameter = 4.891", "diameter = 1.0");
    let bad = tmp("bad-wall.toml");
    std::fs::write(&bad, text).unwrap();
    let (code, _, err) = granhydro(&["solve", bad.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("side-wall diameter D") && err.contains("> 1"),
        "{err}"
    );
}

#[test]
fn a_scene_with_a_floor_condition_predicts_its_heat_input() {
    // examples/n60g15-drive.toml: q0* from the sine floor, nothing fitted
    let (code, out, err) = granhydro(&["solve", &examples("n60g15-drive.toml")]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("q0* from the sine floor (V = 3.4862, ε_w = 0.9)"),
        "{out}"
    );
    assert!(out.contains("heat input q0* (floor)"), "{out}");
    let v = granhydro_json(&["solve", &examples("n60g15-drive.toml"), "--format", "json"]);
    let q0 = v["heat_input"].as_f64().unwrap();
    // the simulated N60 Γ15 bed takes q0* = 7.6 from its floor; the condition with the wall
    // predicts 25 % more (examples/report/REPORT.md)
    assert!(q0 > 7.0 && q0 < 12.0, "{q0}");
    assert!(v["energy_residual"].as_f64().unwrap() < 1e-6);
    // a drive flag replaces the floor, as it replaces a heat input
    let given = granhydro_json(&[
        "solve",
        &examples("n60g15-drive.toml"),
        "--heat-input",
        "3.4",
        "--format",
        "json",
    ]);
    assert_eq!(given["heat_input"].as_f64(), Some(3.4));
}

#[test]
fn a_two_temperature_scene_writes_both_temperatures() {
    // examples/n60g15-two.toml: side wall, sine floor, two temperatures
    let csv = tmp("two-temperature.csv");
    let (code, out, err) = granhydro(&[
        "solve",
        &examples("n60g15-two.toml"),
        "--output",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("two temperatures (T_z, T_x)") && out.contains("T_z/T_x"),
        "{out}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("z [d],n [d^-3],T [m g d],T_z [m g d],T_x [m g d]")
    );
    let floor: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let v = granhydro_json(&["solve", &examples("n60g15-two.toml"), "--format", "json"]);
    let q0 = v["heat_input"].as_f64().unwrap();
    assert_eq!(v["temperature_model"], "two-temperature");
    // the floor feeds the vertical motion only: q_z(0) = q0*, q_x(0) = 0, T_z > T_x there;
    // T is their mean
    assert!(floor[0] == 0.0 && (floor[5] / q0 - 1.0).abs() < 1e-9 && floor[6].abs() < 1e-9);
    assert!(
        floor[3] > floor[4] && ((floor[3] + 2.0 * floor[4]) / 3.0 / floor[2] - 1.0).abs() < 1e-12
    );
    // the simulated bed takes q0* = 7.61 from its floor (examples/report/REPORT.md)
    assert!(q0 > 7.0 && q0 < 9.0, "{q0}");
    assert!(
        text.lines()
            .skip(1)
            .all(|l| l.split(',').all(|x| x.parse::<f64>().unwrap().is_finite()))
    );
}

#[test]
fn a_two_temperature_scene_that_cannot_apply_is_an_input_error() {
    let dir = tmp("two-temperature-bad");
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        (
            "temperature = 1.0\nclosure = { type = \"elastic-enskog\" }\n",
            "is isotropic",
        ),
        (
            "heat_input = 3.4\nclosure = { type = \"garzo-dufty\", restitution = 0.87 }\n\
             temperature_model = { type = \"two-temperature\", exchange_scale = -1 }\n",
            "exchange_scale",
        ),
    ];
    for (i, (body, message)) in cases.iter().enumerate() {
        let path = dir.join(format!("case{i}.toml"));
        let mut text = format!("area_density = 3.42\n{body}");
        if !body.contains("temperature_model") {
            text.push_str("temperature_model = { type = \"two-temperature\" }\n");
        }
        std::fs::write(&path, text).unwrap();
        let (code, _, err) = granhydro(&["solve", path.to_str().unwrap()]);
        assert_eq!(code, 2, "case {i}: {err}");
        assert!(err.contains(message), "case {i}: {err}");
    }
    // a product that solves one temperature only says so
    let path = dir.join("two.toml");
    std::fs::write(
        &path,
        "area_density = 3.42\nheat_input = 3.4\nclosure = { type = \"garzo-dufty\", \
         restitution = 0.87 }\ntemperature_model = { type = \"two-temperature\" }\n",
    )
    .unwrap();
    let (code, _, err) = granhydro(&["compare", path.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("`granhydro compare` solves the one-temperature model only"),
        "{err}"
    );
}
