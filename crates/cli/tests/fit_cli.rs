//! `granhydro fit` and `granhydro synth` end to end.

mod common;
use common::{granhydro, granhydro_json};
use std::path::PathBuf;

fn tmp_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("granhydro-fit-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn study() -> String {
    format!(
        "{}/../../examples/study/study.toml",
        env!("CARGO_MANIFEST_DIR")
    )
}

#[test]
fn fit_json_has_the_documented_keys_and_recovers_the_truth() {
    let v = granhydro_json(&["fit", &study(), "--format", "json"]);
    for key in [
        "closure",
        "parameters",
        "chi2",
        "reduced_chi2",
        "dof",
        "aic",
        "bic",
        "converged",
        "stats",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["converged"], true);
    let params = v["parameters"].as_array().unwrap();
    let names: Vec<&str> = params.iter().map(|p| p["name"].as_str().unwrap()).collect();
    assert_eq!(names[0], "restitution");
    assert!(names.contains(&"N60 G15/heat_input") && names.contains(&"N60 G15/floor"));
    // The synthetic data came from ε = 0.87: within 3 standard errors.
    let (e, se) = (
        params[0]["value"].as_f64().unwrap(),
        params[0]["stderr"].as_f64().unwrap(),
    );
    assert!((e - 0.87).abs() < 3.0 * se, "{e} ± {se}");
    assert!(v["reduced_chi2"].as_f64().unwrap() < 1.5);
}

