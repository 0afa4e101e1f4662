//! `granhydro simulate` end to end: a short run of the study's N60 G15 bed writes a profile the
//! fit reads and a q-space file `nmr reduce` reads, a JSON summary whose balances close, and a
//! checkpoint that resumes to the same result; bad input exits 2 naming the field.

mod common;
use common::{granhydro, granhydro_json, temp_path};

const BED: &str = r#"particles = 60
grain_diameter_mm = 1.84
grain_mass_mg = 4.98
restitution = 0.87
[container]
tube_diameter_mm = 9.0
wall_restitution = 0.9
[floor]
waveform = "sine"
frequency_hz = 50.0
gamma = 15.0
restitution = 0.9
[run]
warmup_s = 0.5
duration_s = 2.0
bin_width = 0.27
seed = 3
[nmr]
interval_ms = 1.38
q_max = 20.0
q_points = 41
slice_width = 0.5
"#;

fn spec_file(name: &str, text: &str) -> String {
    let path = temp_path(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn a_short_bed_run_feeds_the_fit_and_the_nmr_reduction() {
    let spec = spec_file("bed.toml", BED);
    let out = temp_path("bed-out");
    let out_s = out.to_string_lossy().into_owned();
    let v = granhydro_json(&["simulate", &spec, "--output", &out_s, "--format", "json"]);
    for key in [
        "power_input",
        "heat_input",
        "impact_velocity",
        "impulse_rate",
        "dissipation",
        "collisions",
        "events",
        "simulated_time",
        "impulse_balance_error",
        "energy_balance_error",
    ] {
        assert!(!v[key].is_null(), "missing {key}: {v}");
    }
    // 2 s of a 60-grain bed: the balances close to a few per cent (they are exact in the limit)
    assert!(
        v["impulse_balance_error"].as_f64().unwrap().abs() < 0.05,
        "{v}"
    );
    assert!(
        v["energy_balance_error"].as_f64().unwrap().abs() < 0.05,
        "{v}"
    );
    let data = granhydro_fit::data::ProfileData::read(&out.join("profile.csv")).unwrap();
    assert!(data.z.len() > 10 && data.n_err.is_some() && data.t_err.is_some());
    assert!(
        data.n
            .iter()
            .chain(&data.t)
            .all(|x| x.is_finite() && *x > 0.0)
    );
    let nmr = out.join("nmr_z.csv").to_string_lossy().into_owned();
    let reduced = granhydro_json(&[
        "nmr",
        "reduce",
        &nmr,
        "--dt-ms",
        "1.38",
        "--grain-diameter-mm",
        "1.84",
        "--format",
        "json",
    ]);
    let rows = reduced.as_array().unwrap();
    assert!(rows.len() >= 5, "{reduced}");
    assert!(
        rows.iter()
            .any(|r| r["temperature"].as_f64().is_some_and(|t| t > 0.0))
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["collisions"], v["collisions"]);
}

#[test]
fn a_checkpoint_resumes_to_the_same_result_and_refuses_another_spec() {
    let spec = spec_file("ck.toml", BED);
    let ck = temp_path("ck.json");
    let _ = std::fs::remove_file(&ck);
    let ck_s = ck.to_string_lossy().into_owned();
    let whole = granhydro_json(&["simulate", &spec, "--format", "json"]);
    let first = granhydro_json(&["simulate", &spec, "--checkpoint", &ck_s, "--format", "json"]);
    assert!(ck.exists());
    // the checkpoint holds the end state: resuming runs nothing more and reports the same
    let again = granhydro_json(&["simulate", &spec, "--checkpoint", &ck_s, "--format", "json"]);
    for key in ["collisions", "events", "power_input", "heat_input"] {
        assert_eq!(whole[key], first[key], "{key}");
        assert_eq!(first[key], again[key], "{key}");
    }
    let (code, _, err) = granhydro(&["simulate", &spec, "--checkpoint", &ck_s, "--seed", "9"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("another simulation file or seed"), "{err}");
}

#[test]
fn bad_input_exits_2_naming_what_is_wrong() {
    let unknown = spec_file(
        "bad1.toml",
        &BED.replace("seed = 3", "seed = 3\ncolour = 1"),
    );
    let (code, _, err) = granhydro(&["simulate", &unknown]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("colour"), "{err}");
    let bad = spec_file(
        "bad2.toml",
        &BED.replace("restitution = 0.87", "restitution = 1.5"),
    );
    let (code, _, err) = granhydro(&["simulate", &bad]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("restitution"), "{err}");
    let spec = spec_file("ok.toml", BED);
    let file = spec_file("not-a-dir", "x");
    let (code, _, err) = granhydro(&["simulate", &spec, "--output", &file]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not a directory"), "{err}");
}

/// A run whose end, warm-up 1 s + 2 s averaged of examples/sim/n60g15.toml, once made a chunk
/// boundary round below the time's resolution: `simulate` looped forever at 3.0 s. It ends
/// now, in a fraction of a second; the test gives it a minute before it fails.
#[test]
fn a_run_ending_at_three_seconds_finishes() {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/sim/n60g15.toml"
    );
    let text: String = std::fs::read_to_string(file)
        .unwrap()
        .lines()
        .map(|l| match l.split(' ').next() {
            Some("warmup_s") => "warmup_s = 1.0".to_owned(),
            Some("duration_s") => "duration_s = 2.0".to_owned(),
            _ => l.to_owned(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    let spec = spec_file("three-seconds.toml", &text);
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_granhydro"))
        .args(["simulate", &spec, "--format", "json"])
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if started.elapsed() > std::time::Duration::from_secs(60) {
            let _ = child.kill();
            panic!("simulate did not finish a 3 s run within a minute");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    assert!(status.success());
}
