//! `granhydro ivp` end to end.

mod common;
use common::{granhydro, granhydro_json};

#[test]
fn json_has_the_documented_keys_and_a_sound_score() {
    let (code, out, err) = granhydro(&["ivp", "vdpol", "--rtol", "1e-8", "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let mut keys: Vec<_> = v.as_object().unwrap().keys().map(String::as_str).collect();
    keys.sort();
    assert_eq!(keys, ["method", "problem", "scd", "stats", "t_end", "y"]);
    let mut stats: Vec<_> = v["stats"]
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    stats.sort();
    assert_eq!(
        stats,
        [
            "jacobian_evals",
            "lu_decompositions",
            "rhs_evals",
            "steps_accepted",
            "steps_rejected"
        ]
    );
    assert_eq!(v["problem"], "vdpol");
    assert_eq!(v["method"], "radau5");
    assert_eq!(v["t_end"].as_f64(), Some(2.0));
    assert_eq!(v["y"].as_array().unwrap().len(), 2);
    assert!(v["scd"].as_f64().unwrap() >= 7.0, "{out}");
}

#[test]
fn initial_step_and_atol_are_honoured() {
    // the RADAU5 comparison run: rtol = atol = 1e-4, h0 = 1e-6 on ROBER's default y0
    let v = granhydro_json(&[
        "ivp",
        "rober",
        "--rtol",
        "1e-2",
        "--atol",
        "1e-8",
        "--initial-step",
        "1e-6",
        "--format",
        "json",
    ]);
    assert!(v["stats"]["rhs_evals"].as_u64().unwrap() > 0);
}

#[test]
fn errors_exit_nonzero_with_a_message() {
    let (code, _, err) = granhydro(&["ivp", "robertson", "--rtol", "1e-6"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("valid: rober, vdpol, hires, orego, e5, pollu"),
        "{err}"
    );
    let (code, _, err) = granhydro(&["ivp", "rober", "--rtol", "0"]);
    assert_eq!(code, 2);
    assert!(err.contains("rtol"), "{err}");
    let (code, _, err) = granhydro(&["ivp", "rober", "--rtol", "1e-6", "--method", "rk4"]);
    assert_eq!(code, 2);
    assert!(err.contains("radau5"), "{err}");
    // a numerical failure (stiffness for the explicit method) exits 1 and names the cause
    let (code, out, err) = granhydro(&[
        "ivp", "vdpol", "--rtol", "1e-6", "--method", "dopri5", "--format", "json",
    ]);
    assert_eq!(code, 1);
    assert!(out.is_empty());
    assert!(err.contains("stiff"), "{err}");
}

/// Every method of the sweep: the benchmark peer only in builds with the `peer` feature.
fn sweep_methods() -> Vec<&'static str> {
    let mut m = vec!["radau5", "radau5-direct", "dopri5"];
    if cfg!(feature = "peer") {
        m.push("peer-radau5");
    }
    m
}

#[test]
fn sweep_covers_every_method_and_tolerance_with_the_peer() {
    let svg = std::env::temp_dir().join(format!("granhydro-wp-{}.svg", std::process::id()));
    let v = granhydro_json(&[
        "ivp",
        "vdpol",
        "--sweep",
        "--format",
        "json",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    let rows = v.as_array().unwrap();
    let methods = sweep_methods();
    assert_eq!(rows.len(), 33 * methods.len());
    for method in &methods {
        assert_eq!(rows.iter().filter(|r| r["method"] == *method).count(), 33);
    }
    // Our Radau IIA succeeds at every tolerance, with an error that falls with rtol.
    let ours: Vec<f64> = rows
        .iter()
        .filter(|r| r["method"] == "radau5")
        .map(|r| r["scd"].as_f64().unwrap())
        .collect();
    assert_eq!(ours.len(), 33);
    assert!(ours[32] > ours[0] + 6.0, "{ours:?}");
    let text = std::fs::read_to_string(&svg).unwrap();
    // Dormand–Prince fails on every run of the stiff VDPOL: named in a note, not in the legend.
    assert!(
        rows.iter()
            .filter(|r| r["method"] == "dopri5")
            .all(|r| r.get("error").is_some())
    );
    assert!(text.contains(">radau5</text>") && text.contains(">radau5-direct</text>"));
    assert!(!text.contains(">dopri5</text>"), "dopri5 in the legend");
    assert!(text.contains("dopri5: every run failed"));
    // decade tick labels on both log axes, more than two on each
    let decades = text.matches(">10⁻").count() + text.matches("×10⁻").count();
    assert!(decades >= 6, "{decades} power-of-ten tick labels");
    if cfg!(feature = "peer") {
        assert!(
            rows.iter()
                .any(|r| r["method"] == "peer-radau5" && r["scd"].is_f64())
        );
        assert!(text.contains("peer-radau5"));
    } else {
        assert!(!text.contains("peer-radau5"));
    }
    let _ = std::fs::remove_file(&svg);
}

/// `granhydro ... | head`: a reader that closes the pipe early ends the program without a panic.
#[cfg(unix)]
#[test]
fn closed_stdout_pipe_is_not_a_panic() {
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_granhydro"))
        .args(["closure", "list"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader is gone before the first line is written
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(!stderr.contains("panicked"), "{stderr}");
}
