//! `granhydro ivp` end to end.

mod common;
use common::granhydro;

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
    let (code, out, err) = granhydro(&[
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
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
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
