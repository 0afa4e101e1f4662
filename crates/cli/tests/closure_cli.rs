//! `granhydro closure ...` end to end: output contract and error behaviour.

mod common;
use common::{granhydro, granhydro_json};

#[test]
fn list_names_every_builtin_with_its_paper() {
    let (code, out, _) = granhydro(&["closure", "list"]);
    assert_eq!(code, 0);
    assert_eq!(out.lines().count(), 5);
    for (name, paper) in [
        ("garzo-dufty", "Phys. Rev. E 59, 5895"),
        ("lun", "J. Fluid Mech. 140, 223"),
        ("sela-goldhirsch", "J. Fluid Mech. 361, 41"),
        ("elastic-enskog", "Enskog"),
        ("brey-dufty-kim-santos", "Phys. Rev. E 58, 4638"),
    ] {
        assert!(
            out.lines()
                .any(|l| l.starts_with(name) && l.contains(paper)),
            "{out}"
        );
    }
}

#[test]
fn eval_json_has_exactly_the_five_keys_and_matches_the_library() {
    let v = granhydro_json(&[
        "closure",
        "eval",
        "--closure",
        "garzo-dufty",
        "--restitution",
        "0.87",
        "--density",
        "0.85",
        "--temperature",
        "10",
        "--format",
        "json",
    ]);
    let obj = v.as_object().unwrap();
    let mut keys: Vec<_> = obj.keys().map(String::as_str).collect();
    keys.sort();
    assert_eq!(keys, ["dfdn", "f", "kappa", "mu", "pc"]);
    let lib = granhydro_closures::closure_by_name("garzo-dufty", Some(0.87), None)
        .unwrap()
        .coefficients(granhydro_closures::State::new(0.85, 10.0))
        .unwrap();
    assert_eq!(obj["kappa"].as_f64().unwrap(), lib.kappa);
    assert_eq!(obj["mu"].as_f64().unwrap(), lib.mu);
    // the reference table's row (garzo_dufty.csv: e = 0.87, n = 0.85, T = 10)
    assert!((obj["pc"].as_f64().unwrap() / 89.31225141873965 - 1.0).abs() < 1e-12);
}

#[test]
fn eval_from_a_closure_file() {
    let dir = std::env::temp_dir().join(format!("granhydro-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("spec.toml");
    std::fs::write(
        &spec,
        "type = \"lun\"\nrestitution = 0.9\npair_correlation = \"torquato\"\n",
    )
    .unwrap();
    let (code, out, err) = granhydro(&[
        "closure",
        "eval",
        "--closure-file",
        spec.to_str().unwrap(),
        "--density",
        "0.5",
        "--temperature",
        "1",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert!(
        v["mu"].as_f64().unwrap() < 0.0,
        "Lun's mu is negative: {out}"
    );
    std::fs::write(&spec, "type = \"lun\"\nrestitution = \"high\"\n").unwrap();
    let (code, _, err) = granhydro(&[
        "closure",
        "eval",
        "--closure-file",
        spec.to_str().unwrap(),
        "--density",
        "0.5",
        "--temperature",
        "1",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("spec.toml"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_exits_2_with_a_message_and_no_panic() {
    let cases: &[(&[&str], &str)] = &[
        (
            &["--closure", "garzo", "--restitution", "0.9"],
            "unknown closure `garzo`",
        ),
        (&["--closure", "lun", "--restitution", "1.5"], "(0, 1]"),
        (&["--closure", "lun", "--restitution", "0"], "(0, 1]"),
        (&["--closure", "lun", "--restitution", "NaN"], "(0, 1]"),
        (
            &[
                "--closure",
                "lun",
                "--restitution",
                "0.9",
                "--pair-correlation",
                "py",
            ],
            "carnahan-starling",
        ),
        (
            &[
                "--closure",
                "brey-dufty-kim-santos",
                "--restitution",
                "0.9",
                "--pair-correlation",
                "torquato",
            ],
            "pair_correlation",
        ),
        (&["--closure", "lun"], "restitution"),
    ];
    for (spec, needle) in cases {
        let mut args = vec!["closure", "eval"];
        args.extend_from_slice(spec);
        args.extend_from_slice(&["--density", "0.3", "--temperature", "1"]);
        let (code, out, err) = granhydro(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty());
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    for (n, t, needle) in [
        ("-0.1", "1", "density"),
        ("2.0", "1", "pole"),
        ("0.3", "0", "temperature"),
        ("0.3", "inf", "temperature"),
        ("0", "1", "infinite"),
    ] {
        let (code, _, err) = granhydro(&[
            "closure",
            "eval",
            "--closure",
            "garzo-dufty",
            "--restitution",
            "0.9",
            "--density",
            n,
            "--temperature",
            t,
        ]);
        assert_eq!(code, 2, "{n} {t}: {err}");
        assert!(err.contains(needle), "{err}");
    }
    let (code, _, err) = granhydro(&[
        "closure",
        "eval",
        "--closure",
        "lun",
        "--density",
        "x",
        "--temperature",
        "1",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("--density"), "{err}");
}

#[test]
fn closure_files_bare_or_as_in_a_scene_in_toml_or_json() {
    let dir = std::env::temp_dir().join(format!("granhydro-cli-forms-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let eval = |path: &std::path::Path, extra: &[&str]| {
        let mut args = vec![
            "closure",
            "eval",
            "--closure-file",
            path.to_str().unwrap(),
            "--density",
            "0.5",
            "--temperature",
            "1",
            "--format",
            "json",
        ];
        args.extend_from_slice(extra);
        granhydro(&args)
    };
    let lun = |e: &str| {
        granhydro_json(&[
            "closure",
            "eval",
            "--closure",
            "lun",
            "--restitution",
            e,
            "--density",
            "0.5",
            "--temperature",
            "1",
            "--format",
            "json",
        ])
    };
    let expected = lun("0.9");
    for (name, text) in [
        ("bare.toml", "type = \"lun\"\nrestitution = 0.9\n"),
        (
            "scene-form.toml",
            "closure = { type = \"lun\", restitution = 0.9 }\n",
        ),
        ("bare.json", r#"{"type": "lun", "restitution": 0.9}"#),
        (
            "scene-form.json",
            r#"{"closure": {"type": "lun", "restitution": 0.9}}"#,
        ),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let (code, out, err) = eval(&path, &[]);
        assert_eq!(code, 0, "{name}: {err}");
        let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
        assert_eq!(v, expected, "{name}");
        // a flag overrides the file's parameter
        let (code, out, err) = eval(&path, &["--restitution", "0.8"]);
        assert_eq!(code, 0, "{name}: {err}");
        let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
        assert_eq!(v, lun("0.8"), "{name} --restitution 0.8");
    }
    let path = dir.join("broken.json");
    std::fs::write(&path, r#"{"type": "lun", "restitution": }"#).unwrap();
    let (code, _, err) = eval(&path, &[]);
    assert_eq!(code, 2);
    assert!(
        err.contains("broken.json") && err.contains("invalid JSON closure file"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
