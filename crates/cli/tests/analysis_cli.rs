//! `granhydro derive`, `mean-free-path` and `nmr` end to end, on the shipped examples.

mod common;
use common::{granhydro, granhydro_json};

fn example(path: &str) -> String {
    format!("{}/../../examples/{path}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn derive_json_keys_and_the_study_values() {
    let base = [
        "derive",
        "--particles",
        "80",
        "--grain-diameter-mm",
        "1.84",
        "--grain-mass-mg",
        "4.98",
        "--tube-diameter-mm",
        "8.7",
        "--frequency-hz",
        "50",
        "--gamma",
        "15",
        "--restitution",
        "0.87",
        "--format",
        "json",
    ];
    let (code, out, err) = granhydro(&base);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let mut keys: Vec<_> = v.as_object().unwrap().keys().cloned().collect();
    keys.sort();
    assert_eq!(
        keys,
        [
            "area_density",
            "fluidization_number",
            "layers",
            "omega_star",
            "peak_base_velocity_cm_s"
        ]
    );
    assert!((v["area_density"].as_f64().unwrap() - 4.56).abs() < 0.005);
    let mut with_q = base.to_vec();
    with_q.extend(["--heat-input", "3.5"]);
    let (_, out, _) = granhydro(&with_q);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    for k in ["power_w", "impact_velocity_cm_s", "impact_velocity_ratio"] {
        assert!(v[k].as_f64().is_some(), "{k}");
    }
    assert!((v["impact_velocity_ratio"].as_f64().unwrap() - 0.110).abs() < 0.0005);
    let mut bad = base.to_vec();
    bad[14] = "1.5";
    let (code, _, err) = granhydro(&bad);
    assert_eq!(code, 2);
    assert!(err.contains("restitution"), "{err}");
}

#[test]
fn mean_free_path_json() {
    let (code, out, _) = granhydro(&["mean-free-path", "--density", "0.85", "--format", "json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert!((v["lambda"].as_f64().unwrap() - 0.0983).abs() < 5e-5);
    assert!(v.get("crossover_time_ms").is_none());
    let (_, out, _) = granhydro(&[
        "mean-free-path",
        "--density",
        "0.41",
        "--temperature",
        "0.5",
        "--grain-diameter-mm",
        "1.84",
        "--format",
        "json",
    ]);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert!((v["crossover_time_ms"].as_f64().unwrap() - 8.5).abs() < 0.05);
    let (code, _, err) = granhydro(&["mean-free-path", "--density", "1.2"]);
    assert_eq!(code, 2);
    assert!(err.contains("contact density"), "{err}");
}

#[test]
fn nmr_pipeline_on_the_examples() {
    let dir = std::env::temp_dir().join(format!("granhydro-nmr-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let prop = dir.join("prop.csv");
    let rows = granhydro_json(&[
        "nmr",
        "reduce",
        &example("nmr/qspace.csv"),
        "--dt-ms",
        "1.38",
        "--grain-diameter-mm",
        "1.84",
        "--format",
        "json",
    ]);
    assert_eq!(rows.as_array().unwrap().len(), 15);
    let (code, _, err) = granhydro(&[
        "nmr",
        "propagator",
        &example("nmr/qspace.csv"),
        "--output",
        prop.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let svg = dir.join("alpha.svg");
    let rows = granhydro_json(&[
        "nmr",
        "alpha",
        prop.to_str().unwrap(),
        "--format",
        "json",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    let rows = rows.as_array().unwrap();
    // The examples were made with α rising linearly from 1.6 (1 mm) to 1.95 (15 mm).
    for r in rows {
        let z = r["v"].as_f64().unwrap();
        let truth = 1.6 + 0.35 * (z - 1.0) / 14.0;
        let (a, e) = (
            r["alpha"].as_f64().unwrap(),
            r["alpha_err"].as_f64().unwrap(),
        );
        assert!(
            (a - truth).abs() < 4.0 * e + 0.01,
            "z = {z}: {a} ± {e} vs {truth}"
        );
    }
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("Gaussian"));
    // the reference lines: each its own colour and dash pattern, not the gridlines' grey
    let refs = common::svg_groups(&text, "reference");
    assert_eq!(refs.len(), 2);
    let strokes: Vec<&str> = refs
        .iter()
        .map(|g| {
            let body = common::svg_group_body(&text, g);
            common::svg_attr(body, "stroke").unwrap()
        })
        .collect();
    assert_ne!(strokes[0], strokes[1]);
    assert!(strokes.iter().all(|s| *s != "#000000"), "{strokes:?}");
    let dashes: Vec<_> = refs
        .iter()
        .map(|g| common::svg_attr(g, "stroke-dasharray"))
        .collect();
    assert!(dashes[0].is_some() && dashes[0] != dashes[1], "{dashes:?}");
    let (code, out, _) = granhydro(&[
        "nmr",
        "cylinder",
        &example("nmr/horizontal.csv"),
        "--sphere-diameter-mm",
        "1.84",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let (d, e) = (
        v["diameter_mm"].as_f64().unwrap(),
        v["diameter_err_mm"].as_f64().unwrap(),
    );
    assert!((d - 8.7).abs() < 2.0 * e, "{d} ± {e}");
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "v,q\n1,2\n").unwrap();
    let (code, _, err) = granhydro(&["nmr", "reduce", bad.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("line 1") && err.contains("h_re"), "{err}");
}

/// Four points at only two |x| (two heights of one slice) leave the fits' covariances
/// singular: the text says "undetermined" and never NaN, the JSON has null.
#[test]
fn missing_standard_errors_are_undetermined_not_nan() {
    let dir = std::env::temp_dir().join(format!("granhydro-undetermined-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cylinder = dir.join("cylinder.csv");
    std::fs::write(&cylinder, "x,p\n-1,0.5\n-1,0.5\n1,0.5\n1,0.5\n").unwrap();
    let path = cylinder.to_str().unwrap();
    let (code, out, err) = granhydro(&["nmr", "cylinder", path]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("± undetermined mm") && !out.contains("NaN"),
        "{out}"
    );
    let v = granhydro_json(&["nmr", "cylinder", path, "--format", "json"]);
    assert!(
        v["diameter_err_mm"].is_null() && v["diameter_mm"].is_f64(),
        "{v}"
    );

    let propagator = dir.join("propagator.csv");
    std::fs::write(
        &propagator,
        "v,du,p\n1,-1,0.5\n1,-1,0.5\n1,1,0.5\n1,1,0.5\n1,1,0.5\n",
    )
    .unwrap();
    let path = propagator.to_str().unwrap();
    let (code, out, err) = granhydro(&["nmr", "alpha", path]);
    assert_eq!(code, 0, "{err}");
    assert!(!out.contains("NaN"), "{out}");
    assert!(out.lines().next().unwrap().contains("height [mm]"), "{out}");
    let row = out.lines().nth(1).unwrap();
    assert_eq!(row.matches("undetermined").count(), 2, "{out}");
    assert!(
        out.contains("undetermined: the fit's covariance is singular"),
        "{out}"
    );
    let v = granhydro_json(&["nmr", "alpha", path, "--format", "json"]);
    assert!(
        v[0]["alpha_err"].is_null() && v[0]["sigma_err"].is_null(),
        "{v}"
    );
    assert!(v[0]["alpha"].is_f64(), "{v}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn derive_defines_the_power_and_mfp_prints_the_contact_density() {
    let (code, out, err) = granhydro(&[
        "derive",
        "--particles",
        "60",
        "--grain-diameter-mm",
        "1.84",
        "--grain-mass-mg",
        "4.98",
        "--tube-diameter-mm",
        "8.7",
        "--frequency-hz",
        "50",
        "--gamma",
        "15",
        "--restitution",
        "0.87",
        "--heat-input",
        "3.4",
    ]);
    assert_eq!(code, 0, "{err}");
    let power = out.lines().find(|l| l.starts_with("power P")).unwrap();
    assert!(power.contains("P = (π D²/4) q0* m (g/d)^(3/2)"), "{power}");
    assert!(!out.contains("q_z") && !out.contains("^{"), "{out}");
    // every value starts in the same column, after a label and at least one space
    for line in out.lines() {
        let chars: Vec<char> = line.chars().collect();
        assert!(
            chars.len() > 40 && chars[39] == ' ' && chars[40] != ' ',
            "{line:?}"
        );
    }
    // the density beyond n0* = (6/π) φ0: the message gives the number, for φ0 = 0.6 and 0.5
    let (code, _, err) = granhydro(&["mean-free-path", "--density", "1.2"]);
    assert_eq!(code, 2);
    assert!(err.contains("n0* = (6/π) φ0 = 1.1459"), "{err}");
    let (_, _, err) = granhydro(&[
        "mean-free-path",
        "--density",
        "1.0",
        "--packing-fraction",
        "0.5",
    ]);
    assert!(
        err.contains("= 0.9549") && err.contains("φ0 = 0.5"),
        "{err}"
    );
}

/// Help texts are plain text: exponents in parentheses, not LaTeX braces; the scores of `ivp`
/// are explained.
#[test]
fn help_texts_have_no_latex_and_explain_the_scores() {
    let commands: [&[&str]; 12] = [
        &["solve"],
        &["compare"],
        &["fit"],
        &["synth"],
        &["derive"],
        &["mean-free-path"],
        &["ivp"],
        &["closure", "eval"],
        &["nmr", "reduce"],
        &["nmr", "propagator"],
        &["nmr", "alpha"],
        &["nmr", "cylinder"],
    ];
    for command in commands {
        let args = [command, &["--help"]].concat();
        let (code, out, err) = granhydro(&args);
        assert_eq!(code, 0, "{args:?}: {err}");
        assert!(
            !out.contains("^{") && !out.contains("}^"),
            "{args:?}: {out}"
        );
    }
    let (_, out, _) = granhydro(&["ivp", "--help"]);
    assert!(
        out.contains("significant correct digits")
            && out.contains("mixed-error significant digits"),
        "{out}"
    );
    let (_, out, _) = granhydro(&["solve", "--help"]);
    assert!(out.contains("m (g/d)^(3/2)"), "{out}");
}

#[test]
fn nmr_reduce_explains_a_temperature_it_did_not_compute() {
    let data = example("nmr/qspace.csv");
    let (code, out, err) = granhydro(&["nmr", "reduce", &data]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with(&format!("{:>11}", "height [mm]")), "{out}");
    assert!(
        out.contains("T*: - where not computed; give --dt-ms and --grain-diameter-mm"),
        "{out}"
    );
    let (_, out, _) = granhydro(&[
        "nmr",
        "reduce",
        &data,
        "--dt-ms",
        "1.38",
        "--grain-diameter-mm",
        "1.84",
    ]);
    assert!(
        !out.contains("where not computed") && !out.contains(" - "),
        "{out}"
    );
}

/// Issue 31, item 13: a q-space file with one q per slice resolves no displacement; it was
/// written as 258 rows of `du = NaN`, and is now refused, no file written.
#[test]
fn a_propagator_needs_two_q_values_per_slice() {
    let data = common::temp_path("one-q.csv");
    std::fs::write(&data, "v,q,h_re\n1,0,1\n2,0,1\n").unwrap();
    let out = common::temp_path("one-q-propagator.csv");
    let (code, _, err) = common::granhydro(&[
        "nmr",
        "propagator",
        data.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("single distinct q value"), "{err}");
    assert!(!out.exists());
}

/// Issue 31, item 13: a displacement time whose T* = (Δu_rms/Δt)²/(g d) underflows (Δt =
/// 1e308 ms) is refused (exit 2, the arguments named) instead of printing T* = 0.0000, one whose
/// T* overflows (a grain diameter of 1e-320 mm) too, and a closure's state prints tiny numbers
/// short.
#[test]
fn absurd_nmr_scales_are_refused_and_tiny_states_print_short() {
    let qspace = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/nmr/qspace.csv");
    for (dt, d, why) in [
        ("1e308", "1.84", "below the smallest number"),
        ("1.38", "1e-320", "not a finite number"),
    ] {
        let args = [
            "nmr",
            "reduce",
            qspace,
            "--dt-ms",
            dt,
            "--grain-diameter-mm",
            d,
        ];
        let (code, out, err) = granhydro(&args);
        assert!(code == 2 && err.contains(why), "{err}");
        assert!(!out.contains("0.0000"), "{out}");
    }
    let (code, out, err) = granhydro(&[
        "closure",
        "eval",
        "--closure",
        "lun",
        "--restitution",
        "0.9",
        "--density",
        "0.5",
        "--temperature",
        "1e-320",
    ]);
    assert_eq!(code, 0, "{err}");
    let title = out.lines().next().unwrap();
    assert!(
        title.contains("T* = 1e-320") && title.len() < 200,
        "{title}"
    );
}