#[test]
fn several_closures_give_an_array_and_a_plot() {
    let svg = tmp_dir().join("fit.svg");
    let v = granhydro_json(&[
        "fit",
        &study(),
        "--closures",
        "garzo-dufty,elastic-enskog",
        "--format",
        "json",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    let items = v.as_array().unwrap();
    assert_eq!(items.len(), 2);
    // The data were made with Garzó–Dufty: it wins on χ², AIC and BIC.
    assert!(items[0]["chi2"].as_f64() < items[1]["chi2"].as_f64());
    assert!(items[0]["aic"].as_f64() < items[1]["aic"].as_f64());
    assert!(
        std::fs::read_to_string(&svg)
            .unwrap()
            .contains("elastic-enskog")
    );
    let (code, _, err) = granhydro(&["fit", &study(), "--closures", "nope"]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown closure `nope`"), "{err}");
}

#[test]
fn synth_is_reproducible_from_its_seed() {
    let dir = tmp_dir();
    let (a, b, c) = (dir.join("a.csv"), dir.join("b.csv"), dir.join("c.csv"));
    for (path, seed) in [(&a, "7"), (&b, "7"), (&c, "8")] {
        let (code, _, err) = granhydro(&[
            "synth",
            "--example",
            "n60g15",
            "--heights",
            "0.5:0.27:8",
            "--noise",
            "0.03",
            "--seed",
            seed,
            "--floor",
            "0.3",
            "--output",
            path.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
    }
    let (ta, tb, tc) = (
        std::fs::read_to_string(&a).unwrap(),
        std::fs::read_to_string(&b).unwrap(),
        std::fs::read_to_string(&c).unwrap(),
    );
    assert_eq!(ta, tb);
    assert_ne!(ta, tc);
    assert!(ta.starts_with("z,n,T,n_err,T_err\n"));
    assert_eq!(ta.lines().count(), 1 + 28);
    for bad in ["1:0:5", "a,b", "5:1:1", ""] {
        let (code, _, err) = granhydro(&[
            "synth",
            "--example",
            "n60g15",
            "--heights",
            bad,
            "--noise",
            "0.03",
            "--output",
            dir.join("never.csv").to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "{bad}: {err}");
    }
    assert!(!dir.join("never.csv").exists());
}

#[test]
fn bad_study_and_data_files_name_file_line_and_column() {
    let dir = tmp_dir();
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let study_for = |data: &str| {
        write(
            "s.toml",
            &format!(
                "closure = {{ type = \"garzo-dufty\", restitution = 0.9 }}\nfit = [\"restitution\"]\n\
                 [[dataset]]\nname = \"A\"\nfile = \"{data}\"\narea_density = 3.42\nheat_input = 3.0\n"
            ),
        )
    };
    write("missing.csv", "z,n\n1,0.5\n");
    write("nonnum.csv", "z,n,T\n1,0.5,1.0\n2,abc,1.0\n");
    write("empty.csv", "z,n,T\n");
    let cases = [
        ("missing.csv", vec!["missing.csv", "line 1", "column `T`"]),
        (
            "nonnum.csv",
            vec![
                "nonnum.csv",
                "line 3",
                "column `n`",
                "`abc` is not a number",
            ],
        ),
        ("empty.csv", vec!["empty.csv", "no data rows"]),
        ("absent.csv", vec!["absent.csv", "cannot read"]),
    ];
    for (file, expect) in cases {
        let s = study_for(file);
        let (code, _, err) = granhydro(&["fit", s.to_str().unwrap()]);
        assert_eq!(code, 2, "{file}: {err}");
        for e in expect {
            assert!(err.contains(e), "{file}: expected `{e}` in {err}");
        }
    }
    let s = write(
        "u.toml",
        "closure = { type = \"nope\", restitution = 0.9 }\n[[dataset]]\nname = \"A\"\nfile = \"x.csv\"\narea_density = 1\nheat_input = 1\n",
    );
    let (code, _, err) = granhydro(&["fit", s.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("nope"), "{err}");
}

#[test]
fn profile_intervals_bracket_every_fitted_parameter() {
    let v = granhydro_json(&[
        "fit",
        &study(),
        "--profile-intervals",
        "2",
        "--format",
        "json",
    ]);
    for p in v["parameters"].as_array().unwrap() {
        let iv = &p["interval"];
        let (lo, hi, x) = (
            iv["lower"]["value"].as_f64().unwrap(),
            iv["upper"]["value"].as_f64().unwrap(),
            p["value"].as_f64().unwrap(),
        );
        let se = p["stderr"].as_f64().unwrap();
        assert_eq!(iv["sigmas"], 2.0);
        assert_eq!(iv["lower"]["kind"], "found", "{p}");
        assert_eq!(iv["upper"]["kind"], "found", "{p}");
        // whole-bed data: χ² is close to quadratic, so the interval is near ±2σ
        assert!(lo < x && x < hi, "{p}");
        for half in [x - lo, hi - x] {
            assert!(half > 2.0 * se / 1.5 && half < 1.5 * 2.0 * se, "{p}");
        }
    }
    // and the same study without the flag carries no intervals
    let plain = granhydro_json(&["fit", &study(), "--format", "json"]);
    assert!(plain["parameters"][0]["interval"].is_null());
}

#[test]
fn a_profile_interval_width_that_is_not_positive_is_refused() {
    let (code, _, err) = granhydro(&["fit", &study(), "--profile-intervals=-1"]);
    assert_eq!(code, 2);
    assert!(err.contains("positive number"), "{err}");
}

/// A data set of four heights far above the bed's top (data may not repeat a height; up there
/// the model is the top's state, whatever the floor) cannot determine three parameters: the
/// text says "undetermined" (not "-"), the JSON has null, and the stopping reason is in words.
#[test]
fn undetermined_errors_and_the_stopping_reason_are_said_in_words() {
    let dir = tmp_dir().join("one-height");
    std::fs::create_dir_all(&dir).unwrap();
    let rows: String = (0..4)
        .map(|k| format!("{},0.5,1.5,0.02,0.05\n", 500.0 + f64::from(k)))
        .collect();
    std::fs::write(dir.join("d.csv"), format!("z,n,T,n_err,T_err\n{rows}")).unwrap();
    let study = dir.join("study.toml");
    std::fs::write(
        &study,
        "closure = { type = \"garzo-dufty\", restitution = 0.87 }\nfit = [\"restitution\"]\n\
         [[dataset]]\nname = \"one height\"\nfile = \"d.csv\"\narea_density = 3.42\n\
         heat_input = 3.4\nfloor = 0.5\n",
    )
    .unwrap();
    let (code, out, err) = granhydro(&["fit", study.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let restitution = out
        .lines()
        .find(|l| l.trim_start().starts_with("restitution"))
        .unwrap();
    assert!(restitution.contains("± undetermined"), "{out}");
    assert!(!out.contains(" - ") && !out.contains("NaN"), "{out}");
    assert!(out.contains("warning: the covariance is singular"), "{out}");
    // the stopping reason in words, not MINPACK's name
    let first = out.lines().next().unwrap();
    assert!(first.contains("converged: "), "{first}");
    for name in ["Ftol", "Xtol", "Gtol"] {
        assert!(!first.contains(name), "{first}");
    }
    let v = granhydro_json(&["fit", study.to_str().unwrap(), "--format", "json"]);
    assert!(v["parameters"][0]["stderr"].is_null(), "{v}");
}

/// Issue 31, "comparison runs": with `normalize = true` Sela–Goldhirsch's start model puts no
/// mass in N80's measured heights, so it cannot be fitted; the comparison still reports every
/// closure (the failed one with its reason) and exits 0, and fails only when none is fitted.
#[test]
fn a_comparison_reports_a_closure_that_cannot_be_fitted_and_goes_on() {
    let dir = tmp_dir().join("normalized");
    std::fs::create_dir_all(&dir).unwrap();
    let examples = PathBuf::from(study()).parent().unwrap().to_path_buf();
    for name in ["n45g15.csv", "n60g15.csv", "n80g15.csv", "n60g18.csv"] {
        std::fs::copy(examples.join(name), dir.join(name)).unwrap();
    }
    let text = std::fs::read_to_string(study())
        .unwrap()
        .lines()
        .map(|l| {
            if l.starts_with("floor = ") {
                format!("{l}\nnormalize = true")
            } else {
                l.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let path = dir.join("study.toml");
    std::fs::write(&path, text).unwrap();
    let p = path.to_str().unwrap();
    let v = granhydro_json(&[
        "fit",
        p,
        "--closures",
        "garzo-dufty,sela-goldhirsch",
        "--format",
        "json",
    ]);
    let entries = v.as_array().unwrap();
    assert_eq!(entries.len(), 2);
    assert_eq!(entries[0]["closure"], "garzo-dufty");
    assert!(entries[0]["error"].is_null() && entries[0]["chi2"].is_number());
    assert_eq!(entries[1]["closure"], "sela-goldhirsch");
    assert_eq!(entries[1]["kind"], "input");
    let why = entries[1]["error"].as_str().unwrap();
    assert!(why.contains("normalizing needs"), "{why}");
    let (code, out, _) = granhydro(&["fit", p, "--closures", "garzo-dufty,sela-goldhirsch"]);
    assert_eq!(code, 0);
    assert!(
        out.contains("sela-goldhirsch: not fitted: fit with sela-goldhirsch:"),
        "{out}"
    );
    // alone, the closure that cannot be fitted is the run's error
    let (code, _, err) = granhydro(&["fit", p, "--closures", "sela-goldhirsch"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("normalizing needs"), "{err}");
}

/// A study whose data sets take q0* from their drive (examples/study/drive-two.toml: the
/// simulated study beds, two temperatures, the tube's wall, the small-amplitude floor): no
/// heat-input parameter is fitted, the JSON names the temperature model; a data set with both
/// a heat input and a floor condition, or neither, is refused naming the keys.
#[test]
fn a_study_with_floor_conditions_fits_eps_and_floors_only() {
    let file = format!(
        "{}/../../examples/study/drive-two.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let v = granhydro_json(&["fit", &file, "--format", "json"]);
    assert_eq!(v["temperature_model"], "two-temperature");
    let names: Vec<&str> = v["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "restitution",
            "n45g15/floor",
            "n60g15/floor",
            "n80g15/floor",
            "n60g18/floor"
        ]
    );
    let dir = tmp_dir();
    std::fs::write(
        dir.join("d.csv"),
        "z,n,T\n0.5,1.0,2.0\n1.0,0.9,1.9\n1.5,0.8,1.8\n",
    )
    .unwrap();
    for (keys, why) in [
        (
            "heat_input = 1.0\nfloor_condition = { type = \"sine-floor\", velocity_amplitude = 3.0, restitution = 0.9 }\n",
            "not both",
        ),
        ("", "one of them"),
    ] {
        let study = dir.join("drive.toml");
        std::fs::write(
            &study,
            format!(
                "closure = {{ type = \"lun\", restitution = 0.9 }}\n[[dataset]]\nname = \"a\"\n\
                 file = \"d.csv\"\narea_density = 1.0\n{keys}"
            ),
        )
        .unwrap();
        let (code, _, err) = granhydro(&["fit", study.to_str().unwrap()]);
        assert!(
            code == 2 && err.contains("floor_condition") && err.contains(why),
            "{err}"
        );
    }
}
